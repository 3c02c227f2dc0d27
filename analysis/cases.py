"""One verdict per system and gain set: measured rate, certified rate, Lyapunov bounds, margin, holds / violated."""
from __future__ import annotations

import math

import numpy as np

from geosmc.lie import SE2
from geosmc.references import MultiAxisTracking, StraightLine, Circle, Lemniscate

from .bounds import spacecraft_bounds, so3_y_inf, unicycle_bounds
from .empirical import fit_decay_rate, log, unicycle_local_runs, summarize_unicycle_runs
from .linear import (certified_rate, directional_differentiability, jacobians_agree, linearize_analytic,
                     linearize_eps_spread, linearize_numerical, poles_and_damping)
from .models import spacecraft_closed_loop, unicycle_closed_loop
from .paper_run import PAPER_GAINS, PAPER_PLANT

ENVELOPE_RTOL = 1e-4  # W(t) ≤ W(0)e^{−bound_w t} is checked on an LSODA run (rtol 1e-9) whose W spans ~6 decades;
# the bound is tight when the start is on the ς-mode with 2k_s ≤ λy (W-rate exactly 2k_s)
RATE_RTOL = 1e-9  # relative tolerance of the "measured ≥ bound" comparison (the local bound can be tight)

def spacecraft_inertias() -> dict:
    """The report's hub inertias (kg m²): the project's HR16 spacecraft, a diagonal and a non-diagonal SPD one."""
    from geosmc.systems import Spacecraft

    return {
        "project (HR16 wheels)": np.asarray(Spacecraft().J, float),  # the default hub inertia
        "diag(1,2,3)·10": np.diag([10.0, 20.0, 30.0]),
        "non-diagonal SPD": np.array([[12.0, 1.5, -0.8], [1.5, 9.0, 0.6], [-0.8, 0.6, 7.0]]),
    }


def __getattr__(name):
    if name == "SPACECRAFT_INERTIAS":  # kept for existing callers
        return spacecraft_inertias()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
SPACECRAFT_GAINS = [(0.01, 0.02), (0.5, 1.0), (1.0, 0.3)]  # actuator-feasible; λ < k_s; λ > k_s
UNICYCLE_GAINS = PAPER_GAINS  # the built-in unicycle spec's (the paper's Table 1 run)


def verdict(measured: float, bound: float) -> str:
    return "holds" if measured >= bound * (1.0 - RATE_RTOL) else "violated"


def spacecraft_time_domain(sys, t_end: float, amplitude: float = 1e-3, reference=None, n_out: int = 801,
                           backend: str = "reduced") -> dict:
    """A nonlinear simulation started along the dominant eigenvector of the linearization; fits the decay rate of
    ‖I − R_e‖_F and returns W(t) (checked against W(0)e^{−bound_w t} by the caller).

    backend "reduced": the error dynamics (x, ς) of SpacecraftErrorModel.f_reduced by LSODA (rtol 1e-10, atol
    1e-14); with p ≡ 0 they do not depend on the reference, and they equal geosmc's law on the full plant
    (tests/analysis/test_analysis_spacecraft_linear.py::test_reduced_model_matches_core_law). "core": geosmc's
    simulator on the full plant with ``reference`` (default MultiAxisTracking), ~100× slower."""
    from geosmc.simulate.result import SimulationResult

    m = sys.model
    A, _ = m.analytic_jacobian()
    lam, V = np.linalg.eig(A)
    k = int(np.argmax(lam.real))
    v = np.real(V[:, k]) + np.imag(V[:, k])
    v = v / np.linalg.norm(v[:3]) * amplitude
    if backend == "core":
        from geosmc.simulate.simulator import simulate, InitialState

        ref = reference or MultiAxisTracking()
        m.reference = ref
        R, phi, phi_dot, p, _ = m.plant_state(0.0, v)
        res = simulate(m.law, ref, InitialState(R, phi, phi_dot, p), t_end, n_out=n_out)
    else:
        from scipy.integrate import solve_ivp

        ts = np.linspace(0.0, t_end, n_out)
        sol = solve_ivp(lambda t, y: m.f_reduced(t, y, None), (0.0, t_end), v, method="LSODA", t_eval=ts,
                        rtol=1e-10, atol=1e-14 * amplitude)
        th = np.linalg.norm(sol.y[:3], axis=0)
        res = SimulationResult(t=sol.t, series={"pose_error_fro": 2 * math.sqrt(2) * np.abs(np.sin(0.5 * th)),
                                                "W": np.array([m.W(y) for y in sol.y.T])},
                               meta={"backend": "reduced error dynamics (LSODA)"})
    fit = fit_decay_rate(res.t, np.asarray(res["pose_error_fro"]), upper=float(res["pose_error_fro"][0]) * 2,
                         lower=0.0, floor=0.0)
    return {"result": res, "fit": fit, "dominant_eigenvalue": [float(lam[k].real), float(lam[k].imag)],
            "x0": v.tolist()}


def analyze_spacecraft(J, Js=None, lambda_=0.01, k_s=0.02, *, y_info=None, gradient_sign: float = 1.0,
                       time_domain: bool = True, label: str = "") -> dict:
    from geosmc.systems import Spacecraft

    sc = Spacecraft(J) if Js is None else Spacecraft(J, Js)  # Js None: the project's HR16 wheels
    y_info = y_info or so3_y_inf()
    sys = spacecraft_closed_loop(sc, lambda_, k_s, gradient_sign=gradient_sign)
    ss_num = linearize_numerical(sys)
    ss_an = linearize_analytic(sys)
    agree = jacobians_agree(ss_num, ss_an)
    pdp = poles_and_damping(ss_an)
    measured = pdp["measured_rate"]
    cert = certified_rate(np.asarray(ss_an.A))
    b = spacecraft_bounds(sc, lambda_, k_s, y_info=y_info)
    case = {
        "label": label,
        "params": {"J": np.asarray(sc.J).tolist(), "Js": np.asarray(sc.Js).tolist(),
                   "A_diag": np.diag(sc.A()).tolist(), "M_diag": np.diag(sc.M()).tolist()},
        "gains": {"lambda": lambda_, "k_s": k_s, "gradient_sign": gradient_sign},
        "poles": [[float(p.real), float(p.imag)] for p in pdp["poles"]],
        "damping": {"wn": pdp["wn"].tolist(), "zeta": pdp["zeta"].tolist()},
        "measured_rate": measured,
        "certified_rate": cert,
        "bound_state_rate": b["bound_state_rate"],
        "bound_w_rate": b["bound_w_rate"],
        "paper_w_rate": b["paper_w_rate"],
        "paper_state_rate": b["paper_state_rate"],
        "local_state_rate": b["local_state_rate"],
        "local_w_rate": b["local_w_rate"],
        "y_inf": b["y_inf"],
        "W_quadratic_form_eigs": b["W_quadratic_form_eigs"],
        "margin": measured - b["bound_state_rate"],
        "margin_ratio": measured / b["bound_state_rate"],
        "margin_local": measured - b["local_state_rate"],
        "verdict": verdict(measured, b["bound_state_rate"]),
        "verdict_local": verdict(measured, b["local_state_rate"]),
        "verdict_paper_bound": verdict(measured, b["paper_state_rate"]),
        "jacobians": agree,
        "certified_minus_measured": cert - measured,
    }
    if time_domain and measured > 0:
        td = spacecraft_time_domain(sys, t_end=min(7.0 / measured, 2000.0))
        res = td["result"]
        W = np.asarray(res["W"])
        env = W[0] * np.exp(-b["bound_w_rate"] * res.t)
        case["time_domain"] = {
            "fitted_rate": td["fit"]["rate"], "fit_r2": td["fit"]["r2"], "t_end": float(res.t[-1]),
            "dominant_eigenvalue": td["dominant_eigenvalue"],
            "relative_agreement": abs(td["fit"]["rate"] - measured) / measured,
            "W_below_envelope": bool(np.all(W <= env * (1 + ENVELOPE_RTOL) + 1e-300)),
            "envelope_rtol": ENVELOPE_RTOL,
            "W_envelope_worst_ratio": float(np.max(W / env)),
            "backend": res.meta.get("backend", "core"),
        }
        case["_sim"] = res
    return case


def analyze_unicycle(params=None, gains=None, *, quick: bool = False, progress: bool = True,
                     kind: str = "paper") -> dict:
    """The unicycle case. kind: the SE(2) kinematic controller ("paper": eqs. CtrlKin1RM–CtrlKin2RM, verdict
    not_linearizable; "smooth_smc": analysis.unicycle_smooth, gains default to its SMOOTH_GAINS)."""
    if kind == "smooth_smc":
        from .unicycle_smooth import analyze_unicycle_smooth

        return analyze_unicycle_smooth(params, gains, quick=quick, progress=progress)
    if kind != "paper":
        raise ValueError(f"kind: 'paper' or 'smooth_smc', got {kind!r}")
    params = dict(PAPER_PLANT if params is None else params)
    gains = dict(UNICYCLE_GAINS if gains is None else gains)
    from geosmc.systems import Unicycle

    uni = Unicycle(**params)
    g = gains
    sys = unicycle_closed_loop(uni, g["lambda"], g["k_s"], g["k_b"], g["k_1"], g["k_2"], xi_d=(0.1, 0.0, 0.0))
    f = lambda x: sys.model.f_reduced(0.0, x, None)
    nd = directional_differentiability(f, np.zeros(5))
    spread = linearize_eps_spread(sys)
    # the kinematic controller alone: ξ_u along z = ε(1, 1, 0)/√2 tends to (0, 0, −k_b π/4), not 0
    kin = sys.model.kin
    xi_u_lim = [kin.xi_u(SE2.exp(np.array([e, e, 0.0]) / math.sqrt(2))).tolist() for e in (1e-2, 1e-5, 1e-8)]
    z = np.array([0.3, 0.2, 0.1])
    prop_ii = (kin.xi_u(SE2.inverse(SE2.exp(z))) + kin.xi_u(SE2.exp(z))).tolist()
    if progress:
        log("[unicycle] bounds of Thm 4.2")
    bnd = unicycle_bounds(g["lambda"], g["k_s"], g["k_b"], g["k_1"], g["k_2"], quick=quick)
    n_dirs = 6 if quick else 16
    t_end = 10.0 if quick else 15.0
    runs, summ = {}, {}
    refs = {"straight_line": (None, (0.1, 0.0, 0.0), (0.0,)),
            "circle": (None, (0.1, 0.0, 0.1), (0.0,)),
            "lemniscate": (Lemniscate(), None, (0.0, 20.0) if quick else (0.0, 15.0, 30.0, 45.0))}
    for name, (ref, xd, starts) in refs.items():
        if progress:
            log(f"[unicycle] local RK4 runs, reference {name} ({n_dirs * len(starts)} runs, h = 1 ms, {t_end} s)")
        r = unicycle_local_runs(uni, g, reference=ref, xi_d=xd if xd is not None else (0, 0, 0), n_dirs=n_dirs,
                                r0=1e-2, h=1e-3, t_end=t_end, t_starts=starts, every=20)
        runs[name] = r
        summ[name] = summarize_unicycle_runs(r)
    emp = summ["lemniscate"]["rate_median"]
    case = {
        "label": "Table 1, paper gains",
        "kind": "paper",
        "params": params,
        "gains": g,
        "measured_rate": emp,
        "measured_rate_kind": "empirical: median fitted decay rate of ‖I − g_e‖_F above the numerical floor, RK4 "
                              "h = 1 ms, lemniscate, starts at ‖(z, ς̄)‖ = 1e-2 in random directions",
        "certified_rate": None,
        "bound_state_rate": None,
        "bound_w_rate": None,
        "margin": None,
        "verdict": "not_linearizable",
        "nondifferentiability": {
            "directional_test": nd,
            "linearize_eps_spread": spread,
            "xi_u_along_diagonal_eps_1e-2_1e-5_1e-8": xi_u_lim,
            "xi_u_limit_expected": [0.0, 0.0, -g["k_b"] * math.pi / 4],
            "property_ii_defect_xi_u(g^-1)+xi_u(g)": prop_ii,
            "finding": "No Jacobian at the identity: f(εd) does not tend to f(0) = 0 as ε → 0 (θ̇_e → −λk_bβ(d) "
                       "≠ 0, ς̄̇ ~ k₂β∇β grows like 1/ε); control.linearize returns matrices whose entries grow "
                       "like 1/eps² (the 1/ε term divided by the step).",
        },
        "empirical_rates": {k: {kk: vv for kk, vv in v.items() if kk not in ("fits",)} for k, v in summ.items()},
        "theorem_4_2": bnd,
        "_runs": runs,
    }
    return case
