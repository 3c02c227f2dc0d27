"""Constant-velocity SE(2) references (the error system is time-invariant along them)."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..control import Reference
from ..lie import SE2


@dataclass(frozen=True)
class StraightLine:
    """A straight line at constant speed on SE(2), starting at the origin.

    Parameters
    ----------
    nu : float, optional
        Forward speed, m/s.
    theta : float, optional
        Heading of the line, rad.
    """
    nu: float = 0.1  # m/s
    theta: float = 0.0  # rad

    def __call__(self, t: float) -> Reference:
        s = self.nu * t
        return Reference(SE2.from_pose(s * math.cos(self.theta), s * math.sin(self.theta), self.theta),
                         np.array([self.nu, 0.0, 0.0]), np.zeros(3))


@dataclass(frozen=True)
class Circle:
    """A circle at constant speed and turn rate on SE(2): g_d(t) = exp(t (ν, 0, ω)^∧).

    Parameters
    ----------
    nu : float, optional
        Forward speed, m/s.
    omega : float, optional
        Turn rate, rad/s.
    """
    nu: float = 0.1  # m/s
    omega: float = 0.1  # rad/s

    def __call__(self, t: float) -> Reference:
        return Reference(SE2.exp(np.array([self.nu, 0.0, self.omega]) * t),
                         np.array([self.nu, 0.0, self.omega]), np.zeros(3))
