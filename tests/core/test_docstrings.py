"""The public API's numpydoc docstrings (in the spirit of python-control's control/tests/docstrings_test.py).

The public callables are the functions and classes named by ``geosmc.__all__``, by the ``__all__`` of every
subpackage of geosmc, and of the public modules ``geosmc.systems.kit``, ``geosmc.extras`` and
``geosmc.analysis.iosys``. Of those that take parameters:

- each one whose docstring has a ``Parameters`` section names every parameter there (``a, b : float`` documents
  both; ``*args``/``**kw`` need not be named);
- at least 90 % have a ``Parameters`` section.

``PENDING`` lists the callables whose modules are being refactored elsewhere (their docstrings come after the
move); they count in the 90 % like every other callable.
"""
import importlib
import inspect
import pkgutil
import sys

import pytest
from numpydoc.docscrape import NumpyDocString

import geosmc

EXTRA_MODULES = ["geosmc.systems.kit", "geosmc.extras", "geosmc.analysis.iosys",
                 # the paper kits' two runners and their problem objects (the one route from a spec to a run)
                 "geosmc.systems.spacecraft.fmu", "geosmc.systems.spacecraft.twin",
                 "geosmc.systems.unicycle.fmu", "geosmc.systems.unicycle.twin"]
PENDING: set = set()  # callables whose docstrings are waiting for a move (none now)


def _modules():
    names = ["geosmc"] + [f"geosmc.{m.name}" for m in pkgutil.iter_modules(geosmc.__path__) if m.ispkg]
    out = []
    for n in names + EXTRA_MODULES:
        importlib.import_module(n)
        out.append(sys.modules[n])  # geosmc.simulate: the subpackage, not the function of that name
    return out


def _public_callables():
    seen = {}
    for mod in _modules():
        for name in getattr(mod, "__all__", ()):
            if name.startswith("__"):
                continue
            obj = getattr(mod, name)
            if not (inspect.isfunction(obj) or inspect.isclass(obj)):
                continue
            key = f"{obj.__module__}.{obj.__qualname__}"
            seen.setdefault(key, obj)
    return seen


def _parameters(obj):
    try:
        sig = inspect.signature(obj)
    except (TypeError, ValueError):
        return None
    return [p.name for p in sig.parameters.values()
            if p.name not in ("self", "cls") and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]


def _documented(obj):
    """The names of the Parameters / Other Parameters sections, or None without a Parameters section."""
    doc = NumpyDocString(inspect.getdoc(obj) or "")
    entries = list(doc["Parameters"]) + list(doc["Other Parameters"])
    if not doc["Parameters"]:
        return None
    return {n.strip().lstrip("*") for e in entries for n in e.name.split(",")}


CALLABLES = {k: v for k, v in _public_callables().items() if _parameters(v)}


def test_the_public_api_is_found():
    assert len(CALLABLES) >= 80
    for name in ("geosmc.spec.load.load_spec", "geosmc.control.sliding_mode.SlidingModeTracking",
                 "geosmc.systems.kit.register", "geosmc.simulate.simulator.simulate"):
        assert name in CALLABLES, name


@pytest.mark.parametrize("key", sorted(CALLABLES))
def test_every_parameter_is_documented(key):
    obj = CALLABLES[key]
    documented = _documented(obj)
    if documented is None:
        if key in PENDING:
            pytest.skip("docstring pending: its module is being moved")
        pytest.fail(f"{key}: no Parameters section")
    missing = [p for p in _parameters(obj) if p not in documented]
    assert not missing, f"{key}: parameters not documented: {missing}"


def test_most_public_callables_have_a_parameters_section():
    have = [k for k, v in CALLABLES.items() if _documented(v) is not None]
    share = len(have) / len(CALLABLES)
    assert share >= 0.90, f"{len(have)}/{len(CALLABLES)} = {share:.1%} have a Parameters section"


def test_pending_is_not_stale():
    """Remove an entry from PENDING once its docstring is written (the test above then holds it)."""
    for key in PENDING:
        if key in CALLABLES:
            assert _documented(CALLABLES[key]) is None, f"{key} is documented now: remove it from PENDING"
