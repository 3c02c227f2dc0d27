"""The unicycle spec (SE(2) × T², nonholonomic, Section 5.2): schema, validation, spec → run translations.

Tables and keys (SI units):

- ``[plant]`` ``mu`` (kg), ``J_R`` (kg m²), ``J_sigma`` (kg m²), ``rho`` (m), ``d`` (m), all > 0; robustness
  inputs (what the plant has and the controller does not know; 0 = off, the default): ``tau_max`` (N m per wheel,
  ≥ 0: the applied wheel torques are the commands clipped to [−tau_max, tau_max], the Unicycle FMU's parameter),
  ``pose_noise`` (m, ≥ 0: standard deviation of the measured x and y, each), ``heading_noise`` (rad, [0, 10]: of
  the measured θ), ``noise_seed`` (integer in [0, 2³¹ − 1]): the controller reads (x, y, θ) through the PoseSensor
  FMU (seeded, one sample per step h; ``geosmc.systems.unicycle.PoseSensorNoise`` in Python) when a noise is > 0
- ``[controller]`` ``kind = "geometric_smc"`` (the paper's, the default): ``lambda`` (1/s), ``k_s`` (1/s), ``k_b``
  (> 2), ``k_1`` (1/m², weight of ‖z‖²/2 in V_SE(2)), ``k_2`` (weight of β²/2), all > 0 |
  ``"smooth_smc"`` (the same Thm 4.2 law with ``geosmc.kinematic.SE2SmoothController``, not in the paper):
  ``lambda``, ``k_s``, ``smooth_k_1`` (1/m², weight of ‖p_e‖²/2), ``smooth_k_2`` (weight of 1 − cos θ_e),
  ``k_12`` (1/m, weight of y_e sin θ_e), ``c_nu`` (m²), ``c_omega``, all > 0, with k_12² < smooth_k_1 smooth_k_2.
  smooth_k_1, smooth_k_2 are the class's k_1, k_2 (see ``SMOOTH_ARGS``): they weight other terms than the paper's
  k_1, k_2 (default smooth_k_2 = 1.25e-4 against k_2 = 0.1), hence their own names, the same as the FMU's. |
  a baseline, ``"kanayama"`` (``K_x``, ``K_y``, ``K_theta``, ``c_V``), ``"samson"`` (``zeta``, ``b``, ``c_V``),
  with ``lambda``, ``k_s``: each gain derived by compare's rule when absent (geosmc.spec.baselines)
- ``[reference]`` ``kind = "lemniscate"`` (x_d = a_x cos(w_x t), y_d = a_y sin(w_y t): ``a_x`` m, ``w_x`` rad/s,
  ``a_y`` m, ``w_y`` rad/s) | ``"line"``
  (``nu`` m/s > 0, ``theta`` rad) | ``"circle"`` (``nu`` m/s > 0, ``omega`` rad/s)
- ``[initial]`` ``x0``, ``y0`` (m), ``theta0`` (rad), ``sigma0`` (2, rad), ``sigma_dot0`` (2, rad/s)
"""
from __future__ import annotations

import inspect
import math

import numpy as np

from ...spec import baselines as _baselines
from ...spec.campaign import DISPERSION, point_or_empty, value_range
from ...spec.common import builtin_tables, check_fmu_kinds, check_kind, check_run
from ...spec.fields import SpecError, choice, array, nonnegative, positive, real, seed31
from ...spec.load import check_table

_PAPER = builtin_tables("unicycle")

PHYSICAL = ("mu", "J_R", "J_sigma", "rho", "d")  # the Unicycle model's (and the controller's) parameters
PLANT = {k: (positive(), _PAPER["plant"][k]) for k in PHYSICAL}
PLANT.update({  # robustness inputs, 0 = off (absent from the paper's spec: its run is unchanged)
    "tau_max": (nonnegative(), _PAPER["plant"].get("tau_max", 0.0)),
    "pose_noise": (nonnegative(), _PAPER["plant"].get("pose_noise", 0.0)),
    "heading_noise": (real(0.0, 10.0), _PAPER["plant"].get("heading_noise", 0.0)),
    "noise_seed": (seed31(), _PAPER["plant"].get("noise_seed", 0)),
})
# the runner_kwargs keys that are robustness inputs (the plant's wheel torque limit and the PoseSensor, which the
# controller does not know) -> their value when off (geosmc.compare's robust case)
ROBUSTNESS_INPUTS = {"tau_max": 0.0, "sensor": None}
# compare.html: the units of the robustness inputs' keys, and what they are
ROBUSTNESS_UNITS = {"tau_max": "N m per wheel", "sigma_p": "m", "sigma_theta": "rad"}
ROBUSTNESS_NOTE = ("sensor is the PoseSensor FMU's noise on x, y, θ, tau_max the plant's wheel torque limit, which "
                   "no unicycle controller knows")
# spec key (= UnicycleSMC FMU parameter) -> SE2SmoothController argument
SMOOTH_ARGS = {"smooth_k_1": "k_1", "smooth_k_2": "k_2", "k_12": "k_12", "c_nu": "c_nu", "c_omega": "c_omega"}


def _smooth_defaults() -> dict:
    """SE2SmoothController's own defaults (one source of truth), under the spec's names."""
    from ...kinematic import SE2SmoothController

    sig = inspect.signature(SE2SmoothController.__init__).parameters
    return {key: float(sig[arg].default) for key, arg in SMOOTH_ARGS.items()}


_SMOOTH = _smooth_defaults()
# the baselines (``kanayama``, ``samson`` of this folder; Kanayama et al. 1990: v = v_r cos θ_e + K_x x_e, ω = ω_r +
# v_r(K_y y_e + K_θ sin θ_e); De Luca, Oriolo & Samson 1998 §4: ζ, b): K_x (1/s), K_y (1/m²), K_theta (1/m), zeta, b
# (1/m²), all > 0, c_V (N/m, ≥ 0); their inner-loop rate is the spec's k_s (the FMUs' parameter k_s, the gains'
# k_s_inner)
BASELINES = {
    "kanayama": _baselines.BaselineKind("UnicycleKanayama", {
        "K_x": (positive(), None), "K_y": (positive(), None), "K_theta": (positive(), None),
        "c_V": (nonnegative(), None)}, renamed_gains={"k_s": "k_s_inner"}),
    "samson": _baselines.BaselineKind("UnicycleSamson", {
        "zeta": (positive(), None), "b": (positive(), None), "c_V": (nonnegative(), None)},
        renamed_gains={"k_s": "k_s_inner"}),
}
CONTROLLERS = {
    "geometric_smc": {
        "lambda": (positive(), _PAPER["controller"]["lambda"]),
        "k_s": (positive(), _PAPER["controller"]["k_s"]),
        "k_b": (real(2.0, lo_open=True), _PAPER["controller"]["k_b"]),  # Appendix B needs k_b > 2
        "k_1": (positive(), _PAPER["controller"]["k_1"]),
        "k_2": (positive(), _PAPER["controller"]["k_2"]),
    },
    "smooth_smc": {
        "lambda": (positive(), _PAPER["controller"]["lambda"]),
        "k_s": (positive(), _PAPER["controller"]["k_s"]),
        **{k: (positive(), v) for k, v in _SMOOTH.items()},
    },
    # the baselines (BASELINES: their gains, or compare's rule from lambda, k_s)
    **_baselines.schemas(BASELINES, {"lambda": (positive(), _PAPER["controller"]["lambda"]),
                                     "k_s": (positive(), _PAPER["controller"]["k_s"])}),
}
# controller.kind -> value of the UnicycleSMC FMU's Integer parameter ``kinematic``
FMU_KINEMATIC = {"geometric_smc": 1, "smooth_smc": 2}
REFERENCES = {
    "lemniscate": {k: (positive(), _PAPER["reference"][k]) for k in ("a_x", "w_x", "a_y", "w_y")},
    "line": {"nu": (positive(), 0.1), "theta": (real(), 0.0)},
    "circle": {"nu": (positive(), 0.1), "omega": (real(), 0.1)},
}
INITIAL = {
    "x0": (real(), _PAPER["initial"]["x0"]),
    "y0": (real(), _PAPER["initial"]["y0"]),
    "theta0": (real(), _PAPER["initial"]["theta0"]),
    "sigma0": (array((2,), real()), _PAPER["initial"]["sigma0"]),
    "sigma_dot0": (array((2,), real()), _PAPER["initial"]["sigma_dot0"]),
}
FMU_REFERENCES = ("lemniscate",)
FMU_CONTROLLERS = ("geometric_smc", "smooth_smc", *BASELINES)


def validate(doc: dict) -> dict:
    plant = check_table("plant", doc["plant"], PLANT)
    ckind, cpar = check_kind("controller", doc["controller"], CONTROLLERS, _PAPER["controller"]["kind"])
    if ckind == "smooth_smc" and not cpar["k_12"] ** 2 < cpar["smooth_k_1"] * cpar["smooth_k_2"]:
        raise SpecError(f"controller.k_12: must satisfy k_12² < smooth_k_1 smooth_k_2 = "
                        f"{cpar['smooth_k_1'] * cpar['smooth_k_2']:g} (V positive definite), got k_12 = "
                        f"{cpar['k_12']:g} (k_12² = {cpar['k_12'] ** 2:g})")
    rkind, rpar = check_kind("reference", doc["reference"], REFERENCES, _PAPER["reference"]["kind"])
    initial = check_table("initial", doc["initial"], INITIAL)
    run = check_run(doc["run"], _PAPER["run"])
    if rkind == "lemniscate":
        _check_lemniscate_speed(rpar, run["t_end"])
    check_fmu_kinds(run, rkind, FMU_REFERENCES, ckind, FMU_CONTROLLERS)
    return {"plant": plant, "controller": {"kind": ckind, **cpar}, "reference": {"kind": rkind, **rpar},
            "initial": initial, "run": run}


def _check_lemniscate_speed(r: dict, t_end: float) -> None:
    """ν_d = ‖(ẋ_d, ẏ_d)‖ must stay away from 0 (θ_d = atan2(ẏ_d, ẋ_d) is undefined where it vanishes and
    ω_d = (ẋÿ − ẏẍ)/ν_d² unbounded near it). Sampled every ≤ 1 ms/w: near a zero t*, ν_d ≈ |ν̇_d||t − t*|, so a
    sample falls below 1e-3 of the peak speed."""
    n = max(200001, int(t_end * max(r["w_x"], r["w_y"]) * 1000) + 1)
    if n > _SPEED_SAMPLES_MAX:  # a very long run: one period when w_y/w_x is rational, else in bounded chunks
        return _check_lemniscate_speed_long(r, t_end)
    t = np.linspace(0.0, t_end, n)
    vx = -r["a_x"] * r["w_x"] * np.sin(r["w_x"] * t)  # x_d = a_x cos(w_x t)
    vy = r["a_y"] * r["w_y"] * np.cos(r["w_y"] * t)  # y_d = a_y sin(w_y t)
    nu = np.hypot(vx, vy)
    k = int(np.argmin(nu))
    _speed_verdict(float(nu[k]), float(np.max(nu)), float(t[k]))


_SPEED_SAMPLES_MAX = 2_000_000  # 16 MB per array


def _check_lemniscate_speed_long(r: dict, t_end: float) -> None:
    """The same test in memory bounded by _SPEED_SAMPLES_MAX samples at a time: over one common period when
    w_y/w_x is a ratio of small integers (the speed is then periodic), else over [0, t_end] chunk by chunk."""
    from fractions import Fraction

    q = Fraction(r["w_y"] / r["w_x"]).limit_denominator(1000)
    if abs(q.numerator / q.denominator - r["w_y"] / r["w_x"]) <= 1e-12 * (r["w_y"] / r["w_x"]):
        period = 2 * np.pi * q.denominator / r["w_x"]  # w_x T = 2π q, w_y T = 2π p
        if period < t_end:
            return _check_lemniscate_speed(r, period)
    w = max(r["w_x"], r["w_y"])
    span = (_SPEED_SAMPLES_MAX - 1) / (w * 1000)  # the same density, 1 ms / w
    peak = np.hypot(r["a_x"] * r["w_x"], r["a_y"] * r["w_y"])  # sup ν_d (reached to within the sampling)
    t0 = 0.0
    while t0 < t_end:
        t = np.linspace(t0, min(t_end, t0 + span), _SPEED_SAMPLES_MAX)
        nu = np.hypot(r["a_x"] * r["w_x"] * np.sin(r["w_x"] * t), r["a_y"] * r["w_y"] * np.cos(r["w_y"] * t))
        k = int(np.argmin(nu))
        _speed_verdict(float(nu[k]), peak, float(t[k]))
        t0 += span


def _speed_verdict(nu_min: float, nu_peak: float, t_min: float) -> None:
    if nu_min < 1e-3 * nu_peak:
        raise SpecError(f"reference.w_y: the lemniscate's speed vanishes near t = {t_min:.6g} s (ν_d = {nu_min:.3g} "
                        f"m/s; θ_d undefined there); choose w_x, w_y with sin(w_x t), cos(w_y t) never zero together")


# ------------------------------------------------------------------------------------------ spec → run
def gains(spec) -> dict:
    """The controller's parameters (without ``kind``): those of its kind's table, in the table's order (a baseline:
    the keys it gives; controller_law gives all its gains)."""
    c = spec["controller"]
    return {k: c[k] for k in CONTROLLERS[c["kind"]] if k in c}


def kinematic_controller(kind: str, gains: dict):
    """The SE(2) kinematic controller of controller kind ``kind`` with the spec-named ``gains`` (extra keys such as
    lambda and k_s are ignored here)."""
    from ...kinematic import SE2LogController, SE2SmoothController

    if kind == "geometric_smc":
        return SE2LogController(k_b=gains["k_b"], k_1=gains["k_1"], k_2=gains["k_2"])
    if kind == "smooth_smc":
        return SE2SmoothController(**{arg: gains[key] for key, arg in SMOOTH_ARGS.items()})
    raise SpecError(f"controller.kind: must be one of {', '.join(repr(k) for k in CONTROLLERS)}, got {kind!r}")


def reference(spec):
    """The Python reference object of the spec."""
    from ...references import Circle, Lemniscate, StraightLine

    r = {k: v for k, v in spec["reference"].items() if k != "kind"}
    return {"lemniscate": Lemniscate, "line": StraightLine, "circle": Circle}[spec["reference"]["kind"]](**r)


def system(spec):
    """The plant: ``Unicycle(mu, J_R, J_sigma, rho, d)`` of [plant]."""
    from .plant import Unicycle

    return Unicycle(**plant_parameters(spec))


def initial_state(spec):
    """The simulator's InitialState: pose (x0, y0, θ0) → SE(2), σ(0), σ̇(0) (no momentum: nonholonomic)."""
    from ...lie import SE2
    from ...simulate.simulator import InitialState

    ini = spec["initial"]
    return InitialState(SE2.from_pose(ini["x0"], ini["y0"], ini["theta0"]), np.asarray(ini["sigma0"], float),
                        np.asarray(ini["sigma_dot0"], float), np.zeros(0))


def runner_kwargs(spec) -> dict:
    """The spec as flat runner keywords: the run's t_end, h, n_out and the fields of ``UnicycleProblem`` but
    lemniscate and h_int (``UnicycleProblem.from_spec`` adds those). For a baseline controller.kind: the geometric law's loop with its lambda, k_s (simulate_* swap the controller in)."""
    ini, run = spec["initial"], spec["run"]
    kind = spec["controller"]["kind"]
    if _baselines.is_baseline(kind):
        kind, g = "geometric_smc", {k: spec["controller"][k] for k in ("lambda", "k_s")}
    else:
        g = gains(spec)
    return {"t_end": run["t_end"], "h": run["h"], "gains": g, "controller": kind,
            "n_out": run["n_out"],
            "x0": (ini["x0"], ini["y0"], ini["theta0"]), "params": plant_parameters(spec),
            "sigma0": ini["sigma0"], "sigma_dot0": ini["sigma_dot0"],
            "tau_max": spec["plant"].get("tau_max", 0.0), "sensor": sensor(spec)}


def plant_parameters(spec) -> dict:
    """The physical parameters (``PHYSICAL``: mu, J_R, J_sigma, rho, d) shared by the plant and the controller."""
    return {k: spec["plant"][k] for k in PHYSICAL}


def sensor(spec):
    """The PoseSensor's parameters {seed, sigma_p (m), sigma_theta (rad)} when a noise is on, else None (the
    controller reads the plant's pose directly)."""
    p = spec["plant"]
    if not (p.get("pose_noise", 0.0) > 0 or p.get("heading_noise", 0.0) > 0):
        return None
    return {"seed": p["noise_seed"], "sigma_p": p["pose_noise"], "sigma_theta": p["heading_noise"]}


def simulate_python(spec, **kw):
    """The Python twin (``twin.unicycle_python``) of the spec's problem; a baseline controller.kind runs its law
    (geosmc.route.baselines.controller_law) in the same loop. ``kw``: the runner's keywords on top."""
    from .problem import UnicycleProblem
    from .twin import unicycle_python

    if _baselines.is_baseline(spec["controller"]["kind"]) and "law" not in kw:
        kw["law"] = _route_baselines().controller_law(spec)[0]
    run = spec["run"]
    kw = {"t_end": run["t_end"], "h": run["h"], "n_out": run["n_out"], "reference": reference(spec), **kw}
    return unicycle_python(problem=UnicycleProblem.from_spec(spec), **kw)


def simulate_fmu(spec, fmu_dir, **kw):
    """The FMU loop (``fmu.unicycle_fmu``) of the spec's problem; a baseline controller.kind runs its controller FMU
    in UnicycleSMC's place, same wiring. ``kw``: the runner's keywords on top."""
    from .fmu import unicycle_fmu
    from .problem import UnicycleProblem

    if _baselines.is_baseline(spec["controller"]["kind"]) and "controller_fmu" not in kw:
        kw["controller_fmu"] = _route_baselines().baseline_fmu(spec)
    run = spec["run"]
    kw = {"t_end": run["t_end"], "h": run["h"], "n_out": run["n_out"], **kw}
    return unicycle_fmu(fmu_dir=fmu_dir, problem=UnicycleProblem.from_spec(spec), **kw)


# ------------------------------------------------------------------------------------------ [campaign]
CAMPAIGN = {  # the [campaign] keys (geosmc.spec.campaign: the shared ones and the rules)
    "region": (choice("box", "disc", "fixed"), "box"),
    "x0": (value_range(), []),
    "y0": (value_range(), []),
    "center": (point_or_empty, []),
    "radius": (nonnegative(), 1.0),
    "theta0": (value_range(), [-math.pi, math.pi]),
    "lambda": (value_range(positive()), []),
    "k_s": (value_range(positive()), []),
    "k_b": (value_range(real(2.0, lo_open=True)), []),
    "k_1": (value_range(positive()), []),
    "k_2": (value_range(positive()), []),
    "plant_dispersion": (DISPERSION, 0.0),
}


def check_campaign(out: dict, given: dict, plant: dict | None) -> None:
    """The [campaign] rules across keys: keys of another region are errors when they say something (a resolved
    spec has all)."""
    region = out["region"]
    for k in ("x0", "y0"):
        if out[k] and region != "box":
            raise SpecError(f"campaign.{k}: applies only with campaign.region = \"box\" (got {region!r})")
    if out["center"] and region != "disc":
        raise SpecError(f"campaign.center: applies only with campaign.region = \"disc\" (got {region!r})")
    if "radius" in given and region != "disc" and out["radius"] != CAMPAIGN["radius"][1]:
        raise SpecError(f"campaign.radius: applies only with campaign.region = \"disc\" (got {region!r})")


def _route_baselines():
    """geosmc.route.baselines (the baseline kinds' laws: above the spec package, loaded on first use)."""
    from ...route import baselines

    return baselines
