"""The report case of an ``integral_smc`` law (docs/integral_smc.md): the closed loop with the integral state,
linearized at the identity by python-control (geosmc.baselines.linear.jacobian: x = log R_e, δω and the integral z),
the closed-form per-axis poles, a quadratic Lyapunov certificate and the verdict.

Closed form (a diagonal model inertia, A = diag(a), 𝕄 = diag(m); derivation in docs/integral_smc.md), per axis:
    (s + λ)(s² + k_s s + k_s k_i) + (a²/(2m)) s = s³ + (λ + k_s) s² + (λk_s + k_sk_i + a²/(2m)) s + λk_sk_i = 0,
Hurwitz for every λ, k_s, k_i > 0 (Routh–Hurwitz: (λ + k_s)(λk_s + k_sk_i + a²/(2m)) − λk_sk_i > 0 term by term).
Certificate: P = lyap(Aᵀ, I) (AᵀP + PA = −I) positive definite, and the largest α for which A + αI still has one
(analysis.linear.certified_rate): V = δxᵀPδx decays at 2α, the state at α.
"""
from __future__ import annotations

import numpy as np

POLE_RTOL = 1e-6  # closed form vs python-control's finite-difference linearization (measured ≤ 1e-11 here)


def closed_form_poles(A_diag, M_diag, lambda_: float, k_s: float, k_i: float) -> np.ndarray:
    """The 3n roots of the per-axis cubics (a = A_diag[i], m = M_diag[i])."""
    out = []
    for a, m in zip(np.atleast_1d(A_diag), np.atleast_1d(M_diag)):
        out += list(np.roots([1.0, lambda_ + k_s, lambda_ * k_s + k_s * k_i + a * a / (2.0 * m),
                              lambda_ * k_s * k_i]))
    return np.array(out, complex)


def routh_hurwitz(A_diag, M_diag, lambda_: float, k_s: float, k_i: float) -> list:
    """Per axis (a₂a₁ − a₀, and a₂, a₁, a₀ > 0) of the cubic: the margin a₂a₁ − a₀ = (λ + k_s)(λk_s + a²/(2m)) +
    k_s²k_i > 0."""
    rows = []
    for a, m in zip(np.atleast_1d(A_diag), np.atleast_1d(M_diag)):
        a2, a1, a0 = lambda_ + k_s, lambda_ * k_s + k_s * k_i + a * a / (2.0 * m), lambda_ * k_s * k_i
        rows.append({"a2": a2, "a1": a1, "a0": a0, "a2a1_minus_a0": a2 * a1 - a0})
    return rows


def lyapunov_certificate(A) -> dict:
    """P = lyap(Aᵀ, I) (checked: residual, P ≻ 0) and the certified rate (analysis.linear.certified_rate)."""
    import control

    from ...analysis.linear import certified_rate

    A = np.asarray(A, float)
    n = A.shape[0]
    P = np.asarray(control.lyap(A.T, np.eye(n)), float)
    P = 0.5 * (P + P.T)
    eig = np.linalg.eigvalsh(P)
    resid = float(np.linalg.norm(A.T @ P + P @ A + np.eye(n)))
    stable = bool(np.all(np.linalg.eigvals(A).real < 0))
    return {"P_min_eig": float(eig[0]), "P_max_eig": float(eig[-1]), "residual": resid,
            "positive_definite": bool(eig[0] > 0), "certified_rate": certified_rate(A) if stable else None}


def integral_case(law, label: str, A_diag=None, M_diag=None, jacobian=None, states: str = "") -> dict:
    """Poles (python-control), closed form (when ``A_diag``, ``M_diag`` are given: a diagonal model), certificate
    and verdict of an IntegralSlidingModeTracking law. ``jacobian``: law -> {"A", "relative_spread", "smooth"}
    (default geosmc.baselines.linear.jacobian, the spacecraft's chart; any unconstrained system:
    analysis.integral_linear.jacobian)."""
    from ...analysis.cases import verdict as rate_verdict

    if jacobian is None:
        from functools import partial

        from ...baselines.linear import jacobian as _jacobian

        jacobian = partial(_jacobian, kit="spacecraft")

    g = law.gains
    jac = jacobian(law)
    A = np.asarray(jac["A"], float)
    poles = np.linalg.eigvals(A)
    measured = float(np.min(-poles.real))
    cert = lyapunov_certificate(A)
    case = {"label": label, "controller": "integral_smc",
            "gains": {"lambda": g.lambda_, "k_s": g.k_s, "k_i": g.k_i, "integral_limit": g.integral_limit},
            "states": states or "x = log R_e, δω = Ω, z = ∫(ξ_e + λ log R_e) dt; R_d = I, p = 0",
            "poles": [[float(p.real), float(p.imag)] for p in poles[np.argsort(-poles.real)]],
            "measured_rate": measured, "jacobian_relative_spread": jac["relative_spread"],
            "certificate": cert, "bound_state_rate": cert["certified_rate"],
            "lyapunov_W_I": "V_G + ½𝕄(ς,ς) + ½k_sk_i𝕄(ς_z,ς_z), ς_z = −A†z: dW_I/dt = −λ⟨dV, ξ_u⟩ − k_s𝕄(ς,ς) "
                            "≤ 0 exactly "
                            "(unsaturated; LaSalle), docs/integral_smc.md"}
    ok = jac["smooth"] and cert["positive_definite"] and measured > 0
    reason = "python-control linearization with the integral state; quadratic Lyapunov certificate P = lyap(Aᵀ, I)"
    if A_diag is not None:
        cf = closed_form_poles(A_diag, M_diag, g.lambda_, g.k_s, g.k_i)
        a = np.sort_complex(poles)
        b = np.sort_complex(cf)
        dev = float(np.max(np.abs(a - b) / np.abs(b)))
        case["closed_form_poles"] = [[float(p.real), float(p.imag)] for p in b[np.argsort(-b.real)]]
        case["closed_form_max_relative_difference"] = dev
        case["closed_form_rate"] = float(np.min(-cf.real))
        case["routh_hurwitz"] = routh_hurwitz(A_diag, M_diag, g.lambda_, g.k_s, g.k_i)
        ok = ok and dev <= POLE_RTOL
        reason += f"; closed-form per-axis cubic agrees to {dev:.1e}"
    if not measured > 0:
        case["verdict"] = "unstable"
    elif not ok:
        case["verdict"] = "violated"
    else:
        case["verdict"] = rate_verdict(measured, cert["certified_rate"])
    case["reason"] = reason
    return case


def spacecraft_integral_case(spec) -> dict:
    """The report case of a spacecraft spec with controller.kind = integral_smc (the law on the controller's
    model; closed form when that model's J is diagonal)."""
    from . import schema

    law = schema.integral_law(spec)
    S = law.system
    diag = bool(np.all(S.J == np.diag(np.diag(S.J))))
    case = integral_case(law, spec.name, np.diag(S.A()) if diag else None, np.diag(S.M()) if diag else None)
    case["system"] = "spacecraft"
    return case
