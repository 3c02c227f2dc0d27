"""Quaternion sliding-mode attitude tracking with a boundary layer (Crassidis & Markley, "Sliding mode control using
modified Rodrigues parameters", JGCD 19(6), 1996: the quaternion form of their law), on the three-wheel spacecraft.

Sliding variable and reaching law (saturation instead of sign inside the boundary layer of width ε):
    s = δω + k sign(δq₀) δq₁:₃,     ṡ = −G sat(s/ε)
with δq = q(R_e), R_e = R_dᵀR (scalar first, Hamilton, body frame), δω = Ω − R_eᵀω_d. Along q̇ = ½ δq ⊗ (0, δω):
    ṡ = δω̇ + (k/2)(|δq₀| δω + sign(δq₀) δq₁:₃ × δω),
and with the plant's body equation J Ω̇ = −Ω × p − τ, δω̇ = Ω̇ + Ω × ω_r − ω̇_r, the wheel torque is
    τ = −Ω × p + J(Ω × ω_r − ω̇_r) + J[(k/2)(|δq₀|δω + sign(δq₀)δq₁:₃ × δω) + G sat(s/ε)].
On s = 0: δq̇₁:₃ = −(k/2)(|δq₀|δq₁:₃ + …), local rate k/2; inside the layer ṡ = −(G/ε)s.
sign(0) = +1. The quaternion is read from R_e with δq₀ ≥ 0 (geosmc.lie.SO3.to_quaternion), which is the memoryless
equivalent of the sign(δq₀) switch (no unwinding).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...lie import SO3
from ...validation import nonnegative, positive
from ...baselines import MatchedRates
from ...baselines._common import check_inputs, clip, make_diag
from .baseline import SpacecraftBaseline, spacecraft_rates

# the names geosmc.baselines exported before the move (SystemKit.moved); the module's other functions by path
__all__ = ["QuaternionSlidingMode", "QuaternionSMCGains"]


@dataclass(frozen=True)
class QuaternionSMCGains(MatchedRates):
    """The gains of the quaternion sliding-mode attitude law (Crassidis & Markley 1996).

    Parameters
    ----------
    k : float
        Slope of the surface s = δω + k sign(δq₀) δq₁:₃, 1/s (> 0).
    G : float
        Reaching gain, rad/s² (> 0).
    epsilon : float
        Boundary-layer width of sat(s/ε), rad/s (> 0).
    tau_max : float, optional
        Torque limit, N m (0 = off).
    rates : tuple of 2 float, optional
        (α, β), 1/s: the local decay rates the gain-matching rule placed (``gain_rule``); NaN when the gains
        were given.

    Raises
    ------
    ValueError
        A gain out of its range, naming it.
    """

    k: float
    G: float
    epsilon: float
    tau_max: float = 0.0
    rates: tuple = (math.nan, math.nan)

    def __post_init__(self):
        self._check(positive, "k", "G", "epsilon")
        self._check(nonnegative, "tau_max")

    def as_dict(self) -> dict:
        return {"k": self.k, "G": self.G, "epsilon": self.epsilon, "tau_max": self.tau_max,
                "alpha": self.rates[0], "beta": self.rates[1]}


def sat(x, eps: float) -> np.ndarray:
    """Componentwise sat(x/ε) = clip(x/ε, −1, 1)."""
    return np.clip(np.asarray(x, float) / eps, -1.0, 1.0)


class QuaternionSlidingMode(SpacecraftBaseline):
    """The quaternion sliding-mode attitude law: s = δω + k sign(δq₀) δq₁:₃, ṡ = −G sat(s/ε).

    Parameters
    ----------
    system : Spacecraft
        The law's model of the plant.
    gains : QuaternionSMCGains

    Raises
    ------
    ValueError
        ``system`` is not a spacecraft (SO(3) × T³).
    """
    name = "quaternion_smc"

    def evaluate(self, g, r, rdot, p, ref, *, check: bool = True):
        if check:
            check_inputs(g, r, rdot, p, ref)
        sc, gn = self.system, self.gains
        p = np.asarray(p, float)
        R_e, Omega, d_omega, w_r, w_r_dot = spacecraft_rates(sc, g, rdot, p, ref)
        q = SO3.to_quaternion(R_e)
        sgn = 1.0 if q[0] >= 0 else -1.0
        qv = q[1:]
        s = d_omega + gn.k * sgn * qv
        a_des = -(0.5 * gn.k * (abs(q[0]) * d_omega + sgn * np.cross(qv, d_omega)) + gn.G * sat(s, gn.epsilon))
        tau = -np.cross(Omega, p) + sc.J @ (np.cross(Omega, w_r) - w_r_dot) - sc.J @ a_des
        tau = clip(tau, gn.tau_max)
        diag = make_diag(SO3, R_e, Omega, d_omega, ref.xi_d, tau, s, 1.0 - abs(q[0]), 0.5 * float(s @ s),
                         -gn.G * float(s @ sat(s, gn.epsilon)), quaternion=q)
        return tau, diag
