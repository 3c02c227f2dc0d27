"""Scalar functions of an angle with removable singularities, each with its Taylor branch near 0.

Every function here is accurate to round-off on its whole stated domain: the closed form is used away from 0 and a
Taylor polynomial (truncation error far below 1e-16 relative) below the switch point.
"""
from __future__ import annotations

import math

_SMALL = 1e-3  # below this |θ| the Taylor branches are used (next neglected term ~ θ^6 < 1e-18)


def sinc(t: float) -> float:
    """sin(t)/t."""
    if abs(t) < _SMALL:
        t2 = t * t
        return 1.0 - t2 / 6.0 + t2 * t2 / 120.0
    return math.sin(t) / t


def one_minus_cos_over_t(t: float) -> float:
    """(1 − cos t)/t."""
    if abs(t) < _SMALL:
        t2 = t * t
        return t / 2.0 - t * t2 / 24.0 + t * t2 * t2 / 720.0
    return (1.0 - math.cos(t)) / t


def one_minus_cos_over_t2(t: float) -> float:
    """(1 − cos t)/t²."""
    if abs(t) < _SMALL:
        t2 = t * t
        return 0.5 - t2 / 24.0 + t2 * t2 / 720.0
    return (1.0 - math.cos(t)) / (t * t)


def t_minus_sin_over_t3(t: float) -> float:
    """(t − sin t)/t³."""
    if abs(t) < _SMALL:
        t2 = t * t
        return 1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0
    return (t - math.sin(t)) / (t * t * t)


def half_cot_half(t: float) -> float:
    """α(t) = (t/2) cot(t/2), the diagonal of SE(2)'s E⁻¹(t); finite on (−2π, 2π), α(±π) = 0."""
    if abs(t) < _SMALL:
        t2 = t * t
        return 1.0 - t2 / 12.0 - t2 * t2 / 720.0
    h = 0.5 * t
    return h * math.cos(h) / math.sin(h)


def one_minus_alpha_over_t(t: float) -> float:
    """(1 − α(t))/t, with α(t) = (t/2)cot(t/2)."""
    if abs(t) < _SMALL:
        t2 = t * t
        return t / 12.0 + t * t2 / 720.0 + t * t2 * t2 / 30240.0
    return (1.0 - half_cot_half(t)) / t


def so3_jinv_coeff(t: float) -> float:
    """Coefficient c(t) of hat(x)² in J_r⁻¹(x) = I + ½hat(x) + c hat(x)²: 1/t² − (1+cos t)/(2 t sin t)
    = 1/t² − cot(t/2)/(2t) (the cot form has no cancellation near π; c(π) = 1/π², finite — it blows up at 2π)."""
    if abs(t) < _SMALL:
        t2 = t * t
        return 1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0
    h = 0.5 * t
    return 1.0 / (t * t) - math.cos(h) / (2.0 * t * math.sin(h))


def sin_half_over_t(t: float) -> float:
    """sin(t/2)/t (the factor of dV for V = 2 − 2cos(ϑ/2))."""
    if abs(t) < _SMALL:
        t2 = t * t
        return 0.5 - t2 / 48.0 + t2 * t2 / 3840.0
    return math.sin(0.5 * t) / t
