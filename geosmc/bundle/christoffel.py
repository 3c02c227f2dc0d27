"""Levi-Civita connection of the reduced mass matrix 𝕄(r) on the shape space M."""
from __future__ import annotations

import numpy as np


def christoffel(M_inv: np.ndarray, dM: np.ndarray) -> np.ndarray:
    """The Christoffel symbols of the Levi-Civita connection of the metric 𝕄(r).

    Γ^k_ij = ½ 𝕄^{kl} (∂_i 𝕄_lj + ∂_j 𝕄_li − ∂_l 𝕄_ij).

    Parameters
    ----------
    M_inv : ndarray, shape (m, m)
        The inverse mass matrix 𝕄(r)⁻¹.
    dM : ndarray, shape (m, m, m)
        Its derivatives, ``dM[a, b, c]`` = ∂𝕄_ab/∂r^c.

    Returns
    -------
    ndarray, shape (m, m, m)
        ``Gamma[k, i, j]`` = Γ^k_ij.
    """
    # T[l, i, j] = ∂_i M_lj + ∂_j M_li − ∂_l M_ij
    T = np.einsum("lji->lij", dM) + np.einsum("lij->lij", dM) - np.einsum("ijl->lij", dM)
    return 0.5 * np.einsum("kl,lij->kij", M_inv, T)


def covariant_derivative(Gamma: np.ndarray, rdot, w, w_dot) -> np.ndarray:
    """The covariant derivative (∇_ṙ w)^k = ẇ^k + Γ^k_ij ṙ^i w^j of a vector field w along a curve r(t).

    Parameters
    ----------
    Gamma : ndarray, shape (m, m, m)
        Christoffel symbols, ``Gamma[k, i, j]`` (see :func:`christoffel`).
    rdot : array_like, shape (m,)
        The curve's velocity ṙ.
    w : array_like, shape (m,)
        The vector field along the curve.
    w_dot : array_like, shape (m,)
        Its time derivative ẇ.

    Returns
    -------
    ndarray, shape (m,)
    """
    return np.asarray(w_dot, dtype=float) + np.einsum("kij,i,j->k", Gamma, rdot, w)
