"""Campaign throughput for `make bench`: the same runs in a plain loop in this process and as a Dask campaign on
LocalClusters of 1 and 2 worker processes (one thread each; workers warmed up first so that every run is on reused
FMUs, as in a long campaign). Reported, not asserted: runs/min/core, speed-up 1 → 2 workers, Dask overhead
(campaign on 1 worker / plain loop − 1, including the Parquet writes) and the cost of an empty Dask task; and what
explains them: CPU per run in the plain loop's thread and in the workers' task threads (the same clock), the worker
processes' and this process's CPU, page faults per run. The clusters are the engine's (``engine.local_cluster``).

    geosmc bench --campaign-only [--quick]        # this part alone (DIR/campaign_bench.json)"""
from __future__ import annotations

import json
import os
import resource
import shutil
import tempfile
import time

CASES = {  # name: (built-in campaign, overrides, runs)
    "unicycle_20s": ("unicycle_grid", ["run.t_end=20.0"], 480),
    "spacecraft_300s": ("spacecraft_almost_global", ["run.t_end=300.0"], 960),
}
TARGETS = {"dask_overhead_max": 0.10, "speedup_1_to_2_min": 1.8}


def _cluster(n):
    """The campaign engine's own embedded cluster (engine.local_cluster: its Dask settings are part of what is
    measured)."""
    from distributed import Client

    from .engine import local_cluster

    c = local_cluster(n)
    return Client(c), c


def _process_cpu() -> float:
    """CPU seconds (user + system, every thread) of this process."""
    t = os.times()
    return t.user + t.system


def _workers_cpu(client) -> float:
    """CPU seconds of all worker processes (every thread: the task's, the event loop's, Dask's monitors)."""
    return sum(client.run(_process_cpu).values())


def _thread_faults() -> int:
    return resource.getrusage(resource.RUSAGE_THREAD).ru_minflt


def _warm(client, spec, fmu_dir, n_workers, tmp):
    """One single-run task per worker (FMUs loaded, modules imported) before anything is timed."""
    from .engine import run_campaign

    run_campaign(spec, 2 * n_workers, os.path.join(tmp, f"warm{n_workers}-{spec.name}"), seed=99, batch_size=1,
                 fmu_dir=fmu_dir, progress=False, client=client, log=None)


def empty_task_ms(client, n=400) -> float:
    t0 = time.perf_counter()
    client.gather(client.map(lambda i: i, range(n), pure=False))
    return (time.perf_counter() - t0) / n * 1e3


def campaign_bench(fmu_dir, quick: bool = False) -> dict:
    from ..spec import load_spec
    from .engine import default_batch_size, run_campaign
    from .running import run_batch

    tmp = tempfile.mkdtemp(prefix="geosmc-campaign-bench-")
    out = {"cases": {}, "targets": TARGETS, "cores": os.cpu_count(),
           "load_average_at_start": list(os.getloadavg())}
    cases, plain = {}, {}
    for name, (builtin, over, runs) in CASES.items():
        cases[name] = (builtin, over, max(8, runs // 8) if quick else runs, load_spec(builtin, over))
    # the plain loops first: in this process before any Dask thread exists (a cluster's scheduler and nannies
    # would share this process's GIL and cores with the loop)
    for name, (builtin, over, runs, spec) in cases.items():
        run_batch(spec.data, 99, range(2), str(fmu_dir))  # FMUs loaded before timing
        # the same clocks as a worker's task (_task): wall, and this thread's CPU and page faults
        t0, c0, f0 = time.perf_counter(), time.thread_time(), _thread_faults()
        run_batch(spec.data, 0, range(runs), str(fmu_dir))
        plain[name] = (time.perf_counter() - t0, time.thread_time() - c0, _thread_faults() - f0)
    clients = {}
    try:
        for n in (1, 2):
            clients[n] = _cluster(n)
        out["empty_dask_task_ms"] = {n: empty_task_ms(clients[n][0]) for n in (1, 2)}
        for name, (builtin, over, runs, spec) in cases.items():
            plain_wall, plain_cpu, plain_faults = plain[name]
            walls, busy, cpu, faults, driver_cpu, worker_cpu = {}, {}, {}, {}, {}, {}
            for n in (1, 2):
                client = clients[n][0]
                _warm(client, spec, fmu_dir, n, tmp)
                bs = default_batch_size(runs, 2)
                d = os.path.join(tmp, f"{name}-{n}")
                w0 = _workers_cpu(client)
                t0, c0 = time.perf_counter(), _process_cpu()
                run_campaign(spec, runs, d, seed=0, batch_size=bs, fmu_dir=fmu_dir, progress=False,
                             client=client, log=None)
                walls[n] = time.perf_counter() - t0
                driver_cpu[n] = _process_cpu() - c0  # this process: driver, scheduler, nannies, Parquet writes
                worker_cpu[n] = _workers_cpu(client) - w0
                info = [json.loads(line) for line in open(os.path.join(d, "batches.jsonl"))]
                busy[n] = sum(i["wall_s"] for i in info)
                cpu[n] = sum(i["cpu_s"] for i in info)
                faults[n] = sum(i.get("minflt", 0) for i in info)
            out["cases"][name] = {
                "spec": f"{builtin} " + " ".join(f"--set {o}" for o in over), "runs": runs,
                "batch_size": default_batch_size(runs, 2),
                "plain_loop_s": plain_wall, "plain_loop_ms_per_run": plain_wall / runs * 1e3,
                "plain_loop_runs_per_min_per_core": runs / plain_wall * 60.0,
                "dask_1_worker_s": walls[1], "dask_2_workers_s": walls[2],
                "dask_2_workers_runs_per_min_per_core": runs / walls[2] * 60.0 / 2,
                "speedup_1_to_2": walls[1] / walls[2],
                "dask_overhead_vs_plain_loop": walls[1] / plain_wall - 1.0,
                # the campaign's wall time against its workers' busy time (task wall summed / workers): the part
                # of the overhead that is Dask and the driver, not CPU contention on a shared machine
                "worker_ms_per_run": {n: busy[n] / runs * 1e3 for n in (1, 2)},
                "scheduling_overhead": {n: walls[n] / (busy[n] / n) - 1.0 for n in (1, 2)},
                # CPU time (less sensitive to other processes on a shared machine): ms per run in the plain loop's
                # thread and in the workers' task threads; the worker processes' CPU in all their threads (event
                # loop, Dask's monitors); this process's (driver, scheduler, nannies, Parquet); and the campaign's
                # CPU (worker processes + this process) over the loop's
                "plain_loop_cpu_ms_per_run": plain_cpu / runs * 1e3,
                "worker_cpu_ms_per_run": {n: cpu[n] / runs * 1e3 for n in (1, 2)},
                "worker_process_cpu_ms_per_run": {n: worker_cpu[n] / runs * 1e3 for n in (1, 2)},
                "driver_cpu_ms_per_run": {n: driver_cpu[n] / runs * 1e3 for n in (1, 2)},
                "cpu_runs_per_min_per_core": runs / cpu[2] * 60.0,
                "dask_cpu_overhead_vs_plain_loop": {n: (worker_cpu[n] + driver_cpu[n]) / plain_cpu - 1.0
                                                    for n in (1, 2)},
                # minor page faults per run in the plain loop's thread and in the task threads
                "page_faults_per_run": {"plain": plain_faults / runs, **{n: faults[n] / runs for n in (1, 2)}},
            }
    finally:
        for cl, c in clients.values():
            cl.close()
            c.close()
        shutil.rmtree(tmp, ignore_errors=True)
    out["load_average_at_end"] = list(os.getloadavg())
    out["targets_met"] = {name: {"dask_overhead": c["dask_overhead_vs_plain_loop"] < TARGETS["dask_overhead_max"],
                                 "speedup_1_to_2": c["speedup_1_to_2"] >= TARGETS["speedup_1_to_2_min"]}
                          for name, c in out["cases"].items()}
    return out


def format_campaign_bench(r: dict) -> str:
    lines = [f"  campaigns on Dask (LocalCluster, 1 thread per worker process; {r['cores']} cores, load average "
             f"{r['load_average_at_start'][0]:.1f} at start, {r['load_average_at_end'][0]:.1f} at end)",
             f"    empty Dask task: {r['empty_dask_task_ms'][1]:.2f} ms (1 worker), "
             f"{r['empty_dask_task_ms'][2]:.2f} ms (2 workers)"]
    for name, c in r["cases"].items():
        lines.append(
            f"    {name:<16} {c['runs']} runs, batches of {c['batch_size']}: plain loop "
            f"{c['plain_loop_ms_per_run']:.1f} ms/run = {c['plain_loop_runs_per_min_per_core']:.0f} runs/min/core; "
            f"Dask 2 workers {c['dask_2_workers_runs_per_min_per_core']:.0f} runs/min/core; speed-up 1→2 "
            f"{c['speedup_1_to_2']:.2f} (target ≥ {r['targets']['speedup_1_to_2_min']}); Dask overhead "
            f"{c['dask_overhead_vs_plain_loop']:+.1%} (target < {r['targets']['dask_overhead_max']:.0%})")
        lines.append(
            f"    {'':<16} worker-side {c['worker_ms_per_run'][1]:.1f} / {c['worker_ms_per_run'][2]:.1f} ms/run "
            f"(1 / 2 workers); campaign wall over worker busy time − 1 (Dask + driver): "
            f"{c['scheduling_overhead'][1]:+.1%} / {c['scheduling_overhead'][2]:+.1%}")
        lines.append(
            f"    {'':<16} CPU time: plain loop {c['plain_loop_cpu_ms_per_run']:.1f} ms/run, workers "
            f"{c['worker_cpu_ms_per_run'][1]:.1f} / {c['worker_cpu_ms_per_run'][2]:.1f} ms/run = "
            f"{c['cpu_runs_per_min_per_core']:.0f} runs per CPU-minute; campaign CPU (worker processes "
            f"{c['worker_process_cpu_ms_per_run'][1]:.1f} / {c['worker_process_cpu_ms_per_run'][2]:.1f} + driver "
            f"{c['driver_cpu_ms_per_run'][1]:.2f} / {c['driver_cpu_ms_per_run'][2]:.2f} ms/run) over the loop's − 1: "
            f"{c['dask_cpu_overhead_vs_plain_loop'][1]:+.1%} / {c['dask_cpu_overhead_vs_plain_loop'][2]:+.1%}")
        pf = c["page_faults_per_run"]
        lines.append(f"    {'':<16} page faults per run: plain loop {pf['plain']:.0f}, workers {pf[1]:.0f} / "
                     f"{pf[2]:.0f}")
    return "\n".join(lines)
