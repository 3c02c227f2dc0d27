"""The one route from a spec to a run, on either backend: the Python simulator (sampled-data, RK4 plant at run.h_int) or the C FMUs
co-simulated by fmpy (the same problem; the back-to-back tests hold the two together)."""
from __future__ import annotations

from ..fmus.location import default_fmu_dir
from ..spec.load import Spec, load_spec

__all__ = ["default_fmu_dir", "simulate_spec", "system_kit", "system_module"]


def system_module(spec: Spec):
    """The spec module of a paper kit (its ``schema``: runner_kwargs, ROBUSTNESS_INPUTS, ...), reached through its
    kit (``SystemKit.module``).

    Parameters
    ----------
    spec : Spec
        A loaded spec.

    Returns
    -------
    module

    Raises
    ------
    KitError
        The spec's kit has no such module.
    """
    kit = system_kit(spec)
    mod = getattr(kit, "module", None)
    if mod is None:
        from ..systems.kit import KitError

        raise KitError(f"system {spec.kind!r}: this command needs the spec module of a paper kit")
    return mod


def system_kit(spec: Spec):
    """The system kit of ``spec`` (geosmc.systems.kit.get(spec.kind)).

    Parameters
    ----------
    spec : Spec
        A loaded spec.

    Returns
    -------
    SystemKit
    """
    from ..systems import kit

    return kit.get(spec.kind)


def simulate_spec(spec, backend: str | None = None, *, fmu_dir=None, overrides=(), progress: bool = False, **kw):
    """Run a scenario spec and return its SimulationResult.

    Parameters
    ----------
    spec : Spec or str or Path
        A loaded spec, a built-in name or a .toml path (see :func:`geosmc.load_spec`).
    backend : {"fmu", "python"}, optional
        Overrides ``run.backend``.
    fmu_dir : path, optional
        Folder with the FMUs (default: :func:`default_fmu_dir`).
    overrides : sequence of str
        ``"table.key=VALUE"`` overrides applied when ``spec`` is a name or path.
    progress : bool
        Show a progress bar (Python backend; an FMU run of the built-in scenarios takes about a second).

    Returns
    -------
    SimulationResult
        With ``meta["spec"]`` the resolved spec (``Spec.to_dict()``), ``meta["controller_info"]`` the controller's
        kind, FMU, gains and their source (geosmc.spec.baselines: "spec" or compare's "rule") and, for the
        spacecraft, ``meta["margins"]``.
    """
    if not isinstance(spec, Spec):
        spec = load_spec(spec, overrides)
    elif overrides:
        spec = spec.replace(*overrides)
    if backend is not None and backend != spec["run"]["backend"]:
        spec = spec.replace(f"run.backend={backend}")
    from ..spec.baselines import is_baseline
    from .baselines import controller_law, fmu_parameters

    kit = system_kit(spec)
    fmu = spec["run"]["backend"] == "fmu"
    if is_baseline(spec["controller"]["kind"]):  # the law and its gains once (compare's rule where not given)
        law, info = controller_law(spec)
        kw = {("controller_fmu" if fmu else "law"): fmu_parameters(spec, law) if fmu else law, **kw}
    else:
        info = kit.controller_info(spec)
    if fmu:
        res = kit.simulate_fmu(spec, str(fmu_dir or default_fmu_dir()), **kw)
    else:
        res = kit.simulate_python(spec, progress=progress, **kw)
    res.meta["controller_info"] = info
    res.meta["spec"] = spec.to_dict()
    res.meta["scenario"] = spec.name
    res.meta.update(kit.run_meta(spec, res))
    return res
