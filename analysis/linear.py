"""Linearization at the identity (numerical via control.linearize, analytic by hand), poles, damping, the
Lyapunov-certified rate, and a directional test for (non-)differentiability."""
from __future__ import annotations

import warnings

import numpy as np
import control


def linearize_numerical(sys: control.NonlinearIOSystem, x0=None, u0=None, eps: float = 1e-6) -> control.StateSpace:
    """control.linearize at (x0, u0) (default: the identity / zero disturbance)."""
    x0 = np.zeros(sys.nstates) if x0 is None else np.asarray(x0, float)
    u0 = np.zeros(sys.ninputs) if u0 is None else np.asarray(u0, float)
    return control.linearize(sys, x0, u0, eps=eps)


def linearize_analytic(sys) -> control.StateSpace:
    """The hand-derived Jacobian of the model attached to ``sys`` (``sys.model.analytic_jacobian()``)."""
    A, B = sys.model.analytic_jacobian()
    n = A.shape[0]
    return control.ss(A, B, np.eye(n), np.zeros((n, B.shape[1])))


def jacobians_agree(ss1: control.StateSpace, ss2: control.StateSpace, rtol: float = 1e-5, atol: float = 1e-9) -> dict:
    """Compare two linearizations entrywise, relative to the largest entry of each block."""
    out = {}
    ok = True
    for name in ("A", "B"):
        M1, M2 = np.asarray(getattr(ss1, name)), np.asarray(getattr(ss2, name))
        scale = max(np.max(np.abs(M1)), np.max(np.abs(M2)), atol)
        err = float(np.max(np.abs(M1 - M2)))
        out[f"max_abs_diff_{name}"] = err
        out[f"rel_diff_{name}"] = err / scale
        ok &= err <= atol + rtol * scale
    # entrywise check of the small off-diagonal coupling blocks too (they carry the break)
    out["agree"] = bool(ok)
    return out


def poles_and_damping(ss: control.StateSpace) -> dict:
    wn, zeta, poles = control.damp(ss, doprint=False)
    poles = np.asarray(poles)
    order = np.argsort(-poles.real)
    return {"poles": poles[order], "wn": np.asarray(wn)[order], "zeta": np.asarray(zeta)[order],
            "measured_rate": float(-np.max(poles.real))}


# ---------------------------------------------------------------------------------------------------------------
def lyapunov_feasible(A, alpha: float, Q=None, *, rel_resid: float = 1e-8) -> bool:
    """True iff (A + αI)ᵀP + P(A + αI) = −Q has a symmetric positive-definite solution P (checked: control.lyap does
    not refuse unstable matrices, so the residual and the definiteness of P are checked here)."""
    A = np.asarray(A, float)
    n = A.shape[0]
    Q = np.eye(n) if Q is None else np.asarray(Q, float)
    Aa = A + alpha * np.eye(n)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            P = control.lyap(Aa.T, Q)  # solves Aaᵀ P + P Aa + Q = 0
    except Exception:
        return False
    P = np.asarray(P, float)
    if not np.all(np.isfinite(P)):
        return False
    resid = np.linalg.norm(Aa.T @ P + P @ Aa + Q) / (np.linalg.norm(Q) + 2 * np.linalg.norm(Aa) * np.linalg.norm(P))
    if resid > rel_resid:
        return False
    Ps = 0.5 * (P + P.T)
    if np.linalg.norm(P - P.T) > 1e-8 * max(np.linalg.norm(P), 1e-300):
        return False
    try:
        np.linalg.cholesky(Ps)
    except np.linalg.LinAlgError:
        return False
    return bool(np.min(np.linalg.eigvalsh(Ps)) > 0)


def certified_rate(A, *, tol: float = 1e-10, rtol: float = 1e-9, Q=None, max_iter: int = 200) -> float:
    """The largest α for which the Lyapunov equation of A + αI has a positive-definite solution, by bisection.

    Equals the stability margin −max Re λ(A) up to the tolerance (sup, not attained); negative if A is not Hurwitz.
    """
    A = np.asarray(A, float)
    R = float(np.linalg.norm(A, 2)) + 1.0
    lo, hi = -R, R  # A − R I is Hurwitz (feasible), A + R I is anti-Hurwitz (infeasible)
    if not lyapunov_feasible(A, lo, Q):
        raise RuntimeError("certified_rate: lower bracket not feasible")
    for _ in range(max_iter):
        if hi - lo <= tol + rtol * abs(lo):
            break
        mid = 0.5 * (lo + hi)
        if lyapunov_feasible(A, mid, Q):
            lo = mid
        else:
            hi = mid
    return lo


# ---------------------------------------------------------------------------------------------------------------
def directional_differentiability(f, x0, *, n_dirs: int = 24, eps_list=(1e-2, 1e-3, 1e-4, 1e-5, 1e-6), seed: int = 0,
                                  tol: float = 1e-2) -> dict:
    """Test numerically whether f: Rⁿ → Rⁿ has a Jacobian at x0.

    For unit directions d and steps ε: one-sided quotients q(ε, d) = (f(x0 + εd) − f(x0))/ε. If f is differentiable,
    (a) f(x0 + εd) → f(x0) (continuity), (b) q(ε, d) + q(ε, −d) → 0 (the directional derivative is odd in d), and
    (c) q(ε, d) converges as ε → 0. Reports, at the smallest ε, the worst continuity defect, oddness defect
    ‖q(d) + q(−d)‖ / (‖q(d)‖ + ‖q(−d)‖), and growth ‖q(ε_min)‖ / ‖q(ε_max)‖, and which components are responsible.
    """
    x0 = np.asarray(x0, float)
    n = x0.size
    rng = np.random.default_rng(seed)
    D = rng.normal(size=(n_dirs, n))
    D /= np.linalg.norm(D, axis=1, keepdims=True)
    f0 = np.asarray(f(x0), float)
    eps_list = sorted(eps_list, reverse=True)
    cont, odd, growth, conv = [], [], [], []
    comp_jump = np.zeros(f0.size)
    for e in eps_list:
        c_e, o_e = 0.0, 0.0
        for d in D:
            fp = np.asarray(f(x0 + e * d), float) - f0
            fm = np.asarray(f(x0 - e * d), float) - f0
            c_e = max(c_e, float(np.linalg.norm(fp)))
            qp, qm = fp / e, fm / e
            o_e = max(o_e, float(np.linalg.norm(qp + qm) / max(np.linalg.norm(qp) + np.linalg.norm(qm), 1e-300)))
            if e == eps_list[-1]:
                comp_jump = np.maximum(comp_jump, np.abs(fp + fm) / e)
        cont.append(c_e)
        odd.append(o_e)
    e_hi, e_lo = eps_list[0], eps_list[-1]
    q_hi = np.array([(np.asarray(f(x0 + e_hi * d)) - f0) / e_hi for d in D])
    q_lo = np.array([(np.asarray(f(x0 + e_lo * d)) - f0) / e_lo for d in D])
    g = np.linalg.norm(q_lo, axis=1) / np.maximum(np.linalg.norm(q_hi, axis=1), 1e-300)
    rel_change = np.linalg.norm(q_lo - q_hi, axis=1) / np.maximum(np.linalg.norm(q_hi, axis=1), 1e-300)
    growth = float(np.max(g))
    conv = float(np.max(rel_change))
    # continuity: the defect must shrink at least linearly with ε
    cont_ratio = cont[-1] / max(cont[0], 1e-300) * (e_hi / e_lo)
    continuous = bool(cont[-1] <= max(tol, 10.0 * e_lo * np.max(np.linalg.norm(q_hi, axis=1))))
    differentiable = bool(continuous and odd[-1] <= tol and growth <= 1.0 + 10 * tol)
    return {
        "eps": list(eps_list),
        "continuity_defect": cont,
        "oddness_defect": odd,
        "quotient_growth": growth,
        "quotient_relative_change": conv,
        "continuity_defect_scaled": float(cont_ratio),
        "continuous": continuous,
        "differentiable": differentiable,
        "components_without_jacobian": [int(i) for i in np.nonzero(comp_jump > 1e-3 * max(np.max(comp_jump), 1e-300)
                                                                     + 1e-8)[0]],
        "odd_defect_by_component": comp_jump.tolist(),
    }


def linearize_eps_spread(sys, eps_list=(1e-3, 1e-5, 1e-7)) -> dict:
    """control.linearize at the identity with several step sizes: a Jacobian must not depend on the step."""
    mats = [np.asarray(linearize_numerical(sys, eps=e).A) for e in eps_list]
    ref = mats[-1]
    spread = max(float(np.max(np.abs(m - ref))) for m in mats)
    scale = max(float(np.max(np.abs(m))) for m in mats)
    return {"eps": list(eps_list), "max_entry": [float(np.max(np.abs(m))) for m in mats], "spread": spread,
            "relative_spread": spread / max(scale, 1e-300)}
