"""The integral geometric sliding-mode law (issue 18, ``controller.kind = "integral_smc"``), derivation in
docs/integral_smc.md.

The integral state lives in the Lie algebra: ζ ∈ 𝔤 (rad on SO(3), SO(2)), the integral of the kinematic
controller's differential dV_G(g_e) — a body covector, identified with 𝔤 through H = Hess V_G(e) —

    ζ̇ = k_i H⁻¹ dV(g_e)          (k_i in 1/s; on SO(3) and SO(2) H = ½ I, so ζ̇ = 2 k_i dV ≈ k_i log(g_e) near e)

and enters the kinematic controller inside the sliding variable (eq. w of Thm 3.3 with λξ_u → λ(ξ_u + ζ)):

    w = −A†(λ(ξ_u(g_e) + ζ) − Ad_{g_e⁻¹} ξ_d + I⁻¹p),   ς = ṙ + w,
    f_u = −∇_ṙ w − ½𝕄♯h + grad V − k_s ς + 𝕄♯(Aᵀ dV_G(g_e)),   τ = 𝕄 f_u

(∇_ṙ w with the ζ̇ above). On ς = 0: ξ_e = −λ(ξ_u(g_e) + ζ), a kinematic PI law. With

    W_I = V_G(g_e) + (λ / (2k_i)) ζᵀHζ + ½𝕄(ς, ς)

the unsaturated closed loop has exactly dW_I/dt = −λ⟨dV, ξ_u⟩ − k_s 𝕄(ς, ς) ≤ 0 (the λ⟨dV, ζ⟩ term of dV/dt is
cancelled by the integral's): LaSalle gives convergence to (e, ζ = 0, ς = 0) from every g_e off the singular set.
At equilibrium ζ̇ = 0 forces dV(g_e) = 0, i.e. g_e = e, whatever constant disturbance the loop holds: no static error.

Anti-windup (what keeps the nonlinear picture when the wheels saturate):
  * a bound ‖ζ‖_H ≤ integral_limit (rad; ‖ζ‖_H² = ζᵀHζ / h̄, h̄ = tr H / dim, the Euclidean norm on SO(3), SO(2);
    0 = no bound), by projection: on the boundary the outward component of ζ̇ is removed (continuous time), so
    ζᵀHζ̇ ≤ k_i ζᵀdV and dW_I/dt ≤ −λ⟨dV, ξ_u⟩ − k_s 𝕄(ς, ς) still; the sampled update rescales onto the ball;
  * conditional integration: no update at a sample where the command reached tau_max (|τᵢ| ≥ tau_max for some
    wheel: the wheels cannot deliver what W_I's decrease assumes, so the integral does not wind up during a
    saturated slew).

Sampled data (what the controller FMUs do in doStep, and geosmc.simulate's controller-state protocol):
    ζ₀ = 0,   ζ_{k+1} = P_ℓ(ζ_k + h ζ̇_k)  unless sample k saturated (then ζ_{k+1} = ζ_k),   τ_k uses ζ_k.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..validation import finite_array, nonnegative, positive
from .sliding_mode import SlidingModeGains, SlidingModeTracking

CRITICAL_FRACTION = 0.25  # the default k_i = λ/4: the kinematic factor s² + λs + λk_i has a double root at −λ/2


def default_k_i(lambda_: float) -> float:
    """k_i = λ/4 (1/s): the critically damped kinematic PI, s² + λs + λk_i = (s + λ/2)² (docs/integral_smc.md)."""
    return CRITICAL_FRACTION * positive("lambda", lambda_)


@dataclass(frozen=True)
class IntegralSlidingModeGains:
    """λ (lambda_, 1/s), k_s (1/s), k_i (1/s, > 0: the integral gain), integral_limit (rad, ≥ 0; 0 = no bound),
    tau_max (N m, 0 = no saturation)."""

    lambda_: float
    k_s: float
    k_i: float
    integral_limit: float = 0.0
    tau_max: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "lambda_", positive("lambda", self.lambda_))
        object.__setattr__(self, "k_s", positive("k_s", self.k_s))
        object.__setattr__(self, "k_i", positive("k_i", self.k_i))
        object.__setattr__(self, "integral_limit", nonnegative("integral_limit", self.integral_limit))
        object.__setattr__(self, "tau_max", nonnegative("tau_max", self.tau_max))


def hessian_at_identity(kin, eps: float = 1e-5) -> np.ndarray:
    """H = Hess V_G(e) in the algebra basis: the kinematic controller's ``hessian_at_identity()`` when it declares
    one (exact), else central differences of dV along exp(±ε eⱼ)."""
    own = getattr(kin, "hessian_at_identity", None)
    if own is not None:
        return np.asarray(own(), float)
    G = kin.group
    n = G.dim
    H = np.zeros((n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = eps
        H[:, j] = (np.asarray(kin.dV(G.exp(e))) - np.asarray(kin.dV(G.exp(-e)))) / (2 * eps)
    return 0.5 * (H + H.T)


class IntegralSlidingModeTracking:
    """τ = law(g, r, ṙ, p, reference) with the integral ζ as a sampled-data controller state (module docstring).
    ``system`` is an unconstrained ReducedSystem, ``kin`` a KinematicController on its group."""

    name = "integral_smc"

    def __init__(self, system, kin, gains: IntegralSlidingModeGains):
        if getattr(system, "constrained", False):
            raise ValueError("system: the integral sliding-mode law is derived for unconstrained systems (Thm 3.3); "
                             "a nonholonomic one has no integral variant here (docs/integral_smc.md, unicycle)")
        self.gains = gains
        self._smc = SlidingModeTracking(system, kin, SlidingModeGains(gains.lambda_, gains.k_s, 0.0))
        self.system, self.kin = system, kin
        H = hessian_at_identity(kin)
        if H.shape != (system.group.dim,) * 2 or np.min(np.linalg.eigvalsh(H)) <= 0:
            raise ValueError(f"kin: Hess V_G(e) must be positive definite, got {H.tolist()}")
        self.H = H
        self.H_inv = np.linalg.inv(H)
        self._h_bar = float(np.trace(H)) / H.shape[0]
        self._isotropic = bool(np.all(H == self._h_bar * np.eye(H.shape[0])))
        self.controller_state_size = system.group.dim

    def __call__(self, g, r, rdot, p, ref):
        return self.evaluate(g, r, rdot, p, ref)[0]

    # -- the integral -------------------------------------------------------------------------------------------
    def integral_norm(self, zeta) -> float:
        """‖ζ‖_H (rad): the Euclidean norm when H is isotropic (SO(3), SO(2))."""
        z = np.asarray(zeta, float)
        if self._isotropic:
            return float(math.sqrt(float(z @ z)))
        return float(math.sqrt(float(z @ self.H @ z) / self._h_bar))

    def integral_rate(self, zeta, dV) -> np.ndarray:
        """ζ̇ = k_i H⁻¹dV, projected on the boundary of the ball ‖ζ‖_H ≤ integral_limit (outward part removed)."""
        rate = self.gains.k_i * (self.H_inv @ np.asarray(dV, float))
        lim = self.gains.integral_limit
        if lim > 0:
            z = np.asarray(zeta, float)
            if self.integral_norm(z) >= lim:
                Hz = z if self._isotropic else self.H @ z
                out = float(Hz @ rate)
                if out > 0:
                    rate = rate - (out / float(Hz @ z)) * z
        return rate

    def initial_controller_state(self):
        """ζ(0) = 0 (rad)."""
        return np.zeros(self.controller_state_size)

    def update_controller_state(self, state, diag, h: float) -> np.ndarray:
        """ζ_{k+1} from ζ_k and sample k's diagnostics (ζ̇_k, whether τ_k was clipped): module docstring."""
        z = np.asarray(state, float)
        if diag["integral_frozen"]:
            return z.copy()
        z = z + h * diag["integral_rate"]
        lim = self.gains.integral_limit
        if lim > 0:
            n = self.integral_norm(z)
            if n > lim:
                z = z * (lim / n)
        return z

    def controller_state_rate(self, state, diag) -> np.ndarray:
        """dζ/dt of the continuous-time law the update discretizes (for linearizations)."""
        return np.asarray(diag["integral_rate"], float)

    # -- the law ------------------------------------------------------------------------------------------------
    def evaluate(self, g, r, rdot, p, ref, *, check: bool = True, controller_state=None):
        """(τ, diag) at the integral ζ = ``controller_state`` (default 0). diag: the geometric law's, plus
        ``integral`` (ζ), ``integral_rate`` (ζ̇), ``integral_frozen`` (τ at the limit at this sample), W = W_I and its
        exact rate ``dW_dt_theory`` (unsaturated)."""
        n = self.controller_state_size
        if controller_state is None:
            zeta = np.zeros(n)
        else:
            zeta = finite_array("controller_state", controller_state, (n,)) if check else \
                np.asarray(controller_state, float)
        G = self.system.group
        if check:
            finite_array("g", g)
            finite_array("g_d", ref.g_d)
        dV = np.asarray(self.kin.dV(G.error(ref.g_d, g)), float)
        zdot = self.integral_rate(zeta, dV)
        tau, diag = self._smc.evaluate(g, r, rdot, p, ref, check=check, kinematic_offset=zeta,
                                       kinematic_offset_rate=zdot)
        tmax = self.gains.tau_max
        frozen = False
        if tmax > 0:
            tau = np.clip(tau, -tmax, tmax)
            frozen = bool(np.any(np.abs(tau) >= tmax))
        lam, k_i = self.gains.lambda_, self.gains.k_i
        Hz = self.H @ zeta
        diag["tau"] = tau
        diag["tau_norm"] = float(np.linalg.norm(tau))
        diag["integral"] = zeta
        diag["integral_rate"] = zdot
        diag["integral_frozen"] = frozen
        diag["W"] = diag["W"] + 0.5 * lam / k_i * float(zeta @ Hz)
        diag["dW_dt_theory"] = diag["dW_dt_theory"] + lam / k_i * float(Hz @ zdot)
        return tau, diag
