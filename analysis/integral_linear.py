"""The linearization at the identity of a law with a sampled-data controller state (the integral SMC's ζ), for any
unconstrained system kit: analysis.generic_linear's chart (z = log g, ṙ; shape and momentum held at 0) with the
controller state x_c appended, ẋ_c = ``law.controller_state_rate`` (the continuous-time rate its update
discretizes; anti-windup inactive at the identity). python-control's ``linearize`` at several steps; the spread says
whether the Jacobian exists (as geosmc.baselines.linear.jacobian)."""
from __future__ import annotations

import numpy as np


def field(law):
    """(f(t, x, u) of the closed loop with the controller state, n_states)."""
    from geosmc.control import Reference
    from geosmc.simulate.simulator import ClosedLoop, InitialState

    S = law.system
    G = S.group
    n, m = G.dim, S.shape_dim
    nc = len(law.initial_controller_state())
    ref = Reference(G.identity(), np.zeros(n), np.zeros(n))
    cl = ClosedLoop(law, lambda t: ref)
    r0, p0 = np.zeros(m), np.zeros(S.momentum_dim)

    def f(t, x, u=None, params=None):
        z, rdot, xc = np.asarray(x[:n], float), np.asarray(x[n:n + m], float), np.asarray(x[n + m:], float)
        y = cl.pack(InitialState(G.exp(z), r0, rdot, p0))
        tau, d = cl.control(0.0, y, xc)
        dy = cl.plant_rhs(0.0, y, tau)
        xi = S.body_velocity(r0, rdot, p0)
        return np.concatenate([G.right_jacobian_inv(z) @ xi, dy[cl.ng + m:cl.ng + 2 * m],
                               law.controller_state_rate(xc, d)])

    return f, n + m + nc


def jacobian(law, eps_list=(1e-4, 1e-6, 1e-8)) -> dict:
    """{"A", "poles", "relative_spread", "smooth"} of the loop at (e, ṙ = 0, x_c = 0)."""
    import control

    f, N = field(law)
    sys = control.nlsys(lambda t, x, u, params: f(t, x), None, states=N, inputs=0, outputs=N, name="closed_loop")
    mats = [np.asarray(control.linearize(sys, np.zeros(N), np.zeros(0), eps=e).A, float) for e in eps_list]
    ref = mats[1]
    scale = max(float(np.max(np.abs(mm))) for mm in mats)
    spread = max(float(np.max(np.abs(mm - ref))) for mm in mats) / max(scale, 1e-300)
    return {"A": ref, "poles": np.linalg.eigvals(ref), "relative_spread": spread, "smooth": bool(spread < 1e-3)}
