"""Constant-velocity SE(2) references (the error system is time-invariant along them)."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..control import Reference
from ..lie import SE2


@dataclass(frozen=True)
class StraightLine:
    nu: float = 0.1  # m/s
    theta: float = 0.0  # rad

    def __call__(self, t: float) -> Reference:
        s = self.nu * t
        return Reference(SE2.from_pose(s * math.cos(self.theta), s * math.sin(self.theta), self.theta),
                         np.array([self.nu, 0.0, 0.0]), np.zeros(3))


@dataclass(frozen=True)
class Circle:
    nu: float = 0.1  # m/s
    omega: float = 0.1  # rad/s

    def __call__(self, t: float) -> Reference:
        return Reference(SE2.exp(np.array([self.nu, 0.0, self.omega]) * t),
                         np.array([self.nu, 0.0, self.omega]), np.zeros(3))
