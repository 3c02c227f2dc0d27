"""(R^n, +): the abelian group of translations, as a matrix Lie group of (n+1)×(n+1) homogeneous matrices."""
from __future__ import annotations

import numpy as np

from .base import MatrixLieGroup


class Rn(MatrixLieGroup):
    """The translation group (Rⁿ, +), as (n+1)×(n+1) homogeneous matrices.

    Parameters
    ----------
    n : int
        The dimension (≥ 1); two instances of the same dimension compare equal.
    """

    algebra_units = "the coordinates' unit per s"  # ξ = ẋ

    def __init__(self, n: int):
        if int(n) < 1:
            raise ValueError("Rn: n must be a positive integer")
        self.dim = int(n)
        self.state_dim = self.dim

    def __eq__(self, other) -> bool:
        return isinstance(other, Rn) and other.dim == self.dim

    def __hash__(self) -> int:
        return hash(("Rn", self.dim))

    @property
    def name(self) -> str:
        return f"Rn({self.dim})"

    def identity(self) -> np.ndarray:
        return np.eye(self.dim + 1)

    def from_vector(self, x) -> np.ndarray:
        g = np.eye(self.dim + 1)
        g[: self.dim, self.dim] = np.asarray(x, dtype=float)
        return g

    def hat(self, x) -> np.ndarray:
        X = np.zeros((self.dim + 1, self.dim + 1))
        X[: self.dim, self.dim] = np.asarray(x, dtype=float)
        return X

    def vee(self, X) -> np.ndarray:
        return np.asarray(X, dtype=float)[: self.dim, self.dim].copy()

    def multiply(self, a, b) -> np.ndarray:
        return np.asarray(a) @ np.asarray(b)

    def inverse(self, g) -> np.ndarray:
        return self.from_vector(-self.log(g))

    def exp(self, x) -> np.ndarray:
        return self.from_vector(x)

    def log(self, g) -> np.ndarray:
        return np.asarray(g, dtype=float)[: self.dim, self.dim].copy()

    def adjoint(self, g) -> np.ndarray:
        return np.eye(self.dim)

    def ad(self, x) -> np.ndarray:
        return np.zeros((self.dim, self.dim))

    def right_jacobian_inv(self, x) -> np.ndarray:
        return np.eye(self.dim)

    def matrix(self, g) -> np.ndarray:
        return np.asarray(g, dtype=float)

    def _sample(self, regime: int, rng: np.random.Generator, scale: float) -> np.ndarray:
        """Gaussian direction, size scale·10^U(−7, 0)."""
        return self.from_vector(rng.normal(size=self.dim) * scale * (10 ** rng.uniform(-7, 0)))

    # -- ODE chart ---------------------------------------------------------------------------------------------------
    def to_state(self, g) -> np.ndarray:
        return self.log(g)

    def from_state(self, s) -> np.ndarray:
        return self.from_vector(s)

    def state_rate(self, g, xi) -> np.ndarray:
        return np.asarray(xi, dtype=float).copy()
