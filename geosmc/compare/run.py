"""compare(scenario, controllers, out_dir): every controller on one scenario (Python sampled-data simulator or FMU
co-simulation), nominal and — when the spec sets robustness inputs — robust, metrics, linearized poles, compare.csv,
compare.json (metadata: the robustness inputs, gains, rule) and a self-contained compare.html."""
from __future__ import annotations

import csv
import json
import math
import time
from pathlib import Path

import numpy as np

from ..simulate.simulator import simulate
from .metrics import metrics
from .scenario import CASES, Scenario, build_scenario, gains_dict, make_controllers

CSV_COLUMNS = ("controller", "settling_time_0.001_s", "settling_time_1e-06_s", "rms_error_after_settling",
               "peak_tau_Nm", "integral_tau2_N2m2s", "peak_wheel_speed_rad_s", "time_in_saturation_s",
               "chattering_Nm_per_s", "final_pose_error", "slowest_linear_rate_per_s", "linear_poles", "wall_time_s",
               "gains", "case")


class StepLog:
    """Wraps a law and logs (τ, ṙ, e) of every call. geosmc.simulate's sampled-data loop calls the law exactly once
    per step, in order, before ``record`` re-evaluates it at the output points: the first n_steps entries are the
    per-step commands."""

    def __init__(self, law):
        self.law, self.system, self.gains = law, law.system, law.gains
        self.tau, self.rdot, self.err, self.g_d = [], [], [], []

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
        self.g_d.append(np.array(ref.g_d, float))
        return tau, d

    def __call__(self, g, r, rdot, p, ref):
        return self.evaluate(g, r, rdot, p, ref)[0]


class TruthLog:
    """Wraps a measurement (sensor noise, ``ClosedLoop``'s ``measurement``) and records the true pose g of the plant at
    every control evaluation, in the order of StepLog's entries: with noise the law's own pose_error_fro is that of
    the measured pose, the metrics need ‖I − g_d⁻¹g‖_F of the true one."""

    def __init__(self, measurement):
        self.measurement, self.g = measurement, []

    def __call__(self, t, plant, law_system, g, r, rdot, p):
        self.g.append(np.array(g, float))
        return self.measurement(t, plant, law_system, g, r, rdot, p)



def _kit(kind: str):
    from ..systems import kit

    return kit.get(kind)

def true_errors(group, g_d, g) -> np.ndarray:
    """‖I − g_d⁻¹g‖_F for paired sequences of reference and true poses."""
    out = []
    for a, b in zip(g_d, g):
        M = group.matrix(group.multiply(group.inverse(a), b))
        out.append(float(np.linalg.norm(np.eye(M.shape[0]) - M)))
    return np.array(out)


def peak_torque(sc: Scenario, law, t_end: float) -> float:
    """Peak applied ‖τ‖ of ``law`` on ``sc`` over [0, t_end] (output thinned to 2 rows: only the step log is used)."""
    import copy

    s = copy.copy(sc)
    s.n_out = 2
    return run_one(s, law, t_end)["metrics"]["peak_tau_Nm"]


def run_one(sc: Scenario, law, t_end: float | None = None) -> dict:
    """Simulate one controller on a scenario (its case's robustness inputs on: ``Scenario.simulate_kwargs``).

    With sensor noise the metrics and the result's ``pose_error_fro`` are the true error (TruthLog), not what the law
    measured.

    Parameters
    ----------
    sc : Scenario
        The scenario (one case of compare).
    law : callable
        The controller (the geometric law or a baseline).
    t_end : float, optional
        Horizon, s (default the scenario's).

    Returns
    -------
    dict
        ``result``, ``metrics``, ``wall_time_s``, ``case``, ``steps`` (per step t_k: ``t``, ``tau`` commanded,
        ``err``).
    """
    t_end = sc.t_end if t_end is None else t_end
    n_steps = int(round(t_end / sc.h))
    logged = StepLog(law)
    kw = {"actuator": sc.actuator(), **sc.simulate_kwargs(law)}  # a robustness input may bring its own actuator
    act = kw.pop("actuator")
    truth = None
    if kw.get("measurement") is not None:
        truth = kw["measurement"] = TruthLog(kw["measurement"])
    w0 = time.perf_counter()
    res = simulate(logged, sc.reference, sc.x0, t_end, n_out=sc.n_out, sample_time=sc.h, actuator=act,
                   plant_integrator="rk4", substep=sc.h_int, **kw)
    wall = time.perf_counter() - w0
    tau_cmd = np.array(logged.tau[:n_steps])
    rdot = np.array(logged.rdot[:n_steps])
    tau_app = tau_cmd if act is None else np.array([act(a, b) for a, b in zip(tau_cmd, rdot)])
    t = np.arange(n_steps) * sc.h
    err = logged.err[:n_steps]
    if truth is not None:
        e = true_errors(law.system.group, logged.g_d, truth.g)  # n_steps per-step entries, then record's points
        err = e[:n_steps]
        if e.size - n_steps != res.t.size:
            raise RuntimeError(f"compare: {e.size} control evaluations for {n_steps} steps + {res.t.size} points")
        res.series["pose_error_fro"] = e[n_steps:]
    m = metrics(t, err, tau_cmd, tau_app, rdot, sc.h, sc.torque_limit())
    steps = {"t": t, "tau": tau_cmd, "err": np.asarray(err, float)}
    return {"result": res, "metrics": m, "wall_time_s": wall, "case": sc.case, "steps": steps}


def run_one_fmu(sc: Scenario, law, t_end: float | None = None, fmu_dir=None) -> dict:
    """The same as run_one with the controller, plant and reference as FMUs (geosmc.compare.fmu_backend)."""
    from ..simulate.result import SimulationResult
    from .fmu_backend import run_fmu

    t_end = sc.t_end if t_end is None else t_end
    f = run_fmu(sc, law, t_end, fmu_dir)
    act = sc.applied_actuator(law)  # the plant FMU applies the same limits (its own parameters)
    tau_app = f["tau"] if act is None else np.array([act(a, b) for a, b in zip(f["tau"], f["rdot"])])
    m = metrics(f["t"], f["err"], f["tau"], tau_app, f["rdot"], sc.h, sc.torque_limit())
    stride = max(1, len(f["t"]) // max(sc.n_out - 1, 1))
    sl = slice(None, None, stride)
    series = {"pose_error_fro": f["err"][sl], "tau_norm": np.linalg.norm(f["tau"][sl], axis=1), "tau": f["tau"][sl],
              _kit(sc.kind).shape_rate_series: f["rdot"][sl]}
    xi = f["series"].get(f"{f['controller_fmu']}.xi_e_norm")
    series["xi_e_norm"] = np.asarray(xi)[: len(f["t"])][sl] if xi is not None else np.full(len(f["t"][sl]), np.nan)
    res = SimulationResult(t=f["t"][sl], series=series, meta={"backend": "fmu", "controller_fmu": f["controller_fmu"]})
    steps = {"t": f["t"], "tau": f["tau"], "err": f["err"]}
    return {"result": res, "metrics": m, "wall_time_s": f["wall_time_s"], "case": sc.case, "steps": steps}


def linear_rates(law, nu: float = 0.0, kit=None) -> dict:
    """Poles of the law's closed loop linearized at the identity (unicycle: along a straight line at speed ν), in
    the chart of ``kit`` (the scenario's system kit; geosmc.baselines.linear.kit_field)."""
    from ..baselines.linear import jacobian

    j = jacobian(law, nu=nu, kit=kit)
    return {"poles": j["poles"], "rate": j["rate"], "smooth": j["smooth"], "nu": nu}


def _fmt_poles(poles) -> str:
    poles = np.asarray(poles)
    if np.all(np.isnan(poles.real)):
        return "no Jacobian"
    return " ".join(f"{p.real:.4g}{p.imag:+.3g}j" if abs(p.imag) > 1e-12 else f"{p.real:.4g}" for p in poles)


def compare(scenario, controllers=None, out_dir=None, *, t_end: float | None = None, name: str | None = None,
            gain_rule: str = "rate", backend: str = "python", fmu_dir=None) -> dict:
    """Run the geometric SMC and the baselines on one scenario; write compare.csv, compare.json and compare.html.

    Cases: every controller on the nominal scenario (robustness inputs off), then — when the spec sets robustness
    inputs (``Scenario.robustness``) — every controller again with them on (rows with case = "robust"). The
    controllers of the robust case are tuned on what they know (the nominal scenario with the controller's model:
    controller.J when set; the same laws as the nominal rows otherwise).

    Parameters
    ----------
    scenario : dict or str or Path or Spec or Scenario
        A spec dict, a TOML path, a built-in spec name, a :class:`geosmc.spec.Spec`, or a Scenario.
    controllers : list of str, optional
        Controller names (default: all for the scenario's system).
    out_dir : str or Path, optional
        Where to write the three files (nothing written when None).
    t_end : float, optional
        Horizon, s (default the spec's).
    name : str, optional
        The scenario's name in the outputs.
    gain_rule : {"rate", "peak"}, optional
        "rate": the same local decay rates (default); "peak": the same peak torque (geosmc.baselines.gains).
    backend : {"python", "fmu"}, optional
        "python" (geosmc.simulate, sampled-data) or "fmu" (controller, plant and reference FMUs co-simulated, with
        the AttitudeSensor or PoseSensor FMU when sensor noise is on; the gains are the same, computed in Python).
    fmu_dir : str or Path, optional
        The folder of the built FMUs (backend "fmu").

    Returns
    -------
    dict
        ``scenario``, ``rows`` (one dict per controller and case, the CSV columns), ``runs`` (name -> nominal run),
        ``robust_runs`` (name -> robust run, empty without robustness inputs), ``robustness``, ``gain_rule``,
        ``backend``.
    """
    if backend not in ("python", "fmu"):
        raise ValueError(f"backend: must be 'python' or 'fmu', got {backend!r}")
    sc = scenario if isinstance(scenario, Scenario) else build_scenario(scenario, name)
    if sc.case != "nominal":
        raise ValueError("scenario: pass the nominal Scenario (build_scenario); compare runs its robust case itself")
    cases = [sc] + ([sc.robust()] if sc.robustness else [])
    # gains from the spec's own horizon, whatever t_end is run; the robust case's from its controllers' model
    laws = {"nominal": make_controllers(sc, controllers, gain_rule)}
    if len(cases) > 1:
        rob = cases[1]
        laws["robust"] = laws["nominal"] if rob.plant is None else make_controllers(rob.design(), controllers,
                                                                                     gain_rule)
    nu = _kit(sc.kind).linearization_speed(sc)  # m/s: 0 = linearized with the reference at rest
    if t_end is not None:
        from ..validation import positive

        t_end = positive("t_end", t_end)
        for c in cases:
            c.t_end = t_end
    rows, runs = [], {"nominal": {}, "robust": {}}
    for c in cases:
        for n, law in laws[c.case].items():
            r = run_one(c, law) if backend == "python" else run_one_fmu(c, law, fmu_dir=fmu_dir)
            lin = linear_rates(law, nu, _kit(c.kind))
            r["linear"] = lin
            runs[c.case][n] = r
            row = {"controller": n, **r["metrics"], "slowest_linear_rate_per_s": lin["rate"],
                   "linear_poles": _fmt_poles(lin["poles"]), "wall_time_s": r["wall_time_s"],
                   "gains": json.dumps(gains_dict(law), sort_keys=True), "case": c.case}
            rows.append(row)
    out = {"scenario": sc, "rows": rows, "runs": runs["nominal"], "robust_runs": runs["robust"],
           "robustness": sc.robustness, "gain_rule": gain_rule, "backend": backend}
    if out_dir is not None:
        out_dir = Path(out_dir)
        out_dir.mkdir(parents=True, exist_ok=True)
        write_csv(rows, out_dir / "compare.csv")
        write_json(out, out_dir / "compare.json")
        from .html import write_html

        write_html(out, out_dir / "compare.html")
    return out


def metadata(out) -> dict:
    """What compare.json records besides the rows: scenario, backend, gain rule, the cases run and the robustness
    inputs used by the robust case (SI units, as in the spec: N m, rad/s, N m s, rad, kg m²)."""
    sc = out["scenario"]
    return {"scenario": sc.name, "system": sc.kind, "backend": out["backend"], "gain_rule": out["gain_rule"],
            "t_end_s": sc.t_end, "h_s": sc.h, "h_int_s": sc.h_int,
            "cases": sorted({r["case"] for r in out["rows"]}, key=CASES.index),
            "robustness_inputs": out["robustness"], "spec": sc.spec}


def write_json(out, path) -> None:
    def num(v):
        return None if isinstance(v, float) and not math.isfinite(v) else v

    doc = {**metadata(out), "columns": list(CSV_COLUMNS),
           "rows": [{k: num(r[k]) if not isinstance(r[k], str) else r[k] for k in CSV_COLUMNS} for r in out["rows"]]}
    Path(path).write_text(json.dumps(doc, indent=1, default=float) + "\n")


def write_csv(rows, path) -> None:
    """Write compare's rows as compare.csv (the columns ``CSV_COLUMNS``).

    Parameters
    ----------
    rows : list of dict
        The rows of :func:`compare`.
    path : str or Path
        The CSV file.
    """
    with Path(path).open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(CSV_COLUMNS)
        for r in rows:
            w.writerow([r[c] if isinstance(r[c], str) else repr(float(r[c])) for c in CSV_COLUMNS])


def table_markdown(rows, shape_rate_label: str = "wheel") -> str:
    """The metrics table of compare's rows as Markdown (what the docs' results page shows).

    Parameters
    ----------
    rows : list of dict
        The rows of :func:`compare` (or of compare.json: NaN read back as None shows as —).
    shape_rate_label : str, optional
        What the column ``peak_wheel_speed_rad_s`` is the peak of (the system kit's ``shape_rate_label``: "wheel",
        "joint", "shape"): its header is "peak <label> rad/s".

    Returns
    -------
    str
    """
    cols = [("controller", "controller", None)]
    if any(r.get("case", "nominal") != "nominal" for r in rows):
        cols.append(("case", "case", None))
    cols += [("settling_time_0.001_s", "t_s(1e-3) s", "{:.1f}"),
            ("settling_time_1e-06_s", "t_s(1e-6) s", "{:.1f}"), ("rms_error_after_settling", "RMS e after t_s", "{:.2e}"),
            ("peak_tau_Nm", "peak ‖τ‖ N m", "{:.3g}"), ("integral_tau2_N2m2s", "∫‖τ‖²dt N²m²s", "{:.3g}"),
            ("peak_wheel_speed_rad_s", f"peak {shape_rate_label} rad/s", "{:.4g}"), ("time_in_saturation_s", "t_sat s", "{:.4g}"),
            ("chattering_Nm_per_s", "TV(τ)/s N m/s", "{:.3g}"), ("final_pose_error", "final e", "{:.2e}"),
            ("slowest_linear_rate_per_s", "lin. rate 1/s", "{:.4g}")]
    L = ["| " + " | ".join(c[1] for c in cols) + " |", "|" + "---|" * len(cols)]
    for r in rows:
        cells = []
        for key, _, f in cols:
            v = r[key]
            if f is None:
                cells.append(str(v))
            elif v is None or (isinstance(v, float) and math.isnan(v)):  # NaN (None once read back from JSON)
                cells.append("—")
            else:
                cells.append(f.format(v))
        L.append("| " + " | ".join(cells) + " |")
    return "\n".join(L)
