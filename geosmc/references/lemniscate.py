"""The paper's lemniscate x_d = a_x cos(w_x t), y_d = a_y sin(w_y t) (m), as an SE(2) reference with ξ_d ∈ 𝔰𝔢̄(2)."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..control import Reference
from ..lie import SE2


@dataclass(frozen=True)
class Lemniscate:
    """The paper's lemniscate on SE(2): x_d = a_x cos(w_x t), y_d = a_y sin(w_y t), heading along the path.

    Parameters
    ----------
    a_x : float, optional
        Amplitude in x, m.
    w_x : float, optional
        Angular frequency in x, rad/s.
    a_y : float, optional
        Amplitude in y, m.
    w_y : float, optional
        Angular frequency in y, rad/s.
    """
    a_x: float = 0.8  # m
    w_x: float = 0.1  # rad/s
    a_y: float = 0.6  # m
    w_y: float = 0.2  # rad/s

    def derivatives(self, t: float):
        """(x, y) and their first three time derivatives."""
        ax, wx, ay, wy = self.a_x, self.w_x, self.a_y, self.w_y
        cx, sx, cy, sy = math.cos(wx * t), math.sin(wx * t), math.cos(wy * t), math.sin(wy * t)
        x = (ax * cx, -ax * wx * sx, -ax * wx**2 * cx, ax * wx**3 * sx)
        y = (ay * sy, ay * wy * cy, -ay * wy**2 * sy, -ay * wy**3 * cy)
        return x, y

    def state(self, t: float) -> dict:
        """x_d, y_d, θ_d, ν_d, ω_d, ν̇_d, ω̇_d (SI). θ_d = atan2(ẏ, ẋ) ∈ (−π, π]."""
        (x, xd, xdd, xddd), (y, yd, ydd, yddd) = self.derivatives(t)
        v2 = xd * xd + yd * yd
        nu = math.sqrt(v2)
        cross = xd * ydd - yd * xdd
        dot = xd * xdd + yd * ydd
        return {
            "x_d": x,
            "y_d": y,
            "theta_d": math.atan2(yd, xd),
            "nu_d": nu,
            "omega_d": cross / v2,
            "nu_d_dot": dot / nu,
            "omega_d_dot": (xd * yddd - yd * xddd) / v2 - 2.0 * cross * dot / (v2 * v2),
        }

    def __call__(self, t: float) -> Reference:
        s = self.state(t)
        return Reference(
            g_d=SE2.from_pose(s["x_d"], s["y_d"], s["theta_d"]),
            xi_d=np.array([s["nu_d"], 0.0, s["omega_d"]]),
            xi_d_dot=np.array([s["nu_d_dot"], 0.0, s["omega_d_dot"]]),
        )
