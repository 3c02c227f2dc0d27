"""The analysis report: DIR/index.html (self-contained, images base64), DIR/report.md, DIR/report.json.

Entry point: write_report(out_dir, quick=False). The geosmc CLI (`geosmc report --out DIR`) imports this lazily.
This module only orders the work: the cases come from analysis.cases / analysis.unicycle_smooth, the paper's
scenario from analysis.paper_run, the figures from analysis.figures, the text from analysis.markdown and
analysis.html.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np


from .bounds import so3_y_inf_closed_form
from .cases import SPACECRAFT_GAINS, analyze_spacecraft, analyze_unicycle, spacecraft_inertias
from .empirical import log
from .figures import (plot_decay, plot_paper_figure, plot_pole_maps, plot_spacecraft_sweeps, plot_unicycle_local,
                      plot_unicycle_sweep)
from .html import html_page
from .jsonable import to_jsonable
from .markdown import checker_markdown, report_markdown, smooth_markdown
from .paper_run import PAPER_PLANT, paper_scenario
from .spec_cases import summary_markdown
from .sweep import spacecraft_gain_sweep, unicycle_gain_sweep
from .unicycle_smooth import SMOOTH_GAINS, scenario_cost, smooth_kin


def smooth_scenario(t_end: float = 60.0):
    """The paper's scenario with the smooth controller: continuous law, LSODA (rtol 1e-9; the loop is smooth)."""
    from geosmc.systems import Unicycle
    from geosmc.control import SlidingModeGains, SlidingModeTracking
    from geosmc.references import Lemniscate
    from geosmc.scenarios.unicycle import paper_initial_state
    from geosmc.simulate.simulator import simulate

    g = SMOOTH_GAINS
    law = SlidingModeTracking(Unicycle(**PAPER_PLANT), smooth_kin(g), SlidingModeGains(g["lambda"], g["k_s"]))
    res = simulate(law, Lemniscate(), paper_initial_state(), t_end, n_out=1201)
    res.meta["backend"] = "python (LSODA, continuous law)"
    return res


def write_report(out_dir, quick: bool = False, unicycle_result=None, progress: bool = True,
                 fmu_dir=None) -> dict:
    """Run the whole analysis and write DIR/index.html, DIR/report.md, DIR/report.json. Returns the JSON dict.

    quick: fewer directions/samples in the unicycle runs and the sweeps (same kinds of content). unicycle_result:
    optional precomputed SimulationResult of the paper scenario (else the FMUs in ``fmu_dir`` run it, or the
    Python RK4 loop when they are not built)."""
    from geosmc.systems import Spacecraft, Unicycle
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t_wall = time.perf_counter()
    timing = {}

    def lap(name, t0):
        timing[name] = time.perf_counter() - t0
        return time.perf_counter()

    t0 = time.perf_counter()
    y_info = so3_y_inf_closed_form()
    sc_cases = []
    for name, J in spacecraft_inertias().items():
        for lam, ks in SPACECRAFT_GAINS:
            if progress:
                log(f"[report] spacecraft {name}, λ = {lam}, k_s = {ks}")
            sc_cases.append(analyze_spacecraft(J, lambda_=lam, k_s=ks, y_info=y_info, label=name))
    # deliberately broken controller (gradient sign flipped) on the light inertia set: shows the check can fail
    broken = analyze_spacecraft(spacecraft_inertias()["diag(1,2,3)·10"], lambda_=0.01, k_s=0.02, y_info=y_info,
                                gradient_sign=-1.0, time_domain=False, label="diag(1,2,3)·10 BROKEN (gradient sign −1)")
    t0 = lap("spacecraft_cases", t0)
    if progress:
        log("[report] unicycle (paper's controller)")
    uc = analyze_unicycle(quick=quick, progress=progress)
    t0 = lap("unicycle_paper", t0)
    if progress:
        log("[report] unicycle (smooth_smc)")
    us = analyze_unicycle(kind="smooth_smc", quick=quick, progress=progress)
    t0 = lap("unicycle_smooth", t0)
    grid = np.logspace(-3, 1, 7 if quick else 15)
    sweeps = {name: spacecraft_gain_sweep(Spacecraft(J), grid, grid, y_info=y_info, progress=progress)
              for name, J in spacecraft_inertias().items()}
    ug = np.array([0.75, 1.5, 3.0]) if quick else np.array([0.75, 1.0, 1.5, 2.0, 3.0])
    kg = np.array([0.5, 2.2, 5.0]) if quick else np.array([0.5, 1.0, 2.2, 3.5, 5.0])
    usweep = unicycle_gain_sweep(Unicycle(**PAPER_PLANT), ug, kg, n_dirs=2 if quick else 4, t_end=14.0,
                                 progress=progress)
    t0 = lap("sweeps", t0)
    if unicycle_result is None:
        if progress:
            log("[report] paper scenario (60 s, h = 1 ms)")
        unicycle_result = paper_scenario(t_end=60.0, h=1e-3, fmu_dir=fmu_dir)
    smooth_result = smooth_scenario(60.0)
    t0 = lap("paper_scenario", t0)
    from geosmc.kinematic import SE2LogController, SE2SmoothController, SO3LogController
    from geosmc.kinematic.scales import check_by_scale, singular_set

    checker = {}
    for kin in (SO3LogController(), SE2LogController(), SE2SmoothController()):
        checker[type(kin).__name__] = {
            "by_scale": check_by_scale(kin, n=50, refine_maxiter=150),
            "singular_set": singular_set(kin, n_paths=5, n_points=300, n_zero_starts=40, n_refine=2, maxiter=500)}
    t0 = lap("checker", t0)
    pe = np.asarray(unicycle_result["pose_error_fro"])
    tn = np.asarray(unicycle_result["tau_norm"])
    tt = unicycle_result.t
    late = tt >= 0.75 * tt[-1]
    backend = unicycle_result.meta.get("backend", "?")
    paper_summary = (f"Paper's controller ({backend}, h = 1 ms): ‖I − g_e‖_F {pe[0]:.3g} at t = 0, "
                     f"{float(np.interp(7.0, tt, pe)):.3g} at t = 7 s, median {float(np.median(pe[late])):.3g} over "
                     f"the last quarter (t ≤ {tt[-1]:.0f} s); ‖τ‖ max {tn.max():.3g} N m, median over the last quarter "
                     f"{float(np.median(tn[late])):.3g} N m.")
    costs = {"paper (SE2LogController)": (backend, scenario_cost(unicycle_result, (1e-1, 1e-2, 1e-3))),
             "smooth_smc (SE2SmoothController)": (smooth_result.meta["backend"],
                                                  scenario_cost(smooth_result, (1e-1, 1e-2, 1e-3)))}
    us["scenario_cost"] = {k: v[1] for k, v in costs.items()}

    imgs = {
        "poles": plot_pole_maps(sc_cases),
        "decay": plot_decay(sc_cases),
        "spacecraft_sweep": plot_spacecraft_sweeps(sweeps),
        "unicycle_sweep": plot_unicycle_sweep(usweep),
        "unicycle_local": plot_unicycle_local(uc, "Unicycle, paper's controller, near the identity (RK4, h = 1 ms): "
                                                  "large excursions, decay at ≈ λ, then a floor set by the step"),
        "unicycle_local_smooth": plot_unicycle_local(us, "Unicycle, smooth_smc, near the identity (RK4, h = 1 ms): "
                                                         "bounded transient, exponential decay, no floor",
                                                    show_floor=False),
        "paper_figure": plot_paper_figure({f"paper's controller ({backend})": unicycle_result,
                                           f"smooth_smc ({smooth_result.meta['backend']})": smooth_result}),
    }
    t0 = lap("figures", t0)
    report = {
        "systems": {"spacecraft": [to_jsonable(c) for c in sc_cases],
                    "unicycle": [to_jsonable(uc), to_jsonable(us)]},
        "broken_controller_check": to_jsonable(broken),
        "kinematic_checker": to_jsonable(checker),
        "gain_sweep": {"spacecraft": {k: to_jsonable(s) for k, s in sweeps.items()}, "unicycle": to_jsonable(usweep)},
        "paper_scenario": {"summary": paper_summary, "t_end": float(tt[-1]), "pose_error_fro_final": float(pe[-1]),
                           "backend": backend},
        "meta": {"quick": quick, "wall_time_s": None, "timing_s": timing,
                 "notes": "W-rates and state-rates are kept apart: state rate = ½ W-rate (W quadratic near e)."},
    }
    summary = summary_markdown([dict(c, system="spacecraft") for c in sc_cases + [broken]]
                               + [dict(c, system="unicycle", label=f"unicycle ({c.get('kind')})") for c in (uc, us)],
                               title="geosmc Lyapunov-rate analysis")
    md = report_markdown(sc_cases, uc, paper_summary, usweep)
    md += "\n" + smooth_markdown(us, costs)
    md += "\n" + checker_markdown(checker)
    md += ("\n## Broken controller (gradient sign −1)\n\n"
           f"diag(1,2,3)·10, λ = 0.01, k_s = 0.02: measured {broken['measured_rate']:.4g}, bound "
           f"{broken['bound_state_rate']:.4g} → **{broken['verdict']}** (the check detects the break).\n")
    wall = time.perf_counter() - t_wall
    report["meta"]["wall_time_s"] = wall
    md += "\n## Timing\n\n" + ", ".join(f"{k} {v:.2f} s" for k, v in timing.items()) + f"; total {wall:.2f} s.\n"
    (out / "report.json").write_text(json.dumps(report, indent=2))
    (out / "report.md").write_text(summary + "\n" + md + "\n## Figures\n\nSee index.html.\n")
    (out / "index.html").write_text(html_page(summary, imgs, md))
    if progress:
        log(f"[report] written to {out} in {time.perf_counter() - t_wall:.1f} s")
    return report
