"""The linear kinematic controller on (R^n, +): ξ_u = x, V = ½‖x‖²."""
from __future__ import annotations

import numpy as np

from ..lie import Rn
from .base import KinematicController


class RnLinearController(KinematicController):
    """The linear kinematic controller on (Rⁿ, +): ξ_u = x, V = ½‖x‖², dV = x.

    Parameters
    ----------
    n : int
        The dimension of the group ``Rn(n)``.
    """
    def __init__(self, n: int):
        self.group = Rn(n)

    def xi_u(self, g) -> np.ndarray:
        return self.group.log(g)

    def V(self, g) -> float:
        x = self.group.log(g)
        return 0.5 * float(x @ x)

    def dV(self, g) -> np.ndarray:
        return self.group.log(g)

    def xi_u_rate(self, g, xi) -> np.ndarray:
        return np.asarray(xi, dtype=float).copy()

    def in_singular_set(self, g, tol: float = 1e-9) -> bool:
        return False
