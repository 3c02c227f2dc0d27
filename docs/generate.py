"""The generated pages of the documentation site, written before Sphinx reads the sources (docs/conf.py calls
:func:`write_all`; ``python docs/generate.py`` does the same by hand).

Every generated page comes from one source, so that no table is typed by hand:

- ``generated/specs_tables.md``: every key, default and rule of every registered system kit's spec schema
  (:func:`geosmc.systems.kit.names` / ``SystemKit.schema_tables``, the shared ``[run]`` and ``[campaign]`` keys);
- ``generated/builtin_specs.md``: every built-in spec (``geosmc.spec.builtin_names``) with its system and the first
  paragraph of its file's comment;
- ``generated/cli_reference.md``: every subcommand and option of ``geosmc.cli.build_parser()``;
- ``fmus/models/<Model>.md`` and ``generated/fmu_units.md``: one page per ``fmu_src/*/variables.json``;
- ``generated/results_tables.md``: the tables of the JSON files under ``docs/results/`` (written by ``make results``:
  the commands' own JSON output, each folder stamped with the commit and the machine in ``stamp.json``);
- ``generated/comparisons.md``: ``comparisons.md.in`` (the prose of the comparison page) with each ``{{ … }}``
  replaced by a value of those JSON files (:func:`render`: strict, a missing record or field fails the build).

The generated files are not committed (``docs/.gitignore``); tests/docs/test_generated_pages.py checks that each
page follows its source.
"""
from __future__ import annotations

import argparse
import inspect
import json
import math
import os
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent


# ------------------------------------------------------------------------------------------------------ specs
def _fmt_default(v) -> str:
    if v is None:
        return "(optional)"
    if isinstance(v, float) and (math.isnan(v) or math.isinf(v)):
        return str(v)
    return "`" + json.dumps(v, ensure_ascii=False) + "`"


def _rule(check) -> str:
    doc = getattr(check, "doc", None)
    return str(doc).replace("|", "\\|") if doc else ""


def _table(schema: dict) -> list:
    L = ["| key | default | rule |", "|---|---|---|"]
    for key, (check, default) in schema.items():
        L.append(f"| `{key}` | {_fmt_default(default)} | {_rule(check)} |")
    return L


def _kit_prose(k) -> str:
    """The docstring of the kit's schema module (units and cross-key rules live there), else of its kit module."""
    mod = getattr(k, "module", None) or sys.modules.get(type(k).__module__)
    doc = inspect.getdoc(mod) if mod is not None else ""
    return doc or ""


def specs_tables(kits=None) -> str:
    """Markdown of every key of every registered system kit's spec (``kits``: names, default all registered)."""
    from geosmc.spec import load_spec
    from geosmc.spec.campaign import COMMON
    from geosmc.spec.common import run_schema
    from geosmc.systems import kit as _kit

    L = []
    for name in kits or _kit.names():
        k = _kit.get(name)
        L += [f"## `{name}`", "", k.title + ".", ""]
        if k.builtin_specs:
            L += ["Built-in specs: " + ", ".join(f"`{s}`" for s in k.builtin_specs) + ".", ""]
        prose = _kit_prose(k)
        if prose:
            L += ["```text", prose, "```", ""]
        tables = k.schema_tables()
        L += ["### `[plant]`", ""] + _table(tables["plant"]) + [""]
        for table in ("controller", "reference"):
            for kind, schema in tables[table].items():
                L += [f"### `[{table}]` `kind = \"{kind}\"`", ""]
                L += (_table(schema) if schema else ["(no keys)"]) + [""]
        L += ["### `[initial]`", ""] + _table(tables["initial"]) + [""]
        if k.builtin_specs:
            run = load_spec(k.builtin_specs[0])["run"]
            L += ["### `[run]`", "", f"Defaults of `{k.builtin_specs[0]}`; `h_int` ≤ `h`, `t_end` a multiple of `h`.",
                  ""] + _table(run_schema(run)) + [""]
        if k.campaign_schema is not None:
            L += ["### `[campaign]`", ""] + _table({**k.campaign_schema, **COMMON}) + [""]
    return "\n".join(L)


def _spec_summary(text: str) -> str:
    """The first paragraph of a spec file's leading comment (its description), on one line."""
    lines = []
    for line in text.splitlines():
        if not line.startswith("#"):
            break
        words = line.lstrip("#").strip()
        if not words and lines:
            break
        lines.append(words)
    return " ".join(w for w in lines if w).replace("|", "\\|")


def builtin_specs_list() -> str:
    """Markdown table of every built-in spec (``geosmc spec list``: geosmc/specs and each registered kit's own)."""
    from geosmc.spec import builtin_names, builtin_text, load_spec

    names = builtin_names()
    L = [f"{len(names)} built-in specs (`geosmc spec list`):", "", "| spec | system | what |", "|---|---|---|"]
    for n in names:
        L.append(f"| `{n}` | `{load_spec(n).kind}` | {_spec_summary(builtin_text(n))} |")
    return "\n".join(L) + "\n"


# -------------------------------------------------------------------------------------------------------- cli
def _subcommands(parser):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            helps = {a.dest: a.help for a in action._choices_actions}
            for name, sub in action.choices.items():
                yield name, helps.get(name, ""), sub


def _options_table(parser) -> list:
    L = ["| option | default | help |", "|---|---|---|"]
    for a in parser._actions:
        if isinstance(a, (argparse._HelpAction, argparse._SubParsersAction)):
            continue
        names = ", ".join(f"`{o}`" for o in a.option_strings) or f"`{a.metavar or a.dest}`"
        default = "" if a.default in (None, False, argparse.SUPPRESS) or not a.option_strings else f"`{a.default}`"
        text = (a.help or "").replace("%(default)s", str(a.default)).replace("%%", "%").replace("|", "\\|")
        L.append(f"| {names} | {default} | {' '.join(text.split())} |")
    return L


def cli_reference(parser=None) -> str:
    """Markdown of every subcommand of the ``geosmc`` parser: its options table and its ``--help``."""
    from geosmc.cli import build_parser

    old = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = "110"
    try:
        parser = parser or build_parser()
        L = ["## `geosmc`", "", "```text", parser.format_help().rstrip(), "```", ""]
        for name, help_, sub in _subcommands(parser):
            L += [f"## `geosmc {name}`", "", " ".join((help_ or "").split()), ""]
            L += _options_table(sub) + ["", "```text", sub.format_help().rstrip(), "```", ""]
    finally:
        if old is None:
            os.environ.pop("COLUMNS", None)
        else:
            os.environ["COLUMNS"] = old
    return "\n".join(L)


# ------------------------------------------------------------------------------------------------------- FMUs
def fmu_declarations(src: Path | None = None) -> list:
    """The parsed ``<src>/*/variables.json`` (default: the package's fmu_src), sorted by model name."""
    from geosmc.fmus.sources import source_dir

    src = Path(src) if src is not None else Path(source_dir())
    return [json.loads(p.read_text()) for p in sorted(src.glob("*/variables.json"))]


def fmu_page(decl: dict) -> str:
    """One model's page: its description, default experiment and variable table (inputs, outputs, parameters)."""
    from geosmc.fmus.tables import model_table

    name = decl["name"]
    L = [f"# {name}", "", f"Generated from `fmu_src/{name}/variables.json`.", "", model_table(decl), ""]
    return "\n".join(L)


def fmu_units(decls) -> str:
    from geosmc.fmus.tables import units_table

    note = ("FMI 2.0 names an array's elements `R[1,1]` … `R[3,3]` (row-major), `tau[1]`, `tau[2]`; FMI 3.0 has one "
            "array variable per name (`R` with two `<Dimension>`s) and `time` at value reference 0.")
    return note + "\n\n" + units_table(decls) + "\n"


# ---------------------------------------------------------------------------------------------------- results
def _stamp_line(stamp: dict) -> str:
    return (f"Measured at commit `{stamp.get('commit', '?')}` on `{stamp.get('machine', '?')}` "
            f"({stamp.get('date', '?')}), by `{stamp.get('command', '?')}`.")


# cli_bench.json: case -> (numerator command, denominator, target key)
_CLI_CASES = (("help", "help", "bare", "help_over_bare_python_max"),
              ("version", "version", "bare", "version_over_bare_python_max"),
              ("simulate", "simulate", "imports", "simulate_over_imports_plus_run_max"),
              ("report_check", "report", "simulate_spec", "report_check_over_simulate_max"))


def _cli_bench_table(b: dict) -> list:
    """The whole-process ratios of ``geosmc bench --cli-only`` (its cli_bench.json) as a table."""
    cmds, targets = b.get("commands", {}), b.get("targets", {})
    L = [f"Whole processes, back to back, medians of {b.get('repeat', '?')} pairs.", "",
         "| process | against | wall ratio | CPU ratio | target | wall s |", "|---|---|---|---|---|---|"]
    for case, num, den, tkey in _CLI_CASES:
        r = b.get(case)
        if not r:
            continue
        against = cmds.get(den, den) + (" + the run's own setup and loop" if case == "simulate" else "")
        t = targets.get(tkey)
        met = "" if t is None else (" (met)" if r["ratio_wall"] <= t else " (not met)")
        L.append(f"| `{cmds.get(num, num)}` | `{against}` | {r['ratio_wall']:.2f}× | {r['ratio_cpu']:.2f}× | "
                 f"≤ {t:g}×{met} | {r['wall_s']:.3g} |" if t is not None else
                 f"| `{cmds.get(num, num)}` | `{against}` | {r['ratio_wall']:.2f}× | {r['ratio_cpu']:.2f}× | | "
                 f"{r['wall_s']:.3g} |")
    return L


def results_tables(results: Path | None = None) -> str:
    """Markdown of the committed measurements under ``results`` (default docs/results): each folder holds the JSON a
    command wrote and ``stamp.json`` (commit, machine, date, command)."""
    from geosmc.compare import table_markdown

    results = Path(results) if results is not None else DOCS / "results"
    L = []
    for folder in sorted(p for p in results.iterdir() if p.is_dir()) if results.is_dir() else []:
        stamp_p = folder / "stamp.json"
        if not stamp_p.is_file():
            continue
        stamp = json.loads(stamp_p.read_text())
        L += [f"## {stamp.get('title', folder.name)}", "", _stamp_line(stamp), ""]
        cmp_p = folder / "compare.json"
        if cmp_p.is_file():
            data = json.loads(cmp_p.read_text())
            meta = data.get("meta", data)  # compare.json keeps backend and gain rule at its top level
            if meta.get("backend"):
                L += [f"Backend: `{meta['backend']}`; gain rule: `{meta.get('gain_rule', '?')}`.", ""]
            L += [table_markdown(data["rows"]), ""]
        if (folder / "measure.json").is_file():
            L += ["Figures of the [comparison page](comparisons.md) (`measure.json`).", ""]
        bench_p = folder / "cli_bench.json"
        if bench_p.is_file():
            L += _cli_bench_table(json.loads(bench_p.read_text())) + [""]
        for fig in sorted(folder.glob("*.png")):
            L += [f"![{fig.stem}](/results/{folder.name}/{fig.name})", ""]
    return "\n".join(L) if L else "No results committed yet (`make results`).\n"


# ------------------------------------------------------------------------------------------------ comparisons
class TemplateError(Exception):
    """A placeholder of a page template that does not evaluate (a missing record, row or field): the build fails."""


# compare.json's columns under the short names a template uses
COLUMNS = {"ts3": "settling_time_0.001_s", "ts6": "settling_time_1e-06_s", "rms": "rms_error_after_settling",
           "peak": "peak_tau_Nm", "energy": "integral_tau2_N2m2s", "wheel": "peak_wheel_speed_rad_s",
           "tsat": "time_in_saturation_s", "tv": "chattering_Nm_per_s", "final": "final_pose_error",
           "rate": "slowest_linear_rate_per_s", "poles": "linear_poles"}
# the formats of the results tables (geosmc.compare.table_markdown), for cells a template lays out itself
CELL = {"ts3": ".1f", "ts6": ".1f", "rms": ".2e", "peak": ".3g", "energy": ".3g", "wheel": ".4g", "tsat": ".4g",
        "tv": ".3g", "final": ".2e", "rate": ".4g"}


class Strict(dict):
    """A JSON object whose missing key raises a KeyError naming where it was looked for."""

    def __init__(self, data, where: str):
        super().__init__(data)
        self.where = where

    def __getitem__(self, key):
        if key not in self:
            raise KeyError(f"{self.where}: no field {key!r} (has {', '.join(map(str, self)) or 'none'})")
        v = dict.__getitem__(self, key)
        return Strict(v, f"{self.where}.{key}") if isinstance(v, dict) else v

    __getattr__ = __getitem__


def fmt(v, spec: str = ".4g") -> str:
    """One number as the page shows it: a Python format spec, ``sN`` (N significant digits, 1.23e-4 below 1e-2),
    a trailing ``?`` to show None (never, NaN) as —; a string as it is; None without ``?`` is an error."""
    dash = spec.endswith("?")
    spec = spec.rstrip("?")
    if isinstance(v, str):
        return v
    if v is None or (isinstance(v, float) and math.isnan(v)):
        if dash:
            return "—"
        raise TemplateError("a number is None (never / NaN): add '?' to the format to show it as —")
    if spec.startswith("s"):
        n = int(spec[1:])
        if v != 0 and (abs(v) < 1e-2 or abs(v) >= 1e5):
            m, e = f"{v:.{n - 1}e}".split("e")
            return f"{m}e{int(e)}"
        return f"{v:.{n}g}"
    return format(v, spec)


class Records:
    """The folders of docs/results a template refers to, read once (``results``: default docs/results)."""

    def __init__(self, results: Path):
        self.results = Path(results)
        self.used: list = []
        self._cache: dict = {}

    def folder(self, name: str) -> Path:
        f = self.results / name
        if not (f / "stamp.json").is_file():
            raise TemplateError(f"no recorded folder {f} (python docs/record_results.py {name})")
        if name not in self.used:
            self.used.append(name)
        return f

    def json(self, name: str, file: str) -> Strict:
        key = (name, file)
        if key not in self._cache:
            p = self.folder(name) / file
            if not p.is_file():
                raise TemplateError(f"{name}: no {file}")
            self._cache[key] = Strict(json.loads(p.read_text()), f"{name}/{file}")
        return self._cache[key]

    def stamp(self, name: str) -> Strict:
        return self.json(name, "stamp.json")

    def compare(self, name: str) -> Strict:
        return self.json(name, "compare.json")

    def row(self, name: str, controller: str, case: str = "nominal") -> Strict:
        rows = [r for r in self.compare(name)["rows"] if r["controller"] == controller and r["case"] == case]
        if len(rows) != 1:
            raise KeyError(f"{name}/compare.json: {len(rows)} rows for controller {controller!r}, case {case!r}")
        r = rows[0]
        return Strict({**r, **{k: r[c] for k, c in COLUMNS.items() if c in r},
                       "gains_": json.loads(r["gains"]) if "gains" in r else {}}, f"{name}[{controller}, {case}]")

    def measure(self, name: str) -> Strict:
        return self.json(name, "measure.json")["values"]


def _namespace(rec: Records) -> dict:
    import numpy as np

    def row(name, controller, case="nominal"):
        return rec.row(name, controller, case)

    def gains(name, controller, case="nominal"):
        return row(name, controller, case)["gains_"]

    def stamp(*names):
        """The measurement line of a block: commit, date and command of each record it reads."""
        parts = []
        for n in names:
            s = rec.stamp(n)
            parts.append(f"`{s['command']}` at commit `{s['commit']}` ({s['date']})")
        return "*Measured: " + "; ".join(parts) + ".*"

    def table(name):
        from geosmc.compare import table_markdown

        return table_markdown(rec.compare(name)["rows"]) + "\n\n" + stamp(name)

    def cells(name, controller, *cols, case="nominal"):
        r = row(name, controller, case)
        return " / ".join(fmt(r[c], CELL[c] + "?") for c in cols)

    def poles(name, controller, case="nominal"):
        """The linearized poles as the page writes them: −0.01 (×3), −0.02 …"""
        out, vals = [], row(name, controller, case)["poles"].split()
        i = 0
        while i < len(vals):
            j = i
            while j < len(vals) and vals[j] == vals[i]:
                j += 1
            v = vals[i].replace("-", "−")
            out.append(v if j - i == 1 else f"{v} (×{j - i})")
            i = j
        return ", ".join(out)

    def spread(values, spec=".0f"):
        """min–max of a few numbers (the same once when they round alike)."""
        lo, hi = fmt(min(values), spec), fmt(max(values), spec)
        return lo if lo == hi else f"{lo}–{hi}"

    def command(name):
        return rec.stamp(name)["command"]

    def check(cond, message):
        """A claim of the prose that the records must bear out (else the build fails: fix the sentence)."""
        if not cond:
            raise TemplateError(f"the records contradict the prose: {message}")
        return ""

    def pole(name, controller, i, case="nominal"):
        return float(row(name, controller, case)["poles"].split()[i])

    def vec(v, spec=".4g"):
        return "(" + ", ".join(fmt(float(x), spec).replace("-", "−") for x in v) + ")"

    def rel(a, b):
        return abs(a - b) / max(abs(a), abs(b)) if a != b else 0.0

    def maxrel(pairs, cols=("ts3", "ts6", "rms", "peak", "energy", "wheel", "tsat", "tv", "final")):
        """The largest relative difference of the metric columns over pairs of rows (None = None: equal)."""
        out = 0.0
        for a, b in pairs:
            for c in cols:
                x, y = a[c], b[c]
                if (x is None) != (y is None):
                    return math.inf
                if x is not None:
                    out = max(out, rel(x, y))
        return out

    def deg(e):
        """The rotation angle (degrees) of an attitude error e = ‖I − R‖_F = 2√2 sin(ϑ/2)."""
        return math.degrees(2 * math.asin(e / (2 * math.sqrt(2))))

    return {"row": row, "gains": gains, "command": command, "check": check, "pole": pole, "vec": vec, "rel": rel,
            "maxrel": maxrel, "deg": deg, "m": rec.measure, "compare": rec.compare, "stamp": stamp, "table": table,
            "cells": cells, "poles": poles, "spread": spread, "np": np, "math": math, "abs": abs, "min": min,
            "max": max, "sum": sum, "len": len, "round": round, "float": float, "sorted": sorted, "zip": zip,
            "all": all, "any": any, "tuple": tuple, "fmt": fmt, "minputs": lambda name: rec.json(name, "measure.json")[
                "inputs"], "__builtins__": {}}


def render(template: str, results: Path | None = None, *, where: str = "template") -> str:
    """Replace every ``{{ expression | format }}`` of ``template`` by its value (docs/comparisons.md.in: the
    expressions read the recorded JSON through ``row``, ``m``, ``gains``, ``table``, ``stamp`` …; format as
    :func:`fmt`, default ``.4g``). Strict: an expression that fails raises :class:`TemplateError` with its line."""
    import re

    rec = Records(Path(results) if results is not None else DOCS / "results")
    ns = _namespace(rec)
    pattern = re.compile(r"\{\{(.*?)\}\}", re.S)
    # `{% let NAME = expression %}` lines (a record's name, a row): evaluated in order, removed from the page
    for m in re.finditer(r"^\{%\s*let\s+(\w+)\s*=\s*(.*?)\s*%\}[ \t]*\n", template, re.M):
        line = template.count("\n", 0, m.start()) + 1
        try:
            ns[m.group(1)] = eval(m.group(2), ns)  # noqa: S307 — the project's own template (ns: its globals)
        except Exception as exc:  # noqa: BLE001
            raise TemplateError(f"{where}:{line}: let {m.group(1)}: {type(exc).__name__}: {exc}") from exc
    template = re.sub(r"^\{%\s*let\s+.*?%\}[ \t]*\n", "\x00\n", template, flags=re.M)  # lines kept for errors

    def sub(m):
        body = m.group(1)
        expr, _, spec = body.rpartition("|") if "|" in body else (body, "", "")  # a template's expressions use no |
        expr, spec = expr.strip(), spec.strip() or ".4g"
        line = template.count("\n", 0, m.start()) + 1
        try:
            v = eval(expr, ns)  # noqa: S307 — the project's own template
            return fmt(v, spec)
        except Exception as exc:  # noqa: BLE001 — every failure is the template's, reported with its line
            raise TemplateError(f"{where}:{line}: {{{{{body}}}}}: {type(exc).__name__}: {exc}") from exc

    return pattern.sub(sub, template).replace("\x00\n", "")


def comparisons_page(results: Path | None = None, template: Path | None = None) -> str:
    """docs/comparisons.md.in rendered from the records under docs/results."""
    template = Path(template) if template is not None else DOCS / "comparisons.md.in"
    return render(template.read_text(), results, where=template.name)


# ------------------------------------------------------------------------------------------------------ write
def _write(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    if not path.is_file() or path.read_text() != text:  # unchanged files keep their mtime: Sphinx skips them
        path.write_text(text)


def write_all(out: Path | None = None, *, fmu_src: Path | None = None, results: Path | None = None) -> list:
    """Write every generated page under ``out`` (default: this folder); returns the paths written."""
    out = Path(out) if out is not None else DOCS
    pages = {out / "generated" / "specs_tables.md": specs_tables(),
             out / "generated" / "builtin_specs.md": builtin_specs_list(),
             out / "generated" / "cli_reference.md": cli_reference(),
             out / "generated" / "results_tables.md": results_tables(results),
             out / "generated" / "comparisons.md": comparisons_page(results)}
    decls = fmu_declarations(fmu_src)
    pages[out / "generated" / "fmu_units.md"] = fmu_units(decls)
    models = out / "fmus" / "models"
    if models.is_dir():
        for stale in models.glob("*.md"):
            if stale.stem not in {d["name"] for d in decls}:
                stale.unlink()
    for d in decls:
        pages[models / f"{d['name']}.md"] = fmu_page(d)
    for p, t in pages.items():
        _write(p, t)
    return list(pages)


if __name__ == "__main__":
    for p in write_all():
        print(p)
