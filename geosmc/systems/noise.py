"""The counter-based Gaussian generator of the sensor FMUs (fmu_src/common/noise.h) in Python.

A sample is a function of (seed, k = ⌊t/h + ½⌋) only — splitmix64 finalizer on a counter (Steele, Lea & Flood
2014) and Box–Muller (1958) — so a run is reproducible, independent of the call history, and the FMU and the Python
twin draw the same numbers bitwise.
"""
from __future__ import annotations

import math

import numpy as np

_MASK = (1 << 64) - 1
_GOLDEN = 0x9E3779B97F4A7C15


def _mix64(z: int) -> int:
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & _MASK
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & _MASK
    return z ^ (z >> 31)


def counter_normals(seed: int, t: float, h: float, count: int) -> np.ndarray:
    """``count`` standard normals of (seed, k = ⌊t/h + ½⌋), t and h in s (noise_normals of noise.h): uniforms
    u_j = ((mix(z₀ + (j + 1)G) >> 11) + 1) 2⁻⁵³ ∈ (0, 1], z₀ = mix(mix(seed + G) ^ k), Box–Muller on (u₂ᵢ, u₂ᵢ₊₁)."""
    k = math.floor(t / h + 0.5)
    z0 = _mix64(_mix64((int(seed) & 0xFFFFFFFF) + _GOLDEN & _MASK) ^ (k & _MASK))
    m = 2 * ((count + 1) // 2)
    u = [(float(_mix64((z0 + (j + 1) * _GOLDEN) & _MASK) >> 11) + 1.0) * 2.0 ** -53 for j in range(m)]
    n = []
    for j in range(m // 2):
        r, a = math.sqrt(-2.0 * math.log(u[2 * j])), 2.0 * math.pi * u[2 * j + 1]
        n += [r * math.cos(a), r * math.sin(a)]
    return np.array(n[:count])
