"""Write a scenario's result.csv, summary.json and figures into its folder."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from . import plots


def error_at(res, times=(50.0, 100.0, 200.0), key="pose_error_fro") -> dict:
    out = {}
    for t in times:
        if t <= res.t[-1] + 1e-9:
            out[f"{key}@{t:g}s"] = float(np.interp(t, res.t, res[key]))
    return out


def write_scenario(res, out_dir, name: str, *, reference=None, extra=None) -> dict:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    res.to_csv(out / "result.csv")
    summary_extra = {"scenario": name, "errors_at": error_at(res)}
    if reference is not None:
        summary_extra["max_deviation_from_python"] = max_deviation(res, reference)
    if extra:
        summary_extra.update(extra)
    summary = res.write_summary(out / "summary.json", summary_extra)
    sv = r"(c) $\|\bar\varsigma\|$" if name.startswith("unicycle") else r"(c) $\|\varsigma\|$"
    plots.four_panel(res, out / "tracking.png", title=name, varsigma_label=sv, reference=reference)
    if "phi_dot" in res.series:
        from ..systems.spacecraft import PHI_DOT_MAX_DEFAULT

        plots.wheel_speeds(res, out / "wheel_speeds.png", PHI_DOT_MAX_DEFAULT)
    return summary


def max_deviation(res, reference, keys=("pose_error_fro", "xi_e_norm", "varsigma_norm", "tau_norm")) -> dict:
    """Max |a − b| of each diagnostic after interpolating the reference run onto this run's time grid."""
    out = {}
    for k in keys:
        a = np.asarray(res[k], float)
        b = np.interp(res.t, reference.t, np.asarray(reference[k], float))
        out[k] = float(np.max(np.abs(a - b)))
    return out
