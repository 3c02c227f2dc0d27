"""The interface every matrix Lie group of geosmc implements (as jaxlie's ``MatrixLieGroup``).

Groups are objects: ``SO3`` and ``SE2`` are module-level singletons, ``Rn(n)`` is built per dimension. Elements are
plain numpy matrices; tangent vectors are numpy vectors of length ``dim`` in the basis the paper uses.
Besides the group operations every group carries its ODE chart (how an element is stored in a state vector and its
rate along ġ = gξ), so the simulator and the checkers need no per-group switches.
"""
from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np


class MatrixLieGroup(ABC):
    dim: int  # dimension of the Lie algebra
    state_dim: int  # length of the element in an ODE state vector
    # the unit of a body velocity ξ ∈ 𝔤 in the paper's basis (figure labels; "" when the group does not fix it)
    algebra_units: str = ""

    # -- group structure -----------------------------------------------------------------------------------------
    @abstractmethod
    def identity(self) -> np.ndarray: ...

    @abstractmethod
    def multiply(self, a, b) -> np.ndarray: ...

    @abstractmethod
    def inverse(self, g) -> np.ndarray: ...

    def error(self, g_d, g) -> np.ndarray:
        """The left tracking error g_e = g_d⁻¹ g (groups whose kinematic controllers are discontinuous at the
        identity override it to return e exactly when g is within round-off of g_d; see ``SE2Group.error``)."""
        return self.multiply(self.inverse(g_d), g)

    # -- Lie algebra -------------------------------------------------------------------------------------------------
    @abstractmethod
    def hat(self, xi) -> np.ndarray: ...

    @abstractmethod
    def vee(self, X) -> np.ndarray: ...

    @abstractmethod
    def exp(self, xi) -> np.ndarray: ...

    @abstractmethod
    def log(self, g) -> np.ndarray: ...

    @abstractmethod
    def adjoint(self, g) -> np.ndarray: ...

    @abstractmethod
    def ad(self, xi) -> np.ndarray: ...

    @abstractmethod
    def right_jacobian_inv(self, xi) -> np.ndarray: ...

    def matrix(self, g) -> np.ndarray:
        """The element as a matrix (used for ‖I − g_e‖_F)."""
        return np.asarray(g, dtype=float)

    # -- ODE chart ---------------------------------------------------------------------------------------------------
    @abstractmethod
    def to_state(self, g) -> np.ndarray:
        """The element as a vector of length ``state_dim``."""

    @abstractmethod
    def from_state(self, s) -> np.ndarray:
        """Inverse of :meth:`to_state`."""

    @abstractmethod
    def state_rate(self, g, xi) -> np.ndarray:
        """d/dt of :meth:`to_state` along ġ = g ξ^."""

    # -- sampling ----------------------------------------------------------------------------------------------------
    def random(self, rng: np.random.Generator, scale: float = 1.0) -> np.ndarray:
        """A random element: exp of a Gaussian tangent vector of standard deviation ``scale`` (groups override this
        with their natural distribution)."""
        return self.exp(scale * rng.normal(size=self.dim))

    def sample(self, rng: np.random.Generator, n: int, scale: float = 1.0) -> list:
        """n elements for property checks: a mixture, by ``i % 4``, of the group's regimes (uniform, near the identity,
        near the cut locus; see ``_sample``), translations in a box of half width ``scale`` (m)."""
        return [self._sample(i % 4, rng, scale) for i in range(n)]

    def _sample(self, regime: int, rng: np.random.Generator, scale: float) -> np.ndarray:
        return self.random(rng, scale)

    @property
    def name(self) -> str:
        return type(self).__name__

    def __repr__(self) -> str:
        return self.name
