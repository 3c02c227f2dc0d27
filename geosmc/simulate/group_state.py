"""How a group element is stored in an ODE state vector, and its rate along ġ = g ξ."""
from __future__ import annotations

import math

import numpy as np

from ..lie import SE2, SO3, Rn


def state_size(group) -> int:
    if group is SO3:
        return 9
    if group is SE2:
        return 3
    if isinstance(group, Rn):
        return group.dim
    raise TypeError(f"no ODE chart for group {group!r}")


def to_state(group, g) -> np.ndarray:
    g = np.asarray(g, dtype=float)
    if group is SO3:
        return g.reshape(9).copy()  # row-major R
    if group is SE2:
        return np.array([g[0, 2], g[1, 2], math.atan2(g[1, 0], g[0, 0])])  # (x, y, θ), θ unwrapped by the ODE
    return group.log(g)


def from_state(group, s) -> np.ndarray:
    s = np.asarray(s, dtype=float)
    if group is SO3:
        return s.reshape(3, 3)
    if group is SE2:
        return SE2.from_pose(*s)
    return group.from_vector(s)


def state_rate(group, g, xi) -> np.ndarray:
    xi = np.asarray(xi, dtype=float)
    if group is SO3:
        return (np.asarray(g) @ SO3.hat(xi)).reshape(9)  # Ṙ = R Ω^
    if group is SE2:
        g = np.asarray(g)
        return np.concatenate([g[:2, :2] @ xi[:2], [xi[2]]])  # ṗ = R v, θ̇ = ω
    return xi.copy()
