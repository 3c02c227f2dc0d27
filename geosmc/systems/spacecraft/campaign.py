"""The spacecraft's campaign: its sampler (geosmc.spec.campaign keys ``attitude``, ``Omega0_max``, ``J_dispersion``,
``lambda``, ``k_s``, the disturbance magnitudes), its metrics and the series of a baseline's raw co-simulation
(geosmc.campaign reaches them through the kit)."""
from __future__ import annotations

import math

import numpy as np

from ...campaign.sampling import Sample, View as _View, rng, sample_gains as _gains, set_input as _set

SPACECRAFT_GAINS = ("lambda", "k_s")


def uniform_quaternion(g: np.random.Generator) -> np.ndarray:
    """Haar-uniform on SO(3): a unit quaternion uniform on S³ (normalized Gaussian), scalar part ≥ 0."""
    q = g.standard_normal(4)
    q = q / np.linalg.norm(q)
    return -q if q[0] < 0 else q


def uniform_ball(g: np.random.Generator, radius: float, n: int = 3) -> np.ndarray:
    d = g.standard_normal(n)
    d = d / np.linalg.norm(d)
    return d * radius * g.uniform() ** (1.0 / n)


def reference_R0(data: dict) -> np.ndarray:
    """R_d(0) of a spacecraft spec's reference."""
    from ...references import MultiAxisTracking, RestToRestSlew

    r = data["reference"]
    if r["kind"] == "hold":
        return np.asarray(r["R"], float)
    if r["kind"] == "slew":
        return np.asarray(RestToRestSlew(tuple(r["axis"]), r["angle"], r["t0"], r["T"])(0.0).g_d, float)
    return np.asarray(MultiAxisTracking(tuple(r["amp"]), tuple(r["freq"]))(0.0).g_d, float)


def sample(data, camp, seed, index, s: Sample) -> None:
    """Draw run ``index``'s inputs into ``s`` (and ``data``, the run's tables)."""
    from ...lie import SO3
    from .schema import initial_rotation

    if camp["attitude"] == "uniform":
        q = uniform_quaternion(rng(seed, index, "attitude"))
        data["initial"].pop("rotvec0", None)
        q = q / np.linalg.norm(q)  # what the spec loader does to initial.q0 (so --set reproduces it bitwise)
        _set(s, "initial", "q0", q.tolist(), column="q0")
    else:
        for j, x in enumerate(SO3.to_quaternion(initial_rotation(_View(data)))):
            s.inputs[f"q0_{j}"] = float(x)
    if camp["Omega0_max"] > 0:
        _set(s, "initial", "Omega0", uniform_ball(rng(seed, index, "Omega0"), camp["Omega0_max"]).tolist(),
             column="Omega0")
    else:
        for j, x in enumerate(data["initial"]["Omega0"]):
            s.inputs[f"Omega0_{j}"] = float(x)
    x = camp["J_dispersion"]
    u = rng(seed, index, "J").uniform(-x, x, 3) if x > 0 else np.zeros(3)
    if x > 0:
        d = np.sqrt(1.0 + u)
        scale = np.outer(d, d)  # d_i d_j == d_j d_i exactly: D J D stays exactly symmetric
        if not data["controller"].get("J"):  # the law keeps the nominal inertia: a model mismatch, not a sweep
            _set(s, "controller", "J", [list(r) for r in data["plant"]["J"]])
        _set(s, "plant", "J", (np.asarray(data["plant"]["J"], float) * scale).tolist())
    for j in range(3):
        s.inputs[f"J_scale_{j}"] = float(1.0 + u[j])
    _gains(s, camp, SPACECRAFT_GAINS, seed, index)
    p = data["plant"]
    if p.get("attitude_noise", 0.0) > 0 or p.get("rate_noise", 0.0) > 0:  # each run its own noise sequence
        _set(s, "plant", "noise_seed", int(rng(seed, index, "noise").integers(0, 2**31 - 1)), column="noise_seed")
    R0 = initial_rotation(_View(data))
    Re = reference_R0(data).T @ R0
    s.inputs["initial_angle"] = float(np.linalg.norm(SO3.log(Re)))
    s.inputs["initial_rate"] = float(np.linalg.norm(data["initial"]["Omega0"]))
    _disturbances(camp, seed, index, s)


def _disturbances(camp, seed, index, s: Sample) -> None:
    """The sampled disturbance magnitudes (geosmc.spec.campaign: tau_dist_max, tau_dist_amp_max, friction_coulomb),
    each from its own stream; nothing is drawn or recorded for a quantity that is not sampled."""
    if camp.get("tau_dist_max", 0.0) > 0:  # constant body torque uniform in the ball of radius tau_dist_max, N m
        _set(s, "plant", "tau_dist", uniform_ball(rng(seed, index, "tau_dist"), camp["tau_dist_max"]).tolist(),
             column="tau_dist")
    if camp.get("tau_dist_amp_max", 0.0) > 0:  # harmonic amplitude per axis uniform in [0, max], N m
        a = rng(seed, index, "tau_dist_amp").uniform(0.0, camp["tau_dist_amp_max"], 3)
        _set(s, "plant", "tau_dist_amp", a.tolist(), column="tau_dist_amp")
    if camp.get("friction_coulomb"):  # each wheel's Coulomb friction uniform in [lo, hi], N m
        lo, hi = camp["friction_coulomb"]
        u = rng(seed, index, "friction_coulomb").uniform(0.0, 1.0, 3)
        _set(s, "plant", "friction_coulomb", [float(lo + (hi - lo) * x) for x in u], column="friction_coulomb")


# ------------------------------------------------------------------------------------------------ metrics
METRICS = ["final_angle", "wheel_limit_time"]  # after the shared metrics (geosmc.campaign.running.metric_names)


def metrics(data: dict, res, t, err, tau, dt, wheel) -> dict:
    """The final error angle (rad, from ‖I − R_e‖_F = 2√2 sin(ϑ/2)), the time at the torque limit and at the wheel
    speed limit (s; ZOH over [t_j, t_j+1))."""
    p = data["plant"]
    out = {"final_angle": float(2.0 * math.asin(min(1.0, err[-1] / (2.0 * math.sqrt(2.0)))))}
    sat = (np.max(np.abs(tau[:-1]), axis=1) >= p["tau_max"] * (1 - 1e-12)) if p["tau_max"] > 0 else None
    out["saturation_time"] = float(np.sum(dt[sat])) if sat is not None else 0.0
    lim = (np.max(np.abs(wheel[:-1]), axis=1) >= p["phi_dot_max"]) if p["phi_dot_max"] > 0 else None
    out["wheel_limit_time"] = float(np.sum(dt[lim])) if lim is not None else 0.0
    return out


def result(raw, model: str):
    """The series the campaign's metrics read from a baseline's raw co-simulation record (the definitions of
    geosmc.cosim.spacecraft_fmu: the true attitude's errors)."""
    from ...cosim.loops import instance_series
    from ...simulate.result import SimulationResult

    def strip(inst):
        return instance_series(raw, inst)

    ctl, plant, ref = strip(model), strip("Spacecraft3RW"), strip("AttitudeReference")
    R, Rd = plant["R"].reshape(-1, 3, 3), ref["R_d"].reshape(-1, 3, 3)
    Re = np.einsum("nji,njk->nik", Rd, R)  # R_dᵀ R
    xi_e = plant["Omega"] - np.einsum("nji,nj->ni", Re, ref["Omega_d"])  # Ω − R_eᵀ Ω_d
    series = {"pose_error_fro": np.linalg.norm(np.eye(3) - Re, axis=(1, 2)),
              "xi_e_norm": np.linalg.norm(xi_e, axis=1), "tau": ctl["tau"], "phi_dot": plant["phi_dot"]}
    return SimulationResult(t=raw.t, series=series, meta=dict(raw.meta))
