"""ONE implementation of the sliding-mode tracking law for any ReducedSystem and KinematicController.

Unconstrained (Thm 3.3):  w = −A†(λ ξ_u(g_e) − Ad_{g_e⁻¹} ξ_d + I⁻¹p)                                  (eq. w)
Nonholonomic (Thm 4.2):   w̄ = −𝔸†(λ ξ_u(g_e) − ξ_d + Ī⁻¹p̄)                                             (eq. nhw)
Both:  ς = ṙ + w,   f_u = −∇_ṙ w − ½𝕄♯h + grad V − k_s ς + 𝕄♯(Aᵀ dV_G(g_e)),   τ = 𝕄 f_u       (eqs. TckCtrl/nhTckCtrl)

The sign of the gradient term is the one the Lyapunov proofs need (it cancels ⟨dV, −g_e A ς⟩ in dW/dt); the paper's
eq. (CtrlET) lost its operator there (see README.md, section "Where the paper is wrong").
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..bundle.christoffel import covariant_derivative
from ..validation import finite_array, nonnegative, positive


@dataclass(frozen=True)
class SlidingModeGains:
    """λ (lambda_, 1/s): kinematic gain; k_s (1/s): reaching gain; tau_max (N m, 0 = no saturation)."""

    lambda_: float
    k_s: float
    tau_max: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "lambda_", positive("lambda", self.lambda_))
        object.__setattr__(self, "k_s", positive("k_s", self.k_s))
        object.__setattr__(self, "tau_max", nonnegative("tau_max", self.tau_max))


@dataclass
class Reference:
    """A reference sample: g_d ∈ G, ξ_d = (g_d⁻¹ ġ_d)^∨ and its time derivative ξ̇_d."""

    g_d: np.ndarray
    xi_d: np.ndarray
    xi_d_dot: np.ndarray


def _same_group(a, b) -> bool:
    return a is b or a == b  # SO3, SE2 are singletons; Rn(n) compares by dimension


def _group_name(G) -> str:
    return getattr(G, "name", repr(G))


class SlidingModeTracking:
    """τ = law(measurement, reference). ``system`` is a ReducedSystem, ``kin`` a KinematicController on its group."""

    def __init__(self, system, kin, gains: SlidingModeGains):
        if not _same_group(kin.group, system.group):
            raise ValueError(f"kin: the kinematic controller lives on {_group_name(kin.group)}, the system on "
                             f"{_group_name(system.group)}")
        self.system = system
        self.kin = kin
        self.gains = gains

    def __call__(self, g, r, rdot, p, ref: Reference):
        tau, _ = self.evaluate(g, r, rdot, p, ref)
        return tau

    def evaluate(self, g, r, rdot, p, ref: Reference, *, check: bool = True):
        """Returns (τ, diagnostics). Diagnostics hold every intermediate the paper names."""
        S, G, kin = self.system, self.system.group, self.kin
        lam, k_s = self.gains.lambda_, self.gains.k_s
        if check:
            for name, v in (("g", g), ("r", r), ("rdot", rdot), ("p", p), ("g_d", ref.g_d), ("xi_d", ref.xi_d),
                            ("xi_d_dot", ref.xi_d_dot)):
                finite_array(name, v)
        r = np.asarray(r, dtype=float)
        rdot = np.asarray(rdot, dtype=float)
        p = np.asarray(p, dtype=float)
        xi_d = np.asarray(ref.xi_d, dtype=float)

        g_e = G.error(ref.g_d, g)  # left error g_d⁻¹ g (round-off convention at e: MatrixLieGroup.error)
        xi = S.body_velocity(r, rdot, p)  # eq. (xi)
        Ad_inv = G.adjoint(G.inverse(g_e))
        xi_d_moved = Ad_inv @ xi_d  # Ad_{g_e⁻¹} ξ_d
        xi_e = xi - xi_d_moved  # eq. (xie)
        xi_ff = xi_d if S.constrained else xi_d_moved

        u = kin.xi_u(g_e)
        mv = S.momentum_velocity(r, p)
        Adag = S.A_dagger(r)
        a = lam * u - xi_ff + mv
        w = -Adag @ a  # eq. (w) / (nhw)
        varsigma = rdot + w  # eq. (s2) / (nhs2)

        # d/dt w along the closed loop, analytically
        pdot = S.momentum_rate(r, rdot, xi, p)
        u_dot = kin.xi_u_rate(g_e, xi_e)
        if S.constrained:
            ff_dot = np.asarray(ref.xi_d_dot, dtype=float)
        else:  # d/dt Ad_{g_e⁻¹}ξ_d = −ad_{ξ_e} Ad_{g_e⁻¹}ξ_d + Ad_{g_e⁻¹} ξ̇_d
            ff_dot = -G.ad(xi_e) @ xi_d_moved + Ad_inv @ np.asarray(ref.xi_d_dot, dtype=float)
        mv_dot = S.momentum_velocity_rate(r, rdot, p, pdot)
        w_dot = -S.A_dagger_rate(r, rdot) @ a - Adag @ (lam * u_dot - ff_dot + mv_dot)
        nabla_w = covariant_derivative(S.christoffel(r), rdot, w, w_dot)

        M = S.M(r)
        dV = kin.dV(g_e)
        rhs = -0.5 * S.h(r, rdot, xi, p) + S.potential_grad(r) + S.A(r).T @ dV  # covectors, then 𝕄♯
        f_u = -nabla_w - k_s * varsigma + np.linalg.solve(M, rhs)
        tau = M @ f_u
        if self.gains.tau_max > 0:
            tau = np.clip(tau, -self.gains.tau_max, self.gains.tau_max)

        V_G = kin.V(g_e)
        W = V_G + 0.5 * float(varsigma @ M @ varsigma)
        cross = float(dV @ (xi_ff - xi_d_moved))  # ⟨dV, ξ_d − Ad_{g_e⁻¹}ξ_d⟩: zero when unconstrained
        diag = {
            "g_e": g_e,
            "xi": xi,
            "xi_e": xi_e,
            "xi_aux": xi - xi_d,  # Remark 4.1's auxiliary velocity error
            "xi_u": u,
            "w": w,
            "w_dot": w_dot,
            "varsigma": varsigma,
            "tau": tau,
            "V_G": V_G,
            "W": W,
            "dV": dV,
            # exact dW/dt of the unsaturated closed loop (proofs of Thm 3.3 / 4.2)
            "dW_dt_theory": -lam * float(dV @ u) - k_s * float(varsigma @ M @ varsigma) + cross,
            "pose_error_fro": float(np.linalg.norm(np.eye(G.matrix(g_e).shape[0]) - G.matrix(g_e))),
            "xi_e_norm": float(np.linalg.norm(xi_e)),
            "varsigma_norm": float(np.linalg.norm(varsigma)),
            "tau_norm": float(np.linalg.norm(tau)),
        }
        return tau, diag
