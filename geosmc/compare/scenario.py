"""A compare scenario: what every controller runs on, built from a spec resolved by geosmc.spec (the one reading of
the spec format: a dict, a path or a built-in name is validated exactly as ``geosmc simulate`` validates it, with the
same SpecError messages), through the system's spec module (geosmc.spec.spacecraft / geosmc.spec.unicycle:
``system``, ``reference``, ``initial_state``, ``runner_kwargs``), and the controllers it can run.

Two cases. ``nominal``: the spec with its robustness inputs off (the law knows the plant, no disturbance, no sensor
noise, no actuator limit it does not know). ``robust`` (only when the spec sets one): the same scenario with them
on. The robustness inputs are the runner keyword arguments of the spec module's ``runner_kwargs`` that its
``ROBUSTNESS_INPUTS`` names (the spacecraft's ``environment(spec)``, ``sensor(spec)`` and ``controller.J``; the
unicycle's ``tau_max``, the plant's wheel torque limit, and ``sensor(spec)``, the PoseSensor); a system whose spec
module gives them is compared in both cases without a change here. The spacecraft's plant.tau_max is not one: its
controllers know the limit and saturate at it (``Scenario.tau_max``) in both cases; the unicycle's is, and its
controllers are built without a limit (``Scenario.tau_max`` = 0). run.backend is ignored: compare's own
``backend`` argument selects Python or FMU.
"""
from __future__ import annotations

import copy
from dataclasses import dataclass, field, replace


from ..spec.fields import SpecError


def _kit(kind: str):
    from ..systems import kit

    return kit.get(kind)


def __getattr__(name):
    if name == "ROBUSTNESS_INPUTS":  # system kind -> {runner key -> its value when off} (each kit's robustness_off)
        from ..systems import kit

        return {k.name: dict(k.robustness_off) for k in kit.kits()}
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


# robustness inputs that Scenario.robust() applies itself (the law's model), not passed to the runner
MODEL_INPUTS = ("J_model",)
CASES = ("nominal", "robust")


def load_spec(spec) -> dict:
    """The resolved spec tables of ``spec`` (geosmc.spec.load_spec; a Spec as is).

    Parameters
    ----------
    spec : Spec, dict, path or str
        A loaded spec, a dict of tables, a TOML path or a built-in name.

    Returns
    -------
    dict
        Table name -> table.

    Raises
    ------
    SpecError
        The spec is invalid (the message names the key).
    """
    return _resolve(spec).data


def _resolve(spec):
    from ..spec import Spec
    from ..spec import load_spec as load

    if isinstance(spec, Spec):
        return spec
    if hasattr(spec, "data") and isinstance(spec.data, dict):  # a Spec-like object
        return load(spec.data)
    return load(spec if isinstance(spec, dict) else str(spec))


@dataclass
class Scenario:
    """What every controller of a comparison runs on (one case of one spec).

    Parameters
    ----------
    name : str
        The label of the comparison.
    kind : str
        The system kind (geosmc.systems.kit).
    system : ReducedSystem
        The controllers' model of the plant (what they are built and tuned on).
    reference : callable
        t -> Reference.
    x0 : InitialState
        The initial state.
    t_end, h, h_int : float
        Horizon, communication step and the plant's internal step (s).
    n_out : int
        Rows of each run's record.
    tau_max : float
        The torque limit the controllers know and saturate at (N m, 0 = none; the unicycle's is 0).
    phi_dot_max : float
        The wheel-speed limit (rad/s, 0 = none).
    geometric : dict
        The geometric law's gains from ``[controller]``.
    spec : dict
        The resolved spec tables (the FMU backend runs them).
    robustness : dict
        The spec's robustness inputs that are on (``SystemKit.robustness``; {} = no robust case).
    case : {"nominal", "robust"}
        Which case this is.
    plant : ReducedSystem, optional
        The true plant when it differs from ``system`` (robust case with a model mismatch).
    model : ReducedSystem, optional
        The controllers' model in the robust case when the spec sets one (controller.J).
    """
    name: str
    kind: str  # the system kind (geosmc.systems.kit)
    system: object  # the controllers' model of the plant (what they are built and tuned on)
    reference: object
    x0: object
    t_end: float
    h: float
    h_int: float
    n_out: int
    tau_max: float  # N m, the torque limit the controllers know and saturate at (0 = none; the unicycle's is 0)
    phi_dot_max: float
    geometric: dict  # the geometric law's gains from [controller]
    spec: dict = field(default_factory=dict)
    # the spec's robustness inputs that are on (ROBUSTNESS_INPUTS keys; {} = none set, no robust case)
    robustness: dict = field(default_factory=dict)
    case: str = "nominal"
    plant: object = None  # the true plant when it differs from ``system`` (robust case with a model mismatch)
    model: object = None  # the controllers' model in the robust case when the spec sets one (controller.J)

    @property
    def inputs(self) -> dict:
        """The robustness inputs in force in this case ({} for the nominal case)."""
        return dict(self.robustness) if self.case == "robust" else {}

    def robust(self) -> "Scenario":
        """The robust case: the controllers' model is controller.J (when set) and the plant the spec's plant."""
        if not self.robustness:
            raise ValueError(f"{self.name}: the spec sets no robustness input (no robust case)")
        if self.model is None:
            return replace(self, case="robust")
        return replace(self, case="robust", system=self.model, plant=self.system, model=None)

    def design(self) -> "Scenario":
        """What the controllers of this case are tuned on: its model, no robustness input (= self for nominal)."""
        return replace(self, case="nominal", plant=None)

    def actuator(self):
        return _kit(self.kind).actuator_of(self.tau_max, self.phi_dot_max)

    def torque_limit(self) -> float:
        """The limit (N m) the applied torque is held to in this case: the plant's wheel torque limit when it is a
        robustness input in force (the unicycle's plant.tau_max), else the one the controllers know (0 = none)."""
        return float(self.inputs.get("tau_max", 0.0)) or self.tau_max

    def simulate_kwargs(self, law) -> dict:
        """geosmc.simulate keyword arguments of this case's robustness inputs for ``law`` (geosmc.scenarios.twins
        ROBUSTNESS: the same objects ``geosmc simulate`` uses; an ``actuator`` among them replaces the nominal one);
        {} for the nominal case."""
        inputs = self.inputs
        if not inputs:
            return {}
        plant = law.system if self.plant is None else self.plant
        return _kit(self.kind).robustness_kwargs(plant, law.system, self.h,
                                                 **{k: v for k, v in inputs.items() if k not in MODEL_INPUTS})

    def applied_actuator(self, law):
        """The actuator in force in this case for ``law`` (commanded → applied torque; None = the command): the
        nominal one, or the one a robustness input brings (the unicycle's wheel torque limit)."""
        return {"actuator": self.actuator(), **self.simulate_kwargs(law)}["actuator"]


def robustness_inputs(spec) -> dict:
    """The robustness inputs the spec sets: the ROBUSTNESS_INPUTS entries of its spec module's runner_kwargs that
    are not off."""
    return _kit(spec.kind).robustness(spec)


def build_scenario(spec, name: str | None = None) -> Scenario:
    """The nominal Scenario of a spec, its robustness inputs in ``robustness``.

    ``Scenario.robust()`` is the robust case.

    Parameters
    ----------
    spec : Spec, dict, path or str
        A loaded spec, a dict of tables, a TOML path or a built-in name; ``controller.kind`` must be
        ``"geometric_smc"`` (compare takes the geometric law's gains from it).
    name : str, optional
        The label (default: the spec's name).

    Returns
    -------
    Scenario

    Raises
    ------
    SpecError
        An invalid spec, or another controller kind.
    """
    from ..spec import Spec

    label = name or (spec.name if isinstance(spec, Spec) else "scenario" if isinstance(spec, dict) else None)
    s = _resolve(spec)
    label = label or s.name
    c, run, plant = s["controller"], s["run"], s["plant"]
    if c["kind"] != "geometric_smc":
        raise SpecError(f"controller.kind: compare takes the geometric law's gains from the spec (kind = "
                        f"\"geometric_smc\"), got {c['kind']!r}")
    kit = _kit(s.kind)
    b = kit.build(s)
    geometric = {k: v for k, v in c.items() if k not in ("kind", "J")}  # J: the law's model, see Scenario.robust
    model = kit.controller_model(s)
    # a limit the controllers know (the spacecraft's); a plant-side one (the unicycle's) is a robustness input
    known_tau_max = kit.known_torque_limit(plant)
    return Scenario(label, s.kind, b.plant, b.reference, b.initial, run["t_end"], run["h"],
                    run["h_int"], run["n_out"], known_tau_max, plant.get("phi_dot_max", 0.0), geometric,
                    copy.deepcopy(s.data), robustness_inputs(s), model=model)


def default_controllers(kind: str) -> tuple:
    """The controllers of a system, in table order (its kit's ``baselines``)."""
    return tuple(_kit(kind).baselines)


GAIN_RULES = ("rate", "peak")


def linear_budget(law, kit, sc: Scenario | None = None) -> tuple[float, float]:
    """compare's default decay-rate budget (α, β) (1/s) of a geometric ``law`` (SystemKit.compare_law → None): the
    slowest and fastest −Re of the poles of its loop linearized at the identity in ``kit``'s chart
    (geosmc.baselines.linear, along the kit's ``linearization_speed``), else — no Jacobian there, or a pole not in
    the left half-plane — the law's λ, k_s.

    Parameters
    ----------
    law : SlidingModeTracking
        The geometric law (its ``gains``: ``lambda_``, ``k_s``).
    kit : SystemKit
        The law's system kit.
    sc : Scenario, optional
        The scenario (the kit's linearization speed reads it).

    Returns
    -------
    tuple of float
        (α, β), 1/s.
    """
    import numpy as np

    from ..baselines.linear import jacobian

    j = jacobian(law, nu=kit.linearization_speed(sc), kit=kit)
    if j["smooth"]:
        rates = -np.asarray(j["poles"]).real
        if np.all(np.isfinite(rates)) and np.all(rates > 0):
            return float(np.min(rates)), float(np.max(rates))
    return float(law.gains.lambda_), float(law.gains.k_s)


def make_controllers(sc: Scenario, names=None, gain_rule: str = "rate") -> dict:
    """The laws of a comparison, the baselines' gains from the matching rule (geosmc.baselines.gains).

    Parameters
    ----------
    sc : Scenario
        The scenario (the baselines are built on ``sc.system``, the controllers' model).
    names : sequence of str, optional
        Which controllers (default: all of the system's, its kit's ``baselines``).
    gain_rule : {"rate", "peak"}
        "rate": the same local decay rates; "peak": the same peak torque on this scenario
        (geosmc.baselines.gains.PEAK_RULE).

    Returns
    -------
    dict
        Name -> law.

    Raises
    ------
    ValueError
        An unknown rule, or a controller not available for the system, or duplicates.
    """
    if gain_rule not in GAIN_RULES:
        raise ValueError(f"gain_rule: must be one of {', '.join(GAIN_RULES)}, got {gain_rule!r}")
    from ..baselines import gains as rule

    kit = _kit(sc.kind)
    allowed = default_controllers(sc.kind)
    names = list(allowed if names is None else names)
    bad = [n for n in names if n not in allowed]
    if bad or not names:
        raise ValueError(f"controllers: {bad or names} not available for {sc.kind}; choose from {', '.join(allowed)}")
    if len(set(names)) != len(names):
        raise ValueError(f"controllers: duplicates in {names}")
    geo, alpha, beta, ctx = kit.compare_law(sc.system, sc.geometric, sc.tau_max, sc)
    if alpha is None or beta is None:  # the kit asks for the default budget
        alpha, beta = linear_budget(geo, kit, sc)
    family = {n: (lambda a, make=make: make(sc.system, a, beta, sc.tau_max, ctx))
              for n, make in kit.baselines.items() if make is not None}
    geo.name = "geometric_smc"
    matched = {n for n, make in kit.baselines.items()
               if make is not None and getattr(make, "matched", True)}  # SystemKit.own_gains: not tuned
    out = {}
    if gain_rule == "peak" and matched.intersection(names):
        from .run import peak_torque

        window = kit.peak_window(sc.t_end)
        target = peak_torque(sc, geo, window)
    for n in names:
        if n not in family:
            out[n] = geo
        elif gain_rule == "rate" or n not in matched:
            out[n] = family[n](alpha)
        else:
            try:
                a = rule.match_peak(family[n], alpha, target, lambda law: peak_torque(sc, law, window))
            except ValueError as e:
                raise ValueError(f"{n}: {e}") from None
            out[n] = family[n](a)
            out[n].peak_window_s = window
    return out


def gains_dict(law) -> dict:
    gn = law.gains
    if hasattr(gn, "as_dict"):
        return gn.as_dict()
    d = {"lambda": gn.lambda_, "k_s": gn.k_s, "tau_max": gn.tau_max}
    for k in ("k_i", "integral_limit"):  # the integral law's (IntegralSlidingModeGains)
        if hasattr(gn, k):
            d[k] = getattr(gn, k)
    kin = getattr(law, "kin", None)
    for k in ("k_b", "k_1", "k_2"):
        if hasattr(kin, k):
            d[k] = getattr(kin, k)
    return d
