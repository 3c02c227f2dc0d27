"""Kanayama, Kimura, Miyazaki & Noguchi (1990), "A stable tracking control method for an autonomous mobile robot"
(ICRA 1990), with a torque-level backstepping inner loop (``backstepping.unicycle_inner_loop``).

Kinematic law on the error posture (x_e, y_e, θ_e) = pose of g⁻¹g_d (the reference seen from the robot):
    v_c = v_r cos θ_e + K_x x_e,    ω_c = ω_r + v_r (K_y y_e + K_θ sin θ_e)
with Lyapunov function V = ½(x_e² + y_e²) + (1 − cos θ_e)/K_y, V̇ = −K_x x_e² − v_r K_θ sin²θ_e / K_y at (v, ω) =
(v_c, ω_c); V̇ is affine in (v, ω) with slope ∂V̇/∂(v, ω) = (−x_e, −sin θ_e / K_y).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...validation import nonnegative, positive
from ...baselines import MatchedRates
from .backstepping import UnicycleBackstepping

# the names geosmc.baselines exported before the move (SystemKit.moved); the module's other functions by path
__all__ = ["KanayamaTracking", "KanayamaGains"]


@dataclass(frozen=True)
class KanayamaGains(MatchedRates):
    """The gains of Kanayama's tracking law with the backstepping inner loop.

    Parameters
    ----------
    K_x : float
        Along-track gain, 1/s (> 0).
    K_y : float
        Cross-track gain, 1/m² (> 0).
    K_theta : float
        Heading gain, 1/m (> 0).
    k_s_inner : float
        The inner loop's rate k_s, 1/s (> 0).
    c_V : float, optional
        Weight of V in the backstepping term, N/m (≥ 0).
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

    K_x: float
    K_y: float
    K_theta: float
    k_s_inner: float
    c_V: float = 0.01
    tau_max: float = 0.0
    rates: tuple = (math.nan, math.nan)

    def __post_init__(self):
        self._check(positive, "K_x", "K_y", "K_theta", "k_s_inner")
        self._check(nonnegative, "c_V", "tau_max")

    def as_dict(self) -> dict:
        return {"K_x": self.K_x, "K_y": self.K_y, "K_theta": self.K_theta, "k_s": self.k_s_inner, "c_V": self.c_V,
                "tau_max": self.tau_max, "alpha": self.rates[0], "beta": self.rates[1]}


def kanayama_command(e, xi_d, gains: KanayamaGains) -> np.ndarray:
    """ξ_c = (v_c, 0, ω_c) of the module docstring."""
    x_e, y_e, th_e = e
    v_r, w_r = xi_d[0], xi_d[2]
    return np.array([v_r * math.cos(th_e) + gains.K_x * x_e, 0.0,
                     w_r + v_r * (gains.K_y * y_e + gains.K_theta * math.sin(th_e))])


def kanayama_command_rate(e, e_dot, xi_d, xi_d_dot, gains: KanayamaGains) -> np.ndarray:
    x_e, y_e, th_e = e
    xd, yd, thd = e_dot
    v_r = xi_d[0]
    vr_dot, wr_dot = xi_d_dot[0], xi_d_dot[2]
    c, s = math.cos(th_e), math.sin(th_e)
    v_dot = vr_dot * c - v_r * s * thd + gains.K_x * xd
    w_dot = (wr_dot + vr_dot * (gains.K_y * y_e + gains.K_theta * s)
             + v_r * (gains.K_y * yd + gains.K_theta * c * thd))
    return np.array([v_dot, 0.0, w_dot])


class KanayamaTracking(UnicycleBackstepping):
    """Kanayama et al. (1990) kinematic tracker for the unicycle with the torque-level backstepping inner loop.

    Parameters
    ----------
    system : Unicycle
        The law's model of the plant.
    gains : KanayamaGains
    """
    name = "kanayama"

    def outer(self, e, e_dot, xi_d, xi_d_dot):
        gn = self.gains
        xi_c = kanayama_command(e, xi_d, gn)
        xi_c_dot = kanayama_command_rate(e, e_dot, xi_d, xi_d_dot, gn)
        b = np.array([-e[0], 0.0, -math.sin(e[2]) / gn.K_y])  # ∂V̇/∂ξ
        V = 0.5 * (e[0] ** 2 + e[1] ** 2) + (1.0 - math.cos(e[2])) / gn.K_y
        Vdot_c = -gn.K_x * e[0] ** 2 - xi_d[0] * gn.K_theta * math.sin(e[2]) ** 2 / gn.K_y
        return xi_c, xi_c_dot, b, gn.c_V, V, Vdot_c
