"""Write a scenario's result.csv, summary.json and figures into its folder."""
from __future__ import annotations

from pathlib import Path

import numpy as np


def error_at(res, times=(50.0, 100.0, 200.0), key="pose_error_fro") -> dict:
    out = {}
    for t in times:
        if t <= res.t[-1] + 1e-9:
            out[f"{key}@{t:g}s"] = float(np.interp(t, res.t, res[key]))
    return out


def result_order(res):
    """The result schema of the run's system and backend (``SystemKit.result_order``; None without a spec)."""
    kind = (res.meta.get("spec") or {}).get("system", {}).get("kind")
    if kind is None:
        return None
    from ..systems import kit

    try:
        k = kit.get(kind)
    except LookupError:
        return None
    return k.result_order(res.meta.get("backend", "")) or None


def write_scenario(res, out_dir, name: str, *, reference=None, extra=None, figures=None) -> dict:
    """Write one run's folder: result.csv, summary.json, the four-panel tracking.png and the system's own figures.

    Parameters
    ----------
    res : SimulationResult
        The run (``res.meta["spec"]``, when present, is written into summary.json so the run can be repeated).
    out_dir : str or Path
        The folder (created when missing).
    name : str
        The scenario name, for the figures' titles and summary.json.
    reference : SimulationResult, optional
        A Python run of the same problem: its maximum deviation goes into summary.json and its curves (dashed)
        into the figures.
    extra : dict, optional
        More keys for summary.json.
    figures : figjobs.FigureWorkers or False, optional
        Open figure workers that draw the figures while the files are written (default: drawn here, in line;
        False: no figures, result.csv and summary.json only).

    Returns
    -------
    dict
        The summary written.
    """
    from .figjobs import InLine

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    fw = InLine() if figures is None or figures is False else figures
    try:
        return _write(res, out, name, reference, extra, fw, draw=figures is not False)
    except BaseException:
        fw.abort()  # no figure may be written into a folder the caller will discard
        raise


def _write(res, out, name, reference, extra, fw, draw: bool = True) -> dict:
    kit = _kit_of(res)  # (looked up here: a figure worker then needs no registry of its own)
    if draw:
        fw.submit(draw_tracking, res, out, name, reference, constrained=kit is not None and kit.constrained,
                  xi_units=_xi_units(kit, res))
        if kit is not None:
            fw.submit(kit.figures, res, out, name, reference)
    res.to_csv(out / "result.csv", order=result_order(res))
    summary_extra = {"scenario": name, "errors_at": error_at(res)}
    if "spec" in res.meta:  # the fully resolved spec: `geosmc simulate summary.json` repeats the run
        summary_extra["spec"] = res.meta["spec"]
    if "controller_info" in res.meta:  # kind, controller FMU, gains and where each came from (spec | rule)
        summary_extra["controller"] = res.meta["controller_info"]
    if reference is not None:
        summary_extra["max_deviation_from_python"] = max_deviation(res, reference)
    if extra:
        summary_extra.update(extra)
    summary = res.write_summary(out / "summary.json", summary_extra)
    fw.wait()
    return summary


def draw_tracking(res, out, name: str, reference=None, constrained: bool | None = None,
                  xi_units: str | None = None) -> None:
    """tracking.png: the four-panel figure (a job of write_scenario); ``constrained`` (default: from the result's
    kit) labels panel (c) Thm 4.2's ς̄ (nonholonomic) or Thm 3.3's ς; ``xi_units`` (default: from the result's
    kit, :func:`_xi_units`) panel (b)'s unit of ξ."""
    from . import plots

    kit = _kit_of(res) if constrained is None or xi_units is None else None
    if constrained is None:
        constrained = kit is not None and kit.constrained
    if xi_units is None:
        xi_units = _xi_units(kit, res)
    sv = "(c) ‖ς̄‖" if constrained else "(c) ‖ς‖"
    plots.four_panel(res, Path(out) / "tracking.png", title=name, varsigma_label=sv, reference=reference,
                     xi_units=xi_units)


def _xi_units(kit, res) -> str | None:
    """The unit of ξ of the result's plant (``SystemKit.xi_units`` of its resolved spec), None when the result has
    no kit or spec (the figure then guesses, plots.XI_UNITS)."""
    spec = res.meta.get("spec")
    if kit is None or not spec:
        return None
    if kit.body_velocity_units is not None:
        return kit.body_velocity_units
    try:
        from ..spec import load_spec

        return kit.xi_units(load_spec(spec))
    except Exception:  # a label: a kit whose build fails here must not fail the run's output
        return None


def _kit_of(res):
    """The system kit of a result (from its resolved spec), or None for a result without one."""
    kind = res.meta.get("spec", {}).get("system", {}).get("kind")
    if kind is None:
        return None
    from ..systems import kit

    return kit.get(kind)


def max_deviation(res, reference, keys=("pose_error_fro", "xi_e_norm", "varsigma_norm", "tau_norm")) -> dict:
    """Max |a − b| of each diagnostic at the sample times both runs share (interpolation would add its own error);
    falls back to linear interpolation when the grids share fewer than two points. A diagnostic the law does not
    have (NaN on both sides, e.g. the MRP feedback's varsigma_norm) agrees (0); NaN on one side only is inf."""
    ia = np.searchsorted(reference.t, res.t)
    ia = np.clip(ia, 0, len(reference.t) - 1)
    common = np.abs(reference.t[ia] - res.t) <= 1e-9 * max(1.0, float(res.t[-1]))
    out = {}
    for k in keys:
        a = np.asarray(res[k], float)
        bref = np.asarray(reference[k], float)
        if np.count_nonzero(common) >= 2:
            x, y = a[common], bref[ia[common]]
        else:
            x, y = a, np.interp(res.t, reference.t, bref)
        d = np.abs(x - y)
        d = np.where(np.isnan(x) & np.isnan(y), 0.0, np.where(np.isnan(d), np.inf, d))
        out[k] = float(np.max(d))
    return out
