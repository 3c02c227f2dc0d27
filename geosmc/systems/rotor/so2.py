"""SO(2), the hub's group, and its logarithmic kinematic controller (the one-axis restriction of SO(3)'s).

SO(2) = {R(θ) = [[cos θ, −sin θ], [sin θ, cos θ]]}, algebra 𝔰𝔬(2) ≅ R (the hub rate, rad/s): abelian, so
Ad = 1, ad = 0 and the right Jacobian of exp is 1. The logarithm is θ = atan2(R₂₁, R₁₁) ∈ (−π, π]; on the cut
locus θ = π (R = −I) it is two-valued, and geosmc's convention is +π (as SO3.log's: the largest component positive).

The kinematic controller (Def. 3.1) ξ_u = log g = θ, V = 4 sin²(θ/4) = 2 − 2 cos(θ/2), dV = sin(θ/2) is
``SO3LogController`` restricted to rotations about one axis: there ‖x‖ = |θ|, V = 2 − √(1 + tr R) = 4 sin²(ϑ/4)
and dV = (sin(ϑ/2)/ϑ) x, i.e. sin(θ/2) for x = θ e_z (Section 5.1).
"""
from __future__ import annotations

import math

import numpy as np

from ...kinematic.base import KinematicController
from ...lie.base import MatrixLieGroup


from ...lie.se2 import rot2 as rotation  # noqa: E402  R(θ), θ in rad: the rotation block of SE(2)


def wrap_angle(theta: float) -> float:
    """θ mapped to (−π, π] (the principal value SO2.log returns)."""
    return SO2.angle(rotation(theta))


class SO2Group(MatrixLieGroup):
    """SO(2): elements are (2, 2) rotation matrices, algebra elements (1,) arrays (rad, rad/s). Use the singleton
    ``SO2``. ODE chart: the first column (cos θ, sin θ) of the element (smooth through θ = ±π, unlike θ itself);
    :meth:`from_state` normalizes it, so an integrated state that drifted off the unit circle by round-off still
    gives a rotation."""

    dim = 1
    algebra_units = "rad/s"
    state_dim = 2

    def identity(self) -> np.ndarray:
        return np.eye(2)

    def multiply(self, a, b) -> np.ndarray:
        return np.asarray(a, dtype=float) @ np.asarray(b, dtype=float)

    def inverse(self, g) -> np.ndarray:
        return np.asarray(g, dtype=float).T.copy()

    def hat(self, xi) -> np.ndarray:
        w = float(np.asarray(xi, dtype=float).reshape(-1)[0])
        return np.array([[0.0, -w], [w, 0.0]])

    def vee(self, X) -> np.ndarray:
        return np.array([float(np.asarray(X, dtype=float)[1, 0])])

    def exp(self, xi) -> np.ndarray:
        return rotation(float(np.asarray(xi, dtype=float).reshape(-1)[0]))

    def angle(self, g) -> float:
        """θ = atan2(g₂₁, g₁₁) ∈ (−π, π]; exactly on the cut locus (g₂₁ = ±0, g₁₁ < 0) θ = +π."""
        g = np.asarray(g, dtype=float)
        s, c = float(g[1, 0]), float(g[0, 0])
        if s == 0.0 and c < 0.0:
            return math.pi
        return math.atan2(s, c)

    def log(self, g) -> np.ndarray:
        return np.array([self.angle(g)])

    def adjoint(self, g) -> np.ndarray:
        return np.eye(1)

    def ad(self, xi) -> np.ndarray:
        return np.zeros((1, 1))

    def right_jacobian_inv(self, xi) -> np.ndarray:
        return np.eye(1)

    def matrix(self, g) -> np.ndarray:
        return np.asarray(g, dtype=float)

    def validate(self, g, name: str = "g", tol: float = 1e-6) -> np.ndarray:
        g = np.asarray(g, dtype=float)
        if g.shape != (2, 2):
            raise ValueError(f"{name}: expected shape (2, 2), got {g.shape}")
        if not np.all(np.isfinite(g)):
            raise ValueError(f"{name}: contains NaN or Inf")
        err = float(np.max(np.abs(g.T @ g - np.eye(2))))
        if err > tol or np.linalg.det(g) <= 0:
            raise ValueError(f"{name}: not a rotation matrix (‖gᵀg − I‖_max = {err:.3g})")
        return g

    # -- ODE chart and sampling --------------------------------------------------------------------------------------
    def to_state(self, g) -> np.ndarray:
        g = np.asarray(g, dtype=float)
        return np.array([g[0, 0], g[1, 0]])

    def from_state(self, s) -> np.ndarray:
        c, sn = float(s[0]), float(s[1])
        n = math.hypot(c, sn)
        c, sn = c / n, sn / n
        return np.array([[c, -sn], [sn, c]])

    def state_rate(self, g, xi) -> np.ndarray:
        """d/dt (cos θ, sin θ) = (−sin θ, cos θ) ω along ġ = g ω^."""
        g = np.asarray(g, dtype=float)
        w = float(np.asarray(xi, dtype=float).reshape(-1)[0])
        return np.array([-g[1, 0] * w, g[0, 0] * w])

    def random(self, rng: np.random.Generator, scale: float = 1.0) -> np.ndarray:
        """Uniform (Haar) on SO(2); ``scale`` is ignored (SO(2) is compact)."""
        return rotation(rng.uniform(-math.pi, math.pi))

    def _sample(self, regime: int, rng: np.random.Generator, scale: float) -> np.ndarray:
        """0: uniform; 1: near e (|θ| = 1e-7 … 1e-2); 2: near the cut locus (|θ| = π − 1e-6 … π − 0.1); 3: θ
        uniform in [0, π)."""
        sign = 1.0 if rng.uniform() < 0.5 else -1.0
        if regime == 0:
            return self.random(rng)
        if regime == 1:
            return rotation(sign * 10 ** rng.uniform(-7, -2))
        if regime == 2:
            return rotation(sign * (math.pi - 10 ** rng.uniform(-6, -1)))
        return rotation(rng.uniform(0.0, math.pi))


SO2 = SO2Group()


class SO2LogController(KinematicController):
    """ξ_u = log g = θ ∈ (−π, π], V = 4 sin²(θ/4), dV = sin(θ/2) (Def. 3.1; SO3LogController about one axis).

    Properties: (i) ξ_u(e) = 0; (ii) ξ_u(g⁻¹) = −ξ_u(g) off the cut locus; (iii) ⟨dV; −g ξ_u⟩ = −θ sin(θ/2) < 0
    for θ ≠ 0; (iv) y(θ) = θ sin(θ/2) / (4 sin²(θ/4)) (2 at θ → 0, π/2 at θ = π). V is continuous on the circle
    but its derivative jumps at θ = π (sin(θ/2) = ±1 on either side): the singular set is O = {θ = π}, as for
    SO(3) ({tr R = −1}), where the log's convention (+π) applies and dV = 1 stays finite.
    """

    group = SO2

    def xi_u(self, g) -> np.ndarray:
        return SO2.log(g)

    def V(self, g) -> float:
        return 4.0 * math.sin(0.25 * SO2.angle(g)) ** 2

    def dV(self, g) -> np.ndarray:
        return np.array([math.sin(0.5 * SO2.angle(g))])

    def xi_u_rate(self, g, xi) -> np.ndarray:
        return np.asarray(xi, dtype=float).reshape(1).copy()  # J_r⁻¹ = 1 on an abelian group

    def in_singular_set(self, g, tol: float = 1e-9) -> bool:
        return math.pi - abs(SO2.angle(g)) <= tol

    @staticmethod
    def y_analytic(theta: float) -> float:
        """y along the flow: θ sin(θ/2) / (4 sin²(θ/4)); 2 at θ → 0."""
        theta = abs(theta)
        if theta < 1e-4:
            return 2.0 - theta**2 / 24.0
        return theta * math.sin(0.5 * theta) / (4.0 * math.sin(0.25 * theta) ** 2)
