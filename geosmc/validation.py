"""Parameter validation: every rule raises ValueError naming the parameter and the rule broken."""
from __future__ import annotations

import math

import numpy as np


def finite_array(name: str, value, shape: tuple | None = None) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: not numeric ({exc})") from None
    if shape is not None and a.shape != tuple(shape):
        raise ValueError(f"{name}: expected shape {tuple(shape)}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: contains NaN or Inf")
    return a


def _finite_scalar(name: str, value) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: must be a real number, got {value!r}") from None
    if not math.isfinite(v):
        raise ValueError(f"{name}: must be finite, got {v}")
    return v


def positive(name: str, value) -> float:
    v = _finite_scalar(name, value)
    if v <= 0.0:
        raise ValueError(f"{name}: must be > 0, got {v}")
    return v


def nonnegative(name: str, value) -> float:
    v = _finite_scalar(name, value)
    if v < 0.0:
        raise ValueError(f"{name}: must be ≥ 0, got {v}")
    return v


def spd_matrix(name: str, value, n: int) -> np.ndarray:
    """A symmetric positive-definite n×n matrix (symmetry to 1e-12 relative; definiteness by Cholesky)."""
    a = finite_array(name, value, (n, n))
    scale = max(np.max(np.abs(a)), 1e-300)
    if np.max(np.abs(a - a.T)) > 1e-12 * scale:
        raise ValueError(f"{name}: must be symmetric")
    try:
        np.linalg.cholesky(a)
    except np.linalg.LinAlgError:
        raise ValueError(f"{name}: must be positive definite (eigenvalues {np.linalg.eigvalsh(a)})") from None
    return 0.5 * (a + a.T)


def positive_vector(name: str, value, n: int) -> np.ndarray:
    a = finite_array(name, value, (n,))
    if np.any(a <= 0):
        raise ValueError(f"{name}: all entries must be > 0, got {a.tolist()}")
    return a
