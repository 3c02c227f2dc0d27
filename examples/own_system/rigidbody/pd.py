"""A computed-torque PD on SO(3) for the rigid body, with the geometric law's interface (a ``geosmc compare``
baseline).

e = log(R_dᵀR)^∨, ė = Ω − R_eᵀω_d;  τ = −(JΩ)×Ω + J(R_eᵀω̇_d − ė×R_eᵀω_d − K_d ė − K_p e)
⇒ d/dt ė = −K_d ė − K_p e (exact in ė; ė = d/dt e to first order): poles at the roots of s² + K_d s + K_p,
"matched" to −α, −β with K_d = α + β, K_p = αβ (as the rotor's PD, geosmc/systems/rotor/pd.py).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from geosmc.baselines import BaselineLaw, MatchedRates


@dataclass(frozen=True)
class RigidBodyPDGains(MatchedRates):
    K_p: float  # 1/s²
    K_d: float  # 1/s
    tau_max: float = 0.0  # N m per axis (0 = off)

    def __post_init__(self):
        from geosmc.validation import nonnegative, positive

        self._check(positive, "K_p", "K_d")
        self._check(nonnegative, "tau_max")

    @classmethod
    def matched(cls, alpha, beta, tau_max=0.0):
        return cls(K_p=alpha * beta, K_d=alpha + beta, tau_max=tau_max)

    @property
    def rates(self):
        return tuple(sorted(float(r) for r in -np.roots([1.0, self.K_d, self.K_p]).real))

    def as_dict(self):
        return {"K_p": self.K_p, "K_d": self.K_d, "tau_max": self.tau_max}


class RigidBodyPD(BaselineLaw):
    name = "pd"
    needs = "a plant with an inertia J (rigidbody.RigidBody)"

    @staticmethod
    def accepts(system) -> bool:
        return hasattr(system, "J")

    def evaluate(self, g, r, rdot, p, ref, *, check: bool = True):
        S, G, k = self.system, self.system.group, self.gains
        R_e = G.error(ref.g_d, g)
        e = G.log(R_e)
        Om = S.body_velocity(r, rdot, p)
        wd = R_e.T @ np.asarray(ref.xi_d, float)
        e_dot = Om - wd
        J = S.J
        tau = -np.cross(J @ Om, Om) + J @ (R_e.T @ np.asarray(ref.xi_d_dot, float) - np.cross(e_dot, wd)
                                            - k.K_d * e_dot - k.K_p * e)
        if k.tau_max > 0:
            tau = np.clip(tau, -k.tau_max, k.tau_max)
        V = 0.5 * (k.K_p * float(e @ e) + float(e_dot @ e_dot))
        # the diagnostics the simulator records for every law (no sliding variable: NaN)
        return tau, {"tau": tau, "pose_error_fro": float(np.linalg.norm(np.eye(3) - R_e)), "xi_e": e_dot,
                     "xi_e_norm": float(np.linalg.norm(e_dot)), "tau_norm": float(np.linalg.norm(tau)),
                     "varsigma": np.full(3, np.nan), "varsigma_norm": float("nan"),
                     "xi_aux": Om - np.asarray(ref.xi_d, float), "V_G": V, "W": V,
                     "dW_dt_theory": -k.K_d * float(e_dot @ e_dot)}
