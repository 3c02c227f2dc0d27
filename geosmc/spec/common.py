"""What every system's spec shares: the [run] table and the checks that tie it together."""
from __future__ import annotations

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

from .fields import SpecError, choice, integer, positive
from .load import builtin_text, check_table

BACKENDS = ("fmu", "python")


def builtin_tables(name: str) -> dict:
    """The tables of a built-in spec, as written in its TOML file (the defaults of its system)."""
    return tomllib.loads(builtin_text(name))


def run_schema(defaults: dict) -> dict:
    return {
        "t_end": (positive(), defaults["t_end"]),      # s
        "h": (positive(), defaults["h"]),              # s, communication / sample step
        "h_int": (positive(), defaults["h_int"]),      # s, plant RK4 step
        "backend": (choice(*BACKENDS), defaults["backend"]),
        "n_out": (integer(2), defaults["n_out"]),
    }


def check_run(given: dict, defaults: dict) -> dict:
    run = check_table("run", given, run_schema(defaults))
    if run["h_int"] > run["h"]:
        raise SpecError(f"run.h_int: must be ≤ run.h = {run['h']:g}, got {run['h_int']:g}")
    n = round(run["t_end"] / run["h"])
    if n < 1 or abs(n * run["h"] - run["t_end"]) > 1e-9 * run["t_end"]:
        raise SpecError(f"run.t_end: must be a positive multiple of run.h = {run['h']:g}, got {run['t_end']:g}")
    return run


def check_fmu_kinds(run: dict, reference_kind: str, fmu_references, controller_kind: str, fmu_controllers) -> None:
    """With run.backend = "fmu", the spec's reference.kind and controller.kind must each have an FMU (raises SpecError
    naming the one that has none, reference first); the python backend runs every kind."""
    if run["backend"] == "fmu":
        if reference_kind not in fmu_references:
            raise SpecError(f"reference.kind: {reference_kind!r} has no FMU; use run.backend = \"python\"")
        if controller_kind not in fmu_controllers:
            raise SpecError(f"controller.kind: {controller_kind!r} has no FMU; use run.backend = \"python\"")


def check_kind(table: str, given: dict, kinds: dict, default_kind: str) -> tuple:
    """(kind, parameters) of a [controller] or [reference] table whose parameters depend on its ``kind``."""
    kind = given.get("kind", default_kind)
    if kind not in kinds:
        raise SpecError(f"{table}.kind: must be one of {', '.join(repr(k) for k in kinds)}, got {kind!r}")
    rest = {k: v for k, v in given.items() if k != "kind"}
    params = check_table(table, rest, kinds[kind], context=f" for {table}.kind = {kind!r}")
    return kind, params


def _a(word: str) -> str:
    """The indefinite article of a system name as it is read aloud ("an arm_testbed", "a unicycle")."""
    return "an" if word[:1].lower() in "aeio" else "a"


def describe_kinds(kit) -> str:
    """TOML comment lines listing every controller.kind of system ``kit`` (a SystemKit or its name) with its keys
    (``geosmc spec show``): ``key = default``, ``key (optional)`` or ``key (rule)`` for a baseline gain derived by
    compare's gain-matching rule when absent (geosmc.spec.baselines); each kind's controller FMU where the system has
    FMUs, and the line on the rule only where a key is derived by it."""
    from ..systems import kit as _kit

    if isinstance(kit, str):
        kit = _kit.get(kit)
    system = kit.name
    own = kit.controller_fmu
    base = kit.baseline_kinds
    body, ruled = [], False
    for kind, schema in kit.controllers.items():
        fmu = base[kind].fmu if kind in base else kit.kind_fmus.get(kind, own)
        keys = []
        for k, (_, default) in schema.items():
            if default is not None:
                keys.append(f"{k} = {default!r}")
            elif kind in base and k in base[kind].gain_keys:
                keys.append(f"{k} (rule)")
                ruled = True
            else:
                keys.append(f"{k} (optional)")
        where = f" (FMU {fmu})" if fmu else (" (Python only)" if not kit.fmu_models else " (no controller FMU)")
        body.append(f"#   {kind}{where}: " + ", ".join(keys))
    if ruled:
        head = [f"# controller.kind of {_a(system)} {system} spec and its keys; a key left out takes the value shown,",
                "# (rule): derived by compare's gain-matching rule from lambda, k_s (the kit's part: compare.html):"]
    else:
        head = [f"# controller.kind of {_a(system)} {system} spec and its keys; a key left out takes the value shown:"]
    return "\n".join(head + body) + "\n"
