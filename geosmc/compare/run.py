"""compare(scenario, controllers, out_dir): every controller on one scenario (Python sampled-data simulator),
metrics, linearized poles, compare.csv and a self-contained compare.html."""
from __future__ import annotations

import csv
import json
import math
import time
from pathlib import Path

import numpy as np

from ..simulate.simulator import simulate
from .metrics import metrics
from .scenario import Scenario, build_scenario, gains_dict, make_controllers

CSV_COLUMNS = ("controller", "settling_time_0.001_s", "settling_time_1e-06_s", "rms_error_after_settling",
               "peak_tau_Nm", "integral_tau2_N2m2s", "peak_wheel_speed_rad_s", "time_in_saturation_s",
               "chattering_Nm_per_s", "final_pose_error", "slowest_linear_rate_per_s", "linear_poles", "wall_time_s",
               "gains")


class StepLog:
    """Wraps a law and logs (τ, ṙ, e) of every call. geosmc.simulate's sampled-data loop calls the law exactly once
    per step, in order, before ``record`` re-evaluates it at the output points: the first n_steps entries are the
    per-step commands."""

    def __init__(self, law):
        self.law, self.system, self.gains = law, law.system, law.gains
        self.tau, self.rdot, self.err = [], [], []

    def initial_controller_state(self):
        init = getattr(self.law, "initial_controller_state", None)
        return None if init is None else init()

    def update_controller_state(self, state, diag, h):
        return self.law.update_controller_state(state, diag, h)

    def evaluate(self, g, r, rdot, p, ref, *, check: bool = True, **kw):
        tau, d = self.law.evaluate(g, r, rdot, p, ref, check=check, **kw)
        self.tau.append(np.array(tau, float))
        self.rdot.append(np.array(rdot, float))
        self.err.append(d["pose_error_fro"])
        return tau, d

    def __call__(self, g, r, rdot, p, ref):
        return self.evaluate(g, r, rdot, p, ref)[0]


def peak_torque(sc: Scenario, law, t_end: float) -> float:
    """Peak applied ‖τ‖ of ``law`` on ``sc`` over [0, t_end] (output thinned to 2 rows: only the step log is used)."""
    import copy

    s = copy.copy(sc)
    s.n_out = 2
    return run_one(s, law, t_end)["metrics"]["peak_tau_Nm"]


def run_one(sc: Scenario, law, t_end: float | None = None) -> dict:
    """Simulate one controller; returns {"result", "metrics", "wall_time_s"}."""
    t_end = sc.t_end if t_end is None else t_end
    n_steps = int(round(t_end / sc.h))
    logged = StepLog(law)
    act = sc.actuator()
    w0 = time.perf_counter()
    res = simulate(logged, sc.reference, sc.x0, t_end, n_out=sc.n_out, sample_time=sc.h, actuator=act,
                   plant_integrator="rk4", substep=sc.h_int)
    wall = time.perf_counter() - w0
    tau_cmd = np.array(logged.tau[:n_steps])
    rdot = np.array(logged.rdot[:n_steps])
    tau_app = tau_cmd if act is None else np.array([act(a, b) for a, b in zip(tau_cmd, rdot)])
    t = np.arange(n_steps) * sc.h
    m = metrics(t, logged.err[:n_steps], tau_cmd, tau_app, rdot, sc.h, sc.tau_max)
    return {"result": res, "metrics": m, "wall_time_s": wall}


def run_one_fmu(sc: Scenario, law, t_end: float | None = None, fmu_dir=None) -> dict:
    """The same as run_one with the controller, plant and reference as FMUs (geosmc.compare.fmu_backend)."""
    from ..simulate.result import SimulationResult
    from .fmu_backend import DEFAULT_FMU_DIR, run_fmu

    t_end = sc.t_end if t_end is None else t_end
    f = run_fmu(sc, law, t_end, DEFAULT_FMU_DIR if fmu_dir is None else fmu_dir)
    act = sc.actuator()
    tau_app = f["tau"] if act is None else np.array([act(a, b) for a, b in zip(f["tau"], f["rdot"])])
    m = metrics(f["t"], f["err"], f["tau"], tau_app, f["rdot"], sc.h, sc.tau_max)
    stride = max(1, len(f["t"]) // max(sc.n_out - 1, 1))
    sl = slice(None, None, stride)
    series = {"pose_error_fro": f["err"][sl], "tau_norm": np.linalg.norm(f["tau"][sl], axis=1), "tau": f["tau"][sl],
              ("phi_dot" if sc.kind == "spacecraft" else "sigma_dot"): f["rdot"][sl]}
    xi = f["series"].get(f"{f['controller_fmu']}.xi_e_norm")
    series["xi_e_norm"] = np.asarray(xi)[: len(f["t"])][sl] if xi is not None else np.full(len(f["t"][sl]), np.nan)
    res = SimulationResult(t=f["t"][sl], series=series, meta={"backend": "fmu", "controller_fmu": f["controller_fmu"]})
    return {"result": res, "metrics": m, "wall_time_s": f["wall_time_s"]}


def linear_rates(law, nu: float = 0.0) -> dict:
    """Poles of the law's closed loop linearized at the identity (unicycle: along a straight line at speed ν)."""
    from ..baselines.linear import jacobian

    j = jacobian(law, nu=nu)
    return {"poles": j["poles"], "rate": j["rate"], "smooth": j["smooth"], "nu": nu}


def _fmt_poles(poles) -> str:
    poles = np.asarray(poles)
    if np.all(np.isnan(poles.real)):
        return "no Jacobian"
    return " ".join(f"{p.real:.4g}{p.imag:+.3g}j" if abs(p.imag) > 1e-12 else f"{p.real:.4g}" for p in poles)


def compare(scenario, controllers=None, out_dir=None, *, t_end: float | None = None, name: str | None = None,
            gain_rule: str = "rate", backend: str = "python", fmu_dir=None) -> dict:
    """Run ``controllers`` (names; default: all for the scenario's system) on ``scenario`` (a spec dict, a TOML path,
    a built-in spec name, or a Scenario) and write out_dir/compare.csv and out_dir/compare.html (if out_dir is set).
    gain_rule: "rate" (same local decay rates, default) or "peak" (same peak torque), see geosmc.baselines.gains.
    backend: "python" (geosmc.simulate, sampled-data) or "fmu" (controller, plant and reference FMUs co-simulated;
    the gains are the same, computed in Python).
    Returns {"scenario", "rows" (one dict per controller, the CSV columns), "runs" (name -> run dict)}."""
    if backend not in ("python", "fmu"):
        raise ValueError(f"backend: must be 'python' or 'fmu', got {backend!r}")
    sc = scenario if isinstance(scenario, Scenario) else build_scenario(scenario, name)
    laws = make_controllers(sc, controllers, gain_rule)  # gains from the spec's own horizon, whatever t_end is run
    nu = 0.0
    if sc.kind == "unicycle":
        from ..baselines.gains import reference_rms_speed

        nu = reference_rms_speed(sc.reference, sc.t_end)
    if t_end is not None:
        from ..validation import positive

        sc.t_end = positive("t_end", t_end)
    rows, runs = [], {}
    for n, law in laws.items():
        r = run_one(sc, law) if backend == "python" else run_one_fmu(sc, law, fmu_dir=fmu_dir)
        lin = linear_rates(law, nu)
        r["linear"] = lin
        runs[n] = r
        row = {"controller": n, **r["metrics"], "slowest_linear_rate_per_s": lin["rate"],
               "linear_poles": _fmt_poles(lin["poles"]), "wall_time_s": r["wall_time_s"],
               "gains": json.dumps(gains_dict(law), sort_keys=True)}
        rows.append(row)
    out = {"scenario": sc, "rows": rows, "runs": runs, "gain_rule": gain_rule, "backend": backend}
    if out_dir is not None:
        out_dir = Path(out_dir)
        out_dir.mkdir(parents=True, exist_ok=True)
        write_csv(rows, out_dir / "compare.csv")
        from .html import write_html

        write_html(out, out_dir / "compare.html")
    return out


def write_csv(rows, path) -> None:
    with Path(path).open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(CSV_COLUMNS)
        for r in rows:
            w.writerow([r[c] if isinstance(r[c], str) else repr(float(r[c])) for c in CSV_COLUMNS])


def table_markdown(rows) -> str:
    """The metrics table as Markdown (what the README and the note carry)."""
    cols = [("controller", "controller", None), ("settling_time_0.001_s", "t_s(1e-3) s", "{:.1f}"),
            ("settling_time_1e-06_s", "t_s(1e-6) s", "{:.1f}"), ("rms_error_after_settling", "RMS e after t_s", "{:.2e}"),
            ("peak_tau_Nm", "peak ‖τ‖ N m", "{:.3g}"), ("integral_tau2_N2m2s", "∫‖τ‖²dt N²m²s", "{:.3g}"),
            ("peak_wheel_speed_rad_s", "peak wheel rad/s", "{:.4g}"), ("time_in_saturation_s", "t_sat s", "{:.4g}"),
            ("chattering_Nm_per_s", "TV(τ)/s N m/s", "{:.3g}"), ("final_pose_error", "final e", "{:.2e}"),
            ("slowest_linear_rate_per_s", "lin. rate 1/s", "{:.4g}")]
    L = ["| " + " | ".join(c[1] for c in cols) + " |", "|" + "---|" * len(cols)]
    for r in rows:
        cells = []
        for key, _, f in cols:
            v = r[key]
            if f is None:
                cells.append(str(v))
            elif isinstance(v, float) and math.isnan(v):
                cells.append("—")
            else:
                cells.append(f.format(v))
        L.append("| " + " | ".join(cells) + " |")
    return "\n".join(L)
