"""Where the route from a spec to a run used to live: it is ``geosmc.route.run`` now (above the packages it calls:
the kits, the FMUs, compare's rule), and ``geosmc.fmus.default_fmu_dir``; the old names resolve there."""

_MOVED = {n: "geosmc.route.run" for n in ("simulate_spec", "system_kit", "system_module", "default_fmu_dir")}


def __getattr__(name):
    if name in _MOVED:
        import importlib

        return getattr(importlib.import_module(_MOVED[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
