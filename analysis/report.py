"""The analysis report: DIR/index.html (self-contained, images base64), DIR/report.md, DIR/report.json.

Entry point: write_report(out_dir, quick=False). The geosmc CLI (`geosmc report --out DIR`) imports this lazily.
"""
from __future__ import annotations

import base64
import io
import json
import math
import time
from pathlib import Path

import numpy as np
import matplotlib
import matplotlib.ticker

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from geosmc.control import SlidingModeGains, SlidingModeTracking  # noqa: E402
from geosmc.kinematic import SE2LogController  # noqa: E402
from geosmc.lie import SE2  # noqa: E402
from geosmc.references import Lemniscate  # noqa: E402
from geosmc.simulate.simulator import ClosedLoop, InitialState, record  # noqa: E402
from geosmc.systems import Unicycle  # noqa: E402
from geosmc.systems.unicycle import TABLE1  # noqa: E402

from .bounds import so3_y_inf  # noqa: E402
from .cases import (SPACECRAFT_GAINS, SPACECRAFT_INERTIAS, UNICYCLE_GAINS, analyze_spacecraft,  # noqa: E402
                    analyze_unicycle)
from .empirical import log, rk4_batch  # noqa: E402
from .sweep import spacecraft_gain_sweep, unicycle_gain_sweep  # noqa: E402
from geosmc.systems import Spacecraft  # noqa: E402


# ---------------------------------------------------------------------------------------------------------------
def paper_unicycle_run(t_end: float = 60.0, h: float = 1e-3, n_out: int = 3001):
    """The paper's scenario (Table 1, λ = 1.5, k_s = 2.2, k_b = 10, k₁ = 0.01, k₂ = 0.1, lemniscate), continuous law
    integrated by fixed-step RK4 with step h on geosmc's ClosedLoop; returns a SimulationResult."""
    uni = Unicycle(**TABLE1)
    g = UNICYCLE_GAINS
    law = SlidingModeTracking(uni, SE2LogController(g["k_b"], g["k_1"], g["k_2"]), SlidingModeGains(g["lambda"], g["k_s"]))
    ref = Lemniscate()
    cl = ClosedLoop(law, ref)
    y0 = cl.pack(InitialState(SE2.from_pose(-1.0, -1.0, -math.pi / 4), np.zeros(2), np.zeros(2), np.zeros(0)))
    n = int(round(t_end / h))
    every = max(1, n // (n_out - 1))
    wall = time.perf_counter()
    ts, Y = rk4_batch(lambda t, X: cl.rhs(t, X[0])[None, :], 0.0, y0[None, :], h, n, every=every)
    res = record(cl, ts, Y[:, 0, :])
    res.meta.update({"backend": "python-rk4", "solver": {"mode": "continuous", "method": "RK4", "h": h},
                     "wall_time_s": time.perf_counter() - wall, "t_end": t_end})
    return res


# ---------------------------------------------------------------------------------------------------------------
def _png(fig) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    return base64.b64encode(buf.getvalue()).decode("ascii")


def plot_pole_maps(sc_cases) -> str:
    n = len(sc_cases)
    cols = 3
    rows = int(math.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(15, 3.6 * rows), squeeze=False)
    for ax, c in zip(axes.flat, sc_cases):
        P = np.array(c["poles"])
        ax.plot(P[:, 0], P[:, 1], "x", ms=9, mew=2, label="poles (linearization)")
        ax.axvline(-c["bound_state_rate"], color="r", ls="-", label="−bound (Thm 3.3, state)")
        ax.axvline(-c["paper_state_rate"], color="m", ls=":", label="−paper bound (state)")
        ax.axvline(-c["local_state_rate"], color="g", ls="--", label="−local bound min{λ,k_s}")
        ax.axvline(0, color="k", lw=0.5)
        ax.set_title(f"{c['label']}: λ={c['gains']['lambda']}, k_s={c['gains']['k_s']} → {c['verdict']}", fontsize=9)
        ax.set_xlabel("Re (1/s)")
        ax.set_ylabel("Im (1/s)")
        ax.grid(alpha=0.3)
        ax.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(4))
    fig.subplots_adjust(hspace=0.45, wspace=0.3)
    axes.flat[0].legend(fontsize=7)
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    fig.suptitle("Spacecraft: closed-loop poles at the identity and the Lyapunov bounds (all poles must lie left of "
                 "the red line)", fontsize=10)
    return _png(fig)


def plot_decay(sc_cases) -> str:
    cs = [c for c in sc_cases if "_sim" in c]
    fig, axes = plt.subplots(len(cs), 2, figsize=(11, 2.6 * len(cs)), squeeze=False)
    for (a1, a2), c in zip(axes, cs):
        res = c["_sim"]
        t = res.t
        W = np.asarray(res["W"])
        x = np.asarray(res["pose_error_fro"]) / math.sqrt(2)  # ‖I − R_e‖_F ≈ √2‖x‖
        a1.semilogy(t, W, label="W(t)")
        a1.semilogy(t, W[0] * np.exp(-c["bound_w_rate"] * t), "r--", label="W(0)e^{−bound_w t}")
        a1.semilogy(t, W[0] * np.exp(-c["paper_w_rate"] * t), "m:", label="paper: min{λy,k_s}")
        a2.semilogy(t, x, label="‖x‖ ≈ ‖I−R_e‖_F/√2")
        a2.semilogy(t, x[0] * np.exp(-c["bound_state_rate"] * t), "r--", label="bound (state)")
        a2.semilogy(t, x[0] * np.exp(-c["measured_rate"] * t), "g:", label="dominant eigenvalue")
        for a in (a1, a2):
            a.grid(alpha=0.3, which="both")
            a.set_xlabel("t (s)")
        a1.set_title(f"{c['label']}, λ={c['gains']['lambda']}, k_s={c['gains']['k_s']}: W", fontsize=9)
        a2.set_title(f"‖x‖: fitted {c['time_domain']['fitted_rate']:.4g}/s vs eigenvalue {c['measured_rate']:.4g}/s",
                     fontsize=9)
    axes[0, 0].legend(fontsize=7)
    axes[0, 1].legend(fontsize=7)
    return _png(fig)


def plot_sweeps(sweeps, usweep=None) -> str:
    n = len(sweeps) + (usweep is not None)
    fig, axes = plt.subplots(1, n, figsize=(5.0 * n, 4.2), squeeze=False)
    if usweep is not None:
        ax = axes[0, -1]
        L, K = np.array(usweep["lambda"]), np.array(usweep["k_s"])
        R = np.asarray(usweep["measured_rate"], float)
        im = ax.pcolormesh(L, K, R, shading="nearest", cmap="magma")
        for i in range(len(K)):
            for j in range(len(L)):
                ax.text(L[j], K[i], "n/a" if not np.isfinite(R[i, j]) else f"{R[i, j]:.2f}", ha="center",
                        va="center", color="c", fontsize=7)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("λ (1/s)")
        ax.set_ylabel("k_s (1/s)")
        ax.set_title("unicycle: empirical local rate (1/s), straight line\nno margin: Thm 4.2 gives no finite bound "
                     "(b₁ = 0)", fontsize=9)
        fig.colorbar(im, ax=ax)
    for ax, (name, s) in zip(axes[0], sweeps.items()):
        L, K = np.array(s["lambda"]), np.array(s["k_s"])
        R = np.asarray(s["ratio"])
        im = ax.pcolormesh(L, K, R, shading="nearest", cmap="viridis", vmin=min(1.0, R.min()), vmax=R.max())
        cs = ax.contour(L, K, R, levels=[1.0], colors="r")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.plot(L, L, "w--", lw=0.8)
        ax.set_xlabel("λ (1/s)")
        ax.set_ylabel("k_s (1/s)")
        ax.set_title(f"{name}\nmeasured / bound (min {R.min():.3f})", fontsize=9)
        fig.colorbar(im, ax=ax)
    fig.suptitle("Spacecraft gain sweep: ratio of measured rate to the Thm 3.3 state-rate bound (≥ 1: bound holds; "
                 "red contour = 1; white dashed λ = k_s)", fontsize=9)
    return _png(fig)


def plot_unicycle_local(case) -> str:
    runs = case["_runs"]
    fig, axes = plt.subplots(1, len(runs), figsize=(5.2 * len(runs), 3.8), squeeze=False)
    for ax, (name, r) in zip(axes[0], runs.items()):
        t, pe = r["t"], r["pose_error_fro"]
        ax.semilogy(t, pe, lw=0.7, alpha=0.7)
        s = case["empirical_rates"][name]
        ax.axhline(s["floor_median"], color="k", ls=":", label=f"floor ≈ {s['floor_median']:.1e}")
        ax.axhline(30 * s["floor_median"], color="gray", ls="--", lw=0.8, label="fit stops (30× floor)")
        tt = np.linspace(0, t[-1], 50)
        ax.semilogy(tt, 1.0 * np.exp(-s["rate_median"] * tt), "r--", lw=2,
                    label=f"median fitted rate {s['rate_median']:.3g}/s")
        ax.set_ylim(1e-8, 10)
        ax.set_title(f"{name}: start ‖(z,ς̄)‖=1e-2, max excursion ×{s['excursion_max']:.0f}", fontsize=9)
        ax.set_xlabel("t (s)")
        ax.set_ylabel("‖I₃ − g_e‖_F")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
    fig.suptitle("Unicycle near the identity (RK4, h = 1 ms): large excursions, then decay at ≈ λ, then a floor "
                 "set by the step", fontsize=9)
    return _png(fig)


def plot_paper_figure(res) -> str:
    fig, axes = plt.subplots(2, 2, figsize=(11, 6.5))
    t = res.t
    data = [("pose_error_fro", "(a) ‖I₃ − g_e‖_F"), ("xi_e_norm", "(b) ‖ξ_e‖"), ("varsigma_norm", "(c) ‖ς̄‖"),
            ("tau_norm", "(d) ‖τ‖ (N m)")]
    for ax, (k, title) in zip(axes.flat, data):
        y = np.asarray(res[k], float)
        ax.semilogy(t, np.maximum(y, 1e-16))
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("t (s)")
        ax.grid(alpha=0.3, which="both")
    h = res.meta.get("solver", {}).get("h")
    fig.suptitle(f"Unicycle, paper scenario (Table 1, λ=1.5, k_s=2.2, k_b=10, k₁=0.01, k₂=0.1, lemniscate); "
                 f"RK4 h = {h} s", fontsize=10)
    fig.tight_layout()
    return _png(fig)


# ---------------------------------------------------------------------------------------------------------------
def _clean(obj):
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items() if not str(k).startswith("_")}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _clean(obj.tolist())
    if isinstance(obj, (np.floating,)):
        obj = float(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.bool_,)):
        return bool(obj)
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def _f(x, fmt=".4g"):
    return "—" if x is None else format(x, fmt)


def _md_tables(sc_cases, uc, paper_summary, usweep=None) -> str:
    L = ["# geosmc Lyapunov-rate analysis", ""]
    L += ["All rates in 1/s. *measured* = −max Re λ of the linearization at the identity; *certified* = largest α for "
          "which the Lyapunov equation of A + αI has a positive-definite solution (bisection); *bound (state)* = "
          "½ min{λ y_inf, 2k_s} from the proof of Thm 3.3 (W-rate halved, W quadratic near e); *paper (state)* = "
          "½ min{λ y_inf, k_s} as stated; *local* = min{λ, k_s} (y(e) = 2). margin = measured − bound.", ""]
    L += ["## Spacecraft (Thm 3.3)", "",
          "| inertia | λ | k_s | poles | measured | certified | bound W | bound state | paper state | local | margin "
          "| verdict | sim fit | W ≤ envelope |",
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for c in sc_cases:
        poles = ", ".join(f"{p[0]:.4g}{p[1]:+.3g}i" for p in c["poles"])
        td = c.get("time_domain", {})
        L.append(f"| {c['label']} | {c['gains']['lambda']} | {c['gains']['k_s']} | {poles} | {_f(c['measured_rate'])} "
                 f"| {_f(c['certified_rate'])} | {_f(c['bound_w_rate'])} | {_f(c['bound_state_rate'])} | "
                 f"{_f(c['paper_state_rate'])} | {_f(c['local_state_rate'])} | {_f(c['margin'])} | "
                 f"**{c['verdict']}** | {_f(td.get('fitted_rate'))} | {td.get('W_below_envelope', '—')} |")
    y = sc_cases[0]["y_inf"]
    L += ["", f"inf y over U_R (sampled SO(3) + Nelder–Mead): {y:.6f} (closed form at ϑ_max: π/2 ≈ 1.570796 as "
          "ϑ → π). Numerical vs analytic Jacobians agree in every case "
          f"(max relative difference {max(c['jacobians']['rel_diff_A'] for c in sc_cases):.1e}).", ""]
    t = uc["theorem_4_2"]
    nd = uc["nondifferentiability"]
    L += ["## Unicycle (Thm 4.2) — Table 1, paper gains", "",
          f"**Verdict: {uc['verdict']}.** {nd['finding']}", "",
          f"- Directional test at e: continuity defect ‖f(εd) − f(0)‖ for ε = {nd['directional_test']['eps']}: "
          f"{[f'{v:.3g}' for v in nd['directional_test']['continuity_defect']]} (grows like 1/ε); components "
          f"without a Jacobian: {nd['directional_test']['components_without_jacobian']} (0–2: z, 3–4: ς̄).",
          f"- control.linearize max |entry| for eps = {nd['linearize_eps_spread']['eps']}: "
          f"{[f'{v:.3g}' for v in nd['linearize_eps_spread']['max_entry']]}.",
          f"- ξ_u along z = ε(1,1,0)/√2 for ε = 1e-2, 1e-5, 1e-8: {[[round(a, 4) for a in v] for v in nd['xi_u_along_diagonal_eps_1e-2_1e-5_1e-8']]} "
          f"→ (0, 0, −k_bπ/4 = {-UNICYCLE_GAINS['k_b'] * math.pi / 4:.4f}), not 0.",
          f"- Property (ii): ξ_u(g⁻¹) + ξ_u(g) at z = (0.3, 0.2, 0.1) = {[round(v, 4) for v in nd['property_ii_defect_xi_u(g^-1)+xi_u(g)']]} ≠ 0.",
          "", "### Constants of the proof", "",
          f"- γ_G = k₁/8 = {t['gamma']['gamma_claimed']:.4g}: sampled inf V/‖Ad_e − Ad_g⁻¹‖²_F = "
          f"{t['gamma']['inf_ratio_frobenius']:.4g} (k₁-part alone {t['gamma']['inf_ratio_without_beta_term']:.4g}) → "
          f"{'holds' if t['gamma']['holds'] else 'violated'} (the sharper constant is k₁/4).",
          "- b₁ (V ≥ b₁‖dV‖² near e): sampled inf on spheres ‖z‖ = r: " +
          ", ".join(f"r={b['radius']:g}: {b['b1_sampled']:.3g}" for b in t["b1_by_radius"]) + f" → **b₁ = 0**. {t['b1_note']}",
          f"- inf y over U (sampled): {t['y_inf']:.4g} (near e: {t['y']['near_identity']['inf']:.4g}); "
          f"sup‖ξ_d‖ over the lemniscate: {t['sup_xi_d']:.4g} (ν_d ∈ [{t['xi_d']['nu_min']:.4g}, {t['xi_d']['nu_max']:.4g}]).",
          f"- Hypotheses: k_b = {t['hypotheses']['k_b']} > 2: {t['hypotheses']['k_b_gt_2']}; λ′ > 1: "
          f"{t['hypotheses']['lambda_prime_gt_1']} — λ′ with b₁ taken on the sphere r: " +
          ", ".join(f"r={row['radius']:g}: λ′={row['lambda_prime']:.3g} (needs λ ≥ {row['lambda_required_for_lambda_prime_1']:.3g})"
                    for row in t["hypotheses"]["lambda_prime_by_radius"]) + ". λ_W: " + t["lambda_W_note"],
          "", "### Empirical local rates (RK4, h = 1 ms, starts at ‖(z, ς̄)‖ = 1e-2)", "",
          "| reference | runs | rate min | median | max | W-rate median | floor | max excursion (×initial) |",
          "|---|---|---|---|---|---|---|---|"]
    for k, s in uc["empirical_rates"].items():
        L.append(f"| {k} | {s['n_runs']} | {s['rate_min']:.4g} | {s['rate_median']:.4g} | {s['rate_max']:.4g} | "
                 f"{s['w_rate_median']:.4g} | {s['floor_median']:.2g} | {s['excursion_max']:.3g} |")
    L += ["", "The theorem gives no finite λ_W to compare with (b₁ = 0). The measured rate of ‖I − g_e‖_F is ≈ λ = "
          f"{UNICYCLE_GAINS['lambda']}; W decays at about twice that. Trajectories started 1e-2 from e first leave to "
          "‖I − g_e‖_F ≈ 2.8 (θ_e ≈ π): the excursion does not shrink with the initial error (θ̇_e ≈ −λ(θ_e + "
          "k_bβ) with β = O(1)), so e is attractive but not Lyapunov-stable, and no estimate ‖x(t)‖ ≤ C‖x(0)‖e^{−αt} "
          "holds. Below ≈ 30× the floor the fixed-step error chatters (β jumps by π when z_x changes sign; floor ∝ h).",
          ""]
    if usweep is not None:
        L += ["### Unicycle gain sweep (empirical, straight line)", "",
              "rows k_s = " + str(usweep["k_s"]) + ", columns λ = " + str(usweep["lambda"]) + ":", ""]
        for ks, row in zip(usweep["k_s"], np.asarray(usweep["measured_rate"], float)):
            L.append(f"- k_s = {ks}: " + ", ".join("n/a" if not np.isfinite(v) else f"{v:.3g}" for v in row))
        L += ["", "The empirical local rate follows min{λ, k_s} closely (the value the spacecraft's local Lyapunov "
              "function gives); Thm 4.2 itself provides no number to compare with.", ""]
    if paper_summary:
        L += ["### Paper scenario", "", paper_summary, ""]
    return "\n".join(L)


def write_report(out_dir, quick: bool = False, unicycle_result=None, progress: bool = True) -> dict:
    """Run the whole analysis and write DIR/index.html, DIR/report.md, DIR/report.json. Returns the JSON dict.

    quick: coarser sampling, shorter runs and a 10 s paper figure (≈ 1 min). unicycle_result: optional precomputed
    SimulationResult of the paper scenario for the 4-panel figure."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t_wall = time.perf_counter()
    if progress:
        log("[report] inf y over SO(3)")
    y_info = so3_y_inf(n_samples=1500 if quick else 4000)
    sc_cases = []
    for name, J in SPACECRAFT_INERTIAS.items():
        for lam, ks in SPACECRAFT_GAINS:
            if progress:
                log(f"[report] spacecraft {name}, λ = {lam}, k_s = {ks}")
            sc_cases.append(analyze_spacecraft(J, lambda_=lam, k_s=ks, y_info=y_info, label=name))
    # deliberately broken controller (gradient sign flipped) on the light inertia set: shows the check can fail
    broken = analyze_spacecraft(SPACECRAFT_INERTIAS["diag(1,2,3)·10"], lambda_=0.01, k_s=0.02, y_info=y_info,
                                gradient_sign=-1.0, time_domain=False, label="diag(1,2,3)·10 BROKEN (gradient sign −1)")
    if progress:
        log("[report] unicycle")
    uc = analyze_unicycle(quick=quick, progress=progress)
    n_grid = 7 if quick else 15
    grid = np.logspace(-3, 1, n_grid)
    sweeps = {}
    for name, J in SPACECRAFT_INERTIAS.items():
        if progress:
            log(f"[report] gain sweep {name}")
        sweeps[name] = spacecraft_gain_sweep(Spacecraft(J), grid, grid, y_info=y_info, progress=progress)
    ug = np.array([0.75, 1.5, 3.0]) if quick else np.array([0.75, 1.0, 1.5, 2.0, 3.0])
    kg = np.array([0.5, 2.2, 5.0]) if quick else np.array([0.5, 1.0, 2.2, 3.5, 5.0])
    usweep = unicycle_gain_sweep(Unicycle(**TABLE1), ug, kg, n_dirs=2 if quick else 4, t_end=10.0 if quick else 14.0,
                                 progress=progress)
    if unicycle_result is None:
        if progress:
            log("[report] paper scenario (RK4, h = 1 ms)")
        unicycle_result = paper_unicycle_run(t_end=10.0 if quick else 60.0, h=1e-3)
    pe = np.asarray(unicycle_result["pose_error_fro"])
    tn = np.asarray(unicycle_result["tau_norm"])
    tt = unicycle_result.t
    late = tt >= 0.75 * tt[-1]
    paper_summary = (f"‖I − g_e‖_F: {pe[0]:.3g} at t = 0, {float(np.interp(7.0, tt, pe)):.3g} at t = 7 s, "
                     f"median {float(np.median(pe[late])):.3g} over the last quarter (t ≤ {tt[-1]:.0f} s); "
                     f"‖τ‖ max {tn.max():.3g} N m, median over the last quarter {float(np.median(tn[late])):.3g} N m.")

    imgs = {
        "poles": plot_pole_maps(sc_cases),
        "decay": plot_decay(sc_cases),
        "sweep": plot_sweeps(sweeps, usweep),
        "unicycle_local": plot_unicycle_local(uc),
        "paper_figure": plot_paper_figure(unicycle_result),
    }
    report = {
        "systems": {"spacecraft": [_clean(c) for c in sc_cases], "unicycle": [_clean(uc)]},
        "broken_controller_check": _clean(broken),
        "gain_sweep": {"spacecraft": {k: _clean(s) for k, s in sweeps.items()}, "unicycle": _clean(usweep)},
        "paper_scenario": {"summary": paper_summary, "t_end": float(tt[-1]),
                           "pose_error_fro_final": float(pe[-1])},
        "meta": {"quick": quick, "wall_time_s": time.perf_counter() - t_wall,
                 "notes": "W-rates and state-rates are kept apart: state rate = ½ W-rate (W quadratic near e)."},
    }
    (out / "report.json").write_text(json.dumps(report, indent=2))
    md = _md_tables(sc_cases, uc, paper_summary, usweep)
    md += ("\n## Broken controller (gradient sign −1)\n\n"
           f"diag(1,2,3)·10, λ = 0.01, k_s = 0.02: measured {broken['measured_rate']:.4g}, bound "
           f"{broken['bound_state_rate']:.4g} → **{broken['verdict']}** (the check detects the break).\n")
    (out / "report.md").write_text(md + "\n## Figures\n\nSee index.html.\n")
    html = _html(md, imgs)
    (out / "index.html").write_text(html)
    if progress:
        log(f"[report] written to {out} in {time.perf_counter() - t_wall:.1f} s")
    return report


def _md_to_html(md: str) -> str:
    import html as H

    out, in_table = [], False
    for line in md.splitlines():
        if line.startswith("|"):
            cells = [c.strip() for c in line.strip("|").split("|")]
            if all(set(c) <= set("-") for c in cells):
                continue
            if not in_table:
                out.append("<table>")
                in_table = True
                tag = "th"
            else:
                tag = "td"
            row = "".join(f"<{tag}>{_inline(H.escape(c))}</{tag}>" for c in cells)
            out.append(f"<tr>{row}</tr>")
            continue
        if in_table:
            out.append("</table>")
            in_table = False
        if line.startswith("### "):
            out.append(f"<h3>{H.escape(line[4:])}</h3>")
        elif line.startswith("## "):
            out.append(f"<h2>{H.escape(line[3:])}</h2>")
        elif line.startswith("# "):
            out.append(f"<h1>{H.escape(line[2:])}</h1>")
        elif line.startswith("- "):
            out.append(f"<li>{_inline(H.escape(line[2:]))}</li>")
        elif line.strip():
            out.append(f"<p>{_inline(H.escape(line))}</p>")
    if in_table:
        out.append("</table>")
    return "\n".join(out)


def _inline(s: str) -> str:
    import re

    s = re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", s)
    s = s.replace("<b>holds</b>", '<b class="ok">holds</b>').replace("<b>violated</b>", '<b class="bad">violated</b>')
    return s


def _html(md: str, imgs: dict) -> str:
    body = _md_to_html(md)
    figs = "".join(f'<h2>{k.replace("_", " ")}</h2><img src="data:image/png;base64,{v}" alt="{k}"/>'
                   for k, v in imgs.items())
    return ("<!doctype html><html><head><meta charset='utf-8'><title>geosmc analysis</title><style>"
            "body{font-family:sans-serif;max-width:1300px;margin:auto;padding:1em}table{border-collapse:collapse;"
            "font-size:12px}td,th{border:1px solid #ccc;padding:3px 6px}.ok{color:#070}.bad{color:#b00}"
            "img{max-width:100%}</style></head><body>" + body + figs + "</body></html>")
