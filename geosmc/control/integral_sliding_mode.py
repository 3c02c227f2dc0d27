"""The integral geometric sliding-mode law (issue 18, ``controller.kind = "integral_smc"``), derivation in
docs/integral_smc.md.

The integral state lives in the Lie algebra: z ∈ 𝔤 (rad), the integral of the sliding surface's residual

    σ = ξ_e + λ ξ_u(g_e) ∈ 𝔤,      ż = σ,      z = λ∫log(g_e) dt + ∫ξ_e dt       (body frame, no chart)

(on G_SL, Thm 3.3's sliding surface, σ = 0; off it σ = −Aς, A the mechanical connection). It enters the reaching
law of Thm 3.3 through ς_z = −A†z (the same residual pulled back to the shape space, ς̇_z = ς):

    f_u = f_u^{Thm 3.3} − k_s k_i ς_z,    τ = 𝕄 f_u = τ^{Thm 3.3} + k_s k_i 𝕄 A† z      (k_i in 1/s)

so that the sliding variable obeys 𝕄(ς̇ + k_s ς + k_s k_i ς_z) = Aᵀ dV: a PI reaching law on the paper's ς. With

    W_I = V_G(g_e) + ½𝕄(ς, ς) + ½ k_s k_i 𝕄(ς_z, ς_z)

the unsaturated closed loop has exactly dW_I/dt = −λ⟨dV, ξ_u⟩ − k_s 𝕄(ς, ς) ≤ 0 (the integral's cross terms
cancel): LaSalle gives (e, ς = 0, z = 0) from every g_e off the singular set. At an equilibrium ż = σ = 0 and the
velocity error vanishes, so ξ_u(g_e) = 0, i.e. g_e = e, whatever constant disturbance the loop holds: no static
error. The kinematic loop on G_SL is the paper's (rate λ); the integral adds the reaching factor s² + k_s s + k_s k_i
(double root −k_s/2 at the default k_i = k_s/4).

Derived for systems whose A, 𝕄 do not depend on the shape (ConstantReducedSystem: the spacecraft, the rotor) and
with A invertible (A A† = I): then −A ς = σ exactly.

Anti-windup (what keeps the nonlinear picture when the wheels saturate):
  * a bound ‖z‖_N ≤ integral_limit (rad; N = A†ᵀ𝕄A† the metric W_I gives 𝔤, ‖z‖_N² = zᵀNz / n̄, n̄ = tr N / dim;
    0 = no bound), by projection: on the boundary the outward (N-metric) component of ż is removed, so
    d/dt ½𝕄(ς_z, ς_z) ≤ ⟨ς_z, 𝕄ς⟩ and dW_I/dt ≤ −λ⟨dV, ξ_u⟩ − k_s 𝕄(ς, ς) still; the sampled update rescales onto
    the ball;
  * conditional integration: no update at a sample where the command reached tau_max (|τᵢ| ≥ tau_max for some
    wheel: the wheels cannot deliver what W_I's decrease assumes). Off saturation the loop slides (ς ≈ 0, so σ ≈ 0):
    a large slew winds nothing up.

Sampled data (what the controller FMUs do in doStep, and geosmc.simulate's controller-state protocol):
    z₀ = 0,   z_{k+1} = P_ℓ(z_k + h ż_k)  unless τ_k is at the limit (then z_{k+1} = z_k),   τ_k uses z_k.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..validation import finite_array, nonnegative, positive
from .sliding_mode import SlidingModeGains, SlidingModeTracking

ON_BOUNDARY = 1.0 - 1e-12  # ‖z‖_N ≥ ℓ(1 − 1e-12) is "on the ball's boundary" (the rescaled z is there to a few ulp)
CRITICAL_FRACTION = 0.25  # the default k_i = k_s/4: s² + k_s s + k_s k_i = (s + k_s/2)²


def default_k_i(k_s: float) -> float:
    """k_i = k_s/4 (1/s): the critically damped PI reaching law, s² + k_s s + k_s k_i = (s + k_s/2)²
    (docs/integral_smc.md)."""
    return CRITICAL_FRACTION * positive("k_s", k_s)


@dataclass(frozen=True)
class IntegralSlidingModeGains:
    """The integral geometric SMC's gains.

    Parameters
    ----------
    lambda_ : float
        λ, the kinematic gain (1/s, > 0).
    k_s : float
        The reaching gain (1/s, > 0).
    k_i : float
        The integral gain (1/s, > 0; default rule k_s/4, ``default_k_i``).
    integral_limit : float
        Anti-windup bound on the integral z (rad, ≥ 0; 0 = no bound).
    tau_max : float
        Torque saturation (N m, 0 = none).
    """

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


class IntegralSlidingModeTracking:
    """τ = law(g, r, ṙ, p, reference) with the integral z ∈ 𝔤 as a sampled-data controller state (module
    docstring).

    Parameters
    ----------
    system : ConstantReducedSystem
        An unconstrained reduced system with invertible A (the law's model of the plant).
    kin : KinematicController
        The kinematic controller on its group (Def. 3.1).
    gains : IntegralSlidingModeGains
        λ, k_s, k_i, the anti-windup bound and the torque limit.

    Raises
    ------
    ValueError
        A constrained system, A or 𝕄 depending on the shape, or a non-invertible A.
    """

    name = "integral_smc"

    def __init__(self, system, kin, gains: IntegralSlidingModeGains):
        from ..bundle import ConstantReducedSystem

        if getattr(system, "constrained", False):
            raise ValueError("system: the integral sliding-mode law is derived for unconstrained systems (Thm 3.3); "
                             "a nonholonomic one has no integral variant here (docs/integral_smc.md, unicycle)")
        if not isinstance(system, ConstantReducedSystem):
            raise ValueError(f"system: the integral sliding-mode law needs A, 𝕄 independent of the shape "
                             f"(a ConstantReducedSystem), got {type(system).__name__}")
        A, Adag = np.asarray(system.A(None), float), np.asarray(system.A_dagger(None), float)
        n = system.group.dim
        if A.shape != (n, n) or not np.allclose(A @ Adag, np.eye(n), rtol=0, atol=1e-12):
            raise ValueError(f"system: the integral sliding-mode law needs an invertible A (A A† = I), A has shape "
                             f"{A.shape}")
        self.gains = gains
        self._smc = SlidingModeTracking(system, kin, SlidingModeGains(gains.lambda_, gains.k_s, 0.0))
        self.system, self.kin = system, kin
        M = np.asarray(system.M(None), float)
        self._MAdag = M @ Adag  # τ's integral term k_s k_i 𝕄A† z
        N = Adag.T @ M @ Adag  # the metric of ½𝕄(ς_z, ς_z) on 𝔤
        self.N = 0.5 * (N + N.T)
        self._n_bar = float(np.trace(self.N)) / n
        self.controller_state_size = n

    def __call__(self, g, r, rdot, p, ref):
        return self.evaluate(g, r, rdot, p, ref)[0]

    # -- the integral -------------------------------------------------------------------------------------------
    def integral_norm(self, z) -> float:
        """‖z‖_N (rad)."""
        z = np.asarray(z, float)
        return float(math.sqrt(float(z @ (self.N @ z)) / self._n_bar))

    def integral_rate(self, z, sigma) -> np.ndarray:
        """ż = σ, projected on the boundary of the ball ‖z‖_N ≤ integral_limit (the outward part removed)."""
        rate = np.array(sigma, float)
        lim = self.gains.integral_limit
        if lim > 0:
            z = np.asarray(z, float)
            if self.integral_norm(z) >= lim * ON_BOUNDARY:
                Nz = self.N @ z
                out = float(Nz @ rate)
                if out > 0:
                    rate = rate - (out / float(Nz @ z)) * z
        return rate

    def initial_controller_state(self):
        """z(0) = 0 (rad)."""
        return np.zeros(self.controller_state_size)

    def update_controller_state(self, state, diag, h: float) -> np.ndarray:
        """z at sample k + 1 from z at sample k and sample k's diagnostics (ż_k, whether τ_k was at the limit): see the
        module docstring."""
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
        """dz/dt of the continuous-time law the update discretizes (for linearizations)."""
        return np.asarray(diag["integral_rate"], float)

    # -- the law ------------------------------------------------------------------------------------------------
    def evaluate(self, g, r, rdot, p, ref, *, check: bool = True, controller_state=None):
        """(τ, diag) at the integral z = ``controller_state`` (default 0). diag: the geometric law's, plus
        ``integral`` (z), ``sigma`` (σ = ξ_e + λξ_u), ``integral_rate`` (ż), ``integral_frozen`` (τ at the limit),
        W = W_I and its exact rate ``dW_dt_theory`` (unsaturated)."""
        n = self.controller_state_size
        if controller_state is None:
            z = np.zeros(n)
        else:
            z = finite_array("controller_state", controller_state, (n,)) if check else \
                np.asarray(controller_state, float)
        tau, diag = self._smc.evaluate(g, r, rdot, p, ref, check=check)
        g_ = self.gains
        kI = g_.k_s * g_.k_i
        sigma = diag["xi_e"] + g_.lambda_ * diag["xi_u"]
        zdot = self.integral_rate(z, sigma)
        tau = tau + kI * (self._MAdag @ z)
        frozen = False
        if g_.tau_max > 0:
            tau = np.clip(tau, -g_.tau_max, g_.tau_max)
            frozen = bool(np.any(np.abs(tau) >= g_.tau_max))
        Adag, M = self.system.A_dagger(None), self.system.M(None)
        vs_z = -(Adag @ z)
        vs_z_dot = -(Adag @ zdot)
        vs = diag["varsigma"]
        diag["tau"] = tau
        diag["tau_norm"] = float(np.linalg.norm(tau))
        diag["integral"] = z
        diag["sigma"] = sigma
        diag["integral_rate"] = zdot
        diag["integral_frozen"] = frozen
        diag["W"] = diag["W"] + 0.5 * kI * float(vs_z @ M @ vs_z)
        diag["dW_dt_theory"] = diag["dW_dt_theory"] + kI * (float(vs_z @ M @ vs_z_dot) - float(vs @ M @ vs_z))
        return tau, diag
