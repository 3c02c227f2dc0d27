"""The docs' generated pages follow their sources (docs/generate.py): the kits' spec schemas (every registered kit),
the argparse parser, fmu_src/*/variables.json and the committed results JSON. Each source is edited in a temporary
copy (or a monkeypatched copy of the schema) and the page is checked to change with it."""
import argparse
import copy
import importlib.util
import json
import shutil
from pathlib import Path

import pytest

from geosmc.fmus.sources import source_dir
from geosmc.fmus.tables import ORDER
from geosmc.spec.fields import positive
from geosmc.systems import kit as _kit

DOCS = Path(__file__).resolve().parents[2] / "docs"


def _gen():
    spec = importlib.util.spec_from_file_location("geosmc_docs_generate", DOCS / "generate.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


gen = _gen()


# ------------------------------------------------------------------------------------------------------ specs
def test_specs_page_has_every_key_of_every_registered_kit():
    page = gen.specs_tables()
    for name in _kit.names():
        section = page.split(f"## `{name}`", 1)[1].split("\n## `", 1)[0]
        tables = _kit.get(name).schema_tables()
        for table in ("plant", "initial"):
            part = section.split(f"### `[{table}]`", 1)[1].split("\n### ", 1)[0]
            for key in tables[table]:
                assert f"| `{key}` |" in part, (name, table, key)
        for table in ("controller", "reference"):
            for kind, schema in tables[table].items():
                part = section.split(f"### `[{table}]` `kind = \"{kind}\"`", 1)[1].split("\n### ", 1)[0]
                for key in schema:
                    assert f"| `{key}` |" in part, (name, table, kind, key)


def test_specs_page_follows_an_edited_schema(monkeypatch):
    """A key added to (and a default changed in) a copy of the spacecraft's plant schema shows on the page."""
    k = _kit.get("spacecraft")
    before = gen.specs_tables()
    plant = copy.copy(k.module.PLANT)
    plant["my_new_key"] = (positive(), 1.25)
    check, _ = plant["tau_max"]
    plant["tau_max"] = (check, 0.375)
    monkeypatch.setattr(k.module, "PLANT", plant)
    after = gen.specs_tables()
    assert after != before
    section = after.split("## `spacecraft`", 1)[1].split("\n## `", 1)[0]
    assert "| `my_new_key` | `1.25` | real > 0 |" in section
    assert "| `tau_max` | `0.375` | real ≥ 0 |" in section
    assert "my_new_key" not in before


def test_specs_page_iterates_the_registry():
    """A kit registered at run time gets its section (the page lists the registry, not a closed list)."""
    rotor = type(_kit.get("rotor"))

    class Twin(rotor):
        name = "rotor_docs_twin"
        title = "a second rotor, registered by this test"

    _kit.register(Twin())
    try:
        page = gen.specs_tables()
    finally:
        _kit.unregister("rotor_docs_twin")
    assert "## `rotor_docs_twin`" in page and "a second rotor, registered by this test." in page
    assert "## `rotor_docs_twin`" not in gen.specs_tables()


def test_builtin_specs_list_is_every_builtin_spec():
    """docs/specs.md's list of built-in specs is `geosmc spec list`'s (no hand count): every name with its system
    and its file's first comment paragraph; the count in its first line is theirs."""
    from geosmc.spec import builtin_names, builtin_text, load_spec

    page = gen.builtin_specs_list()
    names = builtin_names()
    assert page.startswith(f"{len(names)} built-in specs") and len(names) >= 10
    rows = [line for line in page.splitlines() if line.startswith("| `")]
    assert [r.split("`")[1] for r in rows] == names
    for n, row in zip(names, rows):
        assert f"| `{load_spec(n).kind}` |" in row
        assert builtin_text(n).splitlines()[0].lstrip("# ").strip() in row


# -------------------------------------------------------------------------------------------------------- cli
def _subparsers(parser):
    for a in parser._actions:
        if isinstance(a, argparse._SubParsersAction):
            return a.choices
    return {}


def test_cli_page_has_every_command_and_option():
    from geosmc.cli import build_parser

    parser = build_parser()
    page = gen.cli_reference(parser)
    for name, sub in _subparsers(parser).items():
        section = page.split(f"## `geosmc {name}`", 1)[1].split("\n## `", 1)[0]
        for a in sub._actions:
            if isinstance(a, argparse._HelpAction):
                continue
            for opt in a.option_strings:
                assert f"`{opt}`" in section, (name, opt)


def test_cli_page_follows_the_parser():
    from geosmc.cli import build_parser

    parser = build_parser()
    before = gen.cli_reference(parser)
    _subparsers(parser)["simulate"].add_argument("--my-new-flag", type=float, default=0.5,
                                                  help="a flag added by this test")
    after = gen.cli_reference(parser)
    assert after != before
    section = after.split("## `geosmc simulate`", 1)[1].split("\n## `", 1)[0]
    assert "| `--my-new-flag` | `0.5` | a flag added by this test |" in section


# ------------------------------------------------------------------------------------------------------- FMUs
def test_one_page_per_model_with_every_variable():
    decls = gen.fmu_declarations()
    assert sorted(d["name"] for d in decls) == sorted(p.parent.name for p in Path(source_dir()).glob("*/variables.json"))
    for d in decls:
        page = gen.fmu_page(d)
        rows = [ln for ln in page.splitlines() if ln.startswith("| `")]
        want = [v["name"] for v in sorted((v for v in d["variables"] if v["causality"] != "local"),
                                          key=lambda v: ORDER[v["causality"]])]
        assert [r.split("`")[1] for r in rows] == want, d["name"]


def test_model_page_follows_an_edited_variables_json(tmp_path):
    src = tmp_path / "fmu_src"
    shutil.copytree(Path(source_dir()) / "SpacecraftSMC", src / "SpacecraftSMC")
    before = {p.name: p.read_text() for p in gen.write_all(tmp_path / "a", fmu_src=src) if p.parent.name == "models"}
    path = src / "SpacecraftSMC" / "variables.json"
    decl = json.loads(path.read_text())
    tau_max = next(v for v in decl["variables"] if v["name"] == "tau_max")
    tau_max["start"] = 0.3
    decl["variables"].append({"name": "my_new_output", "causality": "output", "variability": "continuous",
                              "unit": "N.m", "description": "added by this test"})
    path.write_text(json.dumps(decl))
    written = gen.write_all(tmp_path / "b", fmu_src=src)
    after = {p.name: p.read_text() for p in written if p.parent.name == "models"}
    assert list(after) == ["SpacecraftSMC.md"] == list(before)
    assert after != before
    page = after["SpacecraftSMC.md"]
    assert "| `tau_max` | parameter | N.m | 0.3 |" in page
    assert "| `my_new_output` | output | N.m |" in page and "added by this test" in page


# ---------------------------------------------------------------------------------------------------- results
def test_results_page_renders_the_commands_json_with_its_stamp(tmp_path):
    from geosmc.compare import table_markdown

    committed = sorted(p for p in (DOCS / "results").glob("compare_*/compare.json"))
    assert committed, "make results: no compare.json committed under docs/results"
    folder = tmp_path / "results" / "mine"
    folder.mkdir(parents=True)
    data = json.loads(committed[0].read_text())
    (folder / "compare.json").write_text(json.dumps(data))
    stamp = {"title": "my run", "commit": "abc1234", "machine": "box (x86_64, 2 cores)", "date": "2026-01-01 00:00 UTC",
             "command": "python -m geosmc.cli compare spacecraft_slew --out OUT"}
    (folder / "stamp.json").write_text(json.dumps(stamp))
    page = gen.results_tables(tmp_path / "results")
    assert "## my run" in page and "`abc1234`" in page and "`box (x86_64, 2 cores)`" in page
    assert table_markdown(data["rows"]) in page
    data["rows"][0]["final_pose_error"] = 0.125
    (folder / "compare.json").write_text(json.dumps(data))
    assert "1.25e-01" in gen.results_tables(tmp_path / "results")


@pytest.mark.parametrize("folder", sorted(p.name for p in (DOCS / "results").iterdir() if p.is_dir()))
def test_every_committed_result_is_stamped(folder):
    stamp = json.loads((DOCS / "results" / folder / "stamp.json").read_text())
    assert {"commit", "machine", "date", "command", "title"} <= set(stamp)
    assert stamp["commit"] and stamp["machine"]
