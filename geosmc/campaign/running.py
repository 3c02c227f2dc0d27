"""The worker side of a campaign: run a batch of samples on FMUs loaded once per worker process (and thread), and
reduce each run to one row of metrics.

Every run after the first on a worker reuses the loaded FMUs (``fmi2Reset`` + the run's parameters), which
reproduces a fresh run bitwise (tests/cosim). A run whose FMU returns an error, or that exceeds
``campaign.run_timeout`` wall seconds, becomes a row with ``failed = True`` and its ``failure`` reason; the loaded
FMUs of that worker are then discarded and loaded again for the next run (an FMU in the error state is not reused).
"""
from __future__ import annotations

import math
import threading
import time

import numpy as np

from .sampling import Sample, _View, sample

THRESHOLDS = (1e-3, 1e-6)
MAX_RECORDS = 20001  # records kept per run for the metrics (stride 1 when the run has fewer steps)
CHUNK_STEPS = 2000   # steps between two wall-clock checks (timeout)

_local = threading.local()


class RunTimeout(Exception):
    pass


def _cosim(kind: str, fmu_dir: str, sensor: bool = False, name: str | None = None, controller: str | None = None):
    """The open co-simulation of ``kind`` (with its sensor FMU, AttitudeSensor or PoseSensor, when ``sensor``) for
    this worker thread (loaded on first use, reused after); ``name``/``controller``: a baseline's name and its
    controller FMU in place of the spec's geometric law (geosmc.campaign.controllers)."""
    cache = getattr(_local, "sims", None)
    if cache is None:
        cache = _local.sims = {}
    key = (kind, str(fmu_dir), sensor, name)
    sim = cache.get(key)
    if sim is None:
        from ..systems import kit

        sim = kit.get(kind).cosim(fmu_dir, controller=controller, sensor=sensor)
        sim.reuse_records = True  # each run is reduced to its row before the next: no fresh record pages per run
        sim.open()
        cache[key] = sim
        _local.loads = getattr(_local, "loads", 0) + 1
    return sim


def _discard(kind: str, fmu_dir: str, sensor: bool = False, name: str | None = None) -> None:
    sim = getattr(_local, "sims", {}).pop((kind, str(fmu_dir), sensor, name), None)
    if sim is not None:
        try:
            sim.close()
        except Exception:
            pass


def fmu_loads() -> int:
    """How many times this worker thread loaded a co-simulation (1 per kind and controller when the FMUs are
    reused)."""
    return getattr(_local, "loads", 0)


class _Timed:
    """A co-simulation whose ``run`` checks the wall clock every CHUNK_STEPS steps (same records: chunking does not
    change a run)."""

    def __init__(self, sim, timeout: float):
        self.sim, self.timeout = sim, timeout

    def run(self, *a, **kw):
        if not self.timeout > 0:
            return self.sim.run(*a, **kw)
        t0 = time.perf_counter()

        def check(t, t_stop):
            if time.perf_counter() - t0 > self.timeout:
                raise RunTimeout(f"timeout: run exceeded campaign.run_timeout = {self.timeout:g} s wall at "
                                 f"t = {t:g} s of {t_stop:g} s")

        return self.sim.run(*a, progress=check, chunk_steps=CHUNK_STEPS, **kw)


def run_batch(spec_data: dict, seed: int, indices, fmu_dir: str) -> list:
    """Rows (dicts) of the runs ``indices`` of the campaign; never raises for a failing run."""
    return [run_sample(spec_data, sample(spec_data, seed, i), fmu_dir) for i in indices]


def run_sample(spec_data: dict, s: Sample, fmu_dir: str) -> dict:
    from ..systems import kit as _kit

    kind = spec_data["system"]["kind"]
    kit = _kit.get(kind)
    view = _View(s.data)
    row = {"sample": s.index, **s.inputs}
    n_steps = int(round(s.data["run"]["t_end"] / s.data["run"]["h"]))
    stride = max(1, -(-n_steps // (MAX_RECORDS - 1)))
    sensor = kit.sensor(view) is not None
    own = _spec_controller_fmu(kit, view)
    try:
        sim = _Timed(_cosim(kind, fmu_dir, sensor, name=own, controller=own), s.data["campaign"]["run_timeout"])
        res = kit.simulate_fmu(view, fmu_dir, sim=sim, n_out=None, stride=stride)
        row.update(metrics(kind, s.data, res))
        row.update(failed=False, failure="")
    except Exception as exc:  # an FMU error, a timeout, a numerical failure: recorded, never raised
        _discard(kind, fmu_dir, sensor, name=own)
        row.update({k: math.nan for k in metric_names(kind)})
        row.update(converged=False, failed=True, failure=" ".join(f"{type(exc).__name__}: {exc}".split())[:2000])
    row["overrides"] = "\n".join(s.overrides)
    return ordered(row, kind, s)


def _spec_controller_fmu(kit, view):
    """The controller FMU of the spec's own controller.kind when it is not the kit's default one (e.g. integral_smc:
    SpacecraftISMC), else None (the kit's loop as it is)."""
    if view["controller"]["kind"] == "geometric_smc":
        return None
    fmu = kit.controller_info(view).get("fmu")
    return None if fmu in (None, kit.controller_fmu) else fmu


def ordered(row: dict, kind: str, s: Sample) -> dict:
    """The row with its columns in the campaign's fixed order (every batch file has the same schema)."""
    keys = ["sample", *s.inputs, *metric_names(kind), "converged", "failed", "failure", "overrides"]
    return {k: row[k] for k in keys}


def metric_names(kind: str) -> list:
    """The row's metric columns: the shared ones, then the system kit's (``campaign_metric_names``)."""
    from ..systems import kit

    names = ["final_pose_error", "final_xi_e", "t_settle_1e-3", "t_settle_1e-6", "peak_tau", "peak_wheel_speed",
             "tau_sq_integral", "saturation_time"]
    return names + list(kit.get(kind).campaign_metric_names)


def settle_time(t: np.ndarray, err: np.ndarray, tol: float) -> float:
    """The first record time from which ``err`` stays below ``tol`` to the end (NaN if the last record is not)."""
    above = np.flatnonzero(~(err < tol))
    if above.size == 0:
        return float(t[0])
    k = int(above[-1])
    return math.nan if k == len(t) - 1 else float(t[k + 1])


def metrics(kind: str, data: dict, res) -> dict:
    t = np.asarray(res.t)
    err = np.asarray(res["pose_error_fro"])
    tau = np.asarray(res["tau"]).reshape(len(t), -1)
    dt = np.diff(t)  # tau is held over [t_j, t_j+1) (zero-order hold); exact at record stride 1
    tau_sq = np.sum(tau * tau, axis=1)
    from ..systems import kit as _kit

    kit = _kit.get(kind)
    wheel = kit.shape_rates(res)
    out = {
        "final_pose_error": float(err[-1]), "final_xi_e": float(res["xi_e_norm"][-1]),
        "peak_tau": float(np.max(np.sqrt(tau_sq))), "peak_wheel_speed": float(np.max(np.abs(wheel))),
        "tau_sq_integral": float(np.sum(tau_sq[:-1] * dt)),
    }
    for tol in THRESHOLDS:
        out[f"t_settle_{tol:.0e}".replace("e-0", "e-")] = settle_time(t, err, tol)
    out.update(kit.campaign_metrics(data, res, t, err, tau, dt, wheel))  # saturation_time and the kit's own
    out["converged"] = bool(err[-1] < data["campaign"]["converged_tol"])
    return out
