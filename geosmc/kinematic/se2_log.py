"""The SE(2) kinematic controller of eqs. (CtrlKin1RM)–(CtrlKin2RM) (after Tayefi & Tang):

ξ_u(g) = (z_x, 0, θ + k_b β(v_z)), V = k₁/2‖z‖² + k₂/2 β², z = log(g)^∨ = (v_z, θ), β = −arctan(z_y/z_x).

β is homogeneous of degree 0 in v_z: it has no limit at v_z = 0 and jumps by π where z_x changes sign. geosmc's
convention (shared with the C FMUs): β = 0 when v_z = 0, β = −(π/2) sign(z_y) when z_x = 0 ≠ z_y.
"""
from __future__ import annotations

import math

import numpy as np

from ..lie import SE2
from .base import KinematicController


def beta_of(vz) -> float:
    zx, zy = float(vz[0]), float(vz[1])
    if zx == 0.0:
        if zy == 0.0:
            return 0.0
        return -math.copysign(0.5 * math.pi, zy)
    return -math.atan(zy / zx)


class SE2LogController(KinematicController):
    """The paper's kinematic controller on SE(2) (Section 5.2, Appendix B), built on the logarithm z = log g.

    Parameters
    ----------
    k_b : float, optional
        Weight of the heading correction β, > 2 (Appendix B); default 10.
    k_1 : float, optional
        Weight of ‖z‖²/2 in V_SE(2), 1/m² (> 0); default 0.01.
    k_2 : float, optional
        Weight of β²/2 in V_SE(2) (> 0); default 0.1.

    Raises
    ------
    ValueError
        A non-positive weight, or ``k_b`` ≤ 2.
    """
    group = SE2

    def __init__(self, k_b: float = 10.0, k_1: float = 0.01, k_2: float = 0.1):
        from ..validation import positive

        self.k_b = positive("k_b", k_b)
        if self.k_b <= 2.0:
            raise ValueError(f"k_b: must be > 2 (Appendix B), got {self.k_b}")
        self.k_1 = positive("k_1", k_1)
        self.k_2 = positive("k_2", k_2)

    # -- pieces -------------------------------------------------------------------------------------------------
    @staticmethod
    def z(g) -> np.ndarray:
        return SE2.log(g)

    def beta(self, g) -> float:
        return beta_of(SE2.log(g)[:2])

    def _beta_grad(self, z) -> np.ndarray:
        """∂β/∂v_z = (z_y, −z_x)/‖v_z‖² (0 at v_z = 0 by convention)."""
        n2 = z[0] ** 2 + z[1] ** 2
        if n2 == 0.0:
            return np.zeros(2)
        return np.array([z[1], -z[0]]) / n2

    # -- interface ----------------------------------------------------------------------------------------------
    def xi_u(self, g) -> np.ndarray:
        z = SE2.log(g)
        return np.array([z[0], 0.0, z[2] + self.k_b * beta_of(z[:2])])

    def V(self, g) -> float:
        z = SE2.log(g)
        b = beta_of(z[:2])
        return 0.5 * self.k_1 * float(z @ z) + 0.5 * self.k_2 * b * b

    def dV(self, g) -> np.ndarray:
        """k₁Hᵀz − k₂H̄ᵀ(β/‖v_z‖²)^∧ v_z: the gradient term of eq. (CtrlRM)."""
        z = SE2.log(g)
        H = SE2.H(z)
        b = beta_of(z[:2])
        return self.k_1 * H.T @ z + self.k_2 * b * (H[:2].T @ self._beta_grad(z))

    def xi_u_rate(self, g, xi) -> np.ndarray:
        z = SE2.log(g)
        zdot = SE2.H(z) @ np.asarray(xi, dtype=float)
        bdot = float(self._beta_grad(z) @ zdot[:2])
        return np.array([zdot[0], 0.0, zdot[2] + self.k_b * bdot])

    def in_singular_set(self, g, tol: float = 1e-9) -> bool:
        """O_SE(2) of the paper (θ = ±π with p along x) together with the set where β is not defined/continuous
        (v_z = 0 with g ≠ e, and z_x = 0)."""
        z = SE2.log(g)
        near_pi = math.pi - abs(z[2]) <= tol
        pe = np.asarray(g)[:2, 2]
        if near_pi and abs(pe[1]) <= tol:
            return True
        return bool(abs(z[0]) <= tol and np.linalg.norm(z) > tol)
