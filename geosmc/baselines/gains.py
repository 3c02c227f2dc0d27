"""The gain-matching rule: every controller gets the same local decay-rate budget (α, β) taken from the geometric
law it is compared with.

Spacecraft. (α, β) = (slowest, fastest) decay rate −Re λ of the geometric law's closed loop linearized at the
identity (geosmc.baselines.linear; ≈ (λ, k_s): the gradient coupling moves them by ≤ 1.1e-5/s for the built-in
spacecraft). Then
  * MRP PD: K = 4αβ λ_max(J), [P] = αJ + βλ_max(J) I₃. The linearization J δω̇ = −(K/4)x − [P]δω factors as
    (s + α)(Js + βλ_max(J)): poles −α (×3) and −βλ_max(J)/λᵢ(J) (the axis of largest inertia gets exactly {−α, −β},
    the others a faster second pole). K_I = 0 (no disturbance in the nominal scenarios).
  * MRP PID (``mrp_pid``): the MRP PD gains above plus the integral gain that puts one pole of every principal axis
    at −γα, γ = INTEGRAL_POLE_FRACTION = 1/4 (``mrp_pid_gains``). Per principal axis (inertia j, rate gain
    p = αj + βλ_max(J), K/4 = αβλ_max(J)) the linearization with z = K∫σ dt + Jδω, x = 4σ, is
        j s³ + p(1 + k_I j) s² + (K/4) s + p k_I K/4 = 0,
    and (s + c) divides it exactly for k_I = c (K/4 − pc + jc²) / (p (K/4 + jc²)), c = γα; this is > 0 for every
    axis since K/4 − pc + jc² = (α − c)(βλ_max(J) − cj). K_I = V diag(k_I,i) Vᵀ in J's eigenbasis (P shares it).
    With γ = 1/4 the integral pole is the slowest: the other two stay faster than −α/2 for the built-in spacecraft
    (with γ = 1/2 the PD pole −α is pulled below the integral pole). No integral limit by default.
  * quaternion SMC: k = 2α (on s = 0 the error decays at k/2 = α), boundary-layer gain G/ε = β (reaching rate in
    the layer), G = τ_max / (2λ_max(J)) (the switching term alone never asks for more than half the torque limit on
    the axis of largest inertia), ε = G/β. Without a torque limit ε = 0.01 rad/s, G = βε.
Unicycle. The geometric loop has no Jacobian at e (β has no limit there), so (α, β) = (λ, k_s), its design rates
(the analysis report measures a local rate ≈ min{λ, k_s}). Both unicycle baselines get the inner-loop rate
k_s = β and backstepping weight c_V = k₁ of the geometric law, and kinematic gains that put the slowest pole of their
kinematic loop, linearized about a straight line at the reference's RMS speed ν̄ over the run, at −α, critically
damped (each paper's own tuning form):
  * Kanayama: K_x = α, K_y = (α/ν̄)², K_θ = 2α/ν̄ (= 2√K_y, Kanayama's critical damping): poles −α, −α, −α;
  * Samson: ζ = 1, b = (α/ν̄)²: k₁ = k₃ = 2√(ω_d² + bν_d²), poles −2α, −α, −α at ν_d = ν̄, ω_d = 0.
"""
from __future__ import annotations

import math

import numpy as np

from ..validation import nonnegative, positive
from .kanayama import KanayamaGains
from .mrp_feedback import MRPFeedbackGains
from .quaternion_smc import QuaternionSMCGains
from .samson import SamsonGains

RULE = __doc__


def spacecraft_budget(geometric_law) -> tuple[float, float]:
    """(α, β) from the geometric law's linearization at the identity."""
    from .linear import jacobian

    jac = jacobian(geometric_law)
    if not jac["smooth"]:
        raise ValueError("geometric spacecraft loop: no Jacobian at the identity")
    rates = -np.asarray(jac["poles"]).real
    return float(np.min(rates)), float(np.max(rates))


def mrp_gains(J, alpha: float, beta: float, tau_max: float = 0.0) -> MRPFeedbackGains:
    alpha, beta = positive("alpha", alpha), positive("beta", beta)
    J = np.asarray(J, float)
    jmax = float(np.max(np.linalg.eigvalsh(J)))
    return MRPFeedbackGains(K=4.0 * alpha * beta * jmax, P=alpha * J + beta * jmax * np.eye(3), tau_max=tau_max,
                            rates=(alpha, beta))


INTEGRAL_POLE_FRACTION = 0.25


def mrp_pid_gains(J, alpha: float, beta: float, tau_max: float = 0.0, *, gamma: float = INTEGRAL_POLE_FRACTION,
                  integral_limit: float = 0.0) -> MRPFeedbackGains:
    """The MRP PD gains of ``mrp_gains`` and K_I (1/s) with an integral pole at −γα on each principal axis (RULE)."""
    pd = mrp_gains(J, alpha, beta, tau_max)
    gamma = positive("gamma", gamma)
    if not gamma < 1.0:
        raise ValueError(f"gamma: the integral pole must be slower than α (γ < 1), got {gamma}")
    J = np.asarray(J, float)
    lam, V = np.linalg.eigh(J)
    jmax, c, K4 = float(np.max(lam)), gamma * pd.rates[0], pd.K / 4.0
    k = []
    for j in lam:
        p = alpha * j + beta * jmax
        k.append(c * (K4 - p * c + j * c * c) / (p * (K4 + j * c * c)))
    KI = V @ np.diag(k) @ V.T
    return MRPFeedbackGains(K=pd.K, P=pd.P, K_I=0.5 * (KI + KI.T), tau_max=tau_max, rates=pd.rates,
                            integral_limit=integral_limit)


def quaternion_smc_gains(J, alpha: float, beta: float, tau_max: float = 0.0) -> QuaternionSMCGains:
    alpha, beta = positive("alpha", alpha), positive("beta", beta)
    tau_max = nonnegative("tau_max", tau_max)
    jmax = float(np.max(np.linalg.eigvalsh(np.asarray(J, float))))
    if tau_max > 0:
        G = tau_max / (2.0 * jmax)
        eps = G / beta
    else:
        eps = 0.01
        G = beta * eps
    return QuaternionSMCGains(k=2.0 * alpha, G=G, epsilon=eps, tau_max=tau_max, rates=(alpha, beta))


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


PEAK_RULE = """Alternative rule "peak" (--gain-rule peak): the same family of gains as above with the kinematic rate α
of each baseline (β, c_V and the rest unchanged) chosen by bisection on log α so that its peak applied ‖τ‖ on the
scenario, over the window [0, T_w] (unicycle: min(t_end, 10 s); spacecraft: t_end), equals the geometric law's peak
over the same window (relative tolerance 1e-3 on α). The full-run peak is reported; the table says when it differs.
Controllers that keep the spec's own gains (integral_smc: λ, k_s, k_i = k_s/4) are tuned by neither rule."""


def match_peak(make_law, alpha0: float, target: float, peak_of, *, factor: float = 10.0, rtol: float = 1e-3):
    """α in [α₀/factor, α₀·factor] with peak_of(make_law(α)) = target, by bisection on log α (peak increasing in
    α; a non-finite peak — the loop diverged — counts as too large). Raises ValueError when the target is not
    bracketed (e.g. a peak set by feed-forward, not by α)."""
    alpha0, target = positive("alpha0", alpha0), positive("target", target)

    def excess(a):
        with np.errstate(all="ignore"):
            v = float(peak_of(make_law(a)))
        return v - target if math.isfinite(v) else math.inf

    lo, hi = alpha0 / factor, alpha0 * factor
    f_lo, f_hi = excess(lo), excess(hi)
    if not (f_lo < 0 < f_hi) and abs(f_hi - f_lo) <= rtol * target:
        raise ValueError(f"peak rule: the peak ‖τ‖ does not depend on α ∈ [{lo:.3g}, {hi:.3g}] ({f_lo + target:.4g}, "
                         f"{f_hi + target:.4g} N m; the geometric law's {target:.4g} N m): the feed-forward or the "
                         f"initial rate error sets it, so no α matches it; use --gain-rule rate")
    if not (f_lo < 0 < f_hi):
        raise ValueError(f"peak rule: target peak {target:.4g} N m not bracketed by α ∈ [{lo:.3g}, {hi:.3g}] "
                         f"(peaks {f_lo + target:.4g}, {f_hi + target:.4g} N m)")
    while hi / lo > 1.0 + rtol:
        mid = math.sqrt(lo * hi)
        if excess(mid) < 0:
            lo = mid
        else:
            hi = mid
    return math.sqrt(lo * hi)
