"""What the unicycle's baseline laws share (``kanayama``, ``samson``): Kanayama's error posture and its rate, the
torque-level inner loop of a kinematic tracker, and their base class (a ``geosmc.baselines.BaselineLaw`` of the
nonholonomic unicycle)."""
from __future__ import annotations

import numpy as np

from ...baselines import BaselineLaw
from ...baselines._common import check_inputs, clip, make_diag

__all__ = ["UnicycleBackstepping", "robot_frame_error", "robot_frame_error_rate", "unicycle_inner_loop"]


def robot_frame_error(g, g_d):
    """Kanayama's error posture (x_e, y_e, θ_e): the reference in the robot frame, g⁻¹g_d = g_e⁻¹,
    x_e, y_e = R(θ)ᵀ(p_d − p), θ_e = θ_d − θ wrapped into (−π, π]."""
    from ...lie import SE2

    return SE2.to_pose(SE2.multiply(SE2.inverse(g), g_d))


def robot_frame_error_rate(e, xi, xi_d):
    """d/dt (x_e, y_e, θ_e) for body velocity ξ = (v, 0, ω) and reference ξ_d = (v_r, 0, ω_r) (Kanayama et al.
    1990, error dynamics): ẋ_e = ωy_e − v + v_r cos θ_e, ẏ_e = −ωx_e + v_r sin θ_e, θ̇_e = ω_r − ω."""
    x_e, y_e, th_e = e
    v, w = xi[0], xi[2]
    v_r, w_r = xi_d[0], xi_d[2]
    return np.array([w * y_e - v + v_r * np.cos(th_e), -w * x_e + v_r * np.sin(th_e), w_r - w])


def unicycle_inner_loop(uni, xi_c, xi_c_dot, sigma_dot, k_s: float, c_V: float, dVdot_dxi):
    """Torque-level inner loop of a kinematic tracker ξ_c (backstepping through 𝕄̄ and 𝔸).

    σ̇_c = −𝔸†ξ_c (ξ = −𝔸σ̇), e = σ̇ − σ̇_c, so ξ = ξ_c − 𝔸e. With the kinematic Lyapunov function V (weight c_V)
    whose rate is affine in ξ with slope b = ∂V̇/∂ξ (``dVdot_dxi``), W = c_V V + ½eᵀ𝕄̄e gives
    Ẇ = c_V V̇(ξ_c) − c_V (𝔸ᵀb)·e + eᵀ𝕄̄ė; the plant is 𝕄̄σ̈ = τ (h̄ = 0, constant 𝕄̄), so
        τ = 𝕄̄(σ̈_c − k_s e) + c_V 𝔸ᵀb    ⇒    Ẇ = c_V V̇(ξ_c) − k_s eᵀ𝕄̄e.
    Returns (τ, e, W-part ½eᵀ𝕄̄e, its rate −k_s eᵀ𝕄̄e)."""
    Ab, Adag, M = uni.A(), uni.A_dagger(), uni.M()
    sd_c = -Adag @ xi_c
    sdd_c = -Adag @ xi_c_dot
    e = np.asarray(sigma_dot, float) - sd_c
    tau = M @ (sdd_c - k_s * e) + c_V * Ab.T @ np.asarray(dVdot_dxi, float)
    eMe = float(e @ M @ e)
    return tau, e, 0.5 * eMe, -k_s * eMe


class UnicycleBackstepping(BaselineLaw):
    """A kinematic unicycle tracker ξ_c(e) with the torque-level inner loop ``unicycle_inner_loop``: what Kanayama's
    and Samson's laws share. A subclass sets ``name`` and implements ``outer(e, e_dot, xi_d, xi_d_dot)`` returning
    (ξ_c, ξ̇_c, b = ∂V̇/∂ξ, w_V the weight of V in W, V, V̇ along ξ = ξ_c)."""

    name = "unicycle_backstepping"
    needs = "the Unicycle (SE(2) × T², nonholonomic)"

    @staticmethod
    def accepts(system) -> bool:
        from ...lie import SE2

        return getattr(system, "group", None) is SE2 and bool(getattr(system, "constrained", False))

    def outer(self, e, e_dot, xi_d, xi_d_dot):
        raise NotImplementedError

    def evaluate(self, g, r, rdot, p, ref, *, check: bool = True):
        from ...lie import SE2

        if check:
            check_inputs(g, r, rdot, p, ref)
        uni, gn = self.system, self.gains
        xi_d, xi_d_dot = np.asarray(ref.xi_d, float), np.asarray(ref.xi_d_dot, float)
        xi = uni.body_velocity(r, rdot, p)
        e = robot_frame_error(g, ref.g_d)
        e_dot = robot_frame_error_rate(e, xi, xi_d)
        xi_c, xi_c_dot, b, w_V, V, Vdot_c = self.outer(e, e_dot, xi_d, xi_d_dot)
        tau, e_v, Wv, dWv = unicycle_inner_loop(uni, xi_c, xi_c_dot, rdot, gn.k_s_inner, w_V, b)
        tau = clip(tau, gn.tau_max)
        g_e = SE2.multiply(SE2.inverse(ref.g_d), g)
        xi_e = xi - SE2.adjoint(SE2.inverse(g_e)) @ xi_d
        diag = make_diag(SE2, g_e, xi, xi_e, xi_d, tau, e_v, V, w_V * V + Wv, w_V * Vdot_c + dWv,
                         error_posture=e, xi_c=xi_c)
        return tau, diag
