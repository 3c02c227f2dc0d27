"""The unicycle's part of compare's gain-matching rule (geosmc.baselines.gains: every controller gets the same local
decay-rate budget (α, β) taken from the geometric law it is compared with).

Unicycle. The geometric loop has no Jacobian at e (β has no limit there), so (α, β) = (λ, k_s), its design rates
(the analysis report measures a local rate ≈ min{λ, k_s}). Both unicycle baselines get the inner-loop rate
k_s = β and backstepping weight c_V = k₁ of the geometric law, and kinematic gains that put the slowest pole of their
kinematic loop, linearized about a straight line at the reference's RMS speed ν̄ over the run, at −α, critically
damped (each paper's own tuning form):
  * Kanayama: K_x = α, K_y = (α/ν̄)², K_θ = 2α/ν̄ (= 2√K_y, Kanayama's critical damping): poles −α, −α, −α;
  * Samson: ζ = 1, b = (α/ν̄)²: k₁ = k₃ = 2√(ω_d² + bν_d²), poles −2α, −α, −α at ν_d = ν̄, ω_d = 0.
The peak rule's window (below) is T_w = min(t_end, 10 s): the initial transient, before the chattering floor.
"""
from __future__ import annotations

import math

import numpy as np

from ...validation import positive
from .kanayama import KanayamaGains
from .samson import SamsonGains

# the names geosmc.baselines.gains exported before the move (SystemKit.moved)
__all__ = ["reference_rms_speed", "kanayama_gains", "samson_gains"]

RULE = __doc__.split("\n\n", 1)[1]


def reference_rms_speed(reference, t_end: float, n: int = 2001) -> float:
    t_end = positive("t_end", t_end)
    v = np.array([float(reference(t).xi_d[0]) for t in np.linspace(0.0, t_end, n)])
    nu = float(math.sqrt(np.mean(v * v)))
    if not nu > 0:
        raise ValueError("reference: zero forward speed, the unicycle trackers need ν_d ≠ 0")
    return nu


def kanayama_gains(alpha: float, beta: float, nu_bar: float, c_V: float = 0.01, tau_max: float = 0.0):
    alpha, beta, nu_bar = positive("alpha", alpha), positive("beta", beta), positive("nu_bar", nu_bar)
    return KanayamaGains(K_x=alpha, K_y=(alpha / nu_bar) ** 2, K_theta=2.0 * alpha / nu_bar, k_s_inner=beta,
                         c_V=c_V, tau_max=tau_max, rates=(alpha, beta))


def samson_gains(alpha: float, beta: float, nu_bar: float, c_V: float = 0.01, tau_max: float = 0.0):
    alpha, beta, nu_bar = positive("alpha", alpha), positive("beta", beta), positive("nu_bar", nu_bar)
    return SamsonGains(zeta=1.0, b=(alpha / nu_bar) ** 2, k_s_inner=beta, c_V=c_V, tau_max=tau_max,
                       rates=(alpha, beta))
