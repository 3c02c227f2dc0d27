"""Unicycle mobile robot: Q = SE(2) × T², nonholonomic (Section 5.2).

ξ = (ν, 0, ω) = −𝔸σ̇, 𝔸 = [[−ρ/2, −ρ/2], [0, 0], [−ρ/(2d), ρ/(2d)]], 𝕄̄ = J_σ I₂ + 𝔸ᵀ diag(μ, μ, J_R) 𝔸,
σ̈ = 𝕄̄⁻¹τ (eqs. DynRM, KinRM; h̄ = 0, A = 0, no momentum: the constrained vertical space is {0}).
Wheel 1 is on the right (ω > 0 when σ̇₁ > σ̇₂), at lateral offset d from the centre; ρ is the wheel radius.
"""
from __future__ import annotations

import numpy as np

from ...bundle import ConstantReducedSystem
from ...lie import SE2
from ...validation import nonnegative, positive

TABLE1 = {"mu": 3.0, "J_R": 0.025, "J_sigma": 6e-5, "rho": 0.05, "d": 0.165}


class Unicycle(ConstantReducedSystem):
    """The paper's unicycle: Q = SE(2) × T², nonholonomic (no slip; Section 5.2, Table 1).

    Parameters
    ----------
    mu : float, optional
        Mass, kg.
    J_R : float, optional
        Body yaw inertia, kg m².
    J_sigma : float, optional
        Wheel inertia, kg m².
    rho : float, optional
        Wheel radius, m.
    d : float, optional
        Half the wheel track, m.

    Raises
    ------
    ValueError
        A parameter that is not a positive finite number.
    """
    group = SE2
    shape_dim = 2
    momentum_dim = 0
    constrained = True

    def __init__(self, mu=3.0, J_R=0.025, J_sigma=6e-5, rho=0.05, d=0.165):
        """mu: mass, kg; J_R: body yaw inertia, kg m²; J_sigma: wheel inertia, kg m²; rho: wheel radius, m;
        d: half the wheel track, m. All > 0."""
        self.mu = positive("mu", mu)
        self.J_R = positive("J_R", J_R)
        self.J_sigma = positive("J_sigma", J_sigma)
        self.rho = positive("rho", rho)
        self.d = positive("d", d)
        r, d = self.rho, self.d
        self._A = np.array([[-r / 2, -r / 2], [0.0, 0.0], [-r / (2 * d), r / (2 * d)]])
        self._A_dagger = np.array([[-1 / r, 0.0, -d / r], [-1 / r, 0.0, d / r]])
        self.I_bar = np.diag([self.mu, self.mu, self.J_R])
        self._M = self.J_sigma * np.eye(2) + self._A.T @ self.I_bar @ self._A

    def params(self) -> dict:
        return {"mu": self.mu, "J_R": self.J_R, "J_sigma": self.J_sigma, "rho": self.rho, "d": self.d}

    def momentum_velocity(self, r, p):
        return np.zeros(3)

    def momentum_velocity_rate(self, r, rdot, p, pdot):
        return np.zeros(3)

    def constraint_residuals(self, xdot, ydot, thetadot, theta, sigma_dot) -> np.ndarray:
        """The three no-slip constraints of Section 5.2 (zero along every admissible motion)."""
        c, s = np.cos(theta), np.sin(theta)
        s1, s2 = sigma_dot
        return np.array([
            xdot * c + ydot * s - 0.5 * self.rho * (s1 + s2),
            -xdot * s + ydot * c,
            thetadot - self.rho / (2 * self.d) * (s1 - s2),
        ])

    def energy(self, sigma_dot) -> float:
        sd = np.asarray(sigma_dot, float)
        return 0.5 * sd @ self._M @ sd


    def outputs(self, g, r, rdot, p) -> dict:
        """Plant outputs named as the Unicycle FMU's."""
        g = np.asarray(g)
        xi = self.body_velocity(r, rdot, p)
        return {"x": g[0, 2], "y": g[1, 2], "theta": float(np.arctan2(g[1, 0], g[0, 0])),
                "sigma": np.asarray(r, float).copy(), "sigma_dot": np.asarray(rdot, float).copy(),
                "nu": xi[0], "omega": xi[2]}


def wheel_torque_limit(tau_max: float):
    """The Unicycle FMU's wheel motor limit (an actuator the controller does not know): each applied torque is
    τᵢ clipped to [−tau_max, tau_max] (N m, > 0). For ``ClosedLoop``'s ``actuator``."""
    tau_max = positive("tau_max", tau_max)

    def act(tau, sigma_dot):
        return np.clip(np.asarray(tau, dtype=float), -tau_max, tau_max)

    return act


class PoseSensorNoise:
    """The PoseSensor FMU's measurement in Python (same generator, ``geosmc.systems.noise``; see
    fmu_src/PoseSensor/model.c): x_meas = x + sigma_p n₀, y_meas = y + sigma_p n₁ (m), θ_meas = θ + sigma_theta n₂
    (rad), the three standard normals a function of (seed, k = ⌊t/h + ½⌋) only. For ``ClosedLoop``'s
    ``measurement``: the law sees the measured pose and the true wheel rates."""

    def __init__(self, seed: int = 0, sigma_p: float = 0.0, sigma_theta: float = 0.0, h: float = 1e-3):
        """seed: integer in [0, 2³¹ − 1]; sigma_p (m), sigma_theta (rad): ≥ 0 (0 = off); h (s): > 0."""
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= seed <= 2**31 - 1:
            raise ValueError(f"seed: must be an integer in [0, 2^31 - 1], got {seed!r}")
        self.seed, self.h = int(seed), positive("h", h)
        self.sigma_p, self.sigma_theta = nonnegative("sigma_p", sigma_p), nonnegative("sigma_theta", sigma_theta)

    def normals(self, t: float) -> np.ndarray:
        from ..noise import counter_normals

        return counter_normals(self.seed, t, self.h, 3)

    def measure(self, t: float, x: float, y: float, theta: float) -> tuple:
        """(x_meas, y_meas, theta_meas): m, m, rad."""
        if not (self.sigma_p > 0 or self.sigma_theta > 0):
            return x, y, theta
        n = self.normals(t)
        if self.sigma_p > 0:
            x, y = x + self.sigma_p * n[0], y + self.sigma_p * n[1]
        if self.sigma_theta > 0:
            theta = theta + self.sigma_theta * n[2]
        return x, y, theta

    def __call__(self, t, plant, law_system, g, r, rdot, p) -> tuple:
        """(g, p) the law sees: the measured pose (no momentum on the unicycle)."""
        x, y, theta = SE2.to_pose(g)
        return SE2.from_pose(*self.measure(t, x, y, theta)), p


def pose_error_fro(x, y, theta, x_d, y_d, theta_d):
    """‖I₃ − G_e‖_F of G_e = G_d⁻¹G on SE(2) (the law's ``pose_error_fro``) from the poses (m, rad; arrays):
    I − G_e = [[1 − cos e, sin e, −t], [−sin e, 1 − cos e, ·], 0] with e = θ − θ_d and ‖t‖ = ‖p − p_d‖ (a
    rotation keeps the norm), so ‖I − G_e‖_F² = 4(1 − cos e) + (x − x_d)² + (y − y_d)² (1 − cos e = 2 sin²(e/2))."""
    e = np.asarray(theta, float) - np.asarray(theta_d, float)
    dx, dy = np.asarray(x, float) - np.asarray(x_d, float), np.asarray(y, float) - np.asarray(y_d, float)
    s = np.sin(0.5 * e)
    return np.sqrt(8.0 * s * s + dx * dx + dy * dy)
