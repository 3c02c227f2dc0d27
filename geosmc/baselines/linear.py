"""Linearization at the identity of any law's closed loop with its plant (python-control), in coordinates shared by
every controller so that the poles are comparable:

* spacecraft: x = log(R_e)^∨, δω = Ω − R_eᵀω_d; reference at rest (R_d = I, ω_d = 0), zero inertial momentum
  (φ̇ = −A⁻¹Ω); ẋ = J_r⁻¹(x)δω, δω̇ = Ω̇ = −Aφ̈ (ṗ = 0); a law's controller state (MRP PID: I = K∫σ dt) is appended.
* unicycle: z = log(g_e)^∨, δ = σ̇ − σ̇_d along a straight-line reference at speed ν (the error system is then
  time-invariant for every law here); ż = H(z)(ξ − Ad_{g_e⁻¹}ξ_d), δ̇ = σ̈ = 𝕄̄⁻¹τ.

The law is evaluated as coded (no hand-derived model), without actuator limits. ``jacobian`` also returns the spread of
the Jacobian over finite-difference steps: a smooth loop gives a step-independent matrix; the geometric unicycle loop
(β has no limit at e, docs/errata.md, "Where the paper is wrong" 6) does not, and is reported as having no Jacobian.
"""
from __future__ import annotations

import numpy as np
import control

from ..control import Reference
from ..lie import SE2, SO3


def spacecraft_field(law):
    """A law with a sampled-data controller state x_c (the MRP integral) adds it to the state, with the
    continuous-time rate its update discretizes (``law.controller_state_rate``; anti-windup clip inactive)."""
    sc = law.system
    A, ref = sc.A(), Reference(np.eye(3), np.zeros(3), np.zeros(3))
    init = getattr(law, "initial_controller_state", None)
    xc0 = None if init is None else init()
    nc = 0 if xc0 is None else len(xc0)

    def f(t, state, u, params=None):
        x, dw = np.asarray(state[:3], float), np.asarray(state[3:6], float)
        R = SO3.exp(x)
        p = np.zeros(3)
        phi_dot = np.linalg.solve(A, -dw)
        if nc:
            xc = np.asarray(state[6:6 + nc], float)
            tau, d = law.evaluate(R, np.zeros(3), phi_dot, p, ref, check=False, controller_state=xc)
        else:
            tau, _ = law.evaluate(R, np.zeros(3), phi_dot, p, ref, check=False)
        phi_dd = sc.shape_acceleration(np.zeros(3), phi_dot, dw, p, tau + np.asarray(u, float).reshape(3))
        out = [SO3.right_jacobian_inv(x) @ dw, -A @ phi_dd]
        if nc:
            out.append(law.controller_state_rate(xc, d))
        return np.concatenate(out)

    return f, 6 + nc, 3


def unicycle_field(law, nu: float):
    uni = law.system
    Ab, Adag, M = uni.A(), uni.A_dagger(), uni.M()
    xi_d = np.array([nu, 0.0, 0.0])
    ref = Reference(np.eye(3), xi_d, np.zeros(3))
    sd_d = -Adag @ xi_d

    def f(t, state, u, params=None):
        z, dl = np.asarray(state[:3], float), np.asarray(state[3:5], float)
        g_e = SE2.exp(z)
        sd = sd_d + dl
        tau, _ = law.evaluate(g_e, np.zeros(2), sd, np.zeros(0), ref, check=False)
        xi = -Ab @ sd
        xi_e = xi - SE2.adjoint(SE2.inverse(g_e)) @ xi_d
        sdd = np.linalg.solve(M, tau + np.asarray(u, float).reshape(2))
        return np.concatenate([SE2.H(z) @ xi_e, sdd])

    return f, 5, 2


def generic_field(law):
    """The closed loop at rest in the chart of geosmc.analysis.generic_linear (z = log g_e, ṙ; shape and momentum
    held at 0; a law's controller state appended, analysis.integral_linear); the torque-disturbance input is not
    modelled there (zero columns of B)."""
    from ..analysis.generic_linear import _closed_loop_rhs

    S = law.system
    init = getattr(law, "initial_controller_state", None)
    if init is not None and init() is not None:  # e.g. the integral SMC's z
        from ..analysis.integral_linear import field

        f, N = field(law)
        return (lambda t, x, u, params=None: f(t, x)), N, S.shape_dim
    rhs, n, m = _closed_loop_rhs(law, np.zeros(S.shape_dim), np.zeros(S.momentum_dim))
    return (lambda t, x, u, params=None: rhs(x)[0]), n + m, m


def closed_loop(law, *, nu: float = 0.1) -> control.NonlinearIOSystem:
    """The law's closed loop as a NonlinearIOSystem (inputs: wheel-torque disturbance, outputs: the state)."""
    if law.system.group is SO3:
        f, n, m = spacecraft_field(law)
    elif law.system.constrained:
        f, n, m = unicycle_field(law, nu)
    else:  # any other unconstrained system: the generic chart (z = log g, ṙ) at rest (geosmc.analysis.generic_linear)
        f, n, m = generic_field(law)
    return control.nlsys(lambda t, x, u, params: f(t, x, u), lambda t, x, u, params: x, states=n, inputs=m,
                         outputs=n, name=getattr(law, "name", type(law).__name__))


def jacobian(law, *, nu: float = 0.1, eps_list=(1e-4, 1e-6, 1e-8)) -> dict:
    """control.linearize at the identity for several steps. Returns {"A", "poles" (sorted by real part, descending),
    "rate" (−max Re λ), "relative_spread", "smooth"}; poles and rate are NaN when the Jacobian depends on the step
    (relative spread > 1e-3)."""
    sys = closed_loop(law, nu=nu)
    mats = [np.asarray(control.linearize(sys, np.zeros(sys.nstates), np.zeros(sys.ninputs), eps=e).A)
            for e in eps_list]
    ref = mats[1]
    scale = max(float(np.max(np.abs(m))) for m in mats)
    spread = max(float(np.max(np.abs(m - ref))) for m in mats) / max(scale, 1e-300)
    smooth = bool(spread < 1e-3)
    if smooth:
        poles = np.linalg.eigvals(ref)
        poles = poles[np.argsort(-poles.real)]
        rate = float(-np.max(poles.real))
    else:
        poles, rate = np.full(sys.nstates, np.nan + 0j), float("nan")
    return {"A": ref, "poles": poles, "rate": rate, "relative_spread": spread, "smooth": smooth}
