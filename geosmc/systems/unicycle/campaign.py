"""The unicycle's campaign: its sampler (geosmc.spec.campaign keys ``region``, ``x0``, ``y0``, ``center``, ``radius``,
``theta0``, the gain ranges, ``plant_dispersion``), its metrics and the series of a baseline's raw co-simulation
(geosmc.campaign reaches them through the kit)."""
from __future__ import annotations

import math

import numpy as np

from ...campaign.sampling import Sample, View as _View, rng, sample_gains as _gains, set_input as _set

UNICYCLE_GAINS = ("lambda", "k_s", "k_b", "k_1", "k_2")


def reference_start(data: dict) -> tuple:
    """(x_d(0), y_d(0), θ_d(0)) of a unicycle spec's reference."""
    from .schema import reference

    ref = reference(_View(data))(0.0)
    g = np.asarray(ref.g_d, float)
    return float(g[0, 2]), float(g[1, 2]), math.atan2(g[1, 0], g[0, 0])


def sample(data, camp, seed, index, s: Sample) -> None:
    """Draw run ``index``'s inputs into ``s`` (and ``data``, the run's tables)."""
    ini = data["initial"]
    region = camp["region"]
    gp = rng(seed, index, "position")
    u = gp.uniform(0.0, 1.0, 2)
    if region == "box":
        for k, uk in zip(("x0", "y0"), u):
            if camp[k]:
                lo, hi = camp[k]
                _set(s, "initial", k, float(lo + (hi - lo) * uk))
    elif region == "disc":
        xd, yd, _ = reference_start(data)
        cx, cy = camp["center"] if camp["center"] else (xd, yd)
        r = camp["radius"] * math.sqrt(u[0])
        a = 2.0 * math.pi * u[1]
        _set(s, "initial", "x0", float(cx + r * math.cos(a)))
        _set(s, "initial", "y0", float(cy + r * math.sin(a)))
    if camp["theta0"]:
        lo, hi = camp["theta0"]
        _set(s, "initial", "theta0", float(lo + (hi - lo) * rng(seed, index, "theta0").uniform()))
    x = camp["plant_dispersion"]
    if x > 0:
        up = rng(seed, index, "plant").uniform(-x, x, 3)
        for k, uk in zip(("mu", "J_R", "J_sigma"), up):
            _set(s, "plant", k, float(data["plant"][k] * (1.0 + uk)), column=k)
    _gains(s, camp, UNICYCLE_GAINS, seed, index)
    p = data["plant"]
    if p.get("pose_noise", 0.0) > 0 or p.get("heading_noise", 0.0) > 0:  # each run its own noise sequence
        _set(s, "plant", "noise_seed", int(rng(seed, index, "noise").integers(0, 2**31 - 1)), column="noise_seed")
    for k in ("x0", "y0", "theta0"):
        s.inputs[k] = float(ini[k])
    xd, yd, thd = reference_start(data)
    s.inputs["initial_distance"] = float(math.hypot(ini["x0"] - xd, ini["y0"] - yd))
    s.inputs["initial_heading_error"] = float(math.remainder(ini["theta0"] - thd, 2.0 * math.pi))


# ------------------------------------------------------------------------------------------------ metrics
METRICS = ["final_distance"]  # after the shared metrics (geosmc.campaign.running.metric_names)


def metrics(data: dict, res, t, err, tau, dt, wheel) -> dict:
    """The time at the wheel torque limit (a commanded |τᵢ| ≥ tau_max is applied as ±tau_max, held over
    [t_j, t_j+1)) and the final distance to the reference (m)."""
    tmax = data["plant"].get("tau_max", 0.0)
    sat = (np.max(np.abs(tau[:-1]), axis=1) >= tmax) if tmax > 0 else None
    return {"saturation_time": float(np.sum(dt[sat])) if sat is not None else 0.0,
            "final_distance": float(math.hypot(res["x"][-1] - res["x_d"][-1], res["y"][-1] - res["y_d"][-1]))}


def result(raw, model: str):
    """The series the campaign's metrics read from a baseline's raw co-simulation record (the definitions of
    geosmc.cosim.unicycle_fmu: the error of the plant's true pose, not of the measured one)."""
    from ...cosim.loops import instance_series
    from ...simulate.result import SimulationResult

    def strip(inst):
        return instance_series(raw, inst)

    ctl, plant, ref = strip(model), strip("Unicycle"), strip("Lemniscate")
    err = ctl["pose_error_fro"]
    if any(k.startswith("PoseSensor.") for k in raw.series):  # the controller's is the measured pose's error
        from .plant import pose_error_fro

        err = pose_error_fro(plant["x"], plant["y"], plant["theta"], ref["x_d"], ref["y_d"], ref["theta_d"])
    series = {"pose_error_fro": err, "xi_e_norm": ctl["xi_e_norm"], "tau": ctl["tau"],
              "sigma_dot": plant["sigma_dot"], "x": plant["x"], "y": plant["y"], "x_d": ref["x_d"],
              "y_d": ref["y_d"]}
    return SimulationResult(t=raw.t, series=series, meta=dict(raw.meta))
