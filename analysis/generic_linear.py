"""A generic linearization at the identity for any unconstrained system kit (Thm 3.3's closed loop).

The closed loop of ``SlidingModeTracking`` on a ReducedSystem, regulated to g_d = e (ξ_d = ξ̇_d = 0), is written in
the chart z = log g ∈ 𝔤 with the shape velocity ṙ as the other state:

    ż = H(z) ξ,  ξ = body_velocity(r, ṙ, p)     (eq. xi; H = the group's inverse right Jacobian)
    r̈ = the plant's shape acceleration under τ = law(g, r, ṙ, p)   (the simulator's ClosedLoop.rhs)

with the shape r and the momentum p held at the linearization point (r₀, p₀ = 0). Holding them is exact to first
order: at g = e, ṙ = 0 the law's terms that depend on r vanish (w = 0, ς = 0, dV(e) = 0), so δr enters no other
row, and p = 0 is invariant (ṗ = 0 there for the systems of geosmc; :func:`linearize_at_identity` measures
‖∂ṗ/∂x‖ and reports it). python-control's ``linearize`` of the ``nlsys`` gives A; its poles are the local closed loop.
"""
from __future__ import annotations

import numpy as np


def _closed_loop_rhs(law, r0, p0):
    from geosmc.control import Reference
    from geosmc.simulate.simulator import ClosedLoop, InitialState

    S = law.system
    G = S.group
    n, m = G.dim, S.shape_dim
    e = G.identity()
    ref = Reference(e, np.zeros(n), np.zeros(n))
    cl = ClosedLoop(law, lambda t: ref)
    ng = cl.ng

    def split(x):
        return np.asarray(x[:n], float), np.asarray(x[n:n + m], float)

    def f(x):
        z, rdot = split(x)
        g = G.exp(z)
        y = cl.pack(InitialState(g, r0, rdot, p0))
        dy = cl.rhs(0.0, y)
        xi = S.body_velocity(r0, rdot, p0)
        zdot = G.right_jacobian_inv(z) @ xi
        return np.concatenate([zdot, dy[ng + m:ng + 2 * m]]), dy[ng + 2 * m:]

    return f, n, m


def linearize_at_identity(law, r0=None, p0=None, eps: float = 1e-7) -> dict:
    """Linearize the closed loop of an unconstrained ``law`` (SlidingModeTracking) at g_e = e, ṙ = 0.

    Parameters
    ----------
    law : SlidingModeTracking
        The law on its ReducedSystem (``law.system``; must not be constrained).
    r0 : array_like, optional
        The shape at which the loop is linearized (rad or m; default 0).
    p0 : array_like, optional
        The momentum held (default 0).
    eps : float
        Finite-difference step of python-control's ``linearize`` and of the momentum check.

    Returns
    -------
    dict
        ``A`` (n+m square, 1/s), ``poles`` (complex array), ``states`` (names ``z[i]``, ``r_dot[j]``),
        ``measured_rate`` (1/s, min −Re over the poles), ``momentum_leak`` (‖∂ṗ/∂x‖∞: 0 when p₀ is invariant),
        ``sys`` (the python-control StateSpace).
    """
    import control

    S = law.system
    if S.constrained:
        raise ValueError("law: a nonholonomic (constrained) system has no Jacobian at the identity here; use its "
                         "kit's directional test")
    r0 = np.zeros(S.shape_dim) if r0 is None else np.asarray(r0, float)
    p0 = np.zeros(S.momentum_dim) if p0 is None else np.asarray(p0, float)
    f, n, m = _closed_loop_rhs(law, r0, p0)
    N = n + m
    sys = control.nlsys(lambda t, x, u, params: f(x)[0], None, states=N, inputs=0, outputs=N,
                        name="closed_loop")
    lin = control.linearize(sys, np.zeros(N), np.zeros(0), eps=eps)
    A = np.asarray(lin.A, float)
    leak = 0.0
    if S.momentum_dim:
        for i in range(N):
            d = np.zeros(N)
            d[i] = eps
            leak = max(leak, float(np.max(np.abs(f(d)[1] - f(-d)[1]))) / (2 * eps))
    poles = np.linalg.eigvals(A)
    return {"A": A, "poles": poles, "states": [f"z[{i}]" for i in range(n)] + [f"r_dot[{j}]" for j in range(m)],
            "measured_rate": float(np.min(-poles.real)), "momentum_leak": leak,
            "sys": control.ss(A, np.zeros((N, 1)), np.eye(N), np.zeros((N, 1)))}


def generic_case(spec, law, r0=None, label: str = "") -> dict:
    """A report case from the generic linearization: poles, damping-free measured rate, verdict ``stable`` (every
    pole in the open left half-plane) or ``unstable``; no Lyapunov bound (the kit gives none)."""
    lin = linearize_at_identity(law, r0)
    poles = lin["poles"]
    stable = bool(np.all(poles.real < 0))
    return {"label": label or spec.name, "poles": [[float(p.real), float(p.imag)] for p in poles],
            "measured_rate": lin["measured_rate"], "bound_state_rate": None, "momentum_leak": lin["momentum_leak"],
            "verdict": "stable" if stable else "unstable",
            "reason": "generic linearization at the identity (analysis.generic_linear); no Lyapunov bound declared"}


def default_case(kit, spec) -> dict:
    """The report case of a kit that gives none (``SystemKit.analysis_case`` returns None): for an unconstrained
    system the generic linearization at the identity at the spec's initial shape (:func:`generic_case`); for a
    constrained one a one-line ``not_linearizable`` verdict."""
    if not kit.constrained:
        b = kit.build(spec)
        return generic_case(spec, b.law, r0=b.initial.r0)
    return {"name": spec.name, "system": kit.name, "verdict": "not_linearizable",
            "reason": f"system {kit.name!r} is constrained and declares no directional test "
                      f"(SystemKit.analysis_case)"}
