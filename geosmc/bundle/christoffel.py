"""Levi-Civita connection of the reduced mass matrix 𝕄(r) on the shape space M."""
from __future__ import annotations

import numpy as np


def christoffel(M_inv: np.ndarray, dM: np.ndarray) -> np.ndarray:
    """Γ^k_ij = ½ 𝕄^{kl} (∂_i 𝕄_lj + ∂_j 𝕄_li − ∂_l 𝕄_ij), with dM[a, b, c] = ∂𝕄_ab/∂r^c.

    Returns Gamma[k, i, j].
    """
    # T[l, i, j] = ∂_i M_lj + ∂_j M_li − ∂_l M_ij
    T = np.einsum("lji->lij", dM) + np.einsum("lij->lij", dM) - np.einsum("ijl->lij", dM)
    return 0.5 * np.einsum("kl,lij->kij", M_inv, T)


def covariant_derivative(Gamma: np.ndarray, rdot, w, w_dot) -> np.ndarray:
    """(∇_ṙ w)^k = ẇ^k + Γ^k_ij ṙ^i w^j along a curve r(t)."""
    return np.asarray(w_dot, dtype=float) + np.einsum("kij,i,j->k", Gamma, rdot, w)
