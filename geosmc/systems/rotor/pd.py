"""A PD baseline on the rotor's hub angle, with the geometric law's interface (``evaluate(g, r, ṙ, p, ref)``).

Hub dynamics: with p = (J + J_s)θ̇ + J_sφ̇ conserved and J_s(θ̈ + φ̈) = τ, subtracting gives J θ̈ = −τ: the wheel
torque acts on the hub with the opposite sign. With e = θ_e = log(R(θ_d)ᵀR(θ)) ∈ (−π, π] and ė = Ω − ω_d,

    τ = −J (ω̇_d − K_d ė − K_p e)      ⇒      ë + K_d ė + K_p e = 0,

so the closed loop's poles are the roots of s² + K_d s + K_p; "matched" gains put them at −α, −β (K_d = α + β,
K_p = αβ), the geometric law's λ, k_s. τ is clipped at ±tau_max (N m, 0 = off).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...baselines import BaselineLaw, MatchedRates


@dataclass(frozen=True)
class RotorPDGains(MatchedRates):
    """K_p (1/s²), K_d (1/s), tau_max (N m, 0 = off); ``lambda_``, ``k_s`` (the record names every law's gains have)
    are the decay rates α (slow), β (fast)."""

    K_p: float
    K_d: float
    tau_max: float = 0.0

    def __post_init__(self):
        from ...validation import nonnegative, positive

        self._check(positive, "K_p", "K_d")
        self._check(nonnegative, "tau_max")

    @classmethod
    def matched(cls, alpha: float, beta: float, tau_max: float = 0.0) -> RotorPDGains:
        """Poles at −α, −β (1/s): K_d = α + β, K_p = αβ."""
        return cls(K_p=alpha * beta, K_d=alpha + beta, tau_max=tau_max)

    @property
    def rates(self) -> tuple:
        """The decay rates of s² + K_d s + K_p (1/s), slow first (the matched α, β)."""
        return tuple(sorted(float(r) for r in -np.roots([1.0, self.K_d, self.K_p]).real))

    def as_dict(self) -> dict:
        return {"K_p": self.K_p, "K_d": self.K_d, "tau_max": self.tau_max}


class RotorPD(BaselineLaw):
    """τ = −J(ω̇_d − K_d ė − K_p e) on the PlanarRotor model ``system`` with ``gains`` (RotorPDGains)."""

    name = "pd"

    def evaluate(self, g, r, rdot, p, ref, *, check: bool = True):
        S = self.system
        G = S.group
        g_e = G.error(ref.g_d, g)
        e = float(G.log(g_e)[0])
        Omega = float(S.body_velocity(r, rdot, p)[0])
        e_dot = Omega - float(ref.xi_d[0])
        k = self.gains
        tau = np.array([-float(S.J) * (float(ref.xi_d_dot[0]) - k.K_d * e_dot - k.K_p * e)])
        if k.tau_max > 0:
            tau = np.clip(tau, -k.tau_max, k.tau_max)
        err = float(np.linalg.norm(np.eye(2) - G.matrix(g_e)))
        # V = ½(K_p e² + ė²) (the error system's energy), W the same: a PD has no sliding variable
        V = 0.5 * (k.K_p * e * e + e_dot * e_dot)
        xi_e = np.array([e_dot])
        nan1 = np.full(1, np.nan)
        return tau, {"tau": tau, "pose_error_fro": err, "xi_e": xi_e, "xi_e_norm": abs(e_dot),
                     "tau_norm": float(abs(tau[0])), "varsigma": nan1, "varsigma_norm": float("nan"),
                     "xi_aux": xi_e, "V_G": V, "W": V, "dW_dt_theory": -k.K_d * e_dot * e_dot}
