"""SO(3): rotation matrices, algebra so(3) ≅ R³ (body angular velocity), with exp/log/Jacobians correct to round-off
near the identity (Taylor branches) and near the cut locus ϑ = π."""
from __future__ import annotations

import math

import numpy as np

from . import series
from .base import MatrixLieGroup

_NEAR_PI = 1e-6  # 1 − cos… switch: when π − ϑ is below ~1e-3 the axis is taken from the symmetric part


class SO3Group(MatrixLieGroup):
    """SO(3): elements are (3, 3) rotation matrices (body → inertial), algebra elements (3,) arrays (rad, rad/s).
    Use the singleton ``SO3``."""

    dim = 3
    algebra_units = "rad/s"
    state_dim = 9  # R row-major in an ODE state

    def identity(self) -> np.ndarray:
        return np.eye(3)

    def hat(self, w) -> np.ndarray:
        w = np.asarray(w, dtype=float)
        return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])

    def vee(self, W) -> np.ndarray:
        W = np.asarray(W, dtype=float)
        return np.array([W[2, 1], W[0, 2], W[1, 0]])

    def multiply(self, a, b) -> np.ndarray:
        return np.asarray(a) @ np.asarray(b)

    def inverse(self, R) -> np.ndarray:
        return np.asarray(R).T.copy()

    def adjoint(self, R) -> np.ndarray:
        """Ad_R ξ = (R ξ^ Rᵀ)^∨ = R ξ."""
        return np.asarray(R, dtype=float).copy()

    def ad(self, w) -> np.ndarray:
        """ad_w η = w × η."""
        return SO3.hat(w)

    def exp(self, w) -> np.ndarray:
        w = np.asarray(w, dtype=float)
        t = math.sqrt(float(w @ w))
        K = SO3.hat(w)
        return np.eye(3) + series.sinc(t) * K + series.one_minus_cos_over_t2(t) * (K @ K)

    def angle(self, R) -> float:
        """ϑ(R) = arccos(½(tr R − 1)) ∈ [0, π], computed with atan2 for accuracy at both ends."""
        R = np.asarray(R, dtype=float)
        s = 0.5 * np.linalg.norm(SO3.vee(R - R.T))  # sin ϑ
        c = 0.5 * (np.trace(R) - 1.0)  # cos ϑ
        return math.atan2(s, c)

    def log(self, R) -> np.ndarray:
        """log(R)^∨ with |x| = ϑ ∈ [0, π].

        On the cut locus ϑ = π the logarithm is two-valued (±π n); the convention used throughout geosmc (and the C
        FMUs) is that the component of largest magnitude of x is positive.
        """
        R = np.asarray(R, dtype=float)
        t = SO3.angle(R)
        v = 0.5 * SO3.vee(R - R.T)  # sin ϑ · n
        if math.pi - t > 0.5:  # away from π: v / sinc(ϑ); near π (1/sin ϑ amplifies rounding): symmetric part
            return v / series.sinc(t)
        # near π: n n^T = (R + R^T − 2 cos ϑ I) / (2 (1 − cos ϑ))
        c = math.cos(t)
        B = (0.5 * (R + R.T) - c * np.eye(3)) / (1.0 - c)
        k = int(np.argmax(np.diag(B)))
        n = B[:, k] / math.sqrt(max(B[k, k], 1e-300))
        n /= np.linalg.norm(n)
        if float(n @ v) < 0.0:
            n = -n
        if np.linalg.norm(v) < 1e-15:  # exactly on the cut locus: deterministic branch
            j = int(np.argmax(np.abs(n)))
            if n[j] < 0:
                n = -n
        return t * n

    def left_jacobian(self, w) -> np.ndarray:
        """J_l(w): d/dε exp(w + εδ) = exp(J_l δ)^ exp(w) to first order."""
        w = np.asarray(w, dtype=float)
        t = math.sqrt(float(w @ w))
        K = SO3.hat(w)
        return np.eye(3) + series.one_minus_cos_over_t2(t) * K + series.t_minus_sin_over_t3(t) * (K @ K)

    def right_jacobian(self, w) -> np.ndarray:
        """J_r(w) = J_l(−w): exp(w + δ) = exp(w) exp(J_r δ) to first order."""
        return SO3.left_jacobian(-np.asarray(w, dtype=float))

    def left_jacobian_inv(self, w) -> np.ndarray:
        w = np.asarray(w, dtype=float)
        t = math.sqrt(float(w @ w))
        K = SO3.hat(w)
        return np.eye(3) - 0.5 * K + series.so3_jinv_coeff(t) * (K @ K)

    def right_jacobian_inv(self, w) -> np.ndarray:
        """J_r⁻¹(x): d/dt log(R)^∨ = J_r⁻¹(x) Ω for Ṙ = R Ω^ (finite on ϑ ∈ [0, π]; singular only at 2π)."""
        return SO3.left_jacobian_inv(-np.asarray(w, dtype=float))

    def from_quaternion(self, q) -> np.ndarray:
        """Unit quaternion (scalar first) → R (body → inertial)."""
        w, x, y, z = np.asarray(q, dtype=float) / np.linalg.norm(q)
        return np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
            ]
        )

    def to_quaternion(self, R) -> np.ndarray:
        """R → unit quaternion (scalar first, w ≥ 0), Shepperd's method."""
        R = np.asarray(R, dtype=float)
        tr = np.trace(R)
        cands = [tr, R[0, 0], R[1, 1], R[2, 2]]
        k = int(np.argmax(cands))
        if k == 0:
            s = 2.0 * math.sqrt(1.0 + tr)
            q = [0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s]
        elif k == 1:
            s = 2.0 * math.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
            q = [(R[2, 1] - R[1, 2]) / s, 0.25 * s, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s]
        elif k == 2:
            s = 2.0 * math.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2])
            q = [(R[0, 2] - R[2, 0]) / s, (R[0, 1] + R[1, 0]) / s, 0.25 * s, (R[1, 2] + R[2, 1]) / s]
        else:
            s = 2.0 * math.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1])
            q = [(R[1, 0] - R[0, 1]) / s, (R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, 0.25 * s]
        qa = np.array(q)
        return qa if qa[0] >= 0 else -qa

    def matrix(self, R) -> np.ndarray:
        """The element as a matrix (used for ‖I − g_e‖_F)."""
        return np.asarray(R, dtype=float)

    def validate(self, R, name: str = "R", tol: float = 1e-6) -> np.ndarray:
        R = np.asarray(R, dtype=float)
        if R.shape != (3, 3):
            raise ValueError(f"{name}: expected shape (3, 3), got {R.shape}")
        if not np.all(np.isfinite(R)):
            raise ValueError(f"{name}: contains NaN or Inf")
        err = np.max(np.abs(R.T @ R - np.eye(3)))
        if err > tol or np.linalg.det(R) <= 0:
            raise ValueError(f"{name}: not a rotation matrix (‖RᵀR − I‖_max = {err:.3g}, det = {np.linalg.det(R):.6g})")
        return R

    # -- ODE chart and sampling --------------------------------------------------------------------------------------
    def to_state(self, R) -> np.ndarray:
        return np.asarray(R, dtype=float).reshape(9).copy()  # row-major R

    def from_state(self, s) -> np.ndarray:
        return np.asarray(s, dtype=float).reshape(3, 3)

    def state_rate(self, R, w) -> np.ndarray:
        return (np.asarray(R) @ self.hat(w)).reshape(9)  # Ṙ = R Ω^

    def random(self, rng: np.random.Generator, scale: float = 1.0) -> np.ndarray:
        """Haar-uniform on SO(3) (normalised Gaussian quaternion); ``scale`` is ignored (SO(3) is compact)."""
        q = rng.normal(size=4)
        return self.from_quaternion(q / np.linalg.norm(q))

    def _sample(self, regime: int, rng: np.random.Generator, scale: float) -> np.ndarray:
        """0: Haar-uniform; 1: near e (|ω| = 1e-7 … 1e-2); 2: near the cut locus (π − 1e-6 … π − 0.1); 3: angle
        uniform in [0, π)."""
        if regime == 0:
            return self.random(rng)
        v = rng.normal(size=3)
        v = v / np.linalg.norm(v)
        if regime == 1:
            return self.exp(v * 10 ** rng.uniform(-7, -2))
        if regime == 2:
            return self.exp(v * (np.pi - 10 ** rng.uniform(-6, -1)))
        return self.exp(v * rng.uniform(0, np.pi))


SO3 = SO3Group()
