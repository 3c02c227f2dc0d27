"""Figures of docs/comparisons.md that no command's own JSON holds (a time in a run, an error over a window, the
integral state of MRP PID), measured on the time series of ``geosmc.compare.compare`` (FMU backend) and written to
``OUT/measure.json``.

``python docs/measure_comparisons.py NAME --out OUT`` runs one measurement; docs/record_results.py runs them as
records (``make results``), stamps their folders, and docs/generate.py renders docs/comparisons.md from them. Each
measurement states its spec, overrides and controllers in the JSON (``inputs``) next to its figures (``values``).
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

SPACECRAFT = ["geometric_smc", "mrp_pd", "quaternion_smc"]
UNICYCLE = ["geometric_smc", "kanayama", "samson"]
D_SLEW = [1e-3, -5e-4, 2e-4]  # N m, the constant body torque of the MRP PID paragraph
WHEEL_MOVING = 1e-2  # rad/s: a wheel faster than this has broken away from the bearing friction


def _compare(spec: str, sets=(), controllers=None, t_end=None, gain_rule="rate"):
    from geosmc.compare import compare
    from geosmc.spec import load_spec

    return compare(load_spec(spec, list(sets)), controllers, None, t_end=t_end, gain_rule=gain_rule, backend="fmu")


def _window(steps, t0, t1):
    t = np.asarray(steps["t"])
    return (t >= t0 - 1e-9) & (t <= t1 + 1e-9)


def _at(steps, key, t):
    i = int(np.argmin(np.abs(np.asarray(steps["t"]) - t)))
    return np.asarray(steps[key])[i]


def _tv_rate(steps, t0, t1):
    """Σ‖Δτ‖₁ / (t1 − t0) over the window: the chattering metric of geosmc.compare.metrics on [t0, t1]."""
    tau = np.asarray(steps["tau"])[_window(steps, t0, t1)]
    return float(np.abs(np.diff(tau, axis=0)).sum() / (t1 - t0))


def _e_at(run, times):
    return {f"{t:g}": float(_at(run["steps"], "err", t)) for t in times}


def slew_zoh() -> dict:
    """The slew's feed-forward error at the spec's h and at h/2: max e over the run per controller."""
    inputs = {"spec": "spacecraft_slew", "controllers": SPACECRAFT, "h": [0.1, 0.05]}
    values = {}
    for h in inputs["h"]:
        out = _compare("spacecraft_slew", [f"run.h={h}", f"run.h_int={h}"], SPACECRAFT)
        values[f"{h:g}"] = {n: {"max_e": float(np.max(r["steps"]["err"]))} for n, r in out["runs"].items()}
    return {"inputs": inputs, "values": values}


def unicycle_transient() -> dict:
    """The unicycle's first second (rate rule): when each law's torque peaks, per wheel and in norm, its forward speed
    ρ(σ̇₁ + σ̇₂)/2 at 0.2 s, the initial position error, and the error band after the transient."""
    from geosmc.compare import build_scenario
    from geosmc.spec import load_spec

    spec = load_spec("unicycle")
    out = _compare("unicycle", (), UNICYCLE)
    rho = float(spec["plant"]["rho"])
    sc = build_scenario("unicycle")
    g0 = np.asarray(sc.reference(0.0).g_d, float)
    x = spec["initial"]
    values = {"initial_position_error_m": float(np.hypot(x["x0"] - g0[0, 2], x["y0"] - g0[1, 2])),
              "rho_m": rho, "controllers": {}}
    for n, r in out["runs"].items():
        st, res = r["steps"], r["result"]
        tn = np.linalg.norm(st["tau"], axis=1)
        wheel = np.abs(st["tau"]).max(axis=1)
        k = int(np.argmin(np.abs(np.asarray(res.t) - 0.2)))
        sd = np.asarray(res.series["sigma_dot"])[k]
        w = _window(st, 20.0, 200.0)
        values["controllers"][n] = {
            "initial_e": float(st["err"][0]),
            "peak_tau_norm_Nm": float(tn.max()), "t_peak_tau_norm_s": float(st["t"][tn.argmax()]),
            "peak_wheel_tau_Nm": float(wheel.max()), "t_peak_wheel_tau_s": float(st["t"][wheel.argmax()]),
            "t_speed_s": float(res.t[k]), "speed_m_s": float(rho * (sd[0] + sd[1]) / 2),
            "e_min_20_200": float(np.min(st["err"][w])), "e_max_20_200": float(np.max(st["err"][w]))}
    return {"inputs": {"spec": "unicycle", "controllers": UNICYCLE}, "values": values}


def unicycle_zoh() -> dict:
    """The unicycle's error floor at h = 1 ms and 0.5 ms (30 s runs): median e and TV(τ)/s over 20–30 s."""
    ctl = ["geometric_smc", "kanayama"]
    inputs = {"spec": "unicycle", "controllers": ctl, "t_end": 30.0, "h": [0.001, 0.0005], "window_s": [20.0, 30.0]}
    values = {}
    for h in inputs["h"]:
        out = _compare("unicycle", [f"run.h={h}", f"run.h_int={h}"], ctl, t_end=inputs["t_end"])
        values[f"{h:g}"] = {n: {"median_e": float(np.median(r["steps"]["err"][_window(r["steps"], 20.0, 30.0)])),
                                "tv_rate_Nm_s": _tv_rate(r["steps"], 20.0, 30.0)} for n, r in out["runs"].items()}
    return {"inputs": inputs, "values": values}


def _int_sigma(sc, law, t_end):
    """MRP PID's K∫σ dt over the run (the controller FMU's ``int_sigma`` output) and the error per step."""
    from geosmc.compare.fmu_backend import DEFAULT_FMU_DIR, run_fmu

    f = run_fmu(sc, law, t_end, DEFAULT_FMU_DIR)
    return _vector(f["series"], "int_sigma"), f


def _vector(series, name):
    """A controller output of the co-simulation's records: ``Model.name[1]`` … (FMI 2.0 elements) as rows."""
    keys = sorted((k for k in series if k.split(".", 1)[-1].split("[")[0] == name),
                  key=lambda k: int(k.rsplit("[", 1)[1].rstrip("]")) if "[" in k else 0)
    if not keys:
        raise KeyError(f"no output {name!r} in the co-simulation's records")
    return np.column_stack([np.asarray(series[k], float) for k in keys])


def mrp_pid() -> dict:
    """MRP PID against MRP PD: the track's wind-up (e at a few times, peak ‖K∫σ dt‖) and the constant torque d on
    the slew (e at 900 and 3600 s, K∫σ dt at the end), with the gains that predict them."""
    from geosmc.compare import build_scenario, make_controllers
    from geosmc.spec import load_spec

    times = [300, 600, 900, 1500, 2100, 2700]
    values: dict = {"track": {}, "slew_dist": {}}
    track = build_scenario(load_spec("spacecraft_track", ["run.t_end=2700"]))
    laws = make_controllers(track, ["mrp_pd", "mrp_pid"])
    for n, law in laws.items():
        I, f = _int_sigma(track, law, 2700.0)
        values["track"][n] = {"e_at": _e_at({"steps": f}, times), "peak_int_sigma_norm_Nms": float(
            np.linalg.norm(I, axis=1).max())}
    sets = [f"plant.tau_dist={json.dumps(D_SLEW)}", "run.t_end=3600"]
    slew = build_scenario(load_spec("spacecraft_slew", sets))
    rob = slew.robust()
    laws = make_controllers(slew, ["mrp_pd", "mrp_pid"])
    for n, law in laws.items():
        I, f = _int_sigma(rob, law, 3600.0)
        theta = _vector(f["series"], "attitude_error")[:, 0]  # ϑ = |log(R_dᵀR)|, rad
        values["slew_dist"][n] = {"theta_at": {f"{t:g}": float(theta[int(round(t / rob.h))]) for t in (900, 3600)},
                                  "int_sigma_end_Nms": I[-1].tolist(),
                                  "gains": {k: np.asarray(v).tolist() for k, v in _gains(law).items()}}
    values["slew_dist_python"] = _slew_dist_python(slew, laws, 3600.0)
    inputs = {"track": {"spec": "spacecraft_track", "sets": ["run.t_end=2700"], "times_s": times},
              "slew_dist": {"spec": "spacecraft_slew", "sets": sets, "d_Nm": D_SLEW}}
    return {"inputs": inputs, "values": values}


def _slew_dist_python(sc, laws, T) -> dict:
    """The same disturbed slew on the Python simulator (the page's snippet): e = |log(R_dᵀR)| at 900 s and T."""
    from geosmc.lie import SO3
    from geosmc.simulate import simulate
    from geosmc.systems.spacecraft import SpacecraftEnvironment

    out = {}
    for n, law in laws.items():
        res = simulate(law, sc.reference, sc.x0, T, n_out=int(T // 900) + 1, sample_time=sc.h, actuator=sc.actuator(),
                       plant_integrator="rk4", substep=sc.h_int,
                       disturbance=SpacecraftEnvironment(sc.system, tau_dist=np.array(D_SLEW)))
        out[n] = {f"{t:g}": float(np.linalg.norm(SO3.log(sc.reference(t).g_d.T @ np.reshape(res["R"][i], (3, 3)))))
                  for i, t in enumerate(res.t) if t in (900.0, T)}
    return out


def _gains(law) -> dict:
    from geosmc.compare.scenario import gains_dict

    return gains_dict(law)


def spacecraft_robust() -> dict:
    """spacecraft_robust's robust rows over time: the error band over the second half, when e first reaches that
    band's lower edge, how long the wheels stay stuck (max |φ̇ᵢ| < WHEEL_MOVING) and their median creep then."""
    from geosmc.compare import build_scenario, make_controllers
    from geosmc.compare.fmu_backend import DEFAULT_FMU_DIR, run_fmu

    sc = build_scenario("spacecraft_robust")
    rob = sc.robust()
    laws = make_controllers(sc if rob.plant is None else rob.design(), SPACECRAFT)
    values = {}
    for n, law in laws.items():
        f = run_fmu(rob, law, rob.t_end, DEFAULT_FMU_DIR)
        t, e = np.asarray(f["t"]), np.asarray(f["err"])
        w = t >= t[-1] / 2
        lo = float(e[w].min())
        wheel = np.abs(np.asarray(f["rdot"])).max(axis=1)
        moving = np.nonzero(wheel > WHEEL_MOVING)[0]
        stuck = wheel[: moving[0]] if moving.size else wheel
        values[n] = {"e_min_second_half": lo, "e_max_second_half": float(e[w].max()),
                     "t_reach_band_s": float(t[np.argmax(e >= lo)]),
                     "t_wheels_stuck_s": float(t[moving[0]]) if moving.size else None,
                     "median_wheel_speed_stuck_rad_s": float(np.median(stuck))}
    return {"inputs": {"spec": "spacecraft_robust", "controllers": SPACECRAFT, "case": "robust",
                       "wheel_moving_rad_s": WHEEL_MOVING}, "values": values}


J_MODEL = "controller.J=[[945,0,0],[0,760,0],[0,0,630]]"


def slew_model() -> dict:
    """The slew with a ±5 % inertia model error alone (controller.J): e at the end of the slew and after."""
    times = [300, 400, 900]
    out = _compare("spacecraft_slew", [J_MODEL], SPACECRAFT)
    values = {n: {"e_at": _e_at(r, times)} for n, r in out["robust_runs"].items()}
    return {"inputs": {"spec": "spacecraft_slew", "sets": [J_MODEL], "case": "robust", "times_s": times},
            "values": values}


NOISE = ["plant.pose_noise=1e-4", "plant.heading_noise=1e-3"]


def unicycle_noise() -> dict:
    """The unicycle under pose noise alone (true error): RMS e over 10–40 s and 100–200 s, peak e after 10 s, and
    TV(τ)/s over 100–200 s."""
    out = _compare("unicycle", NOISE, UNICYCLE)
    values = {}
    for n, r in out["robust_runs"].items():
        st = r["steps"]
        e = np.asarray(st["err"])
        values[n] = {"rms_e_10_40": float(np.sqrt(np.mean(e[_window(st, 10, 40)] ** 2))),
                     "rms_e_100_200": float(np.sqrt(np.mean(e[_window(st, 100, 200)] ** 2))),
                     "peak_e_after_10": float(e[_window(st, 10, 200)].max()),
                     "tv_rate_100_200_Nm_s": _tv_rate(st, 100.0, 200.0)}
    return {"inputs": {"spec": "unicycle", "sets": NOISE, "case": "robust"}, "values": values}


MEASUREMENTS = {"slew_zoh": slew_zoh, "unicycle_transient": unicycle_transient, "unicycle_zoh": unicycle_zoh,
                "mrp_pid": mrp_pid, "spacecraft_robust": spacecraft_robust, "slew_model": slew_model,
                "unicycle_noise": unicycle_noise}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("name", choices=sorted(MEASUREMENTS))
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    doc = {"measurement": a.name, **MEASUREMENTS[a.name]()}
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "measure.json").write_text(json.dumps(doc, indent=1) + "\n")
    print(out / "measure.json")
    return 0


if __name__ == "__main__":
    sys.exit(main())
