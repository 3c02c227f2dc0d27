"""Rigid spacecraft with three reaction wheels on the body axes: Q = SO(3) × T³ (Section 5.1).

Reduced form: I = J + J_φ, A = I⁻¹J_φ, 𝕄 = J_φ − J_φ I⁻¹ J_φ (all constant),
p = IΩ + J_φ φ̇ (body momentum),  Ω = −Aφ̇ + I⁻¹p,  ṗ = p × Ω,  𝕄φ̈ = τ − Aᵀṗ  (h = −2Aᵀṗ).
τ is the motor torque on each wheel (N m); the body feels −τ. J is the hub inertia without the wheels' spin inertia.
"""
from __future__ import annotations

import numpy as np

from ...bundle import ConstantReducedSystem
from ...lie import SO3
from ...validation import positive_vector, spd_matrix

# The physical setting of this project (docs/specs.md, "The physical setting"; Basilisk's scenarioAttitudeFeedbackRW): HR16-class wheels.
J_DEFAULT = np.diag([900.0, 800.0, 600.0])  # kg m²
JS_DEFAULT = np.array([0.0796, 0.0796, 0.0796])  # kg m² (50 N m s at 6000 rpm)
TAU_MAX_DEFAULT = 0.2  # N m
PHI_DOT_MAX_DEFAULT = 6000.0 * 2.0 * np.pi / 60.0  # rad/s


class Spacecraft(ConstantReducedSystem):
    """A rigid spacecraft with three reaction wheels on its body axes: Q = SO(3) × T³ (Section 5.1).

    Parameters
    ----------
    J : array_like, shape (3, 3), optional
        Hub inertia without the wheels' spin inertia, kg m², symmetric positive definite (default: the project's
        spacecraft).
    Js : array_like, shape (3,), optional
        Wheel spin inertias, kg m², > 0 (default: HR16-class wheels).

    Raises
    ------
    ValueError
        ``J`` not symmetric positive definite, ``Js`` not positive, a wrong shape or a non-finite entry.
    """
    group = SO3
    shape_dim = 3
    momentum_dim = 3
    constrained = False

    def __init__(self, J=J_DEFAULT, Js=JS_DEFAULT):
        """J: (3, 3) hub inertia, kg m², symmetric positive definite. Js: (3,) wheel spin inertias, kg m², > 0."""
        self.J = spd_matrix("J", J, 3)
        self.Js = positive_vector("Js", Js, 3)
        self.Jphi = np.diag(self.Js)
        self.I_lock = self.J + self.Jphi
        self.I_inv = np.linalg.inv(self.I_lock)
        self._A = self.I_inv @ self.Jphi
        self._A_dagger = np.linalg.inv(self._A)  # = J_φ⁻¹ (J + J_φ)
        self._M = self.Jphi - self.Jphi @ self.I_inv @ self.Jphi
        self._M = 0.5 * (self._M + self._M.T)

    def params(self) -> dict:
        return {"J": self.J.tolist(), "Js": self.Js.tolist()}

    def momentum_velocity(self, r, p):
        return self.I_inv @ np.asarray(p, dtype=float)

    def momentum_velocity_rate(self, r, rdot, p, pdot):
        return self.I_inv @ np.asarray(pdot, dtype=float)

    def momentum_rate(self, r, rdot, xi, p):
        return np.cross(p, xi)  # ṗ = ad*_Ω p = p × Ω

    def h(self, r, rdot, xi, p):
        return -2.0 * self._A.T @ self.momentum_rate(r, rdot, xi, p)

    # conveniences
    def momentum(self, Omega, phi_dot):
        return self.I_lock @ np.asarray(Omega, dtype=float) + self.Jphi @ np.asarray(phi_dot, dtype=float)

    def omega(self, p, phi_dot):
        return self.body_velocity(None, phi_dot, p)

    def energy(self, Omega, phi_dot) -> float:
        """½ΩᵀJΩ + ½(Ω + φ̇)ᵀJ_φ(Ω + φ̇)."""
        Omega, phi_dot = np.asarray(Omega, float), np.asarray(phi_dot, float)
        return 0.5 * Omega @ self.J @ Omega + 0.5 * (Omega + phi_dot) @ self.Jphi @ (Omega + phi_dot)


    def outputs(self, g, r, rdot, p) -> dict:
        """Plant outputs named as the Spacecraft3RW FMU's (R row-major, body → inertial)."""
        R = np.asarray(g)
        Omega = self.body_velocity(r, rdot, p)
        return {"R": R.reshape(9).copy(), "Omega": Omega, "phi": np.asarray(r, float).copy(),
                "phi_dot": np.asarray(rdot, float).copy(), "p": np.asarray(p, float).copy(), "h_inertial": R @ p,
                "energy": self.energy(Omega, rdot)}


def wheel_actuator(tau_max: float = 0.0, phi_dot_max: float = 0.0):
    """Reaction-wheel limits (0 = off): |τᵢ| ≤ tau_max; at |φ̇ᵢ| ≥ phi_dot_max torque that would spin the wheel
    further up is cut to zero."""

    def act(tau, phi_dot):
        tau = np.asarray(tau, dtype=float).copy()
        if tau_max > 0:
            tau = np.clip(tau, -tau_max, tau_max)
        if phi_dot_max > 0:
            over = (np.abs(phi_dot) >= phi_dot_max) & (np.sign(tau) == np.sign(phi_dot))
            tau[over] = 0.0
        return tau

    return act


ENVIRONMENT_KEYS = ("tau_dist", "tau_dist_amp", "tau_dist_freq", "orbit_rate", "friction_coulomb", "friction_viscous")


class SpacecraftEnvironment:
    """What the plant feels and the controller does not know (all off by default), as in the Spacecraft3RW FMU:

    - external torque on the body (body frame) τ_ext = tau_dist + tau_dist_ampᵢ sin(tau_dist_freqᵢ t)
      + 3n² c × (I c), c = Rᵀ(cos nt, sin nt, 0): gravity gradient of a circular orbit of rate n = orbit_rate in the
      inertial x–y plane, I = J + J_φ;
    - wheel bearing friction τ_f,i = friction_coulombᵢ sign(φ̇ᵢ) + friction_viscousᵢ φ̇ᵢ (internal: it opposes the
      motor torque on the wheel, the body feels its reaction through the coupling).

    With p the body momentum, ṗ = p × Ω + τ_ext and 𝕄φ̈ = τ − τ_f − Aᵀṗ, i.e. the torque-free equations with the
    shape torque τ − τ_f − Aᵀτ_ext and the momentum rate increased by τ_ext (``ClosedLoop``'s ``disturbance``).
    """

    def __init__(self, system: Spacecraft, tau_dist=(0.0, 0.0, 0.0), tau_dist_amp=(0.0, 0.0, 0.0),
                 tau_dist_freq=(0.0, 0.0, 0.0), orbit_rate: float = 0.0, friction_coulomb=(0.0, 0.0, 0.0),
                 friction_viscous=(0.0, 0.0, 0.0)):
        self.system = system
        self.tau_dist = np.asarray(tau_dist, float)
        self.tau_dist_amp = np.asarray(tau_dist_amp, float)
        self.tau_dist_freq = np.asarray(tau_dist_freq, float)
        self.orbit_rate = float(orbit_rate)
        self.friction_coulomb = np.asarray(friction_coulomb, float)
        self.friction_viscous = np.asarray(friction_viscous, float)

    @property
    def active(self) -> bool:
        return bool(np.any(self.tau_dist) or np.any(self.tau_dist_amp) or self.orbit_rate > 0
                    or np.any(self.friction_coulomb) or np.any(self.friction_viscous))

    def external_torque(self, t: float, R) -> np.ndarray:
        tau = self.tau_dist + self.tau_dist_amp * np.sin(self.tau_dist_freq * t)
        n = self.orbit_rate
        if n > 0:
            c = np.asarray(R).T @ np.array([np.cos(n * t), np.sin(n * t), 0.0])
            tau = tau + 3.0 * n * n * np.cross(c, self.system.I_lock @ c)
        return tau

    def friction(self, phi_dot) -> np.ndarray:
        phi_dot = np.asarray(phi_dot, float)
        return self.friction_coulomb * np.sign(phi_dot) + self.friction_viscous * phi_dot

    def __call__(self, t, g, r, rdot, xi, p, tau):
        """(shape torque, extra momentum rate) for ``ClosedLoop.plant_rhs``."""
        text = self.external_torque(t, g)
        return np.asarray(tau, float) - self.friction(rdot) - self.system._A.T @ text, text


def tracking_errors(R, Omega, R_d, Omega_d) -> tuple:
    """(‖I − R_e‖_F, ξ_e) of the attitude R (n×3×3 or n×9, body → inertial) and body rate Ω (n×3, rad/s) against the
    reference R_d, Ω_d: R_e = R_dᵀR and ξ_e = Ω − R_eᵀΩ_d (rad/s), the law's pose_error_fro and ξ_e (Section 5.1)
    evaluated on whatever pose is given — the plant's true one under sensor noise."""
    R, Rd = np.asarray(R, float).reshape(-1, 3, 3), np.asarray(R_d, float).reshape(-1, 3, 3)
    Re = np.einsum("nji,njk->nik", Rd, R)  # R_dᵀ R
    xi_e = np.asarray(Omega, float) - np.einsum("nji,nj->ni", Re, np.asarray(Omega_d, float))  # Ω − R_eᵀ Ω_d
    return np.linalg.norm(np.eye(3) - Re, axis=(1, 2)), xi_e


class AttitudeSensorNoise:
    """The AttitudeSensor FMU's measurement in Python (same generator, see fmu_src/AttitudeSensor/model.c):
    R_meas = R exp(hat(sigma_R n₀₋₂)), Ω_meas = Ω + sigma_Omega n₃₋₅, with the six standard normals a function of
    (seed, k = ⌊t/h + ½⌋) only (splitmix64 counter + Box–Muller). For ``ClosedLoop``'s ``measurement``."""

    def __init__(self, seed: int = 0, sigma_R: float = 0.0, sigma_Omega: float = 0.0, h: float = 0.1):
        self.seed, self.sigma_R, self.sigma_Omega, self.h = int(seed), float(sigma_R), float(sigma_Omega), float(h)

    def normals(self, t: float) -> np.ndarray:
        from ..noise import counter_normals

        return counter_normals(self.seed, t, self.h, 6)

    def measure(self, t: float, R, Omega) -> tuple:
        if not (self.sigma_R > 0 or self.sigma_Omega > 0):
            return np.asarray(R, float), np.asarray(Omega, float)
        n = self.normals(t)
        Rm = np.asarray(R, float) @ SO3.exp(self.sigma_R * n[:3]) if self.sigma_R > 0 else np.asarray(R, float)
        return Rm, np.asarray(Omega, float) + self.sigma_Omega * n[3:]

    def __call__(self, t, plant, law_system, g, r, rdot, p) -> tuple:
        """(g, p) the law sees: the measured attitude and the momentum its model gives the measured rate."""
        Rm, Om = self.measure(t, g, plant.body_velocity(r, rdot, p))
        return Rm, law_system.momentum(Om, rdot)
