"""A command whose optional extra is not installed says in one line which extra to install."""
import builtins
import importlib

import pytest
from clitools import one_line_error, run

from geosmc import extras


def _hide(monkeypatch, *modules):
    """Imports of ``modules`` (and their submodules) fail as if they were not installed."""
    real_import, real_import_module = builtins.__import__, importlib.import_module

    def hidden(name):
        return any(name == m or name.startswith(m + ".") for m in modules)

    def fake_import(name, *a, **kw):
        if hidden(name):
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
        return real_import(name, *a, **kw)

    def fake_import_module(name, package=None):
        if hidden(name):
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
        return real_import_module(name, package)

    monkeypatch.setattr(builtins, "__import__", fake_import)
    monkeypatch.setattr(importlib, "import_module", fake_import_module)


@pytest.mark.parametrize("missing", ["dask", "distributed", "pyarrow"])
def test_campaign_without_the_campaign_extra(monkeypatch, capsys, tmp_path, missing):
    _hide(monkeypatch, missing)
    rc, out, err = run(capsys, "campaign", "unicycle_grid", "--samples", "2", "--out", tmp_path / "c")
    one_line_error(rc, err, "geosmc campaign needs the [campaign] extra", "pip install 'geosmc[campaign]'",
                   f"(missing: {missing})")
    assert not (tmp_path / "c").exists()


def test_require_passes_when_installed():
    extras.require("campaign", "x")  # make test installs [test], which includes every extra


def test_require_unknown_extra():
    with pytest.raises(KeyError):
        extras.require("nope", "x")
