"""Sampling the inputs of one campaign run from (seed, sample index), whatever the number of workers.

Each sampled quantity of sample ``i`` draws from its own stream ``SeedSequence(seed, spawn_key=(i, k))`` (``k``
fixed per quantity, :data:`STREAMS`): sample ``i`` is the same on any worker, in any batch, and the attitudes of a
seed stay the same when another quantity (a gain range, a dispersion) is switched on — two campaigns with the same
seed are paired.

A sample is a :class:`Sample`: its flat inputs (the Parquet columns), the ``--set`` overrides that reproduce it with
``geosmc simulate`` (exact: floats are written with ``repr``), and the resolved spec tables of the run.
"""
from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field

import numpy as np

STREAMS = {"attitude": 0, "Omega0": 1, "J": 2, "gains": 3, "position": 4, "theta0": 5, "plant": 6, "noise": 7}
STREAMS.update({"tau_dist": 8, "tau_dist_amp": 9, "friction_coulomb": 10})  # the spacecraft's disturbance magnitudes
SPACECRAFT_GAINS = ("lambda", "k_s")
UNICYCLE_GAINS = ("lambda", "k_s", "k_b", "k_1", "k_2")


def rng(seed: int, index: int, stream: str) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=(int(index), STREAMS[stream])))


@dataclass
class Sample:
    index: int
    inputs: dict = field(default_factory=dict)      # column -> float (flat)
    overrides: list = field(default_factory=list)   # "table.key=VALUE" reproducing the run with geosmc simulate
    data: dict = field(default_factory=dict)        # the run's spec tables


def _r(v) -> str:
    """A TOML value that parses back to exactly the same floats."""
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_r(x) for x in v) + "]"
    if isinstance(v, (int, np.integer)) and not isinstance(v, bool):
        return str(int(v))
    return repr(float(v))


def sample(spec_data: dict, seed: int, index: int) -> Sample:
    """The inputs of run ``index`` of the campaign described by ``spec_data`` (a resolved spec's tables)."""
    kind = spec_data["system"]["kind"]
    data = copy.deepcopy(spec_data)
    s = Sample(index=int(index), data=data)
    s.inputs["seed"] = int(seed)
    (_spacecraft if kind == "spacecraft" else _unicycle)(data, data["campaign"], seed, index, s)
    return s


def _set(s: Sample, table: str, key: str, value, column=None) -> None:
    s.data[table][key] = value
    s.overrides.append(f"{table}.{key}={_r(value)}")
    if column is not None:
        if isinstance(value, (list, tuple)):
            flat = np.asarray(value, float).reshape(-1)
            for j, x in enumerate(flat):
                s.inputs[f"{column}_{j}"] = float(x)
        elif isinstance(value, (int, np.integer)):
            s.inputs[column] = int(value)
        else:
            s.inputs[column] = float(value)


def _gains(s: Sample, camp: dict, names, seed, index) -> None:
    g = rng(seed, index, "gains")
    u = g.uniform(0.0, 1.0, len(names))  # always drawn: one gain range does not shift another's stream
    for k, uk in zip(names, u):
        if camp.get(k):
            lo, hi = camp[k]
            _set(s, "controller", k, float(lo + (hi - lo) * uk), column=k)
        elif k in s.data["controller"]:  # a gain of this controller kind (smooth_smc has no k_b, k_1, k_2)
            s.inputs[k] = float(s.data["controller"][k])


# ------------------------------------------------------------------------------------------------ spacecraft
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
    from ..references import MultiAxisTracking, RestToRestSlew

    r = data["reference"]
    if r["kind"] == "hold":
        return np.asarray(r["R"], float)
    if r["kind"] == "slew":
        return np.asarray(RestToRestSlew(tuple(r["axis"]), r["angle"], r["t0"], r["T"])(0.0).g_d, float)
    return np.asarray(MultiAxisTracking(tuple(r["amp"]), tuple(r["freq"]))(0.0).g_d, float)


def _spacecraft(data, camp, seed, index, s: Sample) -> None:
    from ..lie import SO3
    from ..spec.spacecraft import initial_rotation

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


class _View:
    """The spec interface (``spec[table]``) over plain tables, for the spec → run translations."""

    def __init__(self, data):
        self.data = data

    def __getitem__(self, table):
        return self.data[table]

    @property
    def kind(self):
        return self.data["system"]["kind"]


# -------------------------------------------------------------------------------------------------- unicycle
def reference_start(data: dict) -> tuple:
    """(x_d(0), y_d(0), θ_d(0)) of a unicycle spec's reference."""
    from ..spec.unicycle import reference

    ref = reference(_View(data))(0.0)
    g = np.asarray(ref.g_d, float)
    return float(g[0, 2]), float(g[1, 2]), math.atan2(g[1, 0], g[0, 0])


def _unicycle(data, camp, seed, index, s: Sample) -> None:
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
