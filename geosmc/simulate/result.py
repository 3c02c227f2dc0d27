"""The one result type returned by every way of running a closed loop (Python simulator, FMU co-simulation)."""
from __future__ import annotations

import csv
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

# Columns every scenario writes to result.csv, in this order (SI units). Public interface: keep the names.
REQUIRED_COLUMNS = ("t", "pose_error_fro", "xi_e_norm", "varsigma_norm", "tau_norm")


@dataclass
class SimulationResult:
    """Time series of a closed-loop run.

    Parameters
    ----------
    t : ndarray, shape (N,)
        Sample times, s.
    series : dict
        Name -> (N,) or (N, k) array. Always contains ``pose_error_fro`` (‖I − g_e‖_F), ``xi_e_norm`` (‖ξ_e‖),
        ``varsigma_norm`` (‖ς‖ or ‖ς̄‖), ``tau_norm`` (‖τ‖, N m), ``V_G``, ``W``, ``tau`` (N, m) and the plant
        state columns of the system (e.g. ``R`` (N, 9), ``Omega``, ``phi_dot`` or ``x``, ``y``, ``theta``,
        ``sigma_dot``).
    meta : dict
        Parameters, gains, solver settings, backend name, wall time.
    records : dict
        The co-simulation's own records behind ``series`` ("Instance.variable" -> (N,) array) when a kit's FMU
        loop produced the result (empty otherwise; not written to result.csv or summary.json).
    """

    t: np.ndarray
    series: dict = field(default_factory=dict)
    meta: dict = field(default_factory=dict)
    records: dict = field(default_factory=dict, repr=False)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.series[name]

    def final(self) -> dict:
        """Final value of each scalar series."""
        return {k: float(np.asarray(v)[-1]) for k, v in self.series.items() if np.asarray(v).ndim == 1}

    def columns(self) -> dict:
        """Flatten into named scalar columns; vector series become ``name[1]`` .. ``name[k]`` (1-based)."""
        cols = {"t": np.asarray(self.t, dtype=float)}
        for name, v in self.series.items():
            v = np.asarray(v, dtype=float)
            if v.ndim == 1:
                cols[name] = v
            else:
                v = v.reshape(len(self.t), -1)
                for j in range(v.shape[1]):
                    cols[f"{name}[{j + 1}]"] = v[:, j]
        return cols

    def to_csv(self, path, order=None) -> None:
        """Write the columns; ``order``: series names (a system's result schema, ``SystemKit.result_order``) whose
        columns come first, in that order, after ``t`` (names absent from this result are skipped); the other
        series follow in their own order. Without it: the required columns, then every series as recorded."""
        cols = self.columns()
        if order is None:
            names = list(REQUIRED_COLUMNS) + [n for n in cols if n not in REQUIRED_COLUMNS]
        else:
            rank = {n: i for i, n in enumerate(("t",) + tuple(order))}
            base = {n: n.split("[", 1)[0] for n in cols}
            names = sorted(cols, key=lambda n: rank.get(base[n], len(rank)))  # stable: series keep their order
        missing = [n for n in REQUIRED_COLUMNS if n not in cols]
        if missing:
            raise ValueError(f"result is missing required columns {missing}")
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        data = np.column_stack([cols[n] for n in names]).astype(float, copy=False)
        with path.open("w", newline="") as fh:
            csv.writer(fh).writerow(names)
            # the rows as csv.writer writes them (a float's repr holds no delimiter, quote or line break: written
            # unquoted; rows end with its "\r\n"), joined here: 8× faster than a writerow per row
            fh.write("".join(",".join(map(repr, row)) + "\r\n" for row in data.tolist()))

    def write_summary(self, path, extra: dict | None = None) -> dict:
        summary = {"meta": _jsonable({k: v for k, v in self.meta.items() if k != "spec"}), "final": self.final()}
        if extra:
            summary.update(_jsonable(extra))
        Path(path).write_text(json.dumps(summary, indent=2, sort_keys=True))
        return summary


def _jsonable(obj):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    return obj
