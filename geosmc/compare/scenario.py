"""A compare scenario from a spec dict (the tables system, plant, controller, reference, initial, run of the built-in
TOML specs in geosmc/specs/), and the controllers it can run.

Public spec keys used here (SI units): system.kind ∈ {spacecraft, unicycle}; plant (spacecraft: J, Js, tau_max,
phi_dot_max; unicycle: mu, J_R, J_sigma, rho, d, optional tau_max); controller (the geometric law's gains: lambda,
k_s, and for the unicycle k_b, k_1, k_2); reference (kind slew: axis, angle, t0, T; track: amp, freq; hold: R; lemniscate:
a_x, w_x, a_y, w_y; line: nu, theta; circle: nu, omega); initial (spacecraft: exactly one of q0 / rotvec0, Omega0,
phi_dot0; unicycle: x0, y0, theta0, sigma0, sigma_dot0); run (t_end, h, h_int, n_out; run.backend is ignored:
compare's own ``backend`` argument selects Python or FMU). A dict is checked here (precise ValueErrors); a path or
built-in name is read and fully validated by geosmc.spec first.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..validation import finite_array, nonnegative, positive


def load_spec(spec) -> dict:
    """The spec tables as a dict: a dict as is, a geosmc.spec.Spec's resolved data, or a TOML path / built-in name
    read and validated by geosmc.spec.load_spec."""
    if isinstance(spec, dict):
        return spec
    if hasattr(spec, "data") and isinstance(spec.data, dict):
        return spec.data
    from ..spec import load_spec as load

    return load(str(spec)).data


def _name(spec, name) -> str:
    if name:
        return name
    if hasattr(spec, "name"):
        return spec.name
    return "scenario" if isinstance(spec, dict) else Path(str(spec)).stem


def _table(spec, name) -> dict:
    t = spec.get(name)
    if not isinstance(t, dict):
        raise ValueError(f"spec: missing table [{name}]")
    return t


def _key(table: dict, tname: str, key: str, default=None):
    if key in table:
        return table[key]
    if default is None:
        raise ValueError(f"spec: missing key {tname}.{key}")
    return default


@dataclass
class Scenario:
    name: str
    kind: str  # "spacecraft" | "unicycle"
    system: object
    reference: object
    x0: object
    t_end: float
    h: float
    h_int: float
    n_out: int
    tau_max: float
    phi_dot_max: float
    geometric: dict  # the geometric law's gains from [controller]
    spec: dict = field(default_factory=dict)

    def actuator(self):
        if self.kind == "spacecraft":
            from ..systems.spacecraft import wheel_actuator

            return wheel_actuator(self.tau_max, self.phi_dot_max)
        if self.tau_max > 0:
            return lambda tau, rdot: np.clip(tau, -self.tau_max, self.tau_max)
        return None


def _reference(ref: dict):
    from ..references import Circle, ConstantAttitude, Lemniscate, MultiAxisTracking, RestToRestSlew, StraightLine

    kind = _key(ref, "reference", "kind")
    try:
        if kind == "hold":
            from ..lie import SO3

            return ConstantAttitude(SO3.validate(finite_array("reference.R", ref["R"], (3, 3)), "reference.R"))
        if kind == "slew":
            return RestToRestSlew(axis=tuple(finite_array("reference.axis", ref["axis"], (3,))),
                                  angle=float(ref["angle"]), t0=float(ref["t0"]), T=positive("reference.T", ref["T"]))
        if kind == "track":
            return MultiAxisTracking(amp=tuple(finite_array("reference.amp", ref["amp"], (3,))),
                                     freq=tuple(finite_array("reference.freq", ref["freq"], (3,))))
        if kind == "lemniscate":
            return Lemniscate(**{k: float(ref[k]) for k in ("a_x", "w_x", "a_y", "w_y")})
        if kind == "line":
            return StraightLine(nu=float(ref["nu"]), theta=float(ref.get("theta", 0.0)))
        if kind == "circle":
            return Circle(nu=float(ref["nu"]), omega=float(ref["omega"]))
    except KeyError as exc:
        raise ValueError(f"spec: missing key reference.{exc.args[0]} for reference kind {kind!r}") from None
    raise ValueError(f"reference.kind: must be one of slew, track, hold, lemniscate, line, circle, got {kind!r}")


def build_scenario(spec, name: str | None = None) -> Scenario:
    """Scenario from a spec dict (or a path / built-in name, see load_spec)."""
    from ..lie import SE2, SO3
    from ..simulate.simulator import InitialState

    label = _name(spec, name)
    spec = load_spec(spec)
    kind = _key(_table(spec, "system"), "system", "kind")
    plant, ctrl, ini, run = (_table(spec, n) for n in ("plant", "controller", "initial", "run"))
    ckind = ctrl.get("kind", "geometric_smc")
    if ckind != "geometric_smc":
        raise ValueError(f"controller.kind: compare takes the geometric law's gains from the spec (kind = "
                         f"\"geometric_smc\"), got {ckind!r}")
    reference = _reference(_table(spec, "reference"))
    t_end = positive("run.t_end", _key(run, "run", "t_end"))
    h = positive("run.h", _key(run, "run", "h"))
    h_int = positive("run.h_int", run.get("h_int", h))
    n_out = int(run.get("n_out", 2001))
    if n_out < 2:
        raise ValueError(f"run.n_out: must be ≥ 2, got {n_out}")
    geometric = {"lambda": positive("controller.lambda", _key(ctrl, "controller", "lambda")),
                 "k_s": positive("controller.k_s", _key(ctrl, "controller", "k_s"))}
    tau_max = nonnegative("plant.tau_max", plant.get("tau_max", 0.0))
    if kind == "spacecraft":
        from ..systems import Spacecraft

        sc = Spacecraft(_key(plant, "plant", "J"), _key(plant, "plant", "Js"))
        phi_dot_max = nonnegative("plant.phi_dot_max", plant.get("phi_dot_max", 0.0))
        has_q, has_r = "q0" in ini, "rotvec0" in ini
        if has_q == has_r:
            raise ValueError("spec: [initial] needs exactly one of q0, rotvec0")
        R0 = (SO3.from_quaternion(finite_array("initial.q0", ini["q0"], (4,))) if has_q
              else SO3.exp(finite_array("initial.rotvec0", ini["rotvec0"], (3,))))
        Om0 = finite_array("initial.Omega0", ini.get("Omega0", [0.0] * 3), (3,))
        pd0 = finite_array("initial.phi_dot0", ini.get("phi_dot0", [0.0] * 3), (3,))
        x0 = InitialState(R0, np.zeros(3), pd0, sc.momentum(Om0, pd0))
        system = sc
    elif kind == "unicycle":
        from ..systems import Unicycle

        system = Unicycle(**{k: _key(plant, "plant", k) for k in ("mu", "J_R", "J_sigma", "rho", "d")})
        phi_dot_max = 0.0
        for k, dflt in (("k_b", 10.0), ("k_1", 0.01), ("k_2", 0.1)):
            geometric[k] = positive(f"controller.{k}", ctrl.get(k, dflt))
        x0 = InitialState(SE2.from_pose(float(_key(ini, "initial", "x0")), float(_key(ini, "initial", "y0")),
                                        float(_key(ini, "initial", "theta0"))),
                          finite_array("initial.sigma0", ini.get("sigma0", [0.0, 0.0]), (2,)),
                          finite_array("initial.sigma_dot0", ini.get("sigma_dot0", [0.0, 0.0]), (2,)), np.zeros(0))
    else:
        raise ValueError(f"system.kind: must be 'spacecraft' or 'unicycle', got {kind!r}")
    return Scenario(label, kind, system, reference, x0, t_end, h, h_int, n_out, tau_max, phi_dot_max, geometric,
                    spec)


def default_controllers(kind: str) -> tuple:
    from ..baselines import SPACECRAFT_CONTROLLERS, UNICYCLE_CONTROLLERS

    return SPACECRAFT_CONTROLLERS if kind == "spacecraft" else UNICYCLE_CONTROLLERS


GAIN_RULES = ("rate", "peak")


def make_controllers(sc: Scenario, names=None, gain_rule: str = "rate") -> dict:
    """name -> law, with the baselines' gains from the matching rule (geosmc.baselines.gains): "rate" (default, the
    same local decay rates) or "peak" (the same peak torque on this scenario, geosmc.baselines.gains.PEAK_RULE)."""
    if gain_rule not in GAIN_RULES:
        raise ValueError(f"gain_rule: must be one of {', '.join(GAIN_RULES)}, got {gain_rule!r}")
    from ..baselines import (KanayamaTracking, MRPFeedback, QuaternionSlidingMode, SamsonTracking)
    from ..baselines import gains as rule
    from ..control import SlidingModeGains, SlidingModeTracking
    from ..kinematic import SE2LogController, SO3LogController

    allowed = default_controllers(sc.kind)
    names = list(allowed if names is None else names)
    bad = [n for n in names if n not in allowed]
    if bad or not names:
        raise ValueError(f"controllers: {bad or names} not available for {sc.kind}; choose from {', '.join(allowed)}")
    if len(set(names)) != len(names):
        raise ValueError(f"controllers: duplicates in {names}")
    g = sc.geometric
    if sc.kind == "spacecraft":
        geo = SlidingModeTracking(sc.system, SO3LogController(), SlidingModeGains(g["lambda"], g["k_s"], sc.tau_max))
        alpha, beta = rule.spacecraft_budget(geo)
        family = {"mrp_pd": lambda a: MRPFeedback(sc.system, rule.mrp_gains(sc.system.J, a, beta, sc.tau_max)),
                  "mrp_pid": lambda a: MRPFeedback(sc.system, rule.mrp_pid_gains(sc.system.J, a, beta, sc.tau_max)),
                  "quaternion_smc": lambda a: QuaternionSlidingMode(
                      sc.system, rule.quaternion_smc_gains(sc.system.J, a, beta, sc.tau_max))}
    else:
        geo = SlidingModeTracking(sc.system, SE2LogController(g["k_b"], g["k_1"], g["k_2"]),
                                  SlidingModeGains(g["lambda"], g["k_s"], sc.tau_max))
        alpha, beta = g["lambda"], g["k_s"]
        nu_bar = rule.reference_rms_speed(sc.reference, sc.t_end)
        family = {"kanayama": lambda a: KanayamaTracking(sc.system, rule.kanayama_gains(a, beta, nu_bar, g["k_1"],
                                                                                        sc.tau_max)),
                  "samson": lambda a: SamsonTracking(sc.system, rule.samson_gains(a, beta, nu_bar, g["k_1"],
                                                                                  sc.tau_max))}
    geo.name = "geometric_smc"
    out = {}
    if gain_rule == "peak" and any(n != "geometric_smc" for n in names):
        from .run import peak_torque

        window = min(sc.t_end, 10.0) if sc.kind == "unicycle" else sc.t_end
        target = peak_torque(sc, geo, window)
    for n in names:
        if n == "geometric_smc":
            out[n] = geo
        elif gain_rule == "rate":
            out[n] = family[n](alpha)
        else:
            a = rule.match_peak(family[n], alpha, target, lambda law: peak_torque(sc, law, window))
            out[n] = family[n](a)
            out[n].peak_window_s = window
    return out


def gains_dict(law) -> dict:
    gn = law.gains
    if hasattr(gn, "as_dict"):
        return gn.as_dict()
    d = {"lambda": gn.lambda_, "k_s": gn.k_s, "tau_max": gn.tau_max}
    kin = getattr(law, "kin", None)
    for k in ("k_b", "k_1", "k_2"):
        if hasattr(kin, k):
            d[k] = getattr(kin, k)
    return d
