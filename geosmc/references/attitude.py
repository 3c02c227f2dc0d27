"""Attitude references on SO(3) with analytic body rates: a rest-to-rest slew and a smooth multi-axis profile."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..control import Reference
from ..lie import SO3


@dataclass(frozen=True)
class ConstantAttitude:
    """A constant attitude reference: R_d, with zero body rate and acceleration.

    Parameters
    ----------
    R_d : ndarray, shape (3, 3), optional
        The desired rotation (body → inertial); default the identity.
    """
    R_d: np.ndarray = field(default_factory=lambda: np.eye(3))

    def __call__(self, t: float) -> Reference:
        return Reference(np.asarray(self.R_d, float), np.zeros(3), np.zeros(3))


@dataclass(frozen=True)
class RestToRestSlew:
    """A rest-to-rest slew about a fixed axis with a quintic profile.

    R_d = exp(angle·s(τ)·â), τ = clamp((t − t0)/T, 0, 1), s = 10τ³ − 15τ⁴ + 6τ⁵ (zero rate and acceleration at both
    ends).

    Parameters
    ----------
    axis : tuple of 3 float, optional
        The slew axis (normalized here), body frame.
    angle : float, optional
        The slew angle, rad (default π/2).
    t0 : float, optional
        Start time, s.
    T : float, optional
        Duration, s (> 0).
    """

    axis: tuple = (0.0, 0.0, 1.0)
    angle: float = np.pi / 2
    t0: float = 0.0
    T: float = 120.0

    def profile(self, t: float):
        tau = (t - self.t0) / self.T
        if tau <= 0.0:
            return 0.0, 0.0, 0.0
        if tau >= 1.0:
            return 1.0, 0.0, 0.0
        s = tau**3 * (10 - 15 * tau + 6 * tau**2)
        sd = 30 * tau**2 * (1 - tau) ** 2 / self.T
        sdd = (60 * tau - 180 * tau**2 + 120 * tau**3) / self.T**2
        return s, sd, sdd

    def __call__(self, t: float) -> Reference:
        a = np.asarray(self.axis, float)
        a = a / np.linalg.norm(a)
        s, sd, sdd = self.profile(t)
        return Reference(SO3.exp(self.angle * s * a), self.angle * sd * a, self.angle * sdd * a)


@dataclass(frozen=True)
class MultiAxisTracking:
    """A smooth multi-axis attitude reference: R_d = exp(φ₁e₁)exp(φ₂e₂)exp(φ₃e₃), φᵢ = ampᵢ sin(freqᵢ t).

    Parameters
    ----------
    amp : tuple of 3 float, optional
        Amplitudes ampᵢ, rad.
    freq : tuple of 3 float, optional
        Angular frequencies freqᵢ, rad/s.
    """

    amp: tuple = (0.2, 0.2, 0.2)
    freq: tuple = (0.05, 0.07, 0.03)

    def __call__(self, t: float) -> Reference:
        E = np.eye(3)
        amp, fr = np.asarray(self.amp, float), np.asarray(self.freq, float)
        phi = amp * np.sin(fr * t)
        phid = amp * fr * np.cos(fr * t)
        phidd = -amp * fr**2 * np.sin(fr * t)
        R1, R2, R3 = (SO3.exp(phi[i] * E[i]) for i in range(3))
        w1, w2, w3 = (phid[i] * E[i] for i in range(3))
        a1, a2, a3 = (phidd[i] * E[i] for i in range(3))
        Om = R3.T @ R2.T @ w1 + R3.T @ w2 + w3
        Omd = (-SO3.hat(w3) @ R3.T @ R2.T @ w1 - R3.T @ SO3.hat(w2) @ R2.T @ w1 + R3.T @ R2.T @ a1
               - SO3.hat(w3) @ R3.T @ w2 + R3.T @ a2 + a3)
        return Reference(R1 @ R2 @ R3, Om, Omd)
