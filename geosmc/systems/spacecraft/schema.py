"""The spacecraft spec (SO(3) × T³, Section 5.1): schema, validation, and the spec → run translations.

Tables and keys (SI units):

- ``[plant]`` ``J`` (3×3 hub inertia without wheel spin inertia, kg m², SPD), ``Js`` (3, kg m², > 0),
  ``tau_max`` (N m, ≥ 0, 0 = off; the controller saturates its command at it too), ``phi_dot_max`` (rad/s, ≥ 0, 0 = off);
  robustness inputs, 0 = off: ``tau_dist`` (3, N m, constant body torque), ``tau_dist_amp`` (3, N m) and
  ``tau_dist_freq`` (3, rad/s) (harmonic body torque ampᵢ sin(freqᵢ t)), ``orbit_rate`` (rad/s, [0, 1]: gravity
  gradient of a circular orbit), ``friction_coulomb`` (3, N m, ≥ 0), ``friction_viscous`` (3, N m s, ≥ 0) (wheel
  bearings); sensor noise: ``attitude_noise`` (rad) and ``rate_noise`` (rad/s) standard deviations per axis,
  ``noise_seed`` (integer): the controller reads R and Ω through the AttitudeSensor FMU when one is > 0
- ``[controller]`` ``kind = "geometric_smc"``, ``lambda`` (1/s, > 0), ``k_s`` (1/s, > 0), ``J`` (optional: the law's
  model of the hub inertia, SPD; absent = ``plant.J``, another value is a model mismatch) | ``"integral_smc"``
  (the integral law of docs/integral_smc.md, FMU SpacecraftISMC): the same keys plus ``k_i`` (1/s, > 0; absent =
  k_s/4, the critically damped PI reaching law) and ``integral_limit`` (rad, ≥ 0, 0 = no bound: the anti-windup ball
  ‖z‖_N ≤ integral_limit of the integral state z = ∫(ξ_e + λ log R_e) dt) | a baseline,
  ``"mrp_pd"``, ``"mrp_pid"``, ``"quaternion_smc"``: the same keys plus the law's gains (``K``, ``P``, ``K_I``,
  ``integral_limit``; ``k``, ``G``, ``epsilon``), each derived by compare's rule when absent (geosmc.spec.baselines)
- ``[reference]`` ``kind = "slew"`` (``axis``, ``angle`` rad, ``t0`` s, ``T`` s > 0) | ``"track"`` (``amp`` rad,
  ``freq`` rad/s) | ``"hold"`` (``R``, a rotation matrix)
- ``[initial]`` ``q0`` (scalar-first quaternion, nonzero, normalised) or ``rotvec0`` (rad), ``Omega0`` (rad/s),
  ``phi_dot0`` (rad/s)
"""
from __future__ import annotations

import numpy as np

from ...spec import baselines as _baselines
from ...spec.campaign import DISPERSION, value_range
from ...spec.common import builtin_tables, check_fmu_kinds, check_kind, check_run
from ...spec.fields import (SpecError, array, choice, nonnegative, nonzero_vector, positive, psd3, real, rotation3,
                            seed31, spd3)
from ...spec.load import check_table

_SLEW = builtin_tables("spacecraft_slew")
_TRACK = builtin_tables("spacecraft_track")

PLANT = {
    "J": (spd3(), _SLEW["plant"]["J"]),
    "Js": (array((3,), positive()), _SLEW["plant"]["Js"]),
    "tau_max": (nonnegative(), _SLEW["plant"]["tau_max"]),
    "phi_dot_max": (nonnegative(), _SLEW["plant"]["phi_dot_max"]),
    # robustness inputs (what the plant feels and the controller does not know; 0 = off), the FMU's parameters
    "tau_dist": (array((3,), real()), _SLEW["plant"].get("tau_dist", [0.0, 0.0, 0.0])),
    "tau_dist_amp": (array((3,), real()), _SLEW["plant"].get("tau_dist_amp", [0.0, 0.0, 0.0])),
    "tau_dist_freq": (array((3,), real()), _SLEW["plant"].get("tau_dist_freq", [0.0, 0.0, 0.0])),
    "orbit_rate": (real(0.0, 1.0), _SLEW["plant"].get("orbit_rate", 0.0)),
    "friction_coulomb": (array((3,), nonnegative()), _SLEW["plant"].get("friction_coulomb", [0.0, 0.0, 0.0])),
    "friction_viscous": (array((3,), nonnegative()), _SLEW["plant"].get("friction_viscous", [0.0, 0.0, 0.0])),
    # sensor noise (the AttitudeSensor FMU between plant and controller when one is > 0)
    "attitude_noise": (real(0.0, 10.0), _SLEW["plant"].get("attitude_noise", 0.0)),
    "rate_noise": (nonnegative(), _SLEW["plant"].get("rate_noise", 0.0)),
    "noise_seed": (seed31(), _SLEW["plant"].get("noise_seed", 0)),
}
ENVIRONMENT = ("tau_dist", "tau_dist_amp", "tau_dist_freq", "orbit_rate", "friction_coulomb", "friction_viscous")
# the runner_kwargs keys that are robustness inputs (what the controller does not know) -> their value when off
# (geosmc.compare's robust case); plant.tau_max is not one: the controller knows it and saturates at it too
ROBUSTNESS_INPUTS = {"environment": {}, "sensor": None, "J_model": None}
# compare.html: the units of the robustness inputs' keys, and what they are
ROBUSTNESS_UNITS = {"tau_dist": "N m", "tau_dist_amp": "N m", "tau_dist_freq": "rad/s", "orbit_rate": "rad/s",
                    "friction_coulomb": "N m", "friction_viscous": "N m s", "J_model": "kg m²", "sigma_R": "rad",
                    "sigma_Omega": "rad/s"}
ROBUSTNESS_NOTE = ("J_model is the controllers' model of the hub inertia (they are tuned on it), sensor the "
                   "AttitudeSensor FMU's noise on the measured R and Ω")
_RATES = {"lambda": (positive(), _SLEW["controller"]["lambda"]),
          "k_s": (positive(), _SLEW["controller"]["k_s"]),
          # the law's model of the hub inertia (absent = plant.J; another value is a model mismatch)
          "J": (spd3(), None)}
# geometric_smc, integral_smc, then the baselines (geosmc.spec.baselines: their gains, or compare's rule from
# lambda, k_s)
INTEGRAL_KEYS = {"k_i": (positive(), None),  # 1/s; None = k_s/4 (geosmc.control.integral_sliding_mode.default_k_i)
                 "integral_limit": (nonnegative(), 0.1)}  # rad (the largest static offset the integral absorbs)
# the baselines (``mrp_feedback``, ``quaternion_smc`` of this folder; Schaub & Junkins ch. 8 MRP feedback, Eq. 8.104
# integral measure; Crassidis & Markley 1996: s = δω + k δq, ṡ = −G sat(s/ε)): K (N m, > 0), P (3×3 N m s, SPD), K_I
# (3×3 1/s, symmetric PSD), integral_limit (N m s, ≥ 0, 0 = no limit); k (1/s), G (rad/s²), epsilon (rad/s), all > 0
_MRP = {"K": (positive(), None), "P": (spd3(), None)}
BASELINES = {
    "mrp_pd": _baselines.BaselineKind("SpacecraftMRPFeedback", dict(_MRP)),
    "mrp_pid": _baselines.BaselineKind("SpacecraftMRPFeedback", {**_MRP, "K_I": (psd3(), None),
                                                                  "integral_limit": (nonnegative(), None)}),
    "quaternion_smc": _baselines.BaselineKind("SpacecraftQuaternionSMC", {
        "k": (positive(), None), "G": (positive(), None), "epsilon": (positive(), None)}),
}
CONTROLLERS = {"geometric_smc": dict(_RATES), "integral_smc": {**_RATES, **INTEGRAL_KEYS},
               **_baselines.schemas(BASELINES, _RATES)}
REFERENCES = {
    "slew": {k: (chk, _SLEW["reference"][k]) for k, chk in
             (("axis", nonzero_vector(3)), ("angle", real()), ("t0", real()), ("T", positive()))},
    "track": {"amp": (array((3,), real()), _TRACK["reference"]["amp"]),
              "freq": (array((3,), real()), _TRACK["reference"]["freq"])},
    "hold": {"R": (rotation3(), np.eye(3).tolist())},
}
INITIAL = {
    "q0": (nonzero_vector(4), None),
    "rotvec0": (array((3,), real()), None),
    "Omega0": (array((3,), real()), [0.0, 0.0, 0.0]),
    "phi_dot0": (array((3,), real()), [0.0, 0.0, 0.0]),
}
# the reference kinds and controller kinds that exist as FMUs (AttitudeReference; SpacecraftSMC and the baselines'
# BASELINES above)
FMU_REFERENCES = ("slew", "track", "hold")
FMU_CONTROLLERS = ("geometric_smc", "integral_smc", *BASELINES)
INTEGRAL_FMU = "SpacecraftISMC"  # the controller FMU of integral_smc


def validate(doc: dict) -> dict:
    plant = check_table("plant", doc["plant"], PLANT)
    ckind, cpar = check_kind("controller", doc["controller"], CONTROLLERS, _SLEW["controller"]["kind"])
    rkind, rpar = check_kind("reference", doc["reference"], REFERENCES, _SLEW["reference"]["kind"])
    given = doc["initial"]
    if "q0" in given and "rotvec0" in given:
        raise SpecError("initial.rotvec0: give either initial.q0 or initial.rotvec0, not both")
    initial = check_table("initial", given, INITIAL)
    if "q0" not in initial and "rotvec0" not in initial:
        initial = {"q0": [1.0, 0.0, 0.0, 0.0], **initial}
    if "q0" in initial:
        q = np.asarray(initial["q0"])
        initial["q0"] = (q / np.linalg.norm(q)).tolist()
    run = check_run(doc["run"], _SLEW["run"])
    check_fmu_kinds(run, rkind, FMU_REFERENCES, ckind, FMU_CONTROLLERS)
    return {"plant": plant, "controller": {"kind": ckind, **cpar}, "reference": {"kind": rkind, **rpar},
            "initial": initial, "run": run}


# ------------------------------------------------------------------------------------------ spec → run
def initial_rotation(spec) -> np.ndarray:
    from ...lie import SO3

    ini = spec["initial"]
    if "q0" in ini:
        return SO3.from_quaternion(ini["q0"])
    return SO3.exp(np.asarray(ini["rotvec0"], float))


def initial_quaternion(spec) -> list:
    from ...lie import SO3

    ini = spec["initial"]
    return list(ini["q0"]) if "q0" in ini else SO3.to_quaternion(initial_rotation(spec)).tolist()


def system(spec):
    """The plant: ``Spacecraft(plant.J, plant.Js)`` (kg m²)."""
    from .plant import Spacecraft

    p = spec["plant"]
    return Spacecraft(p["J"], p["Js"])


def controller_model(spec):
    """The controller's model of the plant: ``Spacecraft(controller.J, plant.Js)`` when ``controller.J`` is set (a
    model mismatch, a robustness input), else None (the law knows the plant)."""
    from .plant import Spacecraft

    J = spec["controller"].get("J")
    return None if J is None else Spacecraft(J, spec["plant"]["Js"])


def reference(spec):
    """The Python reference object of the spec (hold: ``ConstantAttitude(R)`` exactly; the FMU's form of a hold is
    ``reference_parameters``)."""
    from ...references import ConstantAttitude, MultiAxisTracking, RestToRestSlew

    r = spec["reference"]
    if r["kind"] == "hold":
        return ConstantAttitude(np.asarray(r["R"], float))
    if r["kind"] == "slew":
        return RestToRestSlew(axis=tuple(r["axis"]), angle=r["angle"], t0=r["t0"], T=r["T"])
    return MultiAxisTracking(amp=tuple(r["amp"]), freq=tuple(r["freq"]))


def initial_state(spec, plant=None):
    """The simulator's InitialState: R(0) from q0 / rotvec0, φ(0) = 0, φ̇(0), p(0) = (J + J_φ)Ω(0) + J_φφ̇(0) of
    ``plant`` (default: ``system(spec)``)."""
    from ...simulate.simulator import InitialState

    ini = spec["initial"]
    S = system(spec) if plant is None else plant
    return InitialState(initial_rotation(spec), np.zeros(3), np.asarray(ini["phi_dot0"], float),
                        S.momentum(np.asarray(ini["Omega0"], float), np.asarray(ini["phi_dot0"], float)))


def actuator(spec):
    """The wheels' limits (plant.tau_max, plant.phi_dot_max; 0 = off) as the simulator's actuator callable."""
    from .plant import wheel_actuator

    return wheel_actuator(spec["plant"]["tau_max"], spec["plant"]["phi_dot_max"])


def reference_parameters(spec) -> dict:
    """The reference as the AttitudeReference FMU's parameters (mode 1 slew, 2 track). A hold at R is a slew to R
    that ended before t = 0 (t0 = −1 s, T = 1 s): R_d = exp(angle·axis) and Ω_d = Ω̇_d = 0 exactly."""
    from ...lie import SO3

    ref = spec["reference"]
    track = _TRACK["reference"]
    slew = _SLEW["reference"]
    if ref["kind"] == "slew":
        return {"mode": "slew", "axis": ref["axis"], "angle": ref["angle"], "t0": ref["t0"], "T": ref["T"],
                "amp": track["amp"], "freq": track["freq"]}
    if ref["kind"] == "track":
        return {"mode": "track", "axis": slew["axis"], "angle": slew["angle"], "t0": slew["t0"], "T": slew["T"],
                "amp": ref["amp"], "freq": ref["freq"]}
    w = SO3.log(np.asarray(ref["R"], float))
    angle = float(np.linalg.norm(w))
    axis = (w / angle).tolist() if angle > 0 else [0.0, 0.0, 1.0]
    return {"mode": "slew", "axis": axis, "angle": angle, "t0": -1.0, "T": 1.0,
            "amp": track["amp"], "freq": track["freq"]}


def runner_kwargs(spec) -> dict:
    """The spec as flat runner keywords: the run's t_end, h, n_out and the fields of ``SpacecraftProblem``
    (``SpacecraftProblem.from_spec`` is this without the run settings)."""
    p, c, ini, run = spec["plant"], spec["controller"], spec["initial"], spec["run"]
    ref = reference_parameters(spec)
    return {"mode": ref["mode"], "t_end": run["t_end"], "h": run["h"], "lambda_": c["lambda"], "k_s": c["k_s"],
            "q0": initial_quaternion(spec), "Omega0": ini["Omega0"], "phi_dot0": ini["phi_dot0"],
            "tau_max": p["tau_max"], "phi_dot_max": p["phi_dot_max"], "J": p["J"], "Js": p["Js"],
            "axis": ref["axis"], "angle": ref["angle"], "t0": ref["t0"], "T": ref["T"], "amp": ref["amp"],
            "freq": ref["freq"], "n_out": run["n_out"], "environment": environment(spec),
            "J_model": c.get("J") or None, "sensor": sensor(spec)}


def sensor(spec):
    """The AttitudeSensor's parameters when a noise is on, else None (the controller reads the plant directly)."""
    p = spec["plant"]
    if not (p.get("attitude_noise", 0.0) > 0 or p.get("rate_noise", 0.0) > 0):
        return None
    return {"seed": p["noise_seed"], "sigma_R": p["attitude_noise"], "sigma_Omega": p["rate_noise"]}


def environment(spec) -> dict:
    """The plant's robustness inputs that are on (an empty dict when all are off). tau_dist_freq alone is not an
    input: it is kept only with a nonzero tau_dist_amp (the harmonic torque it times)."""
    p = spec["plant"]
    on = {k: p[k] for k in ENVIRONMENT if k in p and (p[k] if k == "orbit_rate" else any(p[k]))}
    if "tau_dist_amp" not in on:
        on.pop("tau_dist_freq", None)
    return on


def integral_gains(spec):
    """The IntegralSlidingModeGains of an integral_smc spec (k_i absent: k_s/4) and which key came from where."""
    from ...control import IntegralSlidingModeGains
    from ...control.integral_sliding_mode import default_k_i

    c = spec["controller"]
    k_i = c.get("k_i")
    src = {"lambda": "spec", "k_s": "spec", "k_i": "spec" if k_i is not None else "rule", "integral_limit": "spec"}
    g = IntegralSlidingModeGains(c["lambda"], c["k_s"], default_k_i(c["k_s"]) if k_i is None else k_i,
                                 c["integral_limit"], spec["plant"]["tau_max"])
    return g, src


def integral_law(spec, model=None):
    """The integral_smc law on the controller's model of the plant (controller.J when set)."""
    from ...control import IntegralSlidingModeTracking
    from ...kinematic import SO3LogController

    m = model or controller_model(spec) or system(spec)
    return IntegralSlidingModeTracking(m, SO3LogController(), integral_gains(spec)[0])


def integral_fmu_parameters(law) -> tuple[str, dict]:
    """(SpacecraftISMC, its parameters) of an IntegralSlidingModeTracking law on a Spacecraft model."""
    S, g = law.system, law.gains
    return INTEGRAL_FMU, {"J": np.asarray(S.J, float).reshape(9), "Js": list(S.Js), "lambda": g.lambda_,
                          "k_s": g.k_s, "k_i": g.k_i, "integral_limit": g.integral_limit, "tau_max": g.tau_max}


def _special_law(spec):
    """The law a non-default controller.kind brings into the runners (None: geometric_smc, built by them)."""
    kind = spec["controller"]["kind"]
    if _baselines.is_baseline(kind):
        return _route_baselines().controller_law(spec)[0]
    if kind == "integral_smc":
        return integral_law(spec)
    return None


def simulate_python(spec, **kw):
    """The Python twin (``twin.spacecraft_python``) of the spec's problem; a baseline controller.kind runs its law
    (geosmc.route.baselines.controller_law), and integral_smc its law (``integral_law``), in the same loop. ``kw``:
    the runner's keywords on top."""
    from .problem import SpacecraftProblem
    from .twin import spacecraft_python

    if "law" not in kw and (law := _special_law(spec)) is not None:
        kw["law"] = law
    run = spec["run"]
    kw = {"t_end": run["t_end"], "h": run["h"], "n_out": run["n_out"], **kw}
    return spacecraft_python(problem=SpacecraftProblem.from_spec(spec), **kw)


def simulate_fmu(spec, fmu_dir, **kw):
    """The FMU loop (``fmu.spacecraft_fmu``) of the spec's problem; a baseline controller.kind runs its controller
    FMU in SpacecraftSMC's place, same wiring, and integral_smc runs SpacecraftISMC there. ``kw``: the runner's
    keywords on top."""
    from .fmu import spacecraft_fmu
    from .problem import SpacecraftProblem

    kind = spec["controller"]["kind"]
    if _baselines.is_baseline(kind) and "controller_fmu" not in kw:
        kw["controller_fmu"] = _route_baselines().baseline_fmu(spec)
    if kind == "integral_smc" and "controller_fmu" not in kw:
        kw["controller_fmu"] = integral_fmu_parameters(integral_law(spec))
    run = spec["run"]
    kw = {"t_end": run["t_end"], "h": run["h"], "n_out": run["n_out"], **kw}
    return spacecraft_fmu(fmu_dir=fmu_dir, problem=SpacecraftProblem.from_spec(spec), **kw)


def margins(spec, res) -> dict:
    """Peak torque and wheel speed against the spec's limits (margin = 1 − peak/limit; None when the limit is off)."""
    p = spec["plant"]
    tau_peak = float(np.max(np.abs(res["tau"])))
    wheel_peak = float(np.max(np.abs(res["phi_dot"])))
    return {"tau_peak_Nm": tau_peak, "tau_limit_Nm": p["tau_max"],
            "tau_margin": 1 - tau_peak / p["tau_max"] if p["tau_max"] > 0 else None,
            "wheel_speed_peak_rad_s": wheel_peak, "wheel_speed_limit_rad_s": p["phi_dot_max"],
            "wheel_speed_margin": 1 - wheel_peak / p["phi_dot_max"] if p["phi_dot_max"] > 0 else None}


# ------------------------------------------------------------------------------------------ [campaign]
CAMPAIGN = {  # the [campaign] keys (geosmc.spec.campaign: the shared ones and the rules)
    "attitude": (choice("uniform", "fixed"), "uniform"),
    "Omega0_max": (nonnegative(), 0.0),
    "J_dispersion": (DISPERSION, 0.0),
    "lambda": (value_range(positive()), []),
    "k_s": (value_range(positive()), []),
    "tau_dist_max": (nonnegative(), 0.0),
    "tau_dist_amp_max": (nonnegative(), 0.0),
    "friction_coulomb": (value_range(nonnegative()), []),
}


def check_campaign(out: dict, given: dict, plant: dict | None) -> None:
    """The [campaign] rules across keys: a sampled harmonic amplitude needs a frequency."""
    if out["tau_dist_amp_max"] > 0 and plant is not None and not any(plant.get("tau_dist_freq", [])):
        raise SpecError("campaign.tau_dist_amp_max: samples amplitudes of ampᵢ sin(freqᵢ t), but every "
                        "plant.tau_dist_freq is 0 (set plant.tau_dist_freq, rad/s)")


def _route_baselines():
    """geosmc.route.baselines (the baseline kinds' laws: above the spec package, loaded on first use)."""
    from ...route import baselines

    return baselines
