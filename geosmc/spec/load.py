"""Scenario specs: TOML documents with the tables [system], [plant], [controller], [reference], [initial], [run].

``load_spec(source, overrides)`` reads a built-in name (``unicycle``, ``spacecraft_slew``, ``spacecraft_track``), a
``.toml`` file, or a ``summary.json`` written by a run (which holds the resolved spec), applies ``KEY=VALUE``
overrides (TOML value syntax), validates every key against the system's schema and returns a :class:`Spec` whose
``data`` is fully resolved (every default filled in), JSON-serialisable, and loads back to the same spec.
"""
from __future__ import annotations

import copy
import json
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

from .fields import SpecError

TABLES = ("system", "plant", "controller", "reference", "initial", "run", "campaign")
OPTIONAL_TABLES = ("campaign",)  # resolved to {} when absent; written only when not empty
BUILTIN_DIR = "specs"  # geosmc/specs/*.toml, package data


@dataclass
class Spec:
    """A validated, fully resolved scenario spec (what :func:`load_spec` returns).

    ``spec["plant"]`` is a table; ``spec.kind`` the system kind; ``spec.replace(*overrides)`` a new spec with more
    overrides.

    Parameters
    ----------
    name : str
        The built-in name or the file stem.
    source : str
        Where it was read from.
    data : dict
        Table -> key -> value, every default filled in (SI units; arrays as nested lists).
    overrides : list of str, optional
        The ``"table.key=VALUE"`` strings applied on top of the source.
    """

    name: str
    source: str
    data: dict
    overrides: list = field(default_factory=list)

    @property
    def kind(self) -> str:
        return self.data["system"]["kind"]

    def __getitem__(self, table: str) -> dict:
        return self.data[table]

    def to_dict(self) -> dict:
        """The resolved spec as plain data (what summary.json records)."""
        return {"name": self.name, "source": self.source, "overrides": list(self.overrides),
                **copy.deepcopy(self.data)}

    def to_toml(self) -> str:
        """The resolved spec as a TOML document (loads back to the same spec)."""
        lines = [f"# resolved scenario spec {self.name!r} (from {self.source})"]
        for t in TABLES:
            if t in OPTIONAL_TABLES and not self.data.get(t):
                continue
            lines.append(f"\n[{t}]")
            for k, v in self.data[t].items():
                lines.append(f"{k} = {_toml_value(v)}")
        return "\n".join(lines) + "\n"

    def replace(self, *overrides: str) -> Spec:
        """A new spec with more ``KEY=VALUE`` overrides applied."""
        return resolve(self.name, self.source, self.data, list(overrides), prior=self.overrides)


def builtin_names() -> list:
    """Names of the built-in specs: those shipped in geosmc/specs and those in each registered system kit's
    ``spec_dir`` (geosmc.systems.kit)."""
    return sorted(_builtin_files())


def _builtin_dir():
    return resources.files("geosmc").joinpath(BUILTIN_DIR)


def _builtin_files() -> dict:
    """name -> Traversable of every built-in spec (geosmc/specs first; a kit's own folder after)."""
    from ..systems import kit as _kit

    dirs = [_builtin_dir()] + [k.spec_dir for k in _kit.kits() if k.spec_dir is not None]
    out = {}
    for d in dirs:
        for p in d.iterdir():
            if p.name.endswith(".toml"):
                out.setdefault(p.name[:-5], p)
    return out


def missing_builtins() -> list:
    """The built-in specs a registered kit declares (``SystemKit.builtin_specs``) whose TOML file is not there:
    [(kit name, spec name, path it was looked for at)], e.g. a kit's package built without its .toml package data."""
    from ..systems import kit as _kit

    files = _builtin_files()
    out = []
    for k in _kit.kits():
        for n in k.builtin_specs:
            if n not in files:
                where = k.spec_dir if k.spec_dir is not None else _builtin_dir()
                out.append((k.name, n, str(where.joinpath(f"{n}.toml"))))
    return out


def _missing_message(name: str) -> str | None:
    """The one line for a declared built-in spec whose file is missing (None: no kit declares ``name``)."""
    for kind, n, path in missing_builtins():
        if n == name:
            return (f"system kit {kind!r} declares built-in spec {n!r} (SystemKit.builtin_specs) at {path}, but the "
                    f"file is missing (not packaged? list *.toml in the kit package's package-data, e.g. "
                    f"[tool.setuptools.package-data])")
    return None


def builtin_text(name: str) -> str:
    """The TOML text of a built-in spec (with its comments), e.g. to copy and edit.

    Parameters
    ----------
    name : str
        A built-in spec name (:func:`builtin_names`).

    Returns
    -------
    str

    Raises
    ------
    SpecError
        No built-in spec of that name (the message lists them).

    Examples
    --------
    >>> "[plant]" in builtin_text("unicycle")
    True
    """
    files = _builtin_files()
    if name not in files:
        raise SpecError(_missing_message(name) or f"no built-in spec {name!r} (built-in: {', '.join(sorted(files))})")
    return files[name].read_text()


def load_spec(source, overrides=()) -> Spec:
    """Load and validate a scenario spec.

    Parameters
    ----------
    source : str or Path or dict
        A built-in name (see :func:`builtin_names`), a path to a ``.toml`` spec, a path to a ``summary.json`` written
        by ``geosmc simulate`` (its ``spec`` entry is used), or a dict of tables.
    overrides : sequence of str
        ``"table.key=VALUE"`` with VALUE in TOML syntax, e.g. ``"plant.J=[[10,0,0],[0,12,0],[0,0,8]]"``.

    Returns
    -------
    Spec

    Raises
    ------
    SpecError
        (a ValueError) naming the offending key: unknown keys, wrong shapes, non-finite values, non-SPD inertia,
        non-positive gains, a reference kind that does not fit the system, ...

    Examples
    --------
    >>> spec = load_spec("unicycle", ["controller.k_s=3.0"])
    >>> spec.kind, spec["controller"]["k_s"], spec["run"]["t_end"]
    ('unicycle', 3.0, 200.0)
    >>> load_spec("unicycle", ["controller.k_b=1.5"])
    Traceback (most recent call last):
    ...
    geosmc.spec.fields.SpecError: controller.k_b: must be > 2, got 1.5
    """
    if isinstance(source, dict):  # a dict of tables, or Spec.to_dict() (its name, source and overrides kept)
        data = {k: v for k, v in source.items() if k not in ("name", "source", "overrides")}
        prior = list(source.get("overrides", [])) if isinstance(source.get("overrides", []), list) else []
        return resolve(str(source.get("name", "custom")), str(source.get("source", "dict")), data,
                       list(overrides), prior=prior)
    s = str(source)
    p = Path(s)
    if s in builtin_names() and not p.exists():
        return resolve(s, f"builtin:{s}", tomllib.loads(builtin_text(s)), list(overrides))
    if not p.exists():
        missing = _missing_message(s)
        if missing is not None:
            raise SpecError(f"spec {s!r}: {missing}")
        raise SpecError(f"spec {s!r}: no such file and no built-in spec of that name "
                        f"(built-in: {', '.join(builtin_names())})")
    if p.is_dir():
        raise SpecError(f"spec {s!r}: is a folder, expected a .toml file")
    try:
        text = p.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise SpecError(f"spec {s!r}: cannot read ({exc})") from None
    if p.suffix == ".json":
        try:
            doc = json.loads(text)
        except json.JSONDecodeError as exc:
            raise SpecError(f"spec {s!r}: invalid JSON ({exc})") from None
        doc = doc.get("spec", doc) if isinstance(doc, dict) else doc
        if not isinstance(doc, dict):
            raise SpecError(f"spec {s!r}: expected a JSON object")
        name = doc.get("name", p.stem)
        data = {k: v for k, v in doc.items() if k not in ("name", "source", "overrides")}
        return resolve(name, str(p), data, list(overrides), prior=list(doc.get("overrides", [])))
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SpecError(f"spec {s!r}: invalid TOML ({exc})") from None
    return resolve(p.stem, str(p), doc, list(overrides))


def parse_override(item: str) -> tuple:
    """Parse one ``"table.key=VALUE"`` override (the command line's ``--set``).

    Parameters
    ----------
    item : str
        ``table.key=VALUE``; VALUE is parsed as a TOML value (bare words become strings).

    Returns
    -------
    tuple
        (table, key, value).

    Raises
    ------
    SpecError
        No ``=``, a key that is not ``table.key``, or an unknown table.

    Examples
    --------
    >>> parse_override("controller.lambda=0.05")
    ('controller', 'lambda', 0.05)
    """
    if "=" not in item:
        raise SpecError(f"--set {item!r}: expected KEY=VALUE, e.g. controller.lambda=0.05")
    key, raw = item.split("=", 1)
    key = key.strip()
    parts = key.split(".")
    if len(parts) != 2 or not all(parts):
        raise SpecError(f"--set {item!r}: KEY must be table.key (tables: {', '.join(TABLES)})")
    table, name = parts
    if table not in TABLES:
        raise SpecError(f"{key}: unknown table {table!r} (tables: {', '.join(TABLES)})")
    raw = raw.strip()
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        if raw and all(c.isalnum() or c in "_-" for c in raw):
            value = raw  # a bare word: backend=python, kind=track
        else:
            raise SpecError(f"{key}: cannot parse value {raw!r} (TOML syntax: 0.05, [1, 2, 3], \"text\")") from None
    return table, name, value


def resolve(name: str, source: str, doc: dict, overrides: list, *, prior=()) -> Spec:
    """Apply ``overrides`` to the tables ``doc`` and validate; ``prior`` (overrides already contained in ``doc``) is
    only recorded."""
    from . import campaign as _campaign  # (campaign imports this module's check_table)
    from ..systems import kit as _kit

    if not isinstance(doc, dict):
        raise SpecError("spec: expected tables")
    doc = copy.deepcopy(doc)
    for t in doc:
        if t not in TABLES:
            raise SpecError(f"{t}: unknown table (tables: {', '.join(TABLES)})")
        if not isinstance(doc[t], dict):
            raise SpecError(f"{t}: must be a table")
    for t in TABLES:
        doc.setdefault(t, {})
    for item in overrides:
        table, key, value = parse_override(item)
        if key == "kind" and table in ("reference", "controller") and doc[table].get("kind") != value:
            # a new kind: the old kind's parameters do not carry over, the new kind's defaults do — except the keys
            # the system keeps (SystemKit.keep_on_kind_change: the controller's lambda, k_s, which every controller
            # kind has — the baselines' gains are matched to them, geosmc.spec.baselines — and e.g. a model inertia)
            try:
                keep = _kit.get(doc["system"].get("kind")).keep_on_kind_change(table)
            except _kit.KitError:
                keep = ()
            doc[table] = {k: v for k, v in doc[table].items() if k in keep}
        if table == "campaign" and key == "region" and doc["campaign"].get("region") != value:
            for k in ("x0", "y0", "center", "radius"):  # the old region's keys do not carry over
                doc["campaign"].pop(k, None)
        if table == "initial" and key in ("q0", "rotvec0"):
            doc["initial"].pop("rotvec0" if key == "q0" else "q0", None)
        doc[table][key] = value
    kind = doc["system"].get("kind")
    extra = set(doc["system"]) - {"kind"}
    if extra:
        raise SpecError(f"system.{sorted(extra)[0]}: unknown key (system has only 'kind')")
    try:
        kit = _kit.get(kind)
    except _kit.KitError as exc:
        raise SpecError(str(exc)) from None
    data = kit.validate(doc)
    data["system"] = {"kind": kind}
    data["campaign"] = _campaign.validate(kind, doc["campaign"], data["plant"])  # the kit's campaign_schema
    data = {t: data[t] for t in TABLES}
    return Spec(name=name, source=source, data=data, overrides=list(prior) + list(overrides))


def check_table(table: str, given: dict, schema: dict, context: str = "") -> dict:
    """Validate ``given`` against ``schema`` (key -> (check, default)); unknown keys are an error."""
    out = {}
    for k in given:
        if k not in schema:
            known = ", ".join(schema)
            raise SpecError(f"{table}.{k}: unknown key{context} (known: {known})")
    for k, (check, default) in schema.items():
        v = given.get(k, default)
        if v is None:
            continue
        out[k] = check(f"{table}.{k}", v)
    return out


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, float):
        return repr(v)
    return str(v)
