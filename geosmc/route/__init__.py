"""The one route from a scenario spec to a run: ``simulate_spec`` (spec → its system kit → the Python simulator or
the kit's FMU loop) and the baseline controller kinds' laws (``baselines``). Above the packages it calls (the kits
through the registry, the FMUs, compare's gain rule); ``geosmc.spec.simulate_spec`` is the same function."""
from .run import default_fmu_dir, simulate_spec, system_kit, system_module

__all__ = ["default_fmu_dir", "simulate_spec", "system_kit", "system_module"]
