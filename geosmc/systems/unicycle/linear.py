"""The unicycle's chart of geosmc.baselines.linear (compare's "lin. rate" of every unicycle law, the poles comparable
across controllers; ``UnicycleKit.linear_field``): z = log(g_e)^∨, δ = σ̇ − σ̇_d along a straight-line reference at
speed ν (the error system is then time-invariant for every law here); ż = H(z)(ξ − Ad_{g_e⁻¹}ξ_d), δ̇ = σ̈ = 𝕄̄⁻¹τ.
"""
from __future__ import annotations

import numpy as np

from ...control import Reference
from ...lie import SE2


def field(law, nu: float):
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


unicycle_field = field  # the name geosmc.baselines.linear exported before the move (SystemKit.moved)
__all__ = ["unicycle_field"]
