"""Pieces shared by the baseline laws: their base class (``BaselineLaw``: the model, the gains, the call), the
gains' range checks (``MatchedRates``), the diagnostics dict the simulator records, the body-torque → wheel-torque
map of the three-wheel spacecraft, and the unicycle's torque-level inner loop.

Every baseline law has the interface of geosmc.control.SlidingModeTracking: attributes ``system`` and ``gains``
(with ``lambda_``, ``k_s``, ``tau_max`` so that geosmc.simulate.record can store them; for a baseline ``lambda_`` and
``k_s`` are the rates the gain-matching rule assigned, see geosmc.baselines.gains), ``__call__`` and
``evaluate(g, r, rdot, p, ref, check=True) -> (tau, diag)``.

Diagnostics of a baseline (same keys as the geometric law):
  pose_error_fro  ‖I − g_e‖_F, g_e = g_d⁻¹g (the same error for every controller)
  xi_e            ξ − Ad_{g_e⁻¹}ξ_d (spacecraft: δω = Ω − R_eᵀω_d, body frame)
  xi_aux          ξ − ξ_d
  varsigma        the law's own sliding / velocity-error variable (quaternion SMC: s; unicycle inner loop:
                  σ̇ − σ̇_c), NaN where the law has none (MRP PD feedback)
  V_G, W, dW_dt_theory  the law's own kinematic Lyapunov function, its full Lyapunov function and the exact dW/dt of
                  the unsaturated closed loop (units differ between laws; not comparable across controllers)
"""
from __future__ import annotations

import numpy as np

from ..validation import finite_array


class MatchedRates:
    """The simulator's record names of a baseline's gains: ``lambda_`` and ``k_s`` are the local decay rates
    ``rates = (alpha, beta)`` (1/s) the gain-matching rule placed (geosmc.baselines.gains); a unicycle baseline's
    ``k_s`` is its inner loop's own gain (``k_s_inner``)."""

    @property
    def lambda_(self):
        return self.rates[0]

    @property
    def k_s(self):
        return getattr(self, "k_s_inner", self.rates[1])

    def _check(self, check, *names) -> None:
        """Each field of ``names`` through ``check(name, value)`` (geosmc.validation: positive, nonnegative, …),
        which names the gain in its ValueError; the checked value is stored (a frozen dataclass's field)."""
        for n in names:
            object.__setattr__(self, n, check(n, getattr(self, n)))


class BaselineLaw:
    """What every baseline law's object holds: ``system`` (the law's model of the plant) and ``gains``, and
    ``law(g, r, ṙ, p, ref)`` = ``evaluate(...)[0]``. A subclass implements ``evaluate`` and says which plant it needs:
    ``accepts(system)`` and the phrase ``needs`` of the ValueError for any other (default: any plant).

    Parameters
    ----------
    system : ReducedSystem
        The law's model of the plant.
    gains : object
        The law's gains (a frozen dataclass with ``lambda_``, ``k_s``, ``tau_max``: ``MatchedRates``).

    Raises
    ------
    ValueError
        ``system`` is not a plant the law accepts.
    """

    name = "baseline"
    needs = "its plant"

    def __init__(self, system, gains):
        if not self.accepts(system):
            raise ValueError(f"system: {type(self).__name__} needs {self.needs}")
        self.system = system
        self.gains = gains

    @staticmethod
    def accepts(system) -> bool:
        return True

    def __call__(self, g, r, rdot, p, ref):
        return self.evaluate(g, r, rdot, p, ref)[0]

    def evaluate(self, g, r, rdot, p, ref, *, check: bool = True):
        raise NotImplementedError


def check_inputs(g, r, rdot, p, ref):
    for name, v in (("g", g), ("r", r), ("rdot", rdot), ("p", p), ("g_d", ref.g_d), ("xi_d", ref.xi_d),
                    ("xi_d_dot", ref.xi_d_dot)):
        finite_array(name, v)


def make_diag(G, g_e, xi, xi_e, xi_d, tau, varsigma, V_G, W, dW_dt, **extra) -> dict:
    varsigma = np.asarray(varsigma, dtype=float)
    d = {
        "g_e": g_e,
        "xi": xi,
        "xi_e": xi_e,
        "xi_aux": xi - np.asarray(xi_d, dtype=float),
        "varsigma": varsigma,
        "tau": tau,
        "V_G": float(V_G),
        "W": float(W),
        "dW_dt_theory": float(dW_dt),
        "pose_error_fro": float(np.linalg.norm(np.eye(G.matrix(g_e).shape[0]) - G.matrix(g_e))),
        "xi_e_norm": float(np.linalg.norm(xi_e)),
        "varsigma_norm": float(np.linalg.norm(varsigma)),
        "tau_norm": float(np.linalg.norm(tau)),
    }
    d.update(extra)
    return d


def clip(tau, tau_max: float):
    return np.clip(tau, -tau_max, tau_max) if tau_max > 0 else tau


# ---------------------------------------------------------------------------------------------------------------
# spacecraft
class SpacecraftBaseline(BaselineLaw):
    """A baseline law of the three-wheel spacecraft (SO(3) × T³, a model with the hub inertia ``J``)."""

    needs = "a Spacecraft (SO(3) × T³)"

    @staticmethod
    def accepts(system) -> bool:
        from ..lie import SO3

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


# ---------------------------------------------------------------------------------------------------------------
# unicycle
def robot_frame_error(g, g_d):
    """Kanayama's error posture (x_e, y_e, θ_e): the reference in the robot frame, g⁻¹g_d = g_e⁻¹,
    x_e, y_e = R(θ)ᵀ(p_d − p), θ_e = θ_d − θ wrapped into (−π, π]."""
    from ..lie import SE2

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
        from ..lie import SE2

        return getattr(system, "group", None) is SE2 and bool(getattr(system, "constrained", False))

    def outer(self, e, e_dot, xi_d, xi_d_dot):
        raise NotImplementedError

    def evaluate(self, g, r, rdot, p, ref, *, check: bool = True):
        from ..lie import SE2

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
