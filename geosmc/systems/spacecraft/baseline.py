"""What the spacecraft's baseline laws share (``mrp_feedback``, ``quaternion_smc``): their base class (a
``geosmc.baselines.BaselineLaw`` of the three-wheel spacecraft), the body-frame error rates and the body-torque →
wheel-torque map."""
from __future__ import annotations

import numpy as np

from ...baselines import BaselineLaw

__all__ = ["SpacecraftBaseline", "spacecraft_rates", "body_to_wheel_torque"]


class SpacecraftBaseline(BaselineLaw):
    """A baseline law of the three-wheel spacecraft (SO(3) × T³, a model with the hub inertia ``J``)."""

    needs = "a Spacecraft (SO(3) × T³)"

    @staticmethod
    def accepts(system) -> bool:
        from ...lie import SO3

        return getattr(system, "group", None) is SO3 and hasattr(system, "J")


def spacecraft_rates(sc, R, phi_dot, p, ref):
    """(R_e, Ω, δω, ω_r, ω̇_r) in the body frame: R_e = R_dᵀR, ω_r = R_eᵀω_d, ω̇_r = R_eᵀω̇_d (the inertial
    derivative of the reference rate, expressed in the body frame)."""
    R_e = np.asarray(ref.g_d, float).T @ np.asarray(R, float)
    Omega = sc.body_velocity(None, phi_dot, p)
    w_r = R_e.T @ np.asarray(ref.xi_d, float)
    w_r_dot = R_e.T @ np.asarray(ref.xi_d_dot, float)
    return R_e, Omega, Omega - w_r, w_r, w_r_dot


def body_to_wheel_torque(sc, u, Omega, p):
    """Wheel motor torques τ for a desired body control torque u.

    Body equation of the plant (geosmc.systems.spacecraft, derived from 𝕄φ̈ = τ − Aᵀṗ, ṗ = p × Ω):
        J Ω̇ = −Ω × p − τ,   p = (J + J_φ)Ω + J_φφ̇ = JΩ + h_s   (J the hub inertia, h_s the wheels' momentum)
    i.e. Schaub & Junkins' [I_RW]ω̇ = −ω × ([I_RW]ω + [G_s]h_s) − [G_s]u_s with G_s = I₃, u_s = τ. A law that wants
    J Ω̇ = −Ω × p + L_r (gyroscopic term kept explicit) returns τ = −L_r; laws that cancel the gyroscopic term
    write L_r = Ω × p + u and this map returns τ = −(Ω × p + u).
    """
    return -(np.cross(Omega, p) + np.asarray(u, float))
