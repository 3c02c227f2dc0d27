"""MRP PD feedback with feed-forward (Schaub & Junkins, Analytical Mechanics of Space Systems, ch. 8: the
Lyapunov tracking law behind Basilisk's mrpFeedback), on the three-reaction-wheel spacecraft, with the optional
integral term as a sampled-data controller state.

Law (Schaub & Junkins' MRP tracking law with reaction wheels, V = ½δωᵀ[I]δω + 2K ln(1 + σᵀσ), V̇ = −δωᵀ[P]δω):
    L_r = −Kσ − [P]δω + [I](ω̇_r − ω × ω_r) + ω × ([I]ω + [G_s]h_s) − [P][K_I]z,    −[G_s]u_s = L_r
with σ = σ_B/R the MRP of the attitude error R_e = R_dᵀR (shadow set: ‖σ‖ ≤ 1), δω = ω − ω_r (body frame),
[I] = J (hub inertia, wheels' spin inertia excluded, as [I_RW]), [G_s] = I₃, u_s = τ (the wheel motor torques).

Integral term (Schaub & Junkins, Example 8.14 with the integral measure of their nonlinear integral feedback,
Eq. (8.104), as Basilisk's mrpFeedback documentation cites them):
    z = K∫σ dt + [I](δω − δω₀),   δω₀ = 0 (as Basilisk's module hard-codes it),
so ż = Kσ + [I]δω̇ and, with the gyroscopic term cancelled exactly as above ([I]δω̇ = −Kσ − [P]δω − [P][K_I]z),
V = ½δωᵀ[I]δω + 2K ln(1 + σᵀσ) + ½zᵀ[K_I]z has V̇ = −(δω + [K_I]z)ᵀ[P](δω + [K_I]z) ≤ 0 for a symmetric
positive-semidefinite [K_I] (1/s). (Basilisk's default law feeds back (ω_r + [K_I]z) × (…) instead of ω × (…),
which needs the extra [K_I]z cross term there; with ω × p cancelled it is not needed.)

The controller state is the integral I = K∫σ dt (N m s), advanced once per controller sample h (s) by forward Euler
and then clipped element-wise to ±integral_limit (Basilisk's anti-windup ``integralLimit``, applied to each element
of K∫σ dt; here integral_limit = 0 means no limit):
    I₀ = 0,   I_{k+1} = clip(I_k + (K h) σ_k, −ℓ, ℓ),   the torque at t_k uses I_k   (``integral_update``)
(Basilisk adds K h σ_k before it computes the torque at t_k: one sample earlier). The SpacecraftMRPFeedback FMU does
the same update in its doStep. With K_I = 0 the law is memoryless (``initial_controller_state`` is None) and
bitwise the PD law. ``evaluate(..., integral_state=z)`` still takes z itself (the law at a given z).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...lie import SO3
from ...validation import finite_array, nonnegative, positive
from ...baselines import MatchedRates
from ...baselines._common import check_inputs, clip, make_diag
from .baseline import SpacecraftBaseline, spacecraft_rates

# the names geosmc.baselines exported before the move (SystemKit.moved); the module's other functions by path
__all__ = ["MRPFeedback", "MRPFeedbackGains", "mrp_from_quaternion", "mrp_shadow_switch", "mrp_to_rotation"]


def mrp_from_quaternion(q) -> np.ndarray:
    """The MRP σ = q₁:₃/(1 + q₀) of a unit quaternion, then the shadow-set switch (‖σ‖ ≤ 1).

    Parameters
    ----------
    q : array_like, shape (4,)
        Scalar-first unit quaternion (either sign).

    Returns
    -------
    ndarray, shape (3,)

    Examples
    --------
    >>> mrp_from_quaternion([1.0, 0.0, 0.0, 0.0])
    array([0., 0., 0.])
    """
    q = np.asarray(q, dtype=float)
    q = q / np.linalg.norm(q)
    if q[0] <= -1.0 + 1e-15:  # q = −1: the identity seen from the other hemisphere
        return np.zeros(3)
    return mrp_shadow_switch(q[1:] / (1.0 + q[0]))


def mrp_shadow_switch(sigma) -> np.ndarray:
    """σ ← σˢ = −σ/(σᵀσ) when σᵀσ > 1 (Schaub & Junkins: the shadow set describes the same attitude).

    Parameters
    ----------
    sigma : array_like, shape (3,)
        An MRP.

    Returns
    -------
    ndarray, shape (3,)
    """
    sigma = np.asarray(sigma, dtype=float)
    s2 = float(sigma @ sigma)
    return -sigma / s2 if s2 > 1.0 else sigma.copy()


def mrp_to_rotation(sigma) -> np.ndarray:
    """R(σ) = I + (8[σ̃]² + 4(1 − σ²)[σ̃]) / (1 + σ²)² (body → reference, the same convention as SO3.from_quaternion).

    Parameters
    ----------
    sigma : array_like, shape (3,)
        An MRP.

    Returns
    -------
    ndarray, shape (3, 3)
    """
    s = np.asarray(sigma, dtype=float)
    s2 = float(s @ s)
    S = SO3.hat(s)
    return np.eye(3) + (8.0 * S @ S + 4.0 * (1.0 - s2) * S) / (1.0 + s2) ** 2


@dataclass(frozen=True)
class MRPFeedbackGains(MatchedRates):
    """The gains of the MRP feedback law (Schaub & Junkins ch. 8; Basilisk's mrpFeedback).

    Parameters
    ----------
    K : float
        Scalar attitude gain, N m (> 0).
    P : ndarray, shape (3, 3)
        Rate gain, N m s, symmetric positive definite.
    K_I : ndarray, shape (3, 3), optional
        Integral gain, 1/s, symmetric positive semidefinite (a scalar or 3-vector is the diagonal; None or 0 = off:
        MRP PD).
    tau_max : float, optional
        Torque limit, N m (0 = no saturation).
    rates : tuple of 2 float, optional
        (α, β), 1/s: the local decay rates the gain-matching rule placed (``gain_rule``); NaN when the gains
        were given.
        Stored as ``lambda_`` / ``k_s`` for the simulator's records.
    integral_limit : float, optional
        Bound on each element of K∫σ dt, N m s (≥ 0; 0 = no limit).

    Raises
    ------
    ValueError
        A gain out of its range, naming it.
    """

    K: float
    P: np.ndarray
    K_I: np.ndarray | None = None
    tau_max: float = 0.0
    rates: tuple = (math.nan, math.nan)
    integral_limit: float = 0.0

    def __post_init__(self):
        self._check(positive, "K")
        from ...validation import spd_matrix

        object.__setattr__(self, "P", spd_matrix("P", np.atleast_2d(self.P) if np.ndim(self.P) == 2
                                                  else np.diag(np.broadcast_to(np.asarray(self.P, float), 3)), 3))
        KI = np.zeros((3, 3)) if self.K_I is None else np.asarray(self.K_I, float)
        if KI.ndim < 2:
            KI = np.diag(np.broadcast_to(KI, 3))
        if (KI.shape != (3, 3) or not np.all(np.isfinite(KI))
                or np.max(np.abs(KI - KI.T)) > 1e-12 * max(float(np.max(np.abs(KI))), 1e-300)
                or np.min(np.linalg.eigvalsh(0.5 * (KI + KI.T))) < 0):
            raise ValueError(f"K_I: must be a finite symmetric positive-semidefinite (3, 3) matrix (1/s), "
                             f"got {KI.tolist()}")
        object.__setattr__(self, "K_I", KI)
        self._check(nonnegative, "tau_max", "integral_limit")

    def as_dict(self) -> dict:
        d = {"K": self.K, "P": self.P.tolist(), "K_I": self.K_I.tolist(), "tau_max": self.tau_max,
             "alpha": self.rates[0], "beta": self.rates[1]}
        if np.any(self.K_I):
            d["integral_limit"] = self.integral_limit
        return d


def integral_update(integral, sigma, K: float, h: float, limit: float = 0.0) -> np.ndarray:
    """One controller sample of the integral I = K∫σ dt (N m s): forward Euler over h (s), then the anti-windup clip
    of each element to ±limit (N m s; 0 = no limit): I_{k+1} = clip(I_k + (K h) σ_k, −ℓ, ℓ)."""
    out = np.asarray(integral, float) + (K * h) * np.asarray(sigma, float)
    return np.clip(out, -limit, limit) if limit > 0 else out


class MRPFeedback(SpacecraftBaseline):
    """The MRP feedback attitude law, τ = law(R, φ, φ̇, p, reference) for :class:`geosmc.systems.Spacecraft`.

    With ``K_I`` ≠ 0 it carries a sampled-data controller state (the integral K∫σ dt, see the module docstring).

    Parameters
    ----------
    system : Spacecraft
        The law's model of the plant.
    gains : MRPFeedbackGains

    Raises
    ------
    ValueError
        ``system`` is not a spacecraft (SO(3) × T³).
    """

    name = "mrp_pd"
    controller_state_size = 3  # the integral I = K∫σ dt when K_I ≠ 0 (see the module docstring)

    # --- sampled-data controller state (geosmc.simulate calls these when initial_controller_state() is not None)
    def initial_controller_state(self):
        """The integral I = K∫σ dt at t₀ (zeros, N m s), or None when K_I = 0 (memoryless PD law)."""
        return np.zeros(3) if np.any(self.gains.K_I) else None

    def update_controller_state(self, state, diag, h: float) -> np.ndarray:
        """I_{k+1} from I_k, the sample's diagnostics (σ_k) and the sample time h (s): ``integral_update``."""
        return integral_update(state, diag["sigma"], self.gains.K, h, self.gains.integral_limit)

    def controller_state_rate(self, state, diag) -> np.ndarray:
        """dI/dt = Kσ, the continuous-time rate the update discretizes (no clip): for linearizations."""
        return self.gains.K * np.asarray(diag["sigma"], float)

    def body_torque(self, sigma, d_omega, Omega, p, w_r, w_r_dot, integral_state=None):
        """L_r of the module docstring (body frame, N m)."""
        K, P, J = self.gains.K, self.gains.P, self.system.J
        L = -K * sigma - P @ d_omega + J @ (w_r_dot - np.cross(Omega, w_r)) + np.cross(Omega, p)
        if integral_state is not None:
            L = L - P @ self.gains.K_I @ np.asarray(integral_state, float)
        return L

    def evaluate(self, g, r, rdot, p, ref, *, check: bool = True, integral_state=None, controller_state=None):
        """(τ, diag). integral_state: z itself (N m s); controller_state: the integral I = K∫σ dt (N m s), from
        which z = I + [I]δω (δω₀ = 0); at most one of them."""
        if check:
            check_inputs(g, r, rdot, p, ref)
        if controller_state is not None:
            if integral_state is not None:
                raise ValueError("controller_state: give integral_state (z) or controller_state (K∫σ dt), not both")
            controller_state = finite_array("controller_state", controller_state, (3,)) if check else controller_state
        sc = self.system
        p = np.asarray(p, float)
        R_e, Omega, d_omega, w_r, w_r_dot = spacecraft_rates(sc, g, rdot, p, ref)
        sigma = mrp_from_quaternion(SO3.to_quaternion(R_e))
        extra = {}
        if controller_state is not None:
            integral_state = np.asarray(controller_state, float) + sc.J @ d_omega  # z = K∫σ dt + [I]δω
            extra = {"integral": np.asarray(controller_state, float), "z": integral_state}
        L_r = self.body_torque(sigma, d_omega, Omega, p, w_r, w_r_dot, integral_state)
        tau = clip(-L_r, self.gains.tau_max)  # −[G_s]u_s = L_r with G_s = I₃
        s2 = float(sigma @ sigma)
        V_G = 2.0 * math.log1p(s2)
        W = 0.5 * float(d_omega @ sc.J @ d_omega) + self.gains.K * V_G
        v = d_omega
        if extra:  # V + ½zᵀ[K_I]z, V̇ = −(δω + [K_I]z)ᵀ[P](δω + [K_I]z) (continuous-time integral)
            W += 0.5 * float(integral_state @ self.gains.K_I @ integral_state)
            v = d_omega + self.gains.K_I @ integral_state
        diag = make_diag(SO3, R_e, Omega, d_omega, ref.xi_d, tau, np.full(3, np.nan), V_G, W,
                         -float(v @ self.gains.P @ v), sigma=sigma, body_torque=L_r, **extra)
        return tau, diag
