"""The SO(3) logarithmic kinematic controller: Ω_u(R) = log(R)^∨, V = 2 − √(1 + tr R) (Section 5.1)."""
from __future__ import annotations

import math

import numpy as np

from ..lie import SO3
from ..lie import series
from .base import KinematicController


class SO3LogController(KinematicController):
    """ξ_u = log(R)^∨ = x, V = 2 − √(1+tr R) = 4 sin²(ϑ/4), dV = ψ(R)(R − Rᵀ)^∨ = (sin(ϑ/2)/ϑ) x.

    Singular set O = {tr R = −1} (ϑ = π): log is two-valued there; geosmc's convention picks the branch whose
    largest-magnitude component is positive (see SO3.log), and dV = x/π stays finite although ψ → ∞.
    """

    group = SO3

    def xi_u(self, g) -> np.ndarray:
        return SO3.log(g)

    def V(self, g) -> float:
        t = SO3.angle(g)
        return 4.0 * math.sin(0.25 * t) ** 2

    def V_trace_form(self, g) -> float:
        """The paper's formula 2 − √(1 + tr R) (loses accuracy near the identity; kept for cross-checks)."""
        return 2.0 - math.sqrt(max(1.0 + float(np.trace(g)), 0.0))

    def dV(self, g) -> np.ndarray:
        x = SO3.log(g)
        return series.sin_half_over_t(float(np.linalg.norm(x))) * x

    def xi_u_rate(self, g, xi) -> np.ndarray:
        x = SO3.log(g)
        return SO3.right_jacobian_inv(x) @ np.asarray(xi, dtype=float)

    def in_singular_set(self, g, tol: float = 1e-9) -> bool:
        return math.pi - SO3.angle(g) <= tol

    @staticmethod
    def y_analytic(theta: float) -> float:
        """y along the flow: ϑ sin(ϑ/2) / (4 sin²(ϑ/4)); 2 at ϑ → 0, π/2 at ϑ = π."""
        if theta < 1e-4:
            return 2.0 - theta**2 / 24.0
        return theta * math.sin(0.5 * theta) / (4.0 * math.sin(0.25 * theta) ** 2)
