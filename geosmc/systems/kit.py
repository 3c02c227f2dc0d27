"""The system kit: everything the rest of geosmc may ask of a system, and the registry that finds the kits.

A system is one folder (``geosmc/systems/<name>/`` for the built-in ones, or a package of its own) holding a
:class:`SystemKit` subclass: its name (``system.kind`` of a spec), its spec schema, how a spec becomes a plant, a law,
a reference and an initial state (:meth:`SystemKit.build`, the only place a law is constructed), how it runs on each
backend, its FMUs (or none), its figures and its analysis hooks. Shared code (spec loading, the runners, compare,
campaign, report, export, the CLI) reaches a system only through :func:`get` and never names one.

Registration, as jaxlie's ``register_lie_group`` and pytest's plugins:

- built-in kits are listed in :data:`BUILTIN` (module path of each kit) and imported on first lookup;
- another installed package adds a system through the entry-point group ``geosmc.systems``::

      [project.entry-points."geosmc.systems"]
      rotor = "my_package.rotor:KIT"

  the entry point's object is a :class:`SystemKit` instance (or a subclass, instantiated without arguments);
- :func:`register` adds a kit at run time (tests, notebooks).

>>> from geosmc.systems import kit
>>> "unicycle" in kit.names() and kit.get("unicycle").name == "unicycle"
True
"""
from __future__ import annotations

import importlib
import importlib.abc  # (already imported by importlib.metadata)
from typing import Any
from dataclasses import dataclass, field
from importlib import metadata

__all__ = ["SystemKit", "Built", "KitError", "KitNotImplemented", "register", "unregister", "discover", "names", "get", "kits",
           "ENTRY_POINT_GROUP", "BUILTIN"]

ENTRY_POINT_GROUP = "geosmc.systems"
# the kits that ship with geosmc: system kind -> module holding ``KIT``
BUILTIN = {
    "unicycle": "geosmc.systems.unicycle.kit",
    "spacecraft": "geosmc.systems.spacecraft.kit",
    "arm_testbed": "geosmc.systems.arm_testbed.kit",
}


class KitError(LookupError):
    """No kit of that name, or a kit that does not implement what was asked (says which and why)."""


class KitNotImplemented(KitError, NotImplementedError):
    """A :class:`SystemKit` hook the kit must implement and did not (one line: which method, its signature and what
    it returns); a NotImplementedError too."""


def _missing(kit, hook: str, how: str) -> KitNotImplemented:
    """The one-line error of a kit that lacks ``hook``: ``how`` says how to provide it."""
    return KitNotImplemented(f"system {kit.name!r} ({type(kit).__name__}) does not implement {hook}: {how}")


@dataclass
class Built:
    """What :meth:`SystemKit.build` makes of a spec (the Python side of a run).

    Parameters
    ----------
    plant : ReducedSystem
        The true plant.
    law : callable
        The controller (``law(g, r, ṙ, p, ref) -> τ`` with ``law.evaluate``).
    reference : callable
        t -> Reference.
    initial : InitialState
        The initial state.
    actuator : callable, optional
        The simulator's actuator hook (saturation), None = off.
    measurement : callable, optional
        The simulator's measurement hook (sensor noise), None = off.
    extra : dict, optional
        Anything else the kit wants its runners to have.
    """

    plant: object
    law: object
    reference: object
    initial: Any
    actuator: object = None
    measurement: object = None
    extra: dict = field(default_factory=dict)


class SystemKit:
    """The protocol of a system (subclass it; the defaults say "not available" in one line).

    Attributes
    ----------
    name : str
        ``system.kind`` of its specs.
    title : str
        One line for listings and reports.
    builtin_specs : tuple of str
        Names of the built-in specs of this system (geosmc/specs/<name>.toml, or the kit's own ``spec_dir``).
    fmu_roles : dict
        Role ("reference", "controller", "plant") -> FMU model of its closed loop (empty: Python only);
        ``fmu_models`` is the tuple of them in that order.
    sensor_fmu : str or None
        The sensor FMU put between plant and controller when measurement noise is on.
    fmu_source_dirs : tuple
        Folders (``pathlib.Path``, or ``importlib.resources.files(package) / "folder"`` of a package installed
        unzipped) of the kit's own FMU sources, one model folder ``<Model>/variables.json`` + ``<Model>/model.c``
        each, built against geosmc's ``fmu_src/common`` into the user cache and exported with geosmc's own
        (``geosmc.fmus.sources.kit_models``; empty: the kit's FMUs, if any, are geosmc's).
    constrained : bool
        Nonholonomic (Thm 4.2) rather than unconstrained (Thm 3.3).
    """

    name: str = ""
    title: str = ""
    # result.csv's schema: the series both backends record, in this order (after t; one absent from a run, e.g. a
    # sensor's when the noise is off, is skipped), then those only one backend can produce (docs/outputs.md, "result.csv")
    result_series: tuple = ()
    result_series_only: dict = {}  # backend ("fmu" / "python") -> series
    builtin_specs: tuple = ()
    fmu_roles: dict = {}
    sensor_fmu: str | None = None
    fmu_source_dirs: tuple = ()  # folders of the kit's own model folders (<Model>/variables.json + model.c)
    constrained: bool = False
    demo_specs: tuple = ()  # the built-in specs `geosmc demo` runs
    # the result series of the shape velocity ṙ (wheel speeds, joint rates): "rdot" is what the Python runner
    # records of a plant that keeps ReducedSystem.outputs' default; a plant with its own outputs names its series
    shape_rate_series: str = "rdot"
    # what compare's table ("peak shape rad/s") and figure ("max |shape speed|") call that series: "wheel", "joint"
    shape_rate_label: str = "shape"
    # the unit of the body velocity ξ (tracking.png's panel (b)); None: its group's (MatrixLieGroup.algebra_units)
    body_velocity_units: str | None = None
    # controller.kind -> its controller FMU, for the kit's own kinds whose FMU is not ``controller_fmu`` (e.g. the
    # integral law's, with its z); baseline kinds declare theirs in ``baseline_kinds``
    kind_fmus: dict = {}
    modes: dict = {}  # `geosmc simulate <name> --mode M` -> built-in spec; the first is the default
    spec_dir = None  # a Traversable/Path holding this kit's built-in specs when they are not in geosmc/specs
    # shared module the kit's code once lived in -> the kit's module(s) holding those names now: the old import paths
    # (``from geosmc.cosim import unicycle_fmu``) keep working through :func:`moved`, which asks every kit
    moved: dict = {}

    @property
    def fmu_models(self) -> tuple:
        return tuple(self.fmu_roles[r] for r in ("reference", "controller", "plant") if r in self.fmu_roles)

    def shape_rates(self, res):
        """The shape speeds ṙ of a run, (number of records, m): its series ``shape_rate_series`` (KitError naming
        the series and the ones the run has when it does not record it)."""
        import numpy as np

        if self.shape_rate_series not in res.series:
            raise KitError(f"system {self.name!r}: its run records no series {self.shape_rate_series!r} (the kit's "
                           f"shape_rate_series, the shape speeds ṙ); set shape_rate_series to one of "
                           f"{', '.join(sorted(res.series))}, or record it (the plant's outputs())")
        return np.asarray(res[self.shape_rate_series], float).reshape(len(res.t), -1)

    def result_order(self, backend: str) -> tuple:
        """The series order of a ``backend`` run's result.csv: the common series, then that backend's own."""
        return tuple(self.result_series) + tuple(self.result_series_only.get(backend, ()))

    @property
    def controller_fmu(self) -> str | None:
        """The FMU of the kit's own controller kinds (baselines bring their own)."""
        return self.fmu_roles.get("controller")

    # -- spec schema -------------------------------------------------------------------------------------------
    def validate(self, doc: dict) -> dict:
        """The tables ``plant``, ``controller``, ``reference``, ``initial``, ``run`` of ``doc`` validated and with
        every default filled in (raises ``SpecError`` naming the key)."""
        raise _missing(self, "validate(doc) -> dict",
                       "return the tables plant, controller, reference, initial, run validated with defaults filled "
                       "in (or derive the kit from geosmc.systems.kit_schema.TableSchemaKit and give schema_tables)")

    @property
    def controllers(self) -> dict:
        """controller.kind -> {key: (check, default)}."""
        return {}

    @property
    def baseline_kinds(self) -> dict:
        """controller.kind -> ``geosmc.spec.baselines.BaselineKind`` (controller FMU, gain keys) of the baseline
        kinds among ``controllers`` (their laws: ``baselines``, compare's makers); none by default."""
        return {}

    @property
    def references(self) -> dict:
        """reference.kind -> {key: (check, default)}."""
        return {}

    def keep_on_kind_change(self, table: str) -> tuple:
        """Keys of ``table`` that survive a ``--set table.kind=…`` to another kind."""
        return ("lambda", "k_s") if table == "controller" else ()

    def describe_kinds(self) -> str:
        """TOML comment lines listing every controller.kind with its keys (``geosmc spec show``)."""
        lines = [f"# controller.kind of a {self.name} spec and its keys; a key left out takes the value shown:"]
        for kind, schema in self.controllers.items():
            keys = [f"{k} = {d!r}" if d is not None else f"{k} (optional)" for k, (_, d) in schema.items()]
            lines.append(f"#   {kind}: " + ", ".join(keys))
        return "\n".join(lines) + "\n"

    def schema_tables(self) -> dict:
        """The spec schema of this system by table, for the generated reference (docs/specs.md).

        Returns
        -------
        dict
            ``{"plant": {key: (check, default)}, "controller": {kind: {key: (check, default)}}, "reference":
            {kind: {...}}, "initial": {key: (check, default)}}``; ``check.doc`` (when set) states the rule. The
            default reads ``PLANT`` and ``INITIAL`` of the kit's schema module ``self.module`` when it has one;
            a kit that keeps its schema elsewhere overrides this.
        """
        mod = getattr(self, "module", None)
        return {"plant": dict(getattr(mod, "PLANT", {})), "controller": self.controllers,
                "reference": self.references, "initial": dict(getattr(mod, "INITIAL", {}))}

    campaign_schema: dict | None = None  # the [campaign] keys the kit's sampler reads (None: no campaigns)

    def check_campaign(self, out: dict, given: dict, plant: dict | None) -> None:
        """Rules across [campaign] keys (raise SpecError naming the key)."""

    # -- building and running -----------------------------------------------------------------------------------
    def build(self, spec) -> Built:
        """The plant, law, reference and initial state of ``spec`` (the only place a law is constructed)."""
        raise _missing(self, "build(spec) -> Built",
                       "return geosmc.systems.kit.Built(plant=, law=, reference=, initial=) of the spec")

    def simulate_python(self, spec, **kw):
        """Run ``spec`` on the Python simulator: sampled-data at run.h, the plant integrated by classical RK4 with
        substeps ≤ run.h_int (the plant FMUs' scheme; ``plant_integrator="DOP853"`` in ``kw`` chooses the
        adaptive integrator instead)."""
        from ..simulate.simulator import simulate

        b = self.build(spec)
        run = spec["run"]
        kw.setdefault("n_out", run["n_out"])
        kw.setdefault("plant_integrator", "rk4")
        return simulate(b.law, b.reference, b.initial, run["t_end"], sample_time=run["h"],
                        substep=run["h_int"], actuator=b.actuator, measurement=b.measurement, **kw)

    def simulate_fmu(self, spec, fmu_dir, **kw):
        """Run ``spec`` as an FMU co-simulation (kits with ``fmu_models``)."""
        raise KitError(f"system {self.name!r} has no FMUs: use run.backend = \"python\" (a kit with FMUs sets "
                       f"fmu_roles and implements simulate_fmu(spec, fmu_dir, **kw) -> SimulationResult)")

    # -- the FMU loop (export, SSP, importers, campaigns) ---------------------------------------------------------
    export_specs: tuple | None = None  # built-in specs exported as .ssp by `geosmc fmus` (None: demo_specs)
    sensor_keys: tuple = ()  # the [plant] keys that put the sensor FMU in the loop when > 0

    def fmu_connections(self, controller: str | None = None, sensor: bool = False) -> list:
        """The loop's connections [("Model.var", "Model.var"), …] (``controller``: another controller FMU in the
        kit's own's place; ``sensor``: through the sensor FMU)."""
        raise KitError(f"system {self.name!r} has no FMUs: fmu_connections(controller=None, sensor=False) -> "
                       f"[(\"Model.var\", \"Model.var\"), …] is for a kit with fmu_roles")

    def fmu_parameters(self, spec, complete: bool = False) -> dict:
        """The spec as the loop's FMU parameters {"Model.var": value} (the kit's own controller FMU; ``complete``:
        every parameter the spec determines, also those the runner leaves at their start values)."""
        raise KitError(f"system {self.name!r} has no FMUs: fmu_parameters(spec, complete=False) -> "
                       f"{{\"Model.var\": value}} is for a kit with fmu_roles")

    def cosim(self, fmu_dir, controller: str | None = None, sensor: bool = False, loop: str = "auto"):
        """The loop as a not yet opened ``geosmc.cosim.CoSimulation`` (reference, controller, plant[, sensor];
        ``controller``: another controller FMU in the kit's own's place; ``sensor``: through the sensor FMU)."""
        raise KitError(f"system {self.name!r} has no FMUs: cosim(fmu_dir, controller=None, sensor=False, "
                       f"loop=\"auto\") -> geosmc.cosim.CoSimulation is for a kit with fmu_roles")

    def robustness(self, spec) -> dict:
        """The robustness inputs the spec turns on (what the plant has and the law does not know: disturbances,
        model mismatch, sensor noise, a plant-side limit) -> their values; {} for the nominal closed loop."""
        return {}

    def controller_model(self, spec):
        """The controllers' model of the plant when the spec sets one that differs from the plant (a model
        mismatch, a robustness input), else None."""
        return None

    def sensor(self, spec):
        """The sensor FMU's parameters when the spec's measurement noise is on, else None."""
        return None

    def mode_spec(self, mode: str | None) -> str:
        """The built-in spec of ``--mode`` (None: the first mode's)."""
        if mode is None:
            return next(iter(self.modes.values()))
        if mode not in self.modes:
            raise KitError(f"--mode: system {self.name!r} has modes {', '.join(self.modes)}, got {mode!r}")
        return self.modes[mode]

    def simulate_continuous(self, spec):
        """Run the continuous-time law (``geosmc simulate --sample-time 0``)."""
        raise KitError(f"--sample-time 0 (continuous law): system {self.name!r} has no continuous-time runner "
                       f"(implement simulate_continuous(spec) -> SimulationResult)")

    def controller_info(self, spec) -> dict:
        """What summary.json records of the controller (kind, fmu, gains and their source)."""
        gains = {k: v for k, v in spec["controller"].items() if k != "kind" and v is not None}
        return {"kind": spec["controller"]["kind"], "fmu": self.controller_fmu, "gains": gains,
                "gain_source": {k: "spec" for k in gains}}

    def run_meta(self, spec, res) -> dict:
        """Extra entries of a result's meta (e.g. actuator margins)."""
        return {}

    # -- compare (geosmc.compare) and the robustness inputs -----------------------------------------------------
    @property
    def baselines(self) -> dict:
        """Controller name -> maker ``(S, a, b, tau_max, ctx) -> law`` of the laws ``geosmc compare`` runs on this
        system, in table order; ``None`` is the geometric law with the spec's gains (the one entry by default).
        The dict is the kit's own (one line in it registers a controller)."""
        d = self.__dict__.get("_baselines")
        if d is None:
            d = self.__dict__["_baselines"] = self._make_baselines()
        return d

    def _make_baselines(self) -> dict:
        return {"geometric_smc": None}

    @staticmethod
    def own_gains(maker):
        """Mark a ``baselines`` maker whose law keeps the spec's own gains (e.g. the geometric law with integral
        action): compare's gain rule, "rate" or "peak", does not tune it; it is built once with the rule's α
        unused. Returns ``maker``."""
        maker.matched = False
        return maker

    robustness_off: dict = {}  # runner keyword (a robustness input) -> its value when off
    robustness_units: dict = {}  # a robustness input's key (or its sub-key) -> its unit, for compare.html
    robustness_note: str = ""  # compare.html's words on what the system's robustness inputs are (plain text)

    def robustness_kwargs(self, plant, model, h: float, **inputs) -> dict:
        """geosmc.simulate keyword arguments (disturbance, plant, measurement, actuator) of robustness inputs."""
        if not inputs:
            return {}
        raise KitError(f"system {self.name!r}: robustness inputs {', '.join(inputs)} have no Python runner "
                       f"(implement robustness_kwargs(plant, model, h, **inputs) -> geosmc.simulate keyword "
                       f"arguments: disturbance, plant, measurement, actuator)")

    def actuator_of(self, tau_max: float, phi_dot_max: float = 0.0):
        """The actuator callable (commanded → applied torque) of a known torque limit (N m; 0 = none)."""
        import numpy as np

        if tau_max > 0:
            return lambda tau, rdot: np.clip(tau, -tau_max, tau_max)
        return None

    def known_torque_limit(self, plant: dict) -> float:
        """The torque limit (N m) the controllers know and saturate at (a plant-side limit they do not know is a
        robustness input instead)."""
        return 0.0 if "tau_max" in self.robustness_off else float(plant.get("tau_max", 0.0))

    def compare_law(self, model, geometric: dict, tau_max: float, scenario):
        """(the geometric law on ``model`` with the spec's gains, α, β (1/s) the matching rule tunes the baselines
        at, ctx for the baselines' makers). α, β = None (the default) asks for compare's default budget
        (geosmc.compare.scenario.linear_budget): the slowest and fastest local decay rates of the geometric loop
        linearized at the identity in this kit's chart ("same local decay rates"), or the spec's λ, k_s when the loop
        has no Jacobian there."""
        return self.build_law(model, geometric, tau_max), None, None, {}

    def build_law(self, model, gains: dict, tau_max: float = 0.0):
        """The geometric law of controller gains ``gains`` (the spec's [controller] table: ``lambda``, ``k_s``, …) on
        the plant ``model``, saturating at ``tau_max`` (N m, 0 = none). Every kit that compare runs implements it
        (the default raises :class:`KitNotImplemented` saying so); ``build`` may call it too."""
        raise _missing(self, "build_law(model, gains: dict, tau_max=0.0)",
                       "return the geometric law on plant model with the spec's controller gains (gains[\"lambda\"], "
                       "gains[\"k_s\"]) and torque limit tau_max, e.g. geosmc.control.SlidingModeTracking(model, "
                       "a kinematic controller, SlidingModeGains(λ, k_s, tau_max)); build() and compare use it")

    @property
    def matching_rule(self) -> str:
        """The kit's part of compare's gain-matching rule: how its baselines' gains follow from the budget (α, β)
        (compare.html prints it after geosmc.baselines.gains.RULE); none by default."""
        return ""

    def linear_field(self, law, nu: float):
        """(f(t, x, u), number of states, number of inputs) of ``law``'s closed loop in this kit's linearization
        chart (geosmc.baselines.linear, compare's "lin. rate": coordinates shared by all of the system's
        controllers, at the identity, ``nu`` the reference speed), or None when ``law``'s system is not one this
        chart takes (the default: geosmc.baselines.linear then uses the generic chart)."""
        return None

    def linearization_speed(self, scenario) -> float:
        """The reference speed (m/s) compare linearizes the controllers along (0: with the reference at rest)."""
        return 0.0

    def peak_window(self, t_end: float) -> float:
        """The window (s) over which compare's "peak" rule matches the peak torque."""
        return t_end

    def controller_fmu_of(self, law):
        """(controller FMU, parameters) implementing ``law`` (compare's FMU backend)."""
        raise KitError(f"system {self.name!r}: compare's FMU backend has no controller FMU for "
                       f"{type(law).__name__}; use --backend python (or implement controller_fmu_of(law) -> "
                       f"(controller FMU model, {{parameter: value}}))")

    # -- campaigns (geosmc.campaign) ------------------------------------------------------------------------------
    campaign_metric_names: tuple = ()  # the row's metric columns after the shared ones
    campaign_metric_labels: dict = {}  # metric column -> its label (unit) in the controllers' report
    model_keys: tuple = ()  # controller keys that are the law's model of the plant key of the same name
    rule_plant_keys: tuple = ()  # the plant keys compare's gain rule (and the controller FMUs) read
    rule_reads_reference: bool = False  # whether the rule also reads the reference over the horizon

    def campaign_sample(self, data: dict, camp: dict, seed: int, index: int, s) -> None:
        """Draw run ``index``'s inputs into the Sample ``s`` (and ``data``, the run's tables)."""
        raise KitError(f"system {self.name!r} has no campaign sampler (set campaign_schema and implement "
                       f"campaign_sample(data, camp, seed, index, s), drawing run index's inputs into the Sample s)")

    def campaign_metrics(self, data: dict, res, t, err, tau, dt, wheel) -> dict:
        """The kit's metric columns (and ``saturation_time``) of one run."""
        import numpy as np

        tmax = data["plant"].get("tau_max", 0.0)
        sat = (np.max(np.abs(tau[:-1]), axis=1) >= tmax) if tmax > 0 else None
        return {"saturation_time": float(np.sum(dt[sat])) if sat is not None else 0.0}

    def campaign_summary(self, s: dict, cols: dict, n: int, conv, failed, ok, spec_toml: str, input_names) -> None:
        """Add the kit's own sections to a campaign's summary ``s`` (none by default)."""

    def campaign_figures(self, cols: dict, conv, failed, title: str) -> dict:
        """name -> inline PNG of the kit's campaign figures (none by default)."""
        return {}

    def campaign_html(self, s: dict) -> list:
        """The kit's campaign.html sections (none by default)."""
        return []

    def campaign_result(self, raw, model: str):
        """The series the campaign's metrics read from a baseline controller FMU's raw co-simulation record."""
        raise KitError(f"system {self.name!r}: campaigns over baselines are not wired (implement "
                       f"campaign_result(raw, model) -> the series the campaign's metrics read from a baseline "
                       f"controller FMU's raw record)")

    # -- figures (geosmc.scenarios.output) -------------------------------------------------------------------------
    def xi_units(self, spec) -> str:
        """The unit of the body velocity ξ of ``spec``'s plant (tracking.png's panel (b)): ``body_velocity_units``
        when the kit sets it, else the plant's group's ``algebra_units`` (the plant built from the spec); "" when
        neither says."""
        if self.body_velocity_units is not None:
            return self.body_velocity_units
        group = getattr(self.build(spec).plant, "group", None)
        return str(getattr(group, "algebra_units", ""))

    def figures(self, res, out, name: str, reference=None) -> None:
        """Draw the system's own figures of a run into folder ``out`` (the shared four-panel tracking.png is drawn
        for every system; none more by default)."""

    def iosys_loop(self, spec, **kw):
        """(python-control loop with named signals, the state to linearize at) of ``spec`` (the paper kits';
        any unconstrained kit has the generic one: geosmc.analysis.generic_linear)."""
        raise KitError(f"system {self.name!r} has no named-signal loop (iosys_loop(spec) -> (python-control loop, "
                       f"state to linearize at)); use geosmc.analysis.generic_linear")

    def fmu_chart(self, spec):
        """The chart of the FMU loop's linearization (geosmc.analysis.fmu_linear): an object with ``dim``,
        ``states(x)`` -> {plant FMU state: value}, ``rates(x, derivatives)`` -> ẋ, ``reference_inputs()`` ->
        {controller input: value at the identity}, x = (z = log g, ṙ) with the momentum and shape at 0."""
        raise KitError(f"system {self.name!r}: no FMU linearization chart for --from-fmus (implement "
                       f"fmu_chart(spec) -> an object with dim, states(x), rates(x, derivatives), reference_inputs())")

    # -- analysis -----------------------------------------------------------------------------------------------
    def analysis_case(self, spec, quick: bool = True, progress: bool = False) -> dict | None:
        """The report case of ``spec`` (poles, rates, bounds, verdict), or None for the default
        (geosmc.analysis.spec_cases: for an unconstrained system the generic linearization at the identity,
        geosmc.analysis.generic_linear, at the spec's initial shape; for a constrained one a one-line
        ``not_linearizable`` verdict; a kit overrides this with its own case or directional test)."""
        return None

    def __repr__(self) -> str:
        return f"<SystemKit {self.name!r}>"


class FolderCampaign:
    """Mix-in for a kit whose campaign lives in its folder's ``campaign.py`` (``sample``, ``metrics``, ``result``)
    and ``campaign_report.py`` (``summary``, ``figures``, ``html_parts``): the SystemKit campaign hooks delegate."""

    def _folder_module(self, name: str):
        return importlib.import_module(f"{type(self).__module__.rsplit('.', 1)[0]}.{name}")

    def campaign_sample(self, data, camp, seed, index, s):
        self._folder_module("campaign").sample(data, camp, seed, index, s)

    def campaign_metrics(self, data, res, t, err, tau, dt, wheel):
        return self._folder_module("campaign").metrics(data, res, t, err, tau, dt, wheel)

    def campaign_result(self, raw, model):
        return self._folder_module("campaign").result(raw, model)

    def campaign_summary(self, s, cols, n, conv, failed, ok, spec_toml, input_names):
        self._folder_module("campaign_report").summary(s, cols, n, conv, failed, ok, spec_toml, input_names)

    def campaign_figures(self, cols, conv, failed, title):
        return self._folder_module("campaign_report").figures(cols, conv, failed, title)

    def campaign_html(self, s):
        return self._folder_module("campaign_report").html_parts(s)


# ------------------------------------------------------------------------------------------------ the registry
_KITS: dict = {}
_discovered = False


def register(kit: SystemKit, *, replace: bool = False) -> SystemKit:
    """Add a kit to the registry under ``kit.name``.

    Parameters
    ----------
    kit : SystemKit or type
        A kit instance (a subclass is instantiated without arguments).
    replace : bool, optional
        Allow overriding an existing kit of that name.

    Returns
    -------
    SystemKit
        The registered kit.

    Raises
    ------
    KitError
        Not a named SystemKit, or the name is taken (without ``replace``).
    """
    if isinstance(kit, type):
        kit = kit()
    if not isinstance(kit, SystemKit) or not kit.name:
        raise KitError(f"register: expected a SystemKit with a name, got {kit!r}")
    if kit.name in _KITS and not replace and _KITS[kit.name] is not kit:
        raise KitError(f"register: a system {kit.name!r} is registered already ({_KITS[kit.name]!r})")
    _KITS[kit.name] = kit
    return kit


def unregister(name: str) -> None:
    """Remove the kit of system kind ``name`` from the registry (no error when there is none).

    Parameters
    ----------
    name : str
        The system kind.
    """
    _KITS.pop(name, None)


def _load(module: str, attr: str = "KIT") -> SystemKit:
    obj = getattr(importlib.import_module(module), attr)
    return obj() if isinstance(obj, type) else obj


def discover(refresh: bool = False) -> None:
    """Import the built-in kits and every ``geosmc.systems`` entry point (once).

    Parameters
    ----------
    refresh : bool, optional
        Look again (e.g. after installing a package).

    Raises
    ------
    KitError
        An entry point that fails to load, is not a SystemKit, or whose kit has another name.
    """
    global _discovered
    if _discovered and not refresh:
        return
    _discovered = True
    for name, module in BUILTIN.items():
        if name not in _KITS:
            register(_load(module))
    for ep in metadata.entry_points(group=ENTRY_POINT_GROUP):
        if ep.name in _KITS:
            continue
        try:
            kit = ep.load()
        except Exception as exc:  # a broken plug-in must not take the built-in systems down
            raise KitError(f"entry point {ep.name!r} ({ep.value}) of group {ENTRY_POINT_GROUP!r} failed to load: "
                           f"{type(exc).__name__}: {exc}") from exc
        kit = kit() if isinstance(kit, type) else kit
        if not isinstance(kit, SystemKit):
            raise KitError(f"entry point {ep.name!r} ({ep.value}): expected a SystemKit, got {type(kit).__name__}")
        if kit.name != ep.name:
            raise KitError(f"entry point {ep.name!r} ({ep.value}): its kit is named {kit.name!r}")
        register(kit)


def names() -> list:
    """The registered system kinds, built-in first."""
    discover()
    return list(_KITS)


def get(name: str) -> SystemKit:
    """The kit of system kind ``name``.

    Parameters
    ----------
    name : str
        ``system.kind`` of a spec.

    Returns
    -------
    SystemKit

    Raises
    ------
    KitError
        No such kind (the message lists the known ones).

    Examples
    --------
    >>> get("spacecraft").fmu_models
    ('AttitudeReference', 'SpacecraftSMC', 'Spacecraft3RW')
    """
    discover()
    try:
        return _KITS[name]
    except (KeyError, TypeError):
        raise KitError(f"system.kind: must be one of {', '.join(repr(n) for n in _KITS)}, got {name!r}") from None


def kits() -> list:
    """The registered kits, built-in first.

    Returns
    -------
    list of SystemKit
    """
    discover()
    return list(_KITS.values())


def moved(module: str, name: str):
    """The public ``name`` that a kit moved out of shared module ``module`` into its own folder (``SystemKit.moved``):
    what the old module's ``__getattr__`` returns, so that old import paths keep working while the shared module
    names no system. A name no kit moved there is the usual AttributeError."""
    if not name.startswith("_") and not _is_submodule(module, name):
        for k in kits():
            targets = k.moved.get(module, ())
            for target in (targets,) if isinstance(targets, str) else targets:
                mod = importlib.import_module(target)
                public = getattr(mod, "__all__", None)
                if (name in public) if public is not None else hasattr(mod, name):
                    return getattr(mod, name)
    raise AttributeError(f"module {module!r} has no attribute {name!r}")


def _is_submodule(module: str, name: str) -> bool:
    """Whether ``name`` is a submodule of package ``module``: ``from package import submodule`` asks the package's
    ``__getattr__`` first, and the answer (AttributeError: import the submodule) must not import every kit's moved
    modules (``from geosmc.scenarios import plots`` imported scipy.integrate through them: 1.1 s)."""
    import sys
    from importlib.machinery import PathFinder

    path = getattr(sys.modules.get(module), "__path__", None)
    return path is not None and PathFinder.find_spec(name, path) is not None


def moved_names(module: str) -> list:
    """Every public name kits moved out of ``module`` (its ``__dir__``)."""
    out = []
    for k in kits():
        targets = k.moved.get(module, ())
        for target in (targets,) if isinstance(targets, str) else targets:
            mod = importlib.import_module(target)
            out += [n for n in getattr(mod, "__all__", dir(mod)) if not n.startswith("_")]
    return sorted(set(out))


def moved_module(fullname: str) -> str | None:
    """The kit module a whole shared module ``fullname`` moved to (a kit's ``moved[fullname]`` naming one module),
    or None."""
    for k in kits():
        target = k.moved.get(fullname)
        if isinstance(target, str):
            return target
    return None


class _MovedModules(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """The import-system finder and loader of :func:`alias_moved`: ``import package.old`` where ``package.old`` has no
    file of its own and a kit moved it whole (``moved_module``) gives the kit's module itself (the same object, with
    its own name and spec), so that ``from package.old import name`` keeps working for every name of that module."""

    def __init__(self):
        self.packages: set = set()
        self._specs: dict = {}

    def find_spec(self, fullname, path=None, target=None):
        if fullname.rpartition(".")[0] not in self.packages or moved_module(fullname) is None:
            return None
        from importlib.util import spec_from_loader

        return spec_from_loader(fullname, self)

    def create_module(self, spec):
        target = moved_module(spec.name)
        assert target is not None  # find_spec answered only for a moved module
        module = importlib.import_module(target)
        self._specs[spec.name] = module.__spec__  # the import system sets __spec__ to the alias's: put it back
        return module

    def exec_module(self, module):
        module.__spec__ = self._specs.pop(module.__spec__.name)


_MOVED_MODULES = _MovedModules()


def alias_moved(package: str) -> None:
    """Make the old submodule paths of shared ``package`` that kits moved whole (``SystemKit.moved["package.old"] =
    "the.kit.module"``) import as the kit's module (a finder after the usual ones: a file of the package wins)."""
    import sys

    _MOVED_MODULES.packages.add(package)
    if _MOVED_MODULES not in sys.meta_path:
        sys.meta_path.append(_MOVED_MODULES)


def of_fmu(model: str) -> SystemKit | None:
    """The kit whose closed loop holds FMU ``model`` (None: none does)."""
    for k in kits():
        if model in k.fmu_models or model == k.sensor_fmu:
            return k
    return None
