"""Scenario specs: one TOML document per run, read by every way of running it (Python simulator, FMU
co-simulation, analysis). See ``load_spec`` and the built-in specs in ``geosmc/specs/``."""
from .fields import SpecError
from .load import Spec, builtin_names, builtin_text, load_spec, parse_override

__all__ = ["Spec", "SpecError", "load_spec", "builtin_names", "builtin_text", "parse_override", "simulate_spec"]

# the route from a spec to a run lives above this package (geosmc.route: it calls the kits, the FMUs and compare's
# rule); its name is kept here
_MOVED = {"simulate_spec": "geosmc.route.run"}


def __getattr__(name):
    if name in _MOVED:
        import importlib

        return getattr(importlib.import_module(_MOVED[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
