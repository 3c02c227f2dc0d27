"""Field validators of the scenario spec: each checks one value and raises SpecError naming the key.

A field is a callable ``check(key, value) -> normalized value``; ``key`` is the dotted spec key
(``plant.J``) so that every message says where the problem is.
"""
from __future__ import annotations

import math

import numpy as np


class SpecError(ValueError):
    """A scenario spec that cannot be run: the message starts with the offending key."""


def _number(key, v) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise SpecError(f"{key}: must be a number, got {v!r}")
    v = float(v)
    if not math.isfinite(v):
        raise SpecError(f"{key}: must be finite, got {v}")
    return v


def real(lo: float | None = None, hi: float | None = None, *, lo_open: bool = False, hi_open: bool = False):
    """A finite real in [lo, hi] (open ends with lo_open / hi_open)."""

    def check(key, v):
        v = _number(key, v)
        if lo is not None and (v < lo or (lo_open and v == lo)):
            raise SpecError(f"{key}: must be {'>' if lo_open else '≥'} {lo:g}, got {v:g}")
        if hi is not None and (v > hi or (hi_open and v == hi)):
            raise SpecError(f"{key}: must be {'<' if hi_open else '≤'} {hi:g}, got {v:g}")
        return v

    check.doc = _describe("real", lo, hi, lo_open, hi_open)
    return check


def positive():
    return real(0.0, lo_open=True)


def nonnegative():
    return real(0.0)


def integer(lo: int):
    def check(key, v):
        if isinstance(v, bool) or not isinstance(v, int):
            raise SpecError(f"{key}: must be an integer, got {v!r}")
        if v < lo:
            raise SpecError(f"{key}: must be ≥ {lo}, got {v}")
        return int(v)

    check.doc = f"integer ≥ {lo}"
    return check


def seed31():
    """A noise seed: an integer in [0, 2³¹ − 1] (the sensor FMUs' Integer parameter ``seed``)."""
    base = integer(0)

    def check(key, v):
        v = base(key, v)
        if v > 2**31 - 1:
            raise SpecError(f"{key}: must be ≤ 2147483647 (2^31 − 1), got {v}")
        return v

    check.doc = "integer in [0, 2^31 − 1]"
    return check


def array(shape: tuple, elem=None):
    """A nested list of numbers of the given shape (returned as a list of floats, nested like the input)."""
    elem = elem or real()

    def check(key, v):
        try:
            a = np.asarray(v, dtype=object)
        except ValueError:
            raise SpecError(f"{key}: expected an array of shape {list(shape)}, got {v!r}") from None
        if not isinstance(v, list) or a.shape != tuple(shape):
            raise SpecError(f"{key}: expected an array of shape {list(shape)}, got {v!r}")
        flat = [elem(f"{key}{_index(i, shape)}", x) for i, x in enumerate(a.reshape(-1).tolist())]
        return np.asarray(flat, float).reshape(shape).tolist()

    check.doc = f"array {list(shape)}"
    return check


def _index(i, shape) -> str:
    idx = np.unravel_index(i, shape)
    return "[" + ",".join(str(int(j) + 1) for j in idx) + "]"


def _symmetric3(key, v, base):
    """``v`` as a 3×3 array checked symmetric to 1e-12 relative, and its scale (max |aᵢⱼ|)."""
    a = np.asarray(base(key, v))
    scale = max(float(np.max(np.abs(a))), 1e-300)
    if np.max(np.abs(a - a.T)) > 1e-12 * scale:
        raise SpecError(f"{key}: must be symmetric, got {a.tolist()}")
    return a, scale


def spd3():
    """A symmetric positive-definite 3×3 matrix (symmetry to 1e-12 relative, definiteness by Cholesky)."""
    base = array((3, 3), real())

    def check(key, v):
        a, _ = _symmetric3(key, v, base)
        try:
            np.linalg.cholesky(a)
        except np.linalg.LinAlgError:
            raise SpecError(f"{key}: must be positive definite (eigenvalues "
                            f"{np.round(np.linalg.eigvalsh(a), 6).tolist()})") from None
        return (0.5 * (a + a.T)).tolist()

    check.doc = "3×3 symmetric positive definite"
    return check


def psd3():
    """A symmetric positive-semidefinite 3×3 matrix (symmetry to 1e-12 relative, eigenvalues ≥ 0)."""
    base = array((3, 3), real())

    def check(key, v):
        a, scale = _symmetric3(key, v, base)
        ev = np.linalg.eigvalsh(0.5 * (a + a.T))
        if ev[0] < -1e-12 * scale:
            raise SpecError(f"{key}: must be positive semidefinite (eigenvalues {np.round(ev, 9).tolist()})")
        return (0.5 * (a + a.T)).tolist()

    check.doc = "3×3 symmetric positive semidefinite"
    return check


def nonzero_vector(n: int):
    base = array((n,), real())

    def check(key, v):
        a = base(key, v)
        if not np.linalg.norm(a) > 0:
            raise SpecError(f"{key}: must be a nonzero vector, got {a}")
        return a

    check.doc = f"nonzero array [{n}]"
    return check


def rotation3():
    base = array((3, 3), real())

    def check(key, v):
        R = np.asarray(base(key, v))
        err = float(np.max(np.abs(R.T @ R - np.eye(3))))
        if err > 1e-9 or np.linalg.det(R) <= 0:
            raise SpecError(f"{key}: must be a rotation matrix (‖RᵀR − I‖_max = {err:.3g}, "
                            f"det = {np.linalg.det(R):.6g})")
        return R.tolist()

    check.doc = "3×3 rotation matrix"
    return check


def choice(*options):
    def check(key, v):
        if v not in options:
            raise SpecError(f"{key}: must be one of {', '.join(repr(o) for o in options)}, got {v!r}")
        return v

    check.doc = " | ".join(repr(o) for o in options)
    return check


def _describe(kind, lo, hi, lo_open, hi_open) -> str:
    parts = []
    if lo is not None:
        parts.append(f"{'>' if lo_open else '≥'} {lo:g}")
    if hi is not None:
        parts.append(f"{'<' if hi_open else '≤'} {hi:g}")
    return kind + (" " + ", ".join(parts) if parts else "")
