"""Campaign throughput for `make bench`: the same runs in a plain loop in one process and as a Dask campaign
on LocalClusters of 1 and 2 worker processes, in interleaved rounds (``campaign_bench``) (one thread each; workers warmed up first so that every run is on reused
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


ROUNDS = 3  # interleaved rounds (plain loop, 1 worker, 2 workers); the figures are their medians


def _plain_loop(spec_data: dict, runs: int, fmu_dir: str) -> tuple:
    """The runs in a plain loop in this process, FMUs loaded first; the same clocks as a worker's task
    (engine._task): wall, this thread's CPU and page faults."""
    from .running import run_batch

    run_batch(spec_data, 99, range(2), fmu_dir)  # FMUs loaded before timing
    t0, c0, f0 = time.perf_counter(), time.thread_time(), _thread_faults()
    run_batch(spec_data, 0, range(runs), fmu_dir)
    return time.perf_counter() - t0, time.thread_time() - c0, _thread_faults() - f0


def _median(xs):
    xs = sorted(xs)
    n = len(xs)
    return xs[n // 2] if n % 2 else 0.5 * (xs[n // 2 - 1] + xs[n // 2])


def campaign_bench(fmu_dir, quick: bool = False, rounds: int | None = None) -> dict:
    """``rounds`` interleaved rounds (default ROUNDS, 1 with ``quick``), each: every case's plain loop in this
    process while no cluster is alive (a cluster's scheduler and nannies would share the loop's GIL and cores),
    then the campaigns on a fresh 1-worker and a fresh 2-worker cluster, closed at the end of the round. The
    machine's speed drifts and one process's speed is a draw (±8 % measured between processes running the same
    runs): the ratios are taken within a round and reported as their median and range."""
    from ..spec import load_spec
    from .engine import default_batch_size, run_campaign

    rounds = rounds or (1 if quick else ROUNDS)
    tmp = tempfile.mkdtemp(prefix="geosmc-campaign-bench-")
    out = {"cases": {}, "targets": TARGETS, "cores": os.cpu_count(), "rounds": rounds,
           "load_average_at_start": list(os.getloadavg())}
    cases = {}
    for name, (builtin, over, runs) in CASES.items():
        cases[name] = (builtin, over, max(8, runs // 8) if quick else runs, load_spec(builtin, over))
    keys = ("plain", "walls", "busy", "cpu", "faults", "driver_cpu", "worker_cpu")
    m = {name: {k: [] for k in keys} for name in cases}
    empty = {1: [], 2: []}
    try:
        for r in range(rounds):
            for name, (builtin, over, runs, spec) in cases.items():  # no cluster alive (each round closes its own)
                m[name]["plain"].append(_plain_loop(spec.data, runs, str(fmu_dir)))
            per_n = {name: {k: {} for k in keys[1:]} for name in cases}
            for n in (1, 2):
                client, cluster = _cluster(n)
                try:
                    for name, (builtin, over, runs, spec) in cases.items():
                        _warm(client, spec, fmu_dir, n, os.path.join(tmp, f"r{r}"))
                        d = os.path.join(tmp, f"r{r}-{name}-{n}")
                        w0 = _workers_cpu(client)
                        t0, c0 = time.perf_counter(), _process_cpu()
                        run_campaign(spec, runs, d, seed=0, batch_size=default_batch_size(runs, 2),
                                     fmu_dir=fmu_dir, progress=False, client=client, log=None)
                        q = per_n[name]
                        q["walls"][n] = time.perf_counter() - t0
                        q["driver_cpu"][n] = _process_cpu() - c0  # this process: driver, scheduler, nannies
                        q["worker_cpu"][n] = _workers_cpu(client) - w0
                        info = [json.loads(line) for line in open(os.path.join(d, "batches.jsonl"))]
                        q["busy"][n] = sum(i["wall_s"] for i in info)
                        q["cpu"][n] = sum(i["cpu_s"] for i in info)
                        q["faults"][n] = sum(i.get("minflt", 0) for i in info)
                    # after the campaigns, as a precaution: one comparison showed a worker slower right after the
                    # probe's 400 tasks (5.34 → 6.07 ms per 300 s spacecraft run), a repeat did not resolve it
                    empty[n].append(empty_task_ms(client))
                finally:
                    client.close()
                    cluster.close()
            for name in cases:
                for k in keys[1:]:
                    m[name][k].append(per_n[name][k])
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    out["empty_dask_task_ms"] = {n: _median(empty[n]) for n in (1, 2)}
    for name, (builtin, over, runs, spec) in cases.items():
        q = m[name]
        overhead = [w[1] / p[0] - 1.0 for w, p in zip(q["walls"], q["plain"])]
        speedup = [w[1] / w[2] for w in q["walls"]]
        med = {k: {n: _median([x[n] for x in q[k]]) for n in (1, 2)} for k in keys[1:]}
        plain_wall = _median([p[0] for p in q["plain"]])
        plain_cpu = _median([p[1] for p in q["plain"]])
        plain_faults = _median([p[2] for p in q["plain"]])
        out["cases"][name] = {
            "spec": f"{builtin} " + " ".join(f"--set {o}" for o in over), "runs": runs,
            "batch_size": default_batch_size(runs, 2),
            "plain_loop_s": plain_wall, "plain_loop_ms_per_run": plain_wall / runs * 1e3,
            "plain_loop_runs_per_min_per_core": runs / plain_wall * 60.0,
            "dask_1_worker_s": med["walls"][1], "dask_2_workers_s": med["walls"][2],
            "dask_2_workers_runs_per_min_per_core": runs / med["walls"][2] * 60.0 / 2,
            # within-round ratios: their median (the figure) and every round's value
            "speedup_1_to_2": _median(speedup), "speedup_1_to_2_rounds": speedup,
            "dask_overhead_vs_plain_loop": _median(overhead), "dask_overhead_rounds": overhead,
            # the campaign's wall time against its workers' busy time (task wall summed / workers): the part
            # of the overhead that is Dask and the driver, not CPU contention on a shared machine
            "worker_ms_per_run": {n: med["busy"][n] / runs * 1e3 for n in (1, 2)},
            "scheduling_overhead": {n: _median([w[n] / (b[n] / n) - 1.0 for w, b in zip(q["walls"], q["busy"])])
                                    for n in (1, 2)},
            # CPU time: ms per run in the plain loop's thread and in the workers' task threads; the worker
            # processes' CPU in all their threads (event loop, Dask's monitors); this process's (driver,
            # scheduler, nannies, Parquet); and the campaign's CPU (worker processes + this process) over the loop's
            "plain_loop_cpu_ms_per_run": plain_cpu / runs * 1e3,
            "worker_cpu_ms_per_run": {n: med["cpu"][n] / runs * 1e3 for n in (1, 2)},
            "worker_process_cpu_ms_per_run": {n: med["worker_cpu"][n] / runs * 1e3 for n in (1, 2)},
            "driver_cpu_ms_per_run": {n: med["driver_cpu"][n] / runs * 1e3 for n in (1, 2)},
            "cpu_runs_per_min_per_core": runs / med["cpu"][2] * 60.0,
            "dask_cpu_overhead_vs_plain_loop": {n: (med["worker_cpu"][n] + med["driver_cpu"][n]) / plain_cpu - 1.0
                                                for n in (1, 2)},
            # minor page faults per run in the plain loop's thread and in the task threads
            "page_faults_per_run": {"plain": plain_faults / runs, **{n: med["faults"][n] / runs for n in (1, 2)}},
        }
    out["load_average_at_end"] = list(os.getloadavg())
    out["targets_met"] = {name: {"dask_overhead": c["dask_overhead_vs_plain_loop"] < TARGETS["dask_overhead_max"],
                                 "speedup_1_to_2": c["speedup_1_to_2"] >= TARGETS["speedup_1_to_2_min"]}
                          for name, c in out["cases"].items()}
    return out


def format_campaign_bench(r: dict) -> str:
    lines = [f"  campaigns on Dask (LocalCluster, 1 thread per worker process; {r['cores']} cores, load average "
             f"{r['load_average_at_start'][0]:.1f} at start, {r['load_average_at_end'][0]:.1f} at end; medians of "
             f"{r.get('rounds', 1)} interleaved round(s), [min, max] over the rounds)",
             f"    empty Dask task: {r['empty_dask_task_ms'][1]:.2f} ms (1 worker), "
             f"{r['empty_dask_task_ms'][2]:.2f} ms (2 workers)"]
    for name, c in r["cases"].items():
        lines.append(
            f"    {name:<16} {c['runs']} runs, batches of {c['batch_size']}: plain loop "
            f"{c['plain_loop_ms_per_run']:.1f} ms/run = {c['plain_loop_runs_per_min_per_core']:.0f} runs/min/core; "
            f"Dask 2 workers {c['dask_2_workers_runs_per_min_per_core']:.0f} runs/min/core; speed-up 1→2 "
            f"{c['speedup_1_to_2']:.2f}{_span(c.get('speedup_1_to_2_rounds'), '.2f')} (target ≥ "
            f"{r['targets']['speedup_1_to_2_min']}); Dask overhead {c['dask_overhead_vs_plain_loop']:+.1%}"
            f"{_span(c.get('dask_overhead_rounds'), '+.1%')} (target < {r['targets']['dask_overhead_max']:.0%})")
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


def _span(xs, fmt) -> str:
    return f" [{min(xs):{fmt}}, {max(xs):{fmt}}]" if xs and len(xs) > 1 else ""
