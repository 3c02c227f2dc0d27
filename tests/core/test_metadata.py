"""Packaging metadata: one version source, the license, the citation, the core install and its extras."""
import re
from pathlib import Path

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

import geosmc

ROOT = Path(__file__).resolve().parents[2]
PROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())


def test_one_version_source():
    assert "version" not in PROJECT["project"] and "version" in PROJECT["project"]["dynamic"]
    assert PROJECT["tool"]["setuptools"]["dynamic"]["version"] == {"attr": "geosmc._version.__version__"}
    cff = (ROOT / "CITATION.cff").read_text()
    assert re.search(r"^version: (\S+)$", cff, re.M).group(1) == geosmc.__version__
    assert f"## [{geosmc.__version__}]" in (ROOT / "CHANGELOG.md").read_text()


def test_license_is_bsd_3_clause():
    text = (ROOT / "LICENSE").read_text()
    assert text.startswith("BSD 3-Clause License") and "Neither the name of the copyright holder" in text
    assert "license: BSD-3-Clause" in (ROOT / "CITATION.cff").read_text()


def test_citation_names_the_paper():
    cff = (ROOT / "CITATION.cff").read_text()
    assert "preferred-citation:" in cff
    assert "Geometric Control of Mechanical Systems with Symmetries Based on Sliding Modes" in cff
    assert "family-names: Espindola" in cff and "family-names: Tang" in cff


def _names(reqs):
    return {re.split(r"[\[<>=;! ]", r, maxsplit=1)[0].lower() for r in reqs}


def test_core_install_is_what_the_design_needs():
    core = _names(PROJECT["project"]["dependencies"])
    assert {"numpy", "scipy", "fmpy", "control", "matplotlib"} <= core
    assert not core & {"dask", "pyarrow", "bokeh", "libcosimpy", "ecospy", "sphinx"}
    extras = PROJECT["project"]["optional-dependencies"]
    assert _names(extras["campaign"]) == {"dask", "pyarrow", "bokeh"}
    assert {"libcosimpy", "ecospy"} <= _names(extras["interop"])
    # [test] is everything, so that make test (which installs it) runs the whole suite
    test = " ".join(extras["test"])
    for extra in extras:
        if extra != "test":
            assert extra in test.split("geosmc[", 1)[1], extra


def test_py_typed_shipped():
    assert (ROOT / "geosmc" / "py.typed").is_file()
    assert "py.typed" in PROJECT["tool"]["setuptools"]["package-data"]["geosmc"]
