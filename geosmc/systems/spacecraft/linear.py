"""The spacecraft's chart of geosmc.baselines.linear (compare's "lin. rate" of every spacecraft law, the poles
comparable across controllers; ``SpacecraftKit.linear_field``): x = log(R_e)^∨, δω = Ω − R_eᵀω_d; reference at rest
(R_d = I, ω_d = 0), zero inertial momentum (φ̇ = −A⁻¹Ω); ẋ = J_r⁻¹(x)δω, δω̇ = Ω̇ = −Aφ̈ (ṗ = 0); a law's controller
state (MRP PID: I = K∫σ dt) is appended.
"""
from __future__ import annotations

import numpy as np

from ...control import Reference
from ...lie import SO3


def field(law):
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


spacecraft_field = field  # the name geosmc.baselines.linear exported before the move (SystemKit.moved)
__all__ = ["spacecraft_field"]
