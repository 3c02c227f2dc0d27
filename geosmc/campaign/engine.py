"""The campaign driver on Dask (``dask.distributed``): batches of runs as tasks, one Parquet file per finished batch.

No scheduler address: an embedded ``LocalCluster`` of ``workers`` processes (one thread each, see
:func:`local_cluster`). With ``scheduler="tcp://host:8786"`` the same tasks go to an existing cluster (``dask
scheduler`` and ``dask worker`` processes started in this project's environment, with the FMU folder at the same
path; dask-jobqueue starts such workers on Slurm/PBS). Rows do not depend on the cluster: each run's inputs come from
(seed, sample index) only.

A worker process that dies (e.g. an FMU crashing inside a run) takes down the task it was running and every task
the scheduler had assigned to it: Dask marks each of them "suspicious" and reschedules it, until a task has been on
``distributed.scheduler.allowed-failures`` + 1 dead workers (our LocalCluster: 0, i.e. at the first death; Dask's
default is 3), then fails it with ``KilledWorker``. Which tasks shared the dead worker is up to the scheduler, so
the engine does not take such a failure as a verdict on the runs of the task:

1. the batch phase: every batch is one task; a batch task that fails as a whole (``KilledWorker`` or any error
   outside a run, which ``run_sample`` would have recorded) is set aside;
2. when every batch task has finished, each set-aside batch is re-run as single-run tasks, **one at a time, alone
   on the cluster**: a worker that dies now died in that run. A single run whose task fails is recorded as failed
   (``failure = "worker failed: ..."``, the same text whatever the cluster); the others give the rows of a clean
   campaign (bitwise: runs do not depend on the worker), and the batch's file is written once, with all its rows.

The campaign itself never stops on a run, and ``--resume`` redoes only batches without a file.
"""
from __future__ import annotations

import math
import os
import socket
import time

from .._version import __version__
from ..runbudget import duration, per_unit
from .storage import CampaignFolder

DEFAULT_MAX_BATCH = 100


def default_batch_size(samples: int, workers: int) -> int:
    """The number of runs per Dask task: enough tasks to keep every worker busy to the end (≥ 4 per worker), at most
    ``DEFAULT_MAX_BATCH`` runs each.

    A task costs ≈ 2.9 ms of a worker's time besides its runs (a warmed 1-worker LocalCluster, 960 runs of 300 s
    spacecraft: campaign wall − the tasks' busy time = 137 ms in batches of 25, 77 ms in batches of 50, 52 ms in
    batches of 100, of which ≈ 27 ms per campaign whatever the batches), i.e. 2.4 % of 25 such 5.6 ms runs and
    0.5 % of 100; the cheapest runs of the built-in campaigns (300 s spacecraft, 20 s unicycle) are 5–15 ms, so
    100 of them are 0.5–1.5 s of work, and an interrupted campaign loses at most that much per worker.

    Parameters
    ----------
    samples : int
        Runs in the campaign (N).
    workers : int
        Dask workers (W).

    Returns
    -------
    int
        min(DEFAULT_MAX_BATCH, ceil(N / (4 W))), at least 1.
    """
    return max(1, min(DEFAULT_MAX_BATCH, math.ceil(samples / (4 * max(1, workers)))))


# The embedded cluster's settings (measured: `geosmc bench --campaign-only`, docs/campaigns.md):
CLUSTER_CONFIG = {
    # worker deaths are handled by the engine (above), not retried by the scheduler
    "distributed.scheduler.allowed-failures": 0,
    # Dask's nanny starts workers with MALLOC_TRIM_THRESHOLD_=65536, which also fixes glibc's mmap threshold at
    # 128 KiB: every (n, 9) temporary of a run is then a fresh mmap, i.e. one page fault per 4 KiB written (measured
    # per 300 s spacecraft run: 0 → 450 faults, 5.6 → 7.1 ms CPU). The workers hold no data: glibc's defaults, those
    # of the plain process the bench compares with. (A process in which a LocalCluster with Dask's defaults was
    # started has the variable in os.environ, and its later workers inherit it.)
    "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
    # the statistical profiler walks the task thread's stack every 10 ms (CPU taken from the other worker on a
    # machine with as many workers as cores); the dashboard's task stream and progress stay
    "distributed.worker.profile.enabled": False,
    # periodic work of every Dask server (scheduler, nanny, worker) on its event loop, which takes the GIL from
    # the task thread at each wake-up: the event-loop health check every 20 ms (a metric and a warning after 3 s
    # unresponsive; kept, once a second), the dashboard's system monitor every 500 ms (psutil; now 5 s) and the
    # memory monitor every 100 ms (the workers hold no data; now 1 s). Measured, an idle 1-worker LocalCluster:
    # worker process 28.7 → 7.5 ms CPU per s, this process (scheduler, nanny, client) 57.5 → 17.5 ms per s.
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.worker.memory.monitor-interval": "1s",
}


def local_cluster(workers: int, **kw):
    """The embedded ``LocalCluster`` of a campaign: ``workers`` processes of one thread, the engine's scheduler
    settings (:data:`CLUSTER_CONFIG`), no dashboard port clash (``:0``), Dask's logs from ERROR up."""
    import dask
    from distributed import LocalCluster

    opts = dict(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0", silence_logs=40)
    opts.update(kw)
    with dask.config.set(CLUSTER_CONFIG):
        return LocalCluster(**opts)


def _task(spec_data, seed, indices, fmu_dir, controllers=None):
    from . import controllers as ctl
    from .malloc import tune_malloc
    from .running import fmu_loads, run_batch

    tuned = tune_malloc()  # once per worker process (geosmc.campaign.malloc)
    t0, c0, f0 = time.perf_counter(), time.thread_time(), _faults()
    if controllers:
        rows = ctl.run_batch(spec_data, seed, indices, fmu_dir, controllers)
    else:
        rows = run_batch(spec_data, seed, indices, fmu_dir)
    return rows, {"wall_s": time.perf_counter() - t0, "cpu_s": time.thread_time() - c0, "minflt": _faults() - f0,
                  "runs": len(rows), "host": socket.gethostname(), "pid": os.getpid(),
                  "fmu_loads": fmu_loads(), "malloc_tuned": tuned}


def _faults() -> int:
    """Minor page faults of this thread so far (0 where the platform does not count them per thread)."""
    try:
        import resource

        return resource.getrusage(resource.RUSAGE_THREAD).ru_minflt
    except (ImportError, AttributeError, OSError):
        return 0


def run_campaign(spec, samples: int, out, *, seed: int = 0, workers: int | None = None,
                 scheduler: str | None = None, batch_size: int | None = None, resume: bool = False,
                 fmu_dir=None, progress: bool = True, client=None, log=print, controllers=None,
                 force: bool | None = None) -> dict:
    """Run (or finish, with ``resume``) a campaign of ``samples`` runs of ``spec`` into the folder ``out``.

    Nothing is created before every precondition holds (folder writable and consistent, one sample runs here, the
    scheduler answers).

    Parameters
    ----------
    spec : Spec
        A resolved spec with a ``[campaign]`` table, FMU backend.
    samples : int
        Number of samples (≥ 1).
    out : str or Path
        The output folder (Parquet rows per batch, the plan, the report's inputs).
    seed : int, optional
        The campaign's seed (run i's inputs are a function of (seed, i)).
    workers : int, optional
        Workers of the embedded ``LocalCluster`` (default: the cores).
    scheduler : str, optional
        Address of an existing Dask scheduler instead of the embedded cluster.
    batch_size : int, optional
        Runs per task (default :func:`default_batch_size`).
    resume : bool, optional
        Finish an interrupted campaign in ``out`` (the samples already stored are skipped).
    fmu_dir : str or Path, optional
        The folder of the built FMUs.
    progress : bool, optional
        Show a progress bar.
    client : distributed.Client, optional
        An existing client to use (then ``workers``/``scheduler`` are ignored).
    log : callable, optional
        Where the plan and the progress lines go (default ``print``).
    controllers : list of str or str, optional
        Names (or ``"a,b,c"``) as ``geosmc compare`` spells them: every sample runs with each, one row per
        (sample, controller) with a ``controller`` column; None: the spec's own controller.
    force : bool, optional
        Run a campaign projected to take more than a day (default: geosmc.runbudget's setting).

    Returns
    -------
    dict
        ``folder``, ``ran``, ``skipped`` (samples), ``wall_s``, ``runs_per_s``, ``workers``, ``dashboard``,
        ``batch_size``.

    Raises
    ------
    RunTooLong
        The campaign would not finish in a day here (one sample's measured cost × samples / workers), unless
        ``force``.
    """
    from ..fmus.location import default_fmu_dir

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
    # every precondition before anything is created: the folder (checked only), one run here (the FMUs load and
    # run; its measured cost gives the plan's estimate), the scheduler; then the folder is made
    folder = CampaignFolder(out, manifest, resume=resume)
    n_batches = math.ceil(samples / batch_size)
    done = ({b for b in range(n_batches) if folder.done(b)} if resume else set())
    skipped = sum(len(_indices(b, batch_size, samples)) for b in done)
    per_sample = measure_sample(spec.data, seed, fmu_dir, controllers)
    from ..runbudget import options

    force = options()["force"] if force is None else force
    if scheduler is None and client is None:  # known before the cluster starts
        _refuse_beyond_a_day(samples - skipped, per_sample, workers, force)

    own = None
    if client is None:
        own = _connect(scheduler, workers)
        client = own
    try:
        n_workers = len(client.scheduler_info().get("workers", {}))
        _refuse_beyond_a_day(samples - skipped, per_sample, max(1, n_workers), force)
        dash = _dashboard(client)
        folder.create({"spec.toml": spec.to_toml()})  # the resolved spec, which the report's re-run commands name
        todo = [b for b in range(n_batches) if b not in done]
        est = (samples - skipped) * per_sample / max(1, n_workers)
        if log:
            log(f"campaign {spec.name}: {samples} samples ({skipped} already done)"
                + (f" × {len(controllers)} controllers ({', '.join(controllers)})" if controllers else "")
                + f" in {n_batches} batches of {batch_size}, {n_workers} worker(s) at {client.scheduler.address}; "
                f"estimated {duration(est)} ({per_unit(per_sample)} per sample measured here); dashboard: {dash}")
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


def measure_sample(spec_data: dict, seed: int, fmu_dir: str, controllers=None) -> float:
    """Seconds of one sample here (sample 0, run twice in this process: the second, FMUs loaded, is timed); raises
    what the run raises (a missing or broken FMU) before anything is created."""
    from . import controllers as ctl
    from .running import run_batch

    def one():
        if controllers:
            return ctl.run_batch(spec_data, seed, [0], fmu_dir, controllers)
        return run_batch(spec_data, seed, [0], fmu_dir)

    from ..runbudget import run_options

    with run_options(progress=False, force=True):
        one()
        t0 = time.perf_counter()
        one()
        return time.perf_counter() - t0


def _refuse_beyond_a_day(samples: int, per_sample: float, workers: int, force: bool) -> None:
    from ..runbudget import LIMIT_S, RunTooLong, too_long_message

    if not force and samples * per_sample / workers > LIMIT_S:
        raise RunTooLong(too_long_message(samples, per_sample / workers, what="samples", unit="sample on "
                                          f"{workers} worker(s)", keys="--samples", hint="lower --samples"))


def _connect(scheduler, workers):
    """A Client of the scheduler (one line OSError when it does not answer within 10 s) or of a new LocalCluster."""
    from distributed import Client

    if not scheduler:
        return Client(local_cluster(workers))
    try:
        return Client(scheduler, timeout="10s")
    except (OSError, TimeoutError) as exc:
        raise OSError(f"--scheduler {scheduler}: no Dask scheduler answers there "
                      f"({' '.join(str(exc).split())[:200] or type(exc).__name__})") from None


def _indices(b: int, batch_size: int, samples: int) -> list:
    return list(range(b * batch_size, min(samples, (b + 1) * batch_size)))


def _dashboard(client, timeout: float = 2.0) -> str:
    """The Dask dashboard's address, checked: a scheduler started with ``dask scheduler --no-dashboard`` still
    announces an HTTP port (its /status page is then a 404), and a remote cluster's may not be reachable from here.
    Checked with a HEAD request (the dashboard's page answers 405, a missing page 404), not by opening the page: a
    GET of /status makes the scheduler build a dashboard session that keeps updating its plots (measured: the
    driver's CPU per 300 s spacecraft run 0.3 → 0.9 ms in the bench); Dask's /sitemap.json fails on a LocalCluster
    with a dashboard (KeyError in its route crawler, logged as an error)."""
    import urllib.error
    import urllib.request

    try:
        link = client.dashboard_link
    except Exception:
        link = None
    if not link:
        return "(none: install bokeh for the Dask dashboard)"
    try:
        direct = urllib.request.build_opener(urllib.request.ProxyHandler({}))  # no http_proxy for the cluster
        with direct.open(urllib.request.Request(link, method="HEAD"), timeout=timeout):
            return link
    except urllib.error.HTTPError as exc:
        if exc.code == 404:
            return f"(none: {link} is not served; the scheduler has no dashboard, e.g. --no-dashboard)"
        return link  # 405 and the like: the page exists
    except (urllib.error.URLError, OSError) as exc:
        reason = getattr(exc, "reason", exc)
        return f"{link} (not reachable from here: {reason}; forward its port to open it)"


def _drive(client, spec_data, seed, samples, batch_size, todo, fmu_dir, folder, progress, skipped,
           controllers=None) -> int:
    from distributed import as_completed

    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=samples, initial=skipped, unit="run", dynamic_ncols=True, smoothing=0.1)
    futures = {client.submit(_task, spec_data, seed, _indices(b, batch_size, samples), fmu_dir, controllers,
                             pure=False, retries=0): b for b in todo}
    ran, set_aside = 0, []
    for f in as_completed(list(futures)):  # 1. the batches, in parallel
        b = futures.pop(f)
        try:
            rows, info = f.result()
        except Exception:
            set_aside.append(b)
            continue
        finally:
            f.release()
        folder.write_batch(b, rows, info)
        n_samples = len({r["sample"] for r in rows})  # a row per (sample, controller) with --controllers
        ran += n_samples
        if bar:
            bar.update(n_samples)
    for b in sorted(set_aside):  # 2. their runs one at a time, nothing else on the cluster
        rows, wall, cpu, minflt = [], 0.0, 0.0, 0
        for i in _indices(b, batch_size, samples):
            g = client.submit(_task, spec_data, seed, [i], fmu_dir, controllers, pure=False, retries=0)
            try:
                r, info = g.result()
                wall, cpu, minflt = wall + info["wall_s"], cpu + info["cpu_s"], minflt + info["minflt"]
            except Exception as exc:
                r = [_failed_row(spec_data, seed, i, exc, c) for c in (controllers or [None])]
            finally:
                g.release()
            rows += r
            if bar:
                bar.update(1)
        failed = sum(1 for r in rows if r["failure"].startswith(WORKER_FAILED))
        folder.write_batch(b, rows, {"split": True, "wall_s": wall, "cpu_s": cpu, "minflt": minflt,
                                     "runs": len(rows), "failed_tasks": failed})
        ran += len({r["sample"] for r in rows})
    if bar:
        bar.close()
    return ran


WORKER_FAILED = "worker failed: "


def _worker_failure(exc) -> str:
    """The failure reason of a run whose task failed as a whole: the same text on any cluster (a KilledWorker's
    message names the task key, the worker address and the scheduler's allowed-failures)."""
    from distributed import KilledWorker

    if isinstance(exc, KilledWorker):
        return WORKER_FAILED + "the worker process died during this run (Dask KilledWorker)"
    return " ".join(f"{WORKER_FAILED}{type(exc).__name__}: {exc}".split())[:2000]


def _failed_row(spec_data, seed, i, exc, controller=None) -> dict:
    """The row of a run whose task died (no metrics; the sampled inputs are recomputed here, they are cheap)."""
    import math as m

    from .running import metric_names, ordered
    from .sampling import sample

    s = sample(spec_data, seed, i)
    row = {"sample": s.index, **s.inputs}
    row.update({k: m.nan for k in metric_names(spec_data["system"]["kind"])})
    row.update(converged=False, failed=True,
               failure=_worker_failure(exc),
               overrides="\n".join(s.overrides))
    row = ordered(row, spec_data["system"]["kind"], s)
    if controller is None:
        return row
    from .controllers import with_controller

    return with_controller(row, controller, spec_data, s)
