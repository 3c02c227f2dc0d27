"""The FMU variable tables, generated from ``fmu_src/<Model>/variables.json`` (the one source of the variables):
the docs' model pages (docs/generate.py, ``make docs``) use :func:`model_table` and :func:`units_table`;
``python -m geosmc.fmus.tables [--write FILE | --check FILE]`` replaces (checks) the tables between the two marker
lines below in any Markdown file.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from .sources import MODELS, source_dir

BEGIN = "<!-- BEGIN generated FMU variable tables: python -m geosmc.fmus.tables --write README.md -->"
END = "<!-- END generated FMU variable tables -->"
ORDER = {"input": 0, "output": 1, "parameter": 2, "local": 3}


def _num(x) -> str:
    return repr(float(x)).removesuffix(".0") if float(x) != int(float(x)) or abs(float(x)) >= 1e16 else str(int(float(x)))


def _default(var) -> str:
    start = var.get("start")
    if start is None:
        return "(calculated)" if var["causality"] != "input" else ""
    shape = var.get("shape", [])
    if not isinstance(start, list):
        return _num(start) + (" (each)" if shape else "")
    if len(shape) == 2:
        n, m = shape
        return "[" + ", ".join("[" + ", ".join(_num(x) for x in start[i * m:(i + 1) * m]) + "]" for i in range(n)) + "]"
    return "[" + ", ".join(_num(x) for x in start) + "]"


def _name(var) -> str:
    shape = var.get("shape", [])
    return f"`{var['name']}`" + (f" [{'×'.join(map(str, shape))}]" if shape else "")


def model_table(decl: dict) -> str:
    L = [f"**{decl['name']}** — {decl.get('description', '')}. Default experiment: {_num(decl['stopTime'])} s at "
         f"{_num(decl['stepSize'])} s.", "",
         "| name | causality | unit | default | display unit | description |", "|---|---|---|---|---|---|"]
    vars_ = sorted((v for v in decl["variables"] if v["causality"] != "local"), key=lambda v: ORDER[v["causality"]])
    for v in vars_:
        desc = v.get("description", "").replace("|", "\\|")
        L.append(f"| {_name(v)} | {v['causality']} | {v.get('unit', '') or ''} | {_default(v)} | "
                 f"{v.get('displayUnit', '') or ''} | {desc} |")
    return "\n".join(L)


def _generator():
    """fmu_src/tools/generate.py (the units' definitions live there, next to the XML they go into)."""
    import importlib.util
    spec = importlib.util.spec_from_file_location("geosmc_fmu_generate", source_dir() / "tools" / "generate.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def units_table(decls) -> str:
    gen = _generator()
    used = sorted({v["unit"] for d in decls for v in d["variables"] if v.get("unit")})
    # the derivatives' units too (der(x) of every state: the state's unit per second)
    used = sorted(set(used) | {gen.DERIVATIVE_UNIT[v.get("unit")] for d in decls for v in d["variables"]
                               if v.get("state")})
    L = ["Units (`<UnitDefinitions>` of both versions: every unit with its `<BaseUnit>`, SI exponents, factor 1; a "
         "state derivative `der(x)` has the unit of x per second; display value = factor × value):", "",
         "| unit | SI base units | display units |", "|---|---|---|"]
    for u in used:
        base = " ".join(f"{k}{'' if e == 1 else e}" for k in gen.BASE_ORDER for e in [gen.UNITS[u].get(k)] if e)
        disp = ", ".join(f"{n} (× {gen.DISPLAY_UNITS[n][1]:.10g})" for n in sorted(gen.DISPLAY_UNITS)
                         if gen.DISPLAY_UNITS[n][0] == u)
        L.append(f"| {u} | {base} | {disp} |")
    return "\n".join(L)


def tables() -> str:
    root = source_dir()
    decls = [json.loads((root / m / "variables.json").read_text()) for m in MODELS]
    parts = [model_table(d) for d in decls]
    note = ("FMI 2.0 names an array's elements `R[1,1]` … `R[3,3]` (row-major), `tau[1]`, `tau[2]`; FMI 3.0 has one "
            "array variable per name (`R` with two `<Dimension>`s) and `time` at value reference 0.")
    return "\n".join([BEGIN, "", note, "", units_table(decls), "", "\n\n".join(parts), "", END])


def replace_in(text: str) -> str:
    if text.count(BEGIN) != 1 or text.count(END) != 1:
        raise ValueError("README: the generated-table markers are missing or repeated")
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    return head + tables() + tail


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--write", metavar="README", help="replace the tables in this file")
    g.add_argument("--check", metavar="README", help="exit 1 when this file's tables are not the generated ones")
    a = ap.parse_args(argv)
    if not (a.write or a.check):
        print(tables())
        return 0
    p = Path(a.write or a.check)
    text = p.read_text()
    new = replace_in(text)
    if a.check:
        if new != text:
            print(f"{p}: the FMU variable tables are out of date; run `make readme`", file=sys.stderr)
            return 1
        return 0
    if new != text:
        p.write_text(new)
    return 0


if __name__ == "__main__":
    sys.exit(main())
