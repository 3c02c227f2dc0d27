"""The generated pages of the documentation site, written before Sphinx reads the sources (docs/conf.py calls
:func:`write_all`; ``python docs/generate.py`` does the same by hand).

Every generated page comes from one source, so that no table is typed by hand:

- ``generated/specs_tables.md``: every key, default and rule of every registered system kit's spec schema
  (:func:`geosmc.systems.kit.names` / ``SystemKit.schema_tables``, the shared ``[run]`` and ``[campaign]`` keys);
- ``generated/cli_reference.md``: every subcommand and option of ``geosmc.cli.build_parser()``;
- ``fmus/models/<Model>.md`` and ``generated/fmu_units.md``: one page per ``fmu_src/*/variables.json``;
- ``generated/results_tables.md``: the tables of the JSON files under ``docs/results/`` (written by ``make results``:
  the commands' own JSON output, each folder stamped with the commit and the machine in ``stamp.json``).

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
            meta = data.get("meta", {})
            if meta.get("backend"):
                L += [f"Backend: `{meta['backend']}`; gain rule: `{meta.get('gain_rule', '?')}`.", ""]
            L += [table_markdown(data["rows"]), ""]
        bench_p = folder / "cli_bench.json"
        if bench_p.is_file():
            L += _cli_bench_table(json.loads(bench_p.read_text())) + [""]
        for fig in sorted(folder.glob("*.png")):
            L += [f"![{fig.stem}](/results/{folder.name}/{fig.name})", ""]
    return "\n".join(L) if L else "No results committed yet (`make results`).\n"


# ------------------------------------------------------------------------------------------------------ write
def _write(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    if not path.is_file() or path.read_text() != text:  # unchanged files keep their mtime: Sphinx skips them
        path.write_text(text)


def write_all(out: Path | None = None, *, fmu_src: Path | None = None, results: Path | None = None) -> list:
    """Write every generated page under ``out`` (default: this folder); returns the paths written."""
    out = Path(out) if out is not None else DOCS
    pages = {out / "generated" / "specs_tables.md": specs_tables(),
             out / "generated" / "cli_reference.md": cli_reference(),
             out / "generated" / "results_tables.md": results_tables(results)}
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
