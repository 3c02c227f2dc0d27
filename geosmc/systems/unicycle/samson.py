"""Samson's smooth time-varying tracking law for the unicycle, in the form of Samson & Ait-Abderrahim (1991) as given
by De Luca, Oriolo & Samson, "Feedback control of a nonholonomic car-like robot" (1998, §4, nonlinear tracking
controller), with the same torque-level backstepping inner loop as the Kanayama baseline.

Error e = (e₁, e₂, e₃) = pose of g⁻¹g_d (reference in the robot frame), ė₁ = ωe₂ + u₁, ė₂ = −ωe₁ + v_d sin e₃,
ė₃ = u₂ with v = v_d cos e₃ − u₁, ω = ω_d − u₂, and
    u₁ = −k₁ e₁,   u₂ = −k₂ v_d (sin e₃ / e₃) e₂ − k₃ e₃,   k₁ = k₃ = 2ζ√(ω_d² + b v_d²),   k₂ = b
(time-varying gains: the linearization about the reference has characteristic (s + 2ζa)(s² + 2ζas + a²),
a = √(ω_d² + b v_d²), when ξ_d is constant). V = (k₂/2)(e₁² + e₂²) + e₃²/2, V̇ = −k₁k₂e₁² − k₃e₃²; V̇ is affine in
(v, ω) with slope ∂V̇/∂(v, ω) = (−k₂e₁, −e₃). The backstepping inner loop uses V/k₂ = ½(e₁² + e₂²) + e₃²/(2b), the
same quadratic form near e as Kanayama's V when b = K_y, so that c_V weighs both kinematic functions alike.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...validation import nonnegative, positive
from ...baselines import MatchedRates
from .backstepping import UnicycleBackstepping

# the names geosmc.baselines exported before the move (SystemKit.moved); the module's other functions by path
__all__ = ["SamsonTracking", "SamsonGains"]


@dataclass(frozen=True)
class SamsonGains(MatchedRates):
    """The gains of Samson's tracking law with the backstepping inner loop.

    Parameters
    ----------
    zeta : float
        Damping ζ of the kinematic loop (> 0).
    b : float
        The gain b (k₂), 1/m² (> 0).
    k_s_inner : float
        The inner loop's rate k_s, 1/s (> 0).
    c_V : float, optional
        Weight of V/b in W, N/m (≥ 0).
    tau_max : float, optional
        Wheel torque limit, N m (0 = off).
    rates : tuple of 2 float, optional
        (α, β), 1/s: the local decay rates the gain-matching rule placed (``gain_rule``); NaN when the gains
        were given.

    Raises
    ------
    ValueError
        A gain out of its range, naming it.
    """

    zeta: float
    b: float
    k_s_inner: float
    c_V: float = 0.01
    tau_max: float = 0.0
    rates: tuple = (math.nan, math.nan)

    def __post_init__(self):
        self._check(positive, "zeta", "b", "k_s_inner")
        self._check(nonnegative, "c_V", "tau_max")

    def as_dict(self) -> dict:
        return {"zeta": self.zeta, "b": self.b, "k_s": self.k_s_inner, "c_V": self.c_V, "tau_max": self.tau_max,
                "alpha": self.rates[0], "beta": self.rates[1]}


def _sinc(x: float) -> float:
    return 1.0 - x * x / 6.0 if abs(x) < 1e-4 else math.sin(x) / x


def _sinc_prime(x: float) -> float:
    return -x / 3.0 if abs(x) < 1e-4 else (x * math.cos(x) - math.sin(x)) / (x * x)


def samson_gains_k(xi_d, xi_d_dot, gains: SamsonGains):
    """(k₁ = k₃, k̇₁, k₂) at the reference sample."""
    v, w = xi_d[0], xi_d[2]
    a = math.sqrt(w * w + gains.b * v * v)
    k1 = 2.0 * gains.zeta * a
    k1_dot = 0.0 if a == 0.0 else 2.0 * gains.zeta * (w * xi_d_dot[2] + gains.b * v * xi_d_dot[0]) / a
    return k1, k1_dot, gains.b


def samson_command(e, xi_d, gains: SamsonGains, k=None) -> np.ndarray:
    e1, e2, e3 = e
    v_d, w_d = xi_d[0], xi_d[2]
    k1, _, k2 = samson_gains_k(xi_d, np.zeros(3), gains) if k is None else k
    u1 = -k1 * e1
    u2 = -k2 * v_d * _sinc(e3) * e2 - k1 * e3
    return np.array([v_d * math.cos(e3) - u1, 0.0, w_d - u2])


def samson_command_rate(e, e_dot, xi_d, xi_d_dot, gains: SamsonGains) -> np.ndarray:
    e1, e2, e3 = e
    d1, d2, d3 = e_dot
    v_d = xi_d[0]
    vd_dot, wd_dot = xi_d_dot[0], xi_d_dot[2]
    k1, k1_dot, k2 = samson_gains_k(xi_d, xi_d_dot, gains)
    v_dot = vd_dot * math.cos(e3) - v_d * math.sin(e3) * d3 + k1_dot * e1 + k1 * d1
    w_dot = (wd_dot + k2 * (vd_dot * _sinc(e3) * e2 + v_d * _sinc_prime(e3) * d3 * e2 + v_d * _sinc(e3) * d2)
             + k1_dot * e3 + k1 * d3)
    return np.array([v_dot, 0.0, w_dot])


class SamsonTracking(UnicycleBackstepping):
    """Samson's kinematic tracker (De Luca, Oriolo & Samson 1998) for the unicycle with the backstepping inner loop.

    Parameters
    ----------
    system : Unicycle
        The law's model of the plant.
    gains : SamsonGains
    """
    name = "samson"

    def outer(self, e, e_dot, xi_d, xi_d_dot):
        gn = self.gains
        k = samson_gains_k(xi_d, xi_d_dot, gn)
        xi_c = samson_command(e, xi_d, gn, k)
        xi_c_dot = samson_command_rate(e, e_dot, xi_d, xi_d_dot, gn)
        k1, _, k2 = k
        b = np.array([-k2 * e[0], 0.0, -e[2]])  # ∂V̇/∂ξ
        w_V = gn.c_V / k2  # weight of V in W (V/k₂ normalized like Kanayama's V)
        V = 0.5 * k2 * (e[0] ** 2 + e[1] ** 2) + 0.5 * e[2] ** 2
        Vdot_c = -k1 * k2 * e[0] ** 2 - k1 * e[2] ** 2
        return xi_c, xi_c_dot, b, w_V, V, Vdot_c
