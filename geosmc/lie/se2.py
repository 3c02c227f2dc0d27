"""SE(2): planar poses g = (p, R(θ)) as 3×3 homogeneous matrices; algebra se(2) ≅ R³ ordered (v_x, v_y, ω).

The logarithm is the paper's: log(g)^∨ = z = (E⁻¹(θ) p, θ) with E⁻¹(θ) = [[α, θ/2], [−θ/2, α]], α = (θ/2)cot(θ/2),
θ ∈ (−π, π]; H(z) is the paper's map with ż = H(z) ξ for ġ = g ξ (the inverse right Jacobian of SE(2)).
"""
from __future__ import annotations

import math

import numpy as np

from . import series
from .base import MatrixLieGroup

J2 = np.array([[0.0, -1.0], [1.0, 0.0]])
# The round-off convention at the identity (shared with the C FMUs, fmu_src/common/se2.h se2_snap_error): a pose
# error whose translation p − p_d is within ROUNDOFF_ULPS·ε·max(‖p‖∞, ‖p_d‖∞, 1 m) is zero translation, one whose heading
# error is within ROUNDOFF_ULPS·ε rad is zero heading (ε = 2.2e-16).
ROUNDOFF_ULPS = 8.0
EPS = float(np.finfo(float).eps)


def wrap_angle(t: float) -> float:
    """Wrap an angle into (−π, π]."""
    w = math.remainder(t, 2.0 * math.pi)  # in [−π, π]
    return math.pi if w == -math.pi else w


def rot2(t: float) -> np.ndarray:
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, -s], [s, c]])


class SE2Group(MatrixLieGroup):
    """SE(2): elements are (3, 3) homogeneous matrices, algebra elements (3,) arrays (v_x, v_y, ω) (m/s, rad/s).
    Use the singleton ``SE2``."""

    dim = 3
    algebra_units = "m/s and rad/s: ξₑ = (v_x, v_y, ω)"
    state_dim = 3  # (x, y, θ) in an ODE state, θ unwrapped

    def identity(self) -> np.ndarray:
        return np.eye(3)

    def from_pose(self, x: float, y: float, theta: float) -> np.ndarray:
        g = np.eye(3)
        g[:2, :2] = rot2(theta)
        g[:2, 2] = (x, y)
        return g

    def to_pose(self, g) -> np.ndarray:
        g = np.asarray(g, dtype=float)
        return np.array([g[0, 2], g[1, 2], math.atan2(g[1, 0], g[0, 0])])

    def hat(self, xi) -> np.ndarray:
        xi = np.asarray(xi, dtype=float)
        return np.array([[0.0, -xi[2], xi[0]], [xi[2], 0.0, xi[1]], [0.0, 0.0, 0.0]])

    def vee(self, X) -> np.ndarray:
        X = np.asarray(X, dtype=float)
        return np.array([X[0, 2], X[1, 2], X[1, 0]])

    def multiply(self, a, b) -> np.ndarray:
        return np.asarray(a) @ np.asarray(b)

    def inverse(self, g) -> np.ndarray:
        g = np.asarray(g, dtype=float)
        Rt = g[:2, :2].T
        out = np.eye(3)
        out[:2, :2] = Rt
        out[:2, 2] = -Rt @ g[:2, 2]
        return out

    def error(self, g_d, g) -> np.ndarray:
        """g_e = g_d⁻¹ g with the round-off convention at the identity (module constant ``ROUNDOFF_ULPS``).

        The paper's SE(2) controller is discontinuous at v_z = 0 (β and ∂β/∂v_z ∝ 1/‖v_z‖), so a pose error made of
        round-off alone (g = g_d up to the last bits of the coordinates) would decide τ: the translation of g_e is
        set to 0 when p − p_d is at the round-off level of p and p_d, and the rotation to I when the heading error
        is at the round-off level of an angle. Otherwise g_e is the plain product g_d⁻¹ g.

        >>> g_d = SE2.from_pose(0.3, 0.2, 0.5)
        >>> g = SE2.from_pose(np.nextafter(0.3, 1.0), 0.2, 0.5)
        >>> bool(np.all(SE2.error(g_d, g) == np.eye(3)))
        True
        """
        g_d, g = np.asarray(g_d, dtype=float), np.asarray(g, dtype=float)
        g_e = self.multiply(self.inverse(g_d), g)
        dp = g[:2, 2] - g_d[:2, 2]
        scale = max(float(np.max(np.abs(g[:2, 2]))), float(np.max(np.abs(g_d[:2, 2]))), 1.0)
        snap_p = float(np.max(np.abs(dp))) <= ROUNDOFF_ULPS * EPS * scale
        snap_R = abs(math.atan2(g_e[1, 0], g_e[0, 0])) <= ROUNDOFF_ULPS * EPS
        if snap_p or snap_R:
            g_e = g_e.copy()
            if snap_p:
                g_e[:2, 2] = 0.0
            if snap_R:
                g_e[:2, :2] = np.eye(2)
        return g_e

    def adjoint(self, g) -> np.ndarray:
        """Ad_g = [[R, −J p], [0, 1]] (Appendix C: third column (y, −x, 1))."""
        g = np.asarray(g, dtype=float)
        A = np.eye(3)
        A[:2, :2] = g[:2, :2]
        A[:2, 2] = -J2 @ g[:2, 2]
        return A

    def ad(self, xi) -> np.ndarray:
        """ad_ξ η = [ξ, η] = (ω₁J v₂ − ω₂J v₁, 0)."""
        xi = np.asarray(xi, dtype=float)
        A = np.zeros((3, 3))
        A[:2, :2] = xi[2] * J2
        A[:2, 2] = -J2 @ xi[:2]
        return A

    def E(self, theta: float) -> np.ndarray:
        """E(θ) = [[sinθ/θ, −(1−cosθ)/θ], [(1−cosθ)/θ, sinθ/θ]]: p = E(θ) v for exp(v, θ)."""
        a, b = series.sinc(theta), series.one_minus_cos_over_t(theta)
        return np.array([[a, -b], [b, a]])

    def E_inv(self, theta: float) -> np.ndarray:
        """The paper's E⁻¹(θ) = [[α, θ/2], [−θ/2, α]], α(θ) = (θ/2)cot(θ/2)."""
        a = series.half_cot_half(theta)
        return np.array([[a, 0.5 * theta], [-0.5 * theta, a]])

    def exp(self, xi) -> np.ndarray:
        xi = np.asarray(xi, dtype=float)
        g = np.eye(3)
        g[:2, :2] = rot2(xi[2])
        g[:2, 2] = SE2.E(xi[2]) @ xi[:2]
        return g

    def log(self, g) -> np.ndarray:
        """z = (v_z, θ) = (E⁻¹(θ)p, θ), θ ∈ (−π, π]. Cut locus θ = π: θ = +π is returned (continuous from θ < π)."""
        g = np.asarray(g, dtype=float)
        theta = wrap_angle(math.atan2(g[1, 0], g[0, 0]))
        return np.concatenate([SE2.E_inv(theta) @ g[:2, 2], [theta]])

    def H(self, z) -> np.ndarray:
        """The paper's H(z) = [[E⁻ᵀ(θ), (1/θ)(I − E⁻ᵀ(θ)) v_z], [0, 0, 1]] with Taylor branch at θ → 0.

        ż = H(z) ξ along ġ = g ξ, i.e. H is the inverse right Jacobian of log.
        """
        z = np.asarray(z, dtype=float)
        th = z[2]
        Et = SE2.E_inv(th).T
        c = series.one_minus_alpha_over_t(th)
        # (I − E⁻ᵀ)/θ = [[(1−α)/θ, 1/2], [−1/2, (1−α)/θ]]
        M = np.array([[c, 0.5], [-0.5, c]])
        Hm = np.zeros((3, 3))
        Hm[:2, :2] = Et
        Hm[:2, 2] = M @ z[:2]
        Hm[2, 2] = 1.0
        return Hm

    def right_jacobian_inv(self, z) -> np.ndarray:
        return SE2.H(z)

    def matrix(self, g) -> np.ndarray:
        return np.asarray(g, dtype=float)

    def validate(self, g, name: str = "g", tol: float = 1e-6) -> np.ndarray:
        g = np.asarray(g, dtype=float)
        if g.shape != (3, 3):
            raise ValueError(f"{name}: expected shape (3, 3), got {g.shape}")
        if not np.all(np.isfinite(g)):
            raise ValueError(f"{name}: contains NaN or Inf")
        R = g[:2, :2]
        if np.max(np.abs(R.T @ R - np.eye(2))) > tol or np.linalg.det(R) <= 0 or np.max(np.abs(g[2] - [0, 0, 1])) > tol:
            raise ValueError(f"{name}: not an element of SE(2)")
        return g

    # -- ODE chart and sampling --------------------------------------------------------------------------------------
    def to_state(self, g) -> np.ndarray:
        g = np.asarray(g, dtype=float)
        return np.array([g[0, 2], g[1, 2], math.atan2(g[1, 0], g[0, 0])])  # (x, y, θ), θ unwrapped by the ODE

    def from_state(self, s) -> np.ndarray:
        return self.from_pose(*np.asarray(s, dtype=float))

    def state_rate(self, g, xi) -> np.ndarray:
        g, xi = np.asarray(g), np.asarray(xi, dtype=float)
        return np.concatenate([g[:2, :2] @ xi[:2], [xi[2]]])  # ṗ = R v, θ̇ = ω

    def random(self, rng: np.random.Generator, scale: float = 1.0) -> np.ndarray:
        """Translation uniform in [−scale, scale]² (m), heading uniform in (−π, π]."""
        x, y = rng.uniform(-scale, scale, 2)
        return self.from_pose(x, y, rng.uniform(-np.pi, np.pi))

    def _sample(self, regime: int, rng: np.random.Generator, scale: float) -> np.ndarray:
        """1: near e (|ξ| = 1e-7 … 1e-2); 2: heading near ±π (cut locus), translation in the box; else: translation in
        the box of half width ``scale`` m, heading uniform."""
        if regime == 1:
            v = rng.normal(size=3)
            return self.exp(v / np.linalg.norm(v) * 10 ** rng.uniform(-7, -2))
        if regime == 2:
            th = np.pi - 10 ** rng.uniform(-6, -1)
            x, y = rng.uniform(-scale, scale, 2)
            return self.from_pose(x, y, th * rng.choice([-1, 1]))
        return self.random(rng, scale)


SE2 = SE2Group()
