"""The interface every kinematic controller (Def. 3.1) provides."""
from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any

import numpy as np


class KinematicController(ABC):
    """A kinematic controller (ξ_u, V_G) on a matrix Lie group.

    All vectors are in body coordinates of the algebra basis of ``group``; ``dV(g)`` is the body-frame covector
    ⟨dV_G(g); g η⟩ = dV(g) · η.
    """

    group: Any = None  # the group instance (SO3, SE2, Rn(n), …), set by each subclass

    @abstractmethod
    def xi_u(self, g) -> np.ndarray:
        """ξ_u(g) ∈ 𝔤."""

    @abstractmethod
    def V(self, g) -> float:
        """The Morse function V_G(g) ≥ 0."""

    @abstractmethod
    def dV(self, g) -> np.ndarray:
        """Body covector of dV_G at g."""

    @abstractmethod
    def xi_u_rate(self, g, xi) -> np.ndarray:
        """d/dt ξ_u(g(t)) along ġ = g ξ."""

    @abstractmethod
    def in_singular_set(self, g, tol: float = 1e-9) -> bool:
        """Whether g lies (within tol) in the singular set O where the controller is not defined/regular."""

    def descent_rate(self, g) -> float:
        """⟨dV_G(g); −g ξ_u(g)⟩ (negative away from e and O by property (iii))."""
        return -float(np.dot(self.dV(g), self.xi_u(g)))

    def y(self, g) -> float:
        """y(g) = −⟨dV; −g ξ_u⟩ / V (property (iv)); nan at V = 0."""
        v = self.V(g)
        return -self.descent_rate(g) / v if v > 0 else float("nan")
