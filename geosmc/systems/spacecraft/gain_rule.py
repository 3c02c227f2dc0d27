"""The spacecraft's part of compare's gain-matching rule (geosmc.baselines.gains: every controller gets the same local
decay-rate budget (α, β) taken from the geometric law it is compared with).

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
"""
from __future__ import annotations

import numpy as np

from ...validation import nonnegative, positive
from .mrp_feedback import MRPFeedbackGains
from .quaternion_smc import QuaternionSMCGains

# the names geosmc.baselines.gains exported before the move (SystemKit.moved)
__all__ = ["spacecraft_budget", "mrp_gains", "INTEGRAL_POLE_FRACTION", "mrp_pid_gains", "quaternion_smc_gains"]

RULE = __doc__.split("\n\n", 1)[1]


def spacecraft_budget(geometric_law) -> tuple[float, float]:
    """(α, β) from the geometric law's linearization at the identity."""
    from ...baselines.linear import jacobian

    jac = jacobian(geometric_law, kit="spacecraft")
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
