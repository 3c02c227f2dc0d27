"""A testbed with a shape-dependent metric: a planar two-link arm (shape r = joint angles) on a base that translates
freely in the plane (G = (R², +)), base and arm coupled through a constant connection A.

Reduced Lagrangian l = ½ ΩᵀIΩ + ½ ṙᵀ𝕄(r)ṙ with Ω = ξ + Aṙ, 𝕄(r) the two-link arm inertia matrix
[[a + 2b cos r₂, c + b cos r₂], [c + b cos r₂, c]]. G abelian ⇒ ṗ = 0 and h = 0; the shape equation is the geodesic
equation of 𝕄 plus the control force, so the tracking law needs the Christoffel symbols of 𝕄.
"""
from __future__ import annotations

import numpy as np

from ...bundle import ReducedSystem
from ...lie import Rn
from ...validation import finite_array, positive


class ArmTestbed(ReducedSystem):
    """A two-link arm on a translating base, (R², +) with a shape-dependent metric (a testbed, not in the paper).

    Parameters
    ----------
    a, b, c : float, optional
        The metric's constants, kg m² (> 0, with a c − c² − b² > 0: positive definite for all r).
    I_lock : tuple of 2 float, optional
        The locked inertia's diagonal, kg.
    A : array_like, shape (2, 2), optional
        The (constant, invertible) local form of the connection.

    Raises
    ------
    ValueError
        A non-positive constant, a metric that is not positive definite, a non-finite entry.
    """
    shape_dim = 2
    momentum_dim = 2
    constrained = False

    def __init__(self, a=3.0, b=1.0, c=1.2, I_lock=(4.0, 5.0), A=((0.6, 0.2), (-0.1, 0.5))):
        self.a, self.b, self.c = positive("a", a), positive("b", b), positive("c", c)
        if self.a * self.c - self.c**2 - self.b**2 <= 0:
            raise ValueError("a, b, c: metric must be positive definite for all r (need a c − c² − b² > 0)")
        self.group = Rn(2)
        self.I_lock = np.diag(finite_array("I_lock", I_lock, (2,)))
        self._A = finite_array("A", A, (2, 2))
        self._A_inv = np.linalg.inv(self._A)

    def A(self, r=None):
        return self._A

    def A_dagger(self, r=None):
        return self._A_inv

    def A_dagger_rate(self, r, rdot):
        return np.zeros((2, 2))

    def M(self, r):
        c2 = np.cos(r[1])
        return np.array([[self.a + 2 * self.b * c2, self.c + self.b * c2], [self.c + self.b * c2, self.c]])

    def dM_analytic(self, r):
        s2 = np.sin(r[1])
        out = np.zeros((2, 2, 2))
        out[:, :, 1] = np.array([[-2 * self.b * s2, -self.b * s2], [-self.b * s2, 0.0]])
        return out

    def momentum_velocity(self, r, p):
        return np.linalg.solve(self.I_lock, np.asarray(p, dtype=float))

    def momentum_velocity_rate(self, r, rdot, p, pdot):
        return np.linalg.solve(self.I_lock, np.asarray(pdot, dtype=float))

    def momentum_rate(self, r, rdot, xi, p):
        return np.zeros(2)

    def outputs(self, g, r, rdot, p) -> dict:
        return {"x": self.group.log(g), "r": np.asarray(r, float).copy(), "rdot": np.asarray(rdot, float).copy()}

    def params(self) -> dict:
        return {"a": self.a, "b": self.b, "c": self.c, "I_lock": np.diag(self.I_lock).tolist(), "A": self._A.tolist()}
