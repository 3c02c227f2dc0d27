"""A reduced mechanical system on Q = G × M, described by I(r), A(r) (or 𝔸(r)), 𝕄(r) (or 𝕄̄), V(r) and h.

Reduced equations (paper eqs. ShapeDyn, pp, xi; constrained: CnShapeDyn, Cpp, Cxi), with force covector τ on M:
    ∇^𝕄_ṙ ṙ = ½ 𝕄♯ h − grad V(r) + 𝕄♯ τ,      ṗ = ad*_ξ p,      ξ = −A(r) ṙ + I(r)⁻¹ p.
Subclasses provide the model; everything else (Christoffel symbols, plant vector field) is generic.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from .christoffel import christoffel


class ReducedSystem:
    """Base class. Shapes: k = dim G, m = dim M, n_p = number of momentum components (0 if ξ is fixed by ṙ)."""

    group: Any = None  # the structure group, set by each subclass
    shape_dim: int = 0
    momentum_dim: int = 0
    constrained: bool = False  # True: nonholonomic (𝔸, 𝕄̄, ξ ∈ 𝔤̄); the tracking law then uses eq. (nhw)
    fd_step: float = 1e-6  # relative step of the central differences used for r-derivatives

    # -- model: override ------------------------------------------------------------------------------------------
    def A(self, r) -> np.ndarray:
        """Local form of the (mechanical or nonholonomic) connection, (k, m)."""
        raise NotImplementedError

    def A_dagger(self, r) -> np.ndarray:
        """Left inverse of A (Assumption 3.1): A†A = I_m. Default: Moore–Penrose pseudo-inverse."""
        return np.linalg.pinv(self.A(r))

    def M(self, r) -> np.ndarray:
        """Reduced mass matrix 𝕄(r) (or 𝕄̄(r)), (m, m)."""
        raise NotImplementedError

    def momentum_velocity(self, r, p) -> np.ndarray:
        """The term I(r)⁻¹ p of ξ (zero when there is no momentum)."""
        return np.zeros(self.group_dim)

    def momentum_rate(self, r, rdot, xi, p) -> np.ndarray:
        """ṗ (eq. pp with τ_G = 0)."""
        return np.zeros(self.momentum_dim)

    def momentum_velocity_rate(self, r, rdot, p, pdot) -> np.ndarray:
        """d/dt (I(r)⁻¹ p); default for r-independent I is I⁻¹ ṗ via momentum_velocity's linearity in p."""
        return self.momentum_velocity(r, pdot) + self._directional(lambda rr: self.momentum_velocity(rr, p), r, rdot)

    def h(self, r, rdot, xi, p) -> np.ndarray:
        """The covector h(γ̇, γ̇) of the shape equation (Appendix A)."""
        return np.zeros(self.shape_dim)

    def potential_grad(self, r) -> np.ndarray:
        """dV(r) as a covector on M."""
        return np.zeros(self.shape_dim)

    def dM(self, r) -> np.ndarray:
        """dM[a, b, c] = ∂𝕄_ab/∂r^c. Default: central differences (override with the analytic derivative)."""
        r = np.asarray(r, dtype=float)
        out = np.zeros((self.shape_dim,) * 3)
        for c in range(self.shape_dim):
            e = np.zeros(self.shape_dim)
            hc = self.fd_step * max(1.0, abs(r[c]))
            e[c] = hc
            out[:, :, c] = (self.M(r + e) - self.M(r - e)) / (2.0 * hc)
        return out

    # -- generic ---------------------------------------------------------------------------------------------------
    @property
    def group_dim(self) -> int:
        return self.group.dim

    def body_velocity(self, r, rdot, p) -> np.ndarray:
        """ξ = −A(r) ṙ + I(r)⁻¹ p (eq. xi / Cxi)."""
        return -self.A(r) @ np.asarray(rdot, dtype=float) + self.momentum_velocity(r, p)

    def christoffel(self, r) -> np.ndarray:
        return christoffel(np.linalg.inv(self.M(r)), self.dM(r))

    def A_dagger_rate(self, r, rdot) -> np.ndarray:
        """d/dt A†(r(t)) = ∂A†/∂r · ṙ (zero for constant A)."""
        return self._directional(self.A_dagger, r, rdot)

    def shape_acceleration(self, r, rdot, xi, p, tau) -> np.ndarray:
        """r̈ from ∇_ṙ ṙ = ½𝕄♯h − grad V + 𝕄♯τ: r̈ = −Γ(ṙ, ṙ) + 𝕄⁻¹(½h − dV + τ)."""
        rdot = np.asarray(rdot, dtype=float)
        Gam = self.christoffel(r)
        rhs = 0.5 * self.h(r, rdot, xi, p) - self.potential_grad(r) + np.asarray(tau, dtype=float)
        return -np.einsum("kij,i,j->k", Gam, rdot, rdot) + np.linalg.solve(self.M(r), rhs)

    def outputs(self, g, r, rdot, p) -> dict:
        """The plant's named outputs at a state, which the Python runner (``geosmc.simulate.record``) records at every
        record time as the result's series (result.csv's columns after the law's diagnostics): name -> a scalar or
        a 1-D array. A kit with FMUs names them as its plant FMU's outputs, and its ``SystemKit.shape_rate_series``
        (compare's shape speeds) must be one of them. Default: the shape ``r``, the shape velocity ``rdot`` and,
        with momentum, ``p`` — the series ``SystemKit.shape_rate_series`` names by default."""
        out = {"r": np.asarray(r, dtype=float).copy(), "rdot": np.asarray(rdot, dtype=float).copy()}
        if self.momentum_dim:
            out["p"] = np.asarray(p, dtype=float).copy()
        return out

    def kinetic_energy(self, r, rdot, p) -> float:
        """½⟨p, I⁻¹p⟩ + ½ ṙᵀ𝕄ṙ in the block-diagonal (locked velocity) form (eq. rDMetric)."""
        rdot = np.asarray(rdot, dtype=float)
        e = 0.5 * float(rdot @ self.M(r) @ rdot)
        if self.momentum_dim:
            e += 0.5 * float(np.asarray(p) @ self.momentum_velocity(r, p))
        return e

    def _directional(self, f, r, rdot):
        rdot = np.asarray(rdot, dtype=float)
        if not np.any(rdot):
            return np.zeros_like(np.asarray(f(r), dtype=float))
        r = np.asarray(r, dtype=float)
        n = float(np.linalg.norm(rdot))
        hh = self.fd_step * max(1.0, float(np.linalg.norm(r))) / n
        return (np.asarray(f(r + hh * rdot)) - np.asarray(f(r - hh * rdot))) / (2.0 * hh)


class ConstantReducedSystem(ReducedSystem):
    """A reduced system whose A (or 𝔸), A†, 𝕄 do not depend on r: set ``_A``, ``_A_dagger``, ``_M`` in __init__.
    Christoffel symbols and the r-derivatives of A† vanish, so no finite differences are taken."""

    _A: Any = None
    _A_dagger: Any = None
    _M: Any = None

    def A(self, r=None):
        return self._A

    def A_dagger(self, r=None):
        return self._A_dagger

    def M(self, r=None):
        return self._M

    def dM(self, r=None):
        return np.zeros((self.shape_dim,) * 3)

    def christoffel(self, r=None):
        return np.zeros((self.shape_dim,) * 3)

    def A_dagger_rate(self, r, rdot):
        return np.zeros_like(self._A_dagger)
