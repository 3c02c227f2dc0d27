"""Where a system kit keeps its spec schema: the two forms the kits use, as :class:`~geosmc.systems.kit.SystemKit`
subclasses that a kit derives from instead of writing the schema hooks again.

- :class:`ModuleSchemaKit`: the schema and the spec → run translations are one module of the kit's folder
  (``schema.py``: ``PLANT``, ``INITIAL``, ``CONTROLLERS``, ``REFERENCES``, ``CAMPAIGN``, ``ROBUSTNESS_INPUTS``,
  ``validate``, ``check_campaign``, ``runner_kwargs``, ``sensor``, ``simulate_python``, ``simulate_fmu``); the
  kit's hooks delegate to it, and the baselines of ``geosmc.spec.baselines`` are controller kinds of its specs.
- :class:`TableSchemaKit`: the kit declares its schema tables in code (:meth:`SystemKit.schema_tables`) with the
  defaults of its built-in spec ``default_spec``; ``validate`` follows from the tables.

Generic code: neither names a system (the kits name their own modules and tables).
"""
from __future__ import annotations

import importlib

from .kit import SystemKit

__all__ = ["ModuleSchemaKit", "TableSchemaKit"]


class ModuleSchemaKit(SystemKit):
    """A kit whose spec schema and spec → run translations live in its folder's module ``schema_module``.

    Attributes
    ----------
    schema_module : str
        The module's name in the kit's folder (the package of the kit's class).
    """

    schema_module = "schema"

    def _schema(self):
        return importlib.import_module(f"{type(self).__module__.rsplit('.', 1)[0]}.{self.schema_module}")

    @property
    def module(self):
        """The kit's spec module (schema, runner_kwargs, ROBUSTNESS_INPUTS)."""
        return self._schema()

    def validate(self, doc):
        return self._schema().validate(doc)

    @property
    def controllers(self):
        return self._schema().CONTROLLERS

    @property
    def baseline_kinds(self):
        """The baseline controller kinds of the kit's specs: its schema module's ``BASELINES`` (none without)."""
        return getattr(self._schema(), "BASELINES", {})

    @property
    def references(self):
        return self._schema().REFERENCES

    def describe_kinds(self):
        """The controller kinds with their controller FMU and which keys the baselines' rule derives
        (geosmc.spec.common.describe_kinds)."""
        from ..spec.common import describe_kinds

        return describe_kinds(self)

    @property
    def campaign_schema(self):  # type: ignore[override]  # the schema module's table, read on first use
        return self._schema().CAMPAIGN

    def check_campaign(self, out, given, plant):
        self._schema().check_campaign(out, given, plant)

    def simulate_python(self, spec, **kw):
        return self._schema().simulate_python(spec, **kw)

    def simulate_fmu(self, spec, fmu_dir, **kw):
        return self._schema().simulate_fmu(spec, fmu_dir, **kw)

    def robustness(self, spec):
        """The runner keywords of ``runner_kwargs`` that ROBUSTNESS_INPUTS names and the spec turns on."""
        import copy

        S = self._schema()
        kw = S.runner_kwargs(spec)
        return {k: copy.deepcopy(kw[k]) for k, off in S.ROBUSTNESS_INPUTS.items()
                if k in kw and kw[k] not in (off, None, {})}

    def sensor(self, spec):
        return self._schema().sensor(spec)

    @property
    def robustness_off(self):  # type: ignore[override]  # the schema module's table, read on first use
        return dict(self._schema().ROBUSTNESS_INPUTS)

    @property
    def robustness_units(self):  # type: ignore[override]
        return dict(getattr(self._schema(), "ROBUSTNESS_UNITS", {}))

    @property
    def robustness_note(self):  # type: ignore[override]
        return getattr(self._schema(), "ROBUSTNESS_NOTE", "")

    def controller_info(self, spec):
        """What summary.json records of the controller: a baseline kind's law, gains and their source
        (geosmc.route.baselines.controller_info), else the kit's own kind with the spec's gains."""
        from ..route.baselines import controller_info

        return controller_info(spec)

    def baseline_parameters(self, P: dict, spec) -> dict:
        """The loop's FMU parameters ``P`` with the kit's own controller FMU replaced by the controller FMU of the
        spec's baseline controller.kind (geosmc.route.baselines.baseline_fmu) when it is one."""
        from ..spec.baselines import is_baseline

        if not is_baseline(spec["controller"]["kind"]):
            return P
        from ..cosim.loops import swap_controller
        from ..route.baselines import baseline_fmu

        return swap_controller(P, self.fmu_roles["controller"], baseline_fmu(spec))[1]


class TableSchemaKit(SystemKit):
    """A kit that declares its spec schema in :meth:`SystemKit.schema_tables`, with the defaults of its built-in
    spec ``default_spec`` (a TOML file in its ``spec_dir``).

    ``validate`` checks [plant] (then :meth:`check_plant`), [controller] and [reference] by kind, [initial] and [run]
    in that order; a kit without FMUs refuses ``run.backend = "fmu"``.

    Attributes
    ----------
    default_spec : str
        The built-in spec whose tables are the defaults (its ``controller.kind`` and ``reference.kind`` the default
        kinds, its [run] the run's defaults).
    """

    default_spec: str = ""

    def spec_defaults(self) -> dict:
        """The tables of the built-in spec ``default_spec``, as written in its TOML file."""
        try:
            import tomllib
        except ModuleNotFoundError:  # Python 3.10
            import tomli as tomllib
        from .kit import KitNotImplemented

        if self.spec_dir is None:
            raise KitNotImplemented(f"system {self.name!r} ({type(self).__name__}) sets no spec_dir: set it to the "
                                    f"folder holding its default spec {self.default_spec}.toml, e.g. "
                                    f"importlib.resources.files(__package__)")
        path = self.spec_dir.joinpath(f"{self.default_spec}.toml")
        if not path.is_file():
            from ..spec.fields import SpecError

            raise SpecError(f"system kit {self.name!r}: its default spec {self.default_spec!r} (the defaults of its "
                            f"specs) is missing at {path} (not packaged? list *.toml in the kit package's "
                            f"package-data, e.g. [tool.setuptools.package-data])")
        return tomllib.loads(path.read_text())

    @property
    def controllers(self):
        return self.schema_tables()["controller"]

    @property
    def references(self):
        return self.schema_tables()["reference"]

    def check_plant(self, plant: dict) -> None:
        """Rules across the [plant] keys (raise SpecError naming the key); none by default."""

    def validate(self, doc):
        from ..spec.common import check_kind, check_run
        from ..spec.fields import SpecError
        from ..spec.load import check_table

        d, tables = self.spec_defaults(), self.schema_tables()
        plant = check_table("plant", doc["plant"], tables["plant"])
        self.check_plant(plant)
        ckind, cpar = check_kind("controller", doc["controller"], tables["controller"], d["controller"]["kind"])
        rkind, rpar = check_kind("reference", doc["reference"], tables["reference"], d["reference"]["kind"])
        initial = check_table("initial", doc["initial"], tables["initial"])
        run = check_run(doc["run"], d["run"])
        if run["backend"] == "fmu" and not self.fmu_models:
            raise SpecError(f'run.backend: system "{self.name}" has no FMUs; use run.backend = "python"')
        return {"plant": plant, "controller": {"kind": ckind, **cpar}, "reference": {"kind": rkind, **rpar},
                "initial": initial, "run": run}
