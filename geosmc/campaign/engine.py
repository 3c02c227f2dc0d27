"""The campaign driver on Dask (``dask.distributed``): batches of runs as tasks, one Parquet file per finished batch.

No scheduler address: an embedded ``LocalCluster`` of ``workers`` processes (one thread each). With
``scheduler="tcp://host:8786"`` the same tasks go to an existing cluster (``dask scheduler`` and ``dask worker``
processes started in this project's environment, with the FMU folder at the same path; dask-jobqueue starts such
workers on Slurm/PBS). Rows do not depend on the cluster: each run's inputs come from (seed, sample index) only.

A batch whose task fails as a whole (a worker process died, e.g. on a crash inside an FMU) is split into single-run
tasks; a single run that fails that way is recorded as failed with the reason. The campaign itself never stops on a
run.
"""
from __future__ import annotations

import math
import os
import socket
import time

from .. import __version__
from .storage import CampaignFolder, write_atomic

DEFAULT_MAX_BATCH = 25


def default_batch_size(samples: int, workers: int) -> int:
    """Enough tasks to keep every worker busy to the end (≥ 4 per worker), at most DEFAULT_MAX_BATCH runs each
    (a batch of 25 spacecraft or unicycle runs is ≥ 2 s of work, against ~ 1 ms of Dask overhead per task)."""
    return max(1, min(DEFAULT_MAX_BATCH, math.ceil(samples / (4 * max(1, workers)))))


def _task(spec_data, seed, indices, fmu_dir, controllers=None):
    from . import controllers as ctl
    from .running import fmu_loads, run_batch

    t0, c0 = time.perf_counter(), time.thread_time()
    if controllers:
        rows = ctl.run_batch(spec_data, seed, indices, fmu_dir, controllers)
    else:
        rows = run_batch(spec_data, seed, indices, fmu_dir)
    return rows, {"wall_s": time.perf_counter() - t0, "cpu_s": time.thread_time() - c0, "runs": len(rows),
                  "host": socket.gethostname(),
                  "pid": os.getpid(), "fmu_loads": fmu_loads() + ctl.fmu_loads()}


def run_campaign(spec, samples: int, out, *, seed: int = 0, workers: int | None = None,
                 scheduler: str | None = None, batch_size: int | None = None, resume: bool = False,
                 fmu_dir=None, progress: bool = True, client=None, log=print, controllers=None) -> dict:
    """Run (or finish, with ``resume``) a campaign of ``samples`` runs of ``spec`` into the folder ``out``.

    Returns {"folder", "ran", "skipped", "wall_s", "runs_per_s", "workers", "dashboard", "batch_size"}.
    ``client``: an existing ``distributed.Client`` to use (then ``workers``/``scheduler`` are ignored).
    ``controllers``: names (or "a,b,c") as ``geosmc compare`` spells them: every sample runs with each, one row per
    (sample, controller) with a ``controller`` column (geosmc.campaign.controllers); None: the spec's own
    controller, rows without that column (as before). ``ran``/``skipped`` count samples.
    """
    from ..spec.run import default_fmu_dir

    if not spec.data.get("campaign"):
        raise ValueError(f"spec {spec.name!r} has no [campaign] table (add one, or --set campaign.KEY=VALUE)")
    if spec["run"]["backend"] != "fmu":
        raise ValueError("run.backend: campaigns run on the FMU backend")
    from ..spec.baselines import is_baseline

    if is_baseline(spec["controller"]["kind"]):  # the worker loops are the geometric law's (reused FMUs)
        raise ValueError(f"controller.kind: a campaign runs the spec's geometric law; run the baseline "
                         f"{spec['controller']['kind']!r} with --controllers geometric_smc,"
                         f"{spec['controller']['kind']} on a geometric_smc spec")
    if not (isinstance(samples, int) and samples >= 1):
        raise ValueError(f"--samples: must be an integer ≥ 1, got {samples!r}")
    fmu_dir = str(os.path.abspath(fmu_dir or default_fmu_dir()))
    workers = workers or min(2, os.cpu_count() or 1)
    if batch_size is None and resume:
        import json
        from pathlib import Path

        m = Path(out) / "campaign.json"
        batch_size = json.loads(m.read_text()).get("batch_size") if m.is_file() else None
    batch_size = batch_size or default_batch_size(samples, workers)
    manifest = {"spec": spec.to_dict(), "seed": int(seed), "samples": int(samples), "batch_size": int(batch_size),
                "geosmc_version": __version__, "fmu_dir": fmu_dir}
    if controllers is not None:
        from . import controllers as ctl

        controllers = ctl.resolve(spec.kind, controllers, spec["controller"]["kind"])
        manifest.update(controllers=controllers, gain_rule=ctl.GAIN_RULE,
                        gains=ctl.nominal_gains(spec.data, controllers))
    folder = CampaignFolder(out, manifest, resume=resume)
    if not resume:  # the resolved spec, which the re-run commands of the report name
        write_atomic(folder.out / "spec.toml", spec.to_toml())
    n_batches = math.ceil(samples / batch_size)
    todo = [b for b in range(n_batches) if not folder.done(b)]
    skipped = sum(len(_indices(b, batch_size, samples)) for b in range(n_batches) if b not in set(todo))

    own = None
    if client is None:
        from distributed import Client, LocalCluster

        if scheduler:
            own = Client(scheduler)
        else:
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   dashboard_address=":0", silence_logs=40)
            own = Client(cluster)
        client = own
    try:
        n_workers = len(client.scheduler_info().get("workers", {}))
        dash = _dashboard(client)
        if log:
            log(f"campaign {spec.name}: {samples} runs ({skipped} already done)"
                + (f" × {len(controllers)} controllers ({', '.join(controllers)})" if controllers else "")
                + f", batches of {batch_size}, "
                f"{n_workers} worker(s) at {client.scheduler.address}; dashboard: {dash}")
        t0 = time.perf_counter()
        ran = _drive(client, spec.data, seed, samples, batch_size, todo, fmu_dir, folder, progress, skipped,
                     controllers)
        wall = time.perf_counter() - t0
    finally:
        if own is not None:
            cluster = getattr(own, "cluster", None)
            own.close()
            if cluster is not None:
                cluster.close()
    return {"folder": str(out), "ran": ran, "skipped": skipped, "wall_s": wall,
            "runs_per_s": ran / wall if wall > 0 else float("nan"), "workers": n_workers, "dashboard": dash,
            "batch_size": batch_size}


def _indices(b: int, batch_size: int, samples: int) -> list:
    return list(range(b * batch_size, min(samples, (b + 1) * batch_size)))


def _dashboard(client) -> str:
    try:
        link = client.dashboard_link
    except Exception:
        link = None
    return link or "(none: install bokeh for the Dask dashboard)"


def _drive(client, spec_data, seed, samples, batch_size, todo, fmu_dir, folder, progress, skipped,
           controllers=None) -> int:
    from distributed import as_completed

    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=samples, initial=skipped, unit="run", dynamic_ncols=True, smoothing=0.1)
    futures = {}
    for b in todo:
        f = client.submit(_task, spec_data, seed, _indices(b, batch_size, samples), fmu_dir, controllers,
                          pure=False, retries=0)
        futures[f] = (b, None)
    parts: dict = {}  # batch -> {index: row} of a batch split into single runs
    ran = 0
    ac = as_completed(list(futures))
    for f in ac:
        b, single = futures.pop(f)
        try:
            rows, info = f.result()
        except Exception as exc:
            if single is None:  # the batch as a whole failed: one task per run, to find the run that failed
                parts[b] = {}
                for i in _indices(b, batch_size, samples):
                    g = client.submit(_task, spec_data, seed, [i], fmu_dir, controllers, pure=False, retries=0)
                    futures[g] = (b, i)
                    ac.add(g)
                continue
            rows = [_failed_row(spec_data, seed, single, exc, c) for c in (controllers or [None])]
            info = {"wall_s": float("nan"), "runs": len(rows)}
        f.release()
        n_samples = len({r["sample"] for r in rows})
        ran += n_samples
        if bar:
            bar.update(n_samples)
        if single is None:
            folder.write_batch(b, rows, info)
            continue
        parts[b].update({(r["sample"], r.get("controller")): r for r in rows})
        if len(parts[b]) == len(_indices(b, batch_size, samples)) * len(controllers or [None]):
            folder.write_batch(b, list(parts.pop(b).values()), {"split": True, **info})
    if bar:
        bar.close()
    return ran


def _failed_row(spec_data, seed, i, exc, controller=None) -> dict:
    """The row of a run whose task died (no metrics; the sampled inputs are recomputed here, they are cheap)."""
    import math as m

    from .running import metric_names, ordered
    from .sampling import sample

    s = sample(spec_data, seed, i)
    row = {"sample": s.index, **s.inputs}
    row.update({k: m.nan for k in metric_names(spec_data["system"]["kind"])})
    row.update(converged=False, failed=True,
               failure=" ".join(f"worker failed: {type(exc).__name__}: {exc}".split())[:2000],
               overrides="\n".join(s.overrides))
    row = ordered(row, spec_data["system"]["kind"], s)
    if controller is None:
        return row
    from .controllers import with_controller

    return with_controller(row, controller, spec_data, s)
