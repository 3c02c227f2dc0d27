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

    from geosmc.campaign.engine import local_cluster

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
    from geosmc.campaign.engine import run_campaign

    run_campaign(spec, 2 * n_workers, os.path.join(tmp, f"warm{n_workers}-{spec.name}"), seed=99, batch_size=1,
                 fmu_dir=fmu_dir, progress=False, client=client, log=None)


def empty_task_ms(client, n=400) -> float:
    t0 = time.perf_counter()
    client.gather(client.map(lambda i: i, range(n), pure=False))
    return (time.perf_counter() - t0) / n * 1e3


ROUNDS = 8  # rounds of (plain loop, 1 worker, 2 workers): each CPU and each order in 2 of them


def _plain_server(conn, fmu_dir: str) -> None:
    """The plain loop's process: runs ``run_batch`` on request, timed with the clocks of a worker's task
    (engine._task): wall, this thread's CPU and page faults. FMUs loaded (2 untimed runs) before a spec's first
    timed loop."""
    from geosmc.campaign.malloc import tune_malloc
    from geosmc.campaign.running import run_batch

    tune_malloc()  # the workers' malloc settings (engine._task does the same)
    warm = set()
    while True:
        msg = conn.recv()
        if msg is None:
            return
        spec_data, runs = msg
        key = repr(spec_data)
        if key not in warm:
            run_batch(spec_data, 99, range(2), fmu_dir)
            warm.add(key)
        t0, c0, f0 = time.perf_counter(), time.thread_time(), _thread_faults()
        run_batch(spec_data, 0, range(runs), fmu_dir)
        conn.send((time.perf_counter() - t0, time.thread_time() - c0, _thread_faults() - f0))


class _PlainLoop:
    """A separate process (spawned, like Dask's workers) that runs the campaign's runs in a plain loop: no Dask
    in it, and no scheduler or nanny thread sharing its GIL."""

    def __init__(self, fmu_dir: str):
        import multiprocessing as mp

        ctx = mp.get_context("spawn")
        self.conn, child = ctx.Pipe()
        self.proc = ctx.Process(target=_plain_server, args=(child, fmu_dir), daemon=True)
        self.proc.start()

    def run(self, spec_data: dict, runs: int) -> tuple:
        self.conn.send((spec_data, runs))
        return self.conn.recv()

    def close(self) -> None:
        try:
            self.conn.send(None)
        except OSError:
            pass
        self.proc.join(10)
        if self.proc.is_alive():
            self.proc.kill()


def _pin(pid: int, cpus) -> None:
    """Every thread of process ``pid`` on the CPUs ``cpus`` (Linux; threads created later inherit it)."""
    for tid in os.listdir(f"/proc/{pid}/task"):
        try:
            os.sched_setaffinity(int(tid), set(cpus))
        except (ProcessLookupError, PermissionError):  # a thread that ended meanwhile
            pass


def _cpus() -> list:
    """The CPUs the bench can pin to (empty where affinity cannot be set, or fewer than 2)."""
    if not (hasattr(os, "sched_setaffinity") and os.path.isdir("/proc/self/task")):
        return []
    cpus = sorted(os.sched_getaffinity(0))
    return cpus if len(cpus) >= 2 else []


def _median(xs):
    xs = sorted(xs)
    n = len(xs)
    return xs[n // 2] if n % 2 else 0.5 * (xs[n // 2 - 1] + xs[n // 2])


def median_confidence(rounds: int) -> float:
    """Confidence that [min, max] of ``rounds`` independent ratios holds their median (distribution-free: every
    ratio falls on one side of it with probability 2 · 2⁻ⁿ)."""
    return 1.0 - 2.0 ** (1 - rounds) if rounds > 1 else 0.0


def campaign_bench(fmu_dir, quick: bool = False, rounds: int | None = None) -> dict:
    """``rounds`` rounds (default ROUNDS, 1 with ``quick``), each timing every case three ways, one after the
    other: the runs in a plain loop in a process of their own (:class:`_PlainLoop`), and the same runs as a
    campaign on a 1-worker and on a 2-worker cluster. All three stay alive for the whole bench (warmed up: FMUs
    loaded, modules imported); the idle ones wait on a socket or a pipe.

    This machine's speed drifts by up to 2× over seconds, and not on both CPUs alike (two processes running the
    same 300 s spacecraft runs at the same time, one per CPU: 5.8–7.1 ms per run on one, 5.8–10.9 on the other).
    So, where CPU affinity can be set (Linux, ≥ 2 CPUs): in each round the plain loop's process and the 1-worker
    cluster's worker run on the same CPU, this process (driver, schedulers, nannies) on the other, the CPU
    alternating from round to round; the 2-worker cluster has one worker per CPU. The order is reversed every
    second round pair (plain, 1, 2 then 2, 1, plain), so that a drift favours neither side. The ratios are taken
    within a round, between measurements seconds apart on the same CPU, and reported as their median and [min,
    max] (a distribution-free confidence interval for the median: :func:`median_confidence`)."""
    from geosmc.spec import load_spec
    from geosmc.campaign.engine import default_batch_size, run_campaign

    rounds = rounds or (1 if quick else ROUNDS)
    tmp = tempfile.mkdtemp(prefix="geosmc-campaign-bench-")
    out = {"cases": {}, "targets": TARGETS, "cores": os.cpu_count(), "rounds": rounds,
           "median_interval_confidence": median_confidence(rounds),
           "load_average_at_start": list(os.getloadavg())}
    cases = {}
    for name, (builtin, over, runs) in CASES.items():
        cases[name] = (builtin, over, max(8, runs // 8) if quick else runs, load_spec(builtin, over))
    keys = ("plain", "walls", "busy", "cpu", "faults", "driver_cpu", "worker_cpu")
    m = {name: {k: [] for k in keys} for name in cases}
    empty = {1: [], 2: []}
    plain = _PlainLoop(str(fmu_dir))
    clusters, worker_pids = {}, {}
    cpus = _cpus()
    out["pinned_cpus"] = cpus
    try:
        for n in (1, 2):
            clusters[n] = _cluster(n)
            for name, (builtin, over, runs, spec) in cases.items():
                _warm(clusters[n][0], spec, fmu_dir, n, tmp)
            worker_pids[n] = sorted(clusters[n][0].run(os.getpid).values())
        for r in range(rounds):
            order = ["plain", 1, 2] if (r // 2) % 2 == 0 else [2, 1, "plain"]
            for name, (builtin, over, runs, spec) in cases.items():
                per_n = {k: {} for k in keys[1:]}
                for who in order:
                    if cpus:  # plain loop and the 1-worker cluster's worker on one CPU, the driver on the other
                        k, other = cpus[r % 2], cpus[(r + 1) % 2]
                        _pin(plain.proc.pid, [k])
                        _pin(worker_pids[1][0], [k])
                        for i, pid in enumerate(worker_pids[2]):
                            _pin(pid, [cpus[i % len(cpus)]])
                        _pin(os.getpid(), cpus if who == 2 else [other])
                    if who == "plain":
                        m[name]["plain"].append(plain.run(spec.data, runs))
                        continue
                    client = clusters[who][0]
                    d = os.path.join(tmp, f"r{r}-{name}-{who}")
                    w0 = _workers_cpu(client)
                    t0, c0 = time.perf_counter(), _process_cpu()
                    run_campaign(spec, runs, d, seed=0, batch_size=default_batch_size(runs, 2),
                                 fmu_dir=fmu_dir, progress=False, client=client, log=None)
                    per_n["walls"][who] = time.perf_counter() - t0
                    per_n["driver_cpu"][who] = _process_cpu() - c0  # this process: driver, schedulers, nannies
                    per_n["worker_cpu"][who] = _workers_cpu(client) - w0
                    info = [json.loads(line) for line in open(os.path.join(d, "batches.jsonl"))]
                    per_n["busy"][who] = sum(i["wall_s"] for i in info)
                    per_n["cpu"][who] = sum(i["cpu_s"] for i in info)
                    per_n["faults"][who] = sum(i.get("minflt", 0) for i in info)
                    shutil.rmtree(d, ignore_errors=True)
                for k in keys[1:]:
                    m[name][k].append(per_n[k])
        # after every campaign: 400 tiny tasks per cluster (one comparison showed a worker slower right after
        # them, 5.34 → 6.07 ms per 300 s spacecraft run; a repeat did not confirm it)
        for n in (1, 2):
            empty[n].append(empty_task_ms(clusters[n][0]))
    finally:
        if cpus:
            _pin(os.getpid(), cpus)
        plain.close()
        for n in sorted(clusters, reverse=True):  # last created first: each restores the log level it found
            client, cluster = clusters[n]
            client.close()
            cluster.close()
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
            # every round's ms per run: the machine's drift, visible
            "plain_loop_ms_per_run_rounds": [p[0] / runs * 1e3 for p in q["plain"]],
            "dask_1_worker_ms_per_run_rounds": [w[1] / runs * 1e3 for w in q["walls"]],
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
    conf = r.get("median_interval_confidence", 0.0)
    lines = [f"  campaigns on Dask (LocalCluster, 1 thread per worker process; {r['cores']} cores, load average "
             f"{r['load_average_at_start'][0]:.1f} at start, {r['load_average_at_end'][0]:.1f} at end; medians of "
             f"{r.get('rounds', 1)} round(s), [min, max] over the rounds"
             + (f" = a {conf:.1%} confidence interval for the median)" if conf else ")"),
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
        if c.get("plain_loop_ms_per_run_rounds") and len(c["plain_loop_ms_per_run_rounds"]) > 1:
            lines.append(f"    {'':<16} ms/run per round, plain loop / 1 worker: " + ", ".join(
                f"{p:.2f}/{d:.2f}" for p, d in zip(c["plain_loop_ms_per_run_rounds"],
                                                  c["dask_1_worker_ms_per_run_rounds"])))
        pf = c["page_faults_per_run"]
        lines.append(f"    {'':<16} page faults per run: plain loop {pf['plain']:.0f}, workers {pf[1]:.0f} / "
                     f"{pf[2]:.0f}")
    return "\n".join(lines)


def _span(xs, fmt) -> str:
    return f" [{min(xs):{fmt}}, {max(xs):{fmt}}]" if xs and len(xs) > 1 else ""
