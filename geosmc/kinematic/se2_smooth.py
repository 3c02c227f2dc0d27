"""A smooth SE(2) kinematic controller for the unicycle: the constrained gradient of a smooth potential.

Not in the paper. It replaces the paper's (ξ_u, V_SE(2)) of eqs. (CtrlKin1RM)–(CtrlKin2RM), which has no limit at
the identity (β is homogeneous of degree 0), by a pair that is smooth on all of SE(2), and is plugged into the same
Thm 4.2 law (``SlidingModeTracking``) unchanged. Controller kind string: ``"smooth_smc"``.

Math (exact; all a C port needs). Let g = g_e = g_d⁻¹ g have pose p = (x, y) (m) and heading θ (rad), c = cos θ,
s = sin θ, and q = R(θ)ᵀp = (c x + s y, −s x + c y) (m).

    V(g)   = k₁/2 (x² + y²) + k₂ (1 − c) + k₁₂ y s                                       (potential)
    dV(g)  = (k₁ q_x + k₁₂ s², k₁ q_y + k₁₂ c s, k₂ s + k₁₂ y c)                        (body covector)
    ξ_u(g) = (c_ν dV_x, 0, c_ω dV_θ)                                                       (constrained gradient)
    d/dt ξ_u along ġ = g ξ, ξ = (v_x, v_y, ω):  q̇ = (ω q_y + v_x, −ω q_x + v_y),  ẏ = s v_x + c v_y,
        d/dt ξ_u = (c_ν (k₁ q̇_x + 2 k₁₂ s c ω), 0, c_ω (k₂ c ω + k₁₂ (c ẏ − s y ω)))

dV is the body differential: dV · η = d/dε V(g exp(εη)) at ε = 0 (ṗ = R(θ) v, θ̇ = ω).

Facts (each measured by a test in tests/core/test_kinematic_smooth.py):
- V > 0 off e iff k₁₂² < k₁k₂ (complete the square in y: V ≥ k₂(1 − c) − k₁₂² s²/(2k₁), and
  s² = (1 − c)(1 + c) ≤ 2(1 − c)). The critical points of V are e (minimum) and O = {p = 0, θ = π} (saddle).
- ⟨dV, ξ_u⟩ = c_ν dV_x² + c_ω dV_θ² ≥ 0: property (iii) holds in its weak form (V never increases along the
  kinematic flow ġ = −g ξ_u) and is an equality on the curve {dV_x = dV_θ = 0} ∋ e. By Brockett's condition no
  smooth ξ_u with zero lateral component can do better: ξ_u vanishes on a curve through e, so inf y = 0 on every
  neighbourhood of e (along ker K, y = O(ε²); property (iv) fails for every C¹ constrained ξ_u, not only for this one).
- Property (ii) fails at second order (ξ_u(g⁻¹) + ξ_u(g) = O(|θ| |p|)); Lemma 3.1 (ii) does not need it (docs/analysis.md).
- Linearization at e: dV ≈ P z, ξ_u ≈ K z with P = [[k₁, 0, 0], [0, k₁, k₁₂], [0, k₁₂, k₂]], K = diag(c_ν, 0, c_ω) P,
  i.e. ξ_u ≈ (k_x z_x, 0, k_θ θ + k_y z_y) with k_x = c_ν k₁, k_θ = c_ω k₂, k_y = c_ω k₁₂. Along a reference with
  constant ξ_d = (ν_d, 0, ω_d) on the sliding set, the lateral/heading pair obeys z̈_y + λk_θ ż_y + λk_y ν_d z_y = 0
  (ω_d = 0): the loop is exponentially stable iff ν_d k_y > 0, i.e. for references moving forward (the lemniscate:
  ν_d ∈ [0.057, 0.144] m/s). Stability comes from the reference's motion, as in every smooth unicycle tracker.

Defaults: k₁ = 0.01, k₂ = 1.25e-4, k₁₂ = 8e-4 (k₁₂²/(k₁k₂) = 0.512), c_ν = 100, c_ω = 8000, i.e. k_x = 1,
k_θ = 1 rad/rad, k_y = 6.4 rad/m.
"""
from __future__ import annotations

import math

import numpy as np

from ..lie import SE2
from .base import KinematicController

KIND = "smooth_smc"


def _pose(g):
    g = np.asarray(g, dtype=float)
    x, y = float(g[0, 2]), float(g[1, 2])
    c, s = float(g[0, 0]), float(g[1, 0])
    n = math.hypot(c, s)  # re-normalise: exact rotation parts give n = 1 to round-off
    return x, y, c / n, s / n


def one_minus_cos(c: float, s: float) -> float:
    """1 − cos θ from (cos θ, sin θ) without cancellation near θ = 0: s²/(1 + c) for c > 0."""
    return s * s / (1.0 + c) if c > 0 else 1.0 - c


class SE2SmoothController(KinematicController):
    """A smooth kinematic controller on SE(2) (not in the paper): ξ_u = (c_ν dV_x, 0, c_ω dV_θ).

    V = k₁/2‖p‖² + k₂(1 − cos θ) + k₁₂ y sin θ (see the module docstring). V is dimensionless as in the paper; ξ_u
    has units (m, –, rad).

    Parameters
    ----------
    k_1 : float, optional
        Weight of ‖p‖²/2, 1/m² (> 0).
    k_2 : float, optional
        Weight of 1 − cos θ (> 0).
    k_12 : float, optional
        Weight of y sin θ, 1/m; k₁₂² < k₁k₂ (V positive definite).
    c_nu : float, optional
        The gradient metric's forward weight, m² (> 0).
    c_omega : float, optional
        The gradient metric's heading weight (> 0).

    Raises
    ------
    ValueError
        A non-positive weight or k₁₂² ≥ k₁k₂.
    """

    group = SE2
    kind = KIND

    def __init__(self, k_1: float = 0.01, k_2: float = 1.25e-4, k_12: float = 8e-4, c_nu: float = 100.0,
                 c_omega: float = 8000.0):
        from ..validation import positive

        self.k_1 = positive("k_1", k_1)
        self.k_2 = positive("k_2", k_2)
        self.k_12 = positive("k_12", k_12)
        if self.k_12 ** 2 >= self.k_1 * self.k_2:
            raise ValueError(f"k_12: need k_12² < k_1 k_2 (V positive definite), got k_12 = {self.k_12}")
        self.c_nu = positive("c_nu", c_nu)
        self.c_omega = positive("c_omega", c_omega)

    # -- linear gains at e ----------------------------------------------------------------------------------------
    @property
    def linear_gains(self) -> dict:
        """ξ_u ≈ (k_x z_x, 0, k_θ θ + k_y z_y) at e."""
        return {"k_x": self.c_nu * self.k_1, "k_theta": self.c_omega * self.k_2, "k_y": self.c_omega * self.k_12}

    def hessian(self) -> np.ndarray:
        """P = Hess V at e in the coordinates (z_x, z_y, θ) (dV ≈ P z)."""
        return np.array([[self.k_1, 0.0, 0.0], [0.0, self.k_1, self.k_12], [0.0, self.k_12, self.k_2]])

    def gain_matrix(self) -> np.ndarray:
        """K = ∂ξ_u/∂z at e = diag(c_ν, 0, c_ω) P."""
        return np.diag([self.c_nu, 0.0, self.c_omega]) @ self.hessian()

    # -- interface ------------------------------------------------------------------------------------------------
    def V(self, g) -> float:
        x, y, c, s = _pose(g)
        return 0.5 * self.k_1 * (x * x + y * y) + self.k_2 * one_minus_cos(c, s) + self.k_12 * y * s

    def dV(self, g) -> np.ndarray:
        x, y, c, s = _pose(g)
        qx, qy = c * x + s * y, -s * x + c * y
        return np.array([self.k_1 * qx + self.k_12 * s * s, self.k_1 * qy + self.k_12 * c * s,
                         self.k_2 * s + self.k_12 * y * c])

    def xi_u(self, g) -> np.ndarray:
        d = self.dV(g)
        return np.array([self.c_nu * d[0], 0.0, self.c_omega * d[2]])

    def xi_u_rate(self, g, xi) -> np.ndarray:
        x, y, c, s = _pose(g)
        vx, vy, w = (float(v) for v in xi)
        qy = -s * x + c * y
        qx_dot = w * qy + vx
        y_dot = s * vx + c * vy
        return np.array([self.c_nu * (self.k_1 * qx_dot + 2.0 * self.k_12 * s * c * w), 0.0,
                         self.c_omega * (self.k_2 * c * w + self.k_12 * (c * y_dot - s * y * w))])

    def in_singular_set(self, g, tol: float = 1e-9) -> bool:
        """O = {p = 0, θ = π}: the only critical point of V besides e (ξ_u = 0 and dV = 0 there)."""
        x, y, c, s = _pose(g)
        return math.hypot(x, y) <= tol and c < 0 and abs(s) <= tol
