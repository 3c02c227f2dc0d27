"""geosmc — geometric sliding-mode control for mechanical systems with symmetry (Espindola & Tang).

The public names, imported lazily (``import geosmc`` is cheap and never touches matplotlib's backend):

- scenario specs: ``load_spec``, ``simulate_spec``, ``Spec``, ``SpecError``, ``builtin_names``
- groups: ``SO3``, ``SE2``, ``Rn``; systems: ``Spacecraft``, ``Unicycle``, ``ArmTestbed``
- kinematic controllers: ``SO3LogController``, ``SE2LogController``, ``RnLinearController``, ``check_properties``
- the sliding-mode law: ``SlidingModeTracking``, ``SlidingModeGains``, ``Reference``
- references: ``Lemniscate``, ``RestToRestSlew``, ``MultiAxisTracking``, ``ConstantAttitude``, ``StraightLine``,
  ``Circle``
- running a spec: ``simulate(spec, backend=None, ...)`` (Python simulator or FMU co-simulation; the same as
  ``simulate_spec``); a law of your own: ``simulate_law(law, reference, InitialState(...), t_end, ...)``;
  ``SimulationResult``, ``write_scenario``
- analysis of one case: ``analyze`` (linearization, poles, Lyapunov bounds and verdict of a spec)

Example
-------
>>> import geosmc
>>> spec = geosmc.load_spec("spacecraft_slew", ["plant.J=[[10,0,0],[0,12,0],[0,0,8]]", "run.backend=python"])
>>> spec["plant"]["J"][1][1], spec["controller"]["lambda"]
(12.0, 0.01)
"""
from __future__ import annotations

import importlib

from ._version import __version__

_EXPORTS = {
    "load_spec": "spec", "simulate_spec": "route", "Spec": "spec", "SpecError": "spec", "builtin_names": "spec",
    "SO3": "lie", "SE2": "lie", "Rn": "lie",
    "Spacecraft": "systems", "Unicycle": "systems", "ArmTestbed": "systems",
    "SO3LogController": "kinematic", "SE2LogController": "kinematic", "RnLinearController": "kinematic",
    "check_properties": "kinematic",
    "SlidingModeTracking": "control", "SlidingModeGains": "control", "Reference": "control",
    "Lemniscate": "references", "RestToRestSlew": "references", "MultiAxisTracking": "references",
    "ConstantAttitude": "references", "StraightLine": "references", "Circle": "references",
    "InitialState": "simulate", "SimulationResult": "simulate",
    "write_scenario": "scenarios.output",
}

__all__ = sorted(_EXPORTS) + ["analyze", "simulate", "simulate_law", "__version__"]

# The subpackage geosmc.simulate is imported first so that the name ``geosmc.simulate`` is bound once, below, to the
# function (a later ``import geosmc.simulate.simulator`` does not rebind it). It is cheap: the simulator itself (and
# scipy) loads on first use of ``simulate_law`` (see ``__getattr__``).
from . import simulate as _simulate_pkg  # noqa: E402


def simulate(spec, backend=None, *, overrides=(), fmu_dir=None, progress: bool = False, **kw):
    """Run a scenario spec on the Python simulator or the FMUs; see :func:`geosmc.spec.simulate_spec`.

    Parameters
    ----------
    spec : Spec or str or Path
        A loaded spec, a built-in name or a .toml file.
    backend : {"fmu", "python"}, optional
        Overrides ``run.backend``.
    overrides : sequence of str
        ``"table.key=VALUE"`` overrides.
    fmu_dir : str or Path, optional
        The folder of the built FMUs (default: ``build/fmus`` of a checkout, ``$GEOSMC_FMU_DIR`` or the user
        cache, built on first use).
    progress : bool, optional
        Show a progress bar for a long run.
    **kw
        Passed to the backend's runner.

    Returns
    -------
    SimulationResult
        Time ``t`` (s) and series ``pose_error_fro``, ``xi_e_norm``, ``varsigma_norm``, ``tau_norm`` (N m),
        ``V_G``, ``W``, ``tau`` and the plant states (SI units); ``meta["spec"]`` is the resolved spec.
    """
    from .route import simulate_spec

    return simulate_spec(spec, backend, overrides=overrides, fmu_dir=fmu_dir, progress=progress, **kw)


def __getattr__(name):
    if name == "simulate_law":
        return _simulate_pkg.simulate
    if name in _EXPORTS:
        return getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
    raise AttributeError(f"module 'geosmc' has no attribute {name!r}")


def __dir__():
    return __all__


def analyze(spec, overrides=(), *, quick: bool = True) -> dict:
    """Linearize a spec's closed loop at the identity and compare its local rate with the Lyapunov bounds.

    Parameters
    ----------
    spec : Spec or str or Path
        A loaded spec, a built-in name or a .toml file.
    overrides : sequence of str
        ``"table.key=VALUE"`` overrides.
    quick : bool
        Coarser sampling for the unicycle's empirical rates.

    Returns
    -------
    dict
        ``poles`` ([re, im] pairs, 1/s), ``measured_rate`` (1/s, the slowest state-decay rate), ``bound_state_rate``
        (1/s, from the proofs' constants), ``verdict`` (``"holds"``, ``"violated"`` or ``"not_linearizable"``) and
        ``spec`` (the resolved spec), with more detail under the other keys.
    """
    from .analysis.spec_cases import case_from_spec
    from .spec import Spec, load_spec

    if not isinstance(spec, Spec):
        spec = load_spec(spec, overrides)
    elif overrides:
        spec = spec.replace(*overrides)
    return case_from_spec(spec, quick=quick)
