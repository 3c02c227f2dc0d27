"""`make bench` (`geosmc bench`): the paper's unicycle loop (Lemniscate → UnicycleSMC ⇄ Unicycle, h = 1 ms) run
every way the project can, in ONE process, with ratios to a compiled-limit baseline measured in the same run.

The baseline is a plain C program (``bench_c/unicycle_limit.c``, compiled here with ``$CC``/``cc -O2``) that drives the
same three FMUs through the FMI 2.0 API with the master's connections and Gauss–Seidel order written out by hand; its
configuration (value references, parameters) is written from the model descriptions. Measured, as medians of
interleaved repetitions, each as process CPU time (what a core spends, robust to other load on a shared machine: the
ratios and the per-core throughput use it) and as wall time: per-step cost (µs/step) of the baseline, the master's
compiled loop (FMI 2.0 and, when built, FMI 3.0 FMUs), the master's Python loop, ecospy (when importable) and the
Python sampled-data simulator; setup per run with and without FMU reuse; whole-process times; model evaluations per
step (from the FMUs' optional ``geosmc_evaluation_count`` export); throughput of 20 s runs with the FMUs reused.
Nothing is asserted: the targets are reported with the figures.
Everything also goes to ``<out>/bench.json``.
"""
from __future__ import annotations

import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

LIMIT_SOURCE = Path(__file__).resolve().parent / "bench_c" / "unicycle_limit.c"
NAMES = ("Lemniscate", "UnicycleSMC", "Unicycle")  # the baseline's roles 0 (reference), 1 (controller), 2 (plant)
TARGETS = {"master_over_limit_max": 1.5, "setup_reused_ms_max": 1.0, "runs_per_minute_per_core_min": 5000.0}


def _loadavg():
    try:
        return round(os.getloadavg()[0], 2)
    except (AttributeError, OSError):  # not on every platform
        return None


def _median(xs):
    return float(statistics.median(xs)) if xs else None


# ------------------------------------------------------------------------------------------ the C baseline
def build_limit(build_dir: Path) -> Path:
    """Compile the baseline program into build_dir (raises RuntimeError with the compiler's message)."""
    from geosmc.cosim.native import compiler

    exe = Path(build_dir) / "unicycle_limit"
    cmd = compiler() + ["-std=c99", "-O2", "-ffp-contract=off", "-Wall", "-Wextra", "-o", str(exe),
                        str(LIMIT_SOURCE), "-ldl"]
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=build_dir)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{proc.stderr}")
    return exe


def limit_config(fmu_dir, unzip_root: Path, connections, parameters: dict, t_end: float, h: float, stride: int,
                 runs: int) -> tuple:
    """The baseline's configuration text and the record layout ('Inst.var' of every output, in order)."""
    from fmpy import extract, read_model_description

    lines, outs, vrs = [], [], {}
    for i, n in enumerate(NAMES):
        path = str(Path(fmu_dir) / f"{n}.fmu")
        md = read_model_description(path)
        unzip = extract(path, unzipdir=str(unzip_root / n))
        ident = md.coSimulation.modelIdentifier
        lib = Path(unzip) / "binaries" / ("linux64" if sys.platform.startswith("linux") else "darwin64") / \
            (ident + (".so" if sys.platform.startswith("linux") else ".dylib"))
        lines.append(f"fmu {i} {n} {lib} {md.guid}")
        vrs[n] = {v.name: v for v in md.modelVariables}
        for v in md.modelVariables:
            if v.causality == "output" and v.type == "Real":
                lines.append(f"out {i} {v.valueReference}")
                outs.append(f"{n}.{v.name}")

    def scalars(inst, name):
        if name in vrs[inst]:
            return [name]
        return [k for k in vrs[inst] if k.startswith(name + "[")]

    for full, value in parameters.items():
        inst, _, var = full.partition(".")
        names = scalars(inst, var)
        vals = np.broadcast_to(np.ravel(np.asarray(value, float)), (len(names),))
        for nm, val in zip(names, vals):
            if vrs[inst][nm].type != "Real":
                raise TypeError(f"baseline: {inst}.{nm} is not Real")
            lines.append(f"param {NAMES.index(inst)} {vrs[inst][nm].valueReference} {float(val)!r}")
    for src, dst in connections:
        si, _, sv = src.partition(".")
        di, _, dv = dst.partition(".")
        for a, b in zip(scalars(si, sv), scalars(di, dv)):
            lines.append(f"conn {outs.index(f'{si}.{a}')} {NAMES.index(di)} {vrs[di][b].valueReference}")
    lines.append(f"run {t_end!r} {h!r} {stride} {runs}")
    return "\n".join(lines) + "\n", outs


def run_limit(exe: Path, cfg: Path, record: Path | None = None) -> list:
    """Run the baseline; one dict per run (setup_s, loop_s, steps, rows)."""
    cmd = [str(exe), str(cfg)] + ([str(record)] if record else [])
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"baseline failed: {proc.stderr.strip()}")
    runs = []
    for line in proc.stdout.splitlines():
        w = line.split()
        runs.append({w[i]: float(w[i + 1]) for i in range(2, len(w), 2)})
    return runs


# ------------------------------------------------------------------------------------------------- ecospy
def _ecospy_note() -> str:
    try:
        import ecospy  # noqa: F401
    except Exception as exc:  # not installed, or its native library does not load here
        return f"skipped: ecospy not importable ({type(exc).__name__}: {str(exc).splitlines()[0]})"
    return ""


def ecospy_per_step(fmu_dir, tmp: Path, t_end: float, h: float):
    """(wall s, CPU s) per step of ecospy running the unicycle loop from its exported .ssp (ecos's own fixed-step
    Jacobi algorithm: one ``step(n)`` call, setup excluded), or a note string when ecospy cannot run here."""
    note = _ecospy_note()
    if note:
        return note
    from ecospy import EcosSimulation

    from geosmc.fmus.interop import read_loop
    from geosmc.fmus.ssp import write_ssp
    from geosmc.spec import load_spec

    ssp = write_ssp(load_spec("unicycle"), fmu_dir, tmp / "unicycle.ssp")
    sim = EcosSimulation(ssp_path=str(ssp), step_size=h)
    try:
        if not sim.init(parameter_set=read_loop(ssp)[0]):
            return "skipped: ecos could not initialize the unicycle .ssp"
        n = int(round(t_end / h))
        wall, cpu, _ = _timed(lambda: sim.step(n))
        sim.terminate()
    finally:
        sim.free()
    return wall / n, cpu / n


# ------------------------------------------------------------------------------------------------ the bench
def _children_cpu() -> float:
    import resource

    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def _process_time(cmd, env=None) -> tuple:
    """(wall s, CPU s of the child) of a subprocess."""
    c0, t0 = _children_cpu(), time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
    wall, cpu = time.perf_counter() - t0, _children_cpu() - c0
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(map(str, cmd))} failed:\n{proc.stderr[-2000:]}")
    return wall, cpu


def _timed(fn):
    """(wall s, process CPU s, result) of fn()."""
    t0, c0 = time.perf_counter(), time.process_time()
    res = fn()
    return time.perf_counter() - t0, time.process_time() - c0, res


def run_bench(out_dir, t_end: float = 200.0, h: float = 1e-3, fmu_dir: str | None = None, repeat: int = 5,
              quick: bool = False, campaign: bool = True) -> dict:
    """Measure and print; returns the report written to <out_dir>/bench.json. quick: shorter horizons and fewer
    repetitions (for a smoke test, figures noisier). campaign: also the Dask campaign figures
    (benchmarks.campaign_bench, under ``campaign`` in bench.json)."""
    from geosmc.cosim.scenarios import unicycle_cosim, unicycle_fmu, unicycle_parameters
    from geosmc.scenarios.twins import unicycle_python

    if fmu_dir is None:
        from geosmc.spec.run import default_fmu_dir

        fmu_dir = default_fmu_dir()
    fmu_dir = str(fmu_dir)
    for n in NAMES:
        if not (Path(fmu_dir) / f"{n}.fmu").is_file():
            raise FileNotFoundError(f"FMU {Path(fmu_dir) / (n + '.fmu')} not found (run `make fmus`)")
    if quick:
        t_end, repeat = min(t_end, 5.0), min(repeat, 2)
    n_steps = int(round(t_end / h))
    t_py = min(t_end, 2.0 if quick else 20.0)     # the Python loop: same per-step cost, shorter run
    t_sim = min(t_end, 0.1 if quick else 1.0)     # the Python simulator (~200 µs/step)
    t_run = min(t_end, 20.0)                      # "a 20 s run" for throughput and whole processes
    stride = 100
    P = unicycle_parameters(h)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    load_start = _loadavg()
    # every figure twice: wall time (what a user waits) and process CPU time (what a core spends; robust to the
    # other load on a shared machine)
    keys = ("limit_loop", "limit_setup_fresh", "limit_setup_reused", "native_loop", "native_setup_reused",
            "native_setup_fresh", "native_oneshot_overhead", "python_loop", "simulator", "native_fmi3_loop")
    rows: dict = {k: [] for k in keys}
    cpu: dict = {k: [] for k in keys}
    fmi3_dir = Path(fmu_dir) / "fmi3"
    has_fmi3 = all((fmi3_dir / f"{n}.fmu").is_file() for n in NAMES)
    with tempfile.TemporaryDirectory(prefix="geosmc-bench-") as tmp:
        tmp = Path(tmp)
        exe = build_limit(tmp)
        sim_n = unicycle_cosim(fmu_dir, loop="native").open()
        sim_p = unicycle_cosim(fmu_dir, loop="python").open()
        sim_3 = unicycle_cosim(str(fmi3_dir), loop="native").open() if has_fmi3 else None
        cfg_text, outs = limit_config(fmu_dir, tmp / "fmus", sim_n.connections, P, t_end, h, stride, runs=3)
        (tmp / "limit.cfg").write_text(cfg_text)
        try:
            for _ in range(repeat):  # interleaved: every variant once per repetition
                lim = run_limit(exe, tmp / "limit.cfg", tmp / "limit.rec")
                rows["limit_loop"] += [r["loop_s"] / n_steps for r in lim]
                cpu["limit_loop"] += [r["loop_cpu_s"] / n_steps for r in lim]
                rows["limit_setup_fresh"].append(lim[0]["setup_s"])
                cpu["limit_setup_fresh"].append(lim[0]["setup_cpu_s"])
                rows["limit_setup_reused"] += [r["setup_s"] for r in lim[1:]]
                cpu["limit_setup_reused"] += [r["setup_cpu_s"] for r in lim[1:]]

                def master(key, sim, horizon):
                    wall, c, res = _timed(lambda: sim.run(horizon, h, stride=stride, parameters=P))
                    rows[key].append((wall - sim.setup_time_s) / round(horizon / h))
                    cpu[key].append((c - sim.setup_cpu_s) / round(horizon / h))
                    return res

                for _ in range(3):
                    res_n = master("native_loop", sim_n, t_end)
                    rows["native_setup_reused"].append(sim_n.setup_time_s)
                    cpu["native_setup_reused"].append(sim_n.setup_cpu_s)
                if sim_3 is not None:
                    master("native_fmi3_loop", sim_3, t_end)
                one = unicycle_cosim(fmu_dir, loop="native")
                wall, c, _ = _timed(lambda: one.run(h, h, parameters=P))  # one step, fresh: load ... free
                rows["native_oneshot_overhead"].append(wall)
                cpu["native_oneshot_overhead"].append(c)
                rows["native_setup_fresh"].append(one.setup_time_s)
                cpu["native_setup_fresh"].append(one.setup_cpu_s)
                master("python_loop", sim_p, t_py)
                wall, c, _ = _timed(lambda: unicycle_python(t_end=t_sim, h=h, n_out=11))
                rows["simulator"].append(wall / round(t_sim / h))
                cpu["simulator"].append(c / round(t_sim / h))
            rec = np.fromfile(tmp / "limit.rec").reshape(-1, len(outs) + 1)
            bitwise = bool(outs == list(res_n.series) and np.array_equal(rec[:, 0], res_n.t)
                           and all(np.array_equal(rec[:, 1 + j], res_n.series[n]) for j, n in enumerate(outs)))
            # model evaluations per step (FMUs exporting geosmc_evaluation_count): counted from the end of the
            # first chunk of steps (after initialization, whatever fmi2Reset does to the counter) to the end
            insts, marks = sim_n._insts, []
            chunk = max(1, round(t_run / h) // 10)
            sim_n.run(t_run, h, stride=stride, parameters=P, chunk_steps=chunk,
                      progress=lambda t, t_stop: marks.append({n: i.evaluation_count() for n, i in insts.items()}))
            evals = {n: (None if marks[0][n] is None else
                         (marks[-1][n] - marks[0][n]) / (round(t_run / h) - chunk)) for n in insts}
            evals["total"] = None if any(v is None for v in evals.values()) else sum(evals.values())
            # throughput: 20 s runs through the scenario API, FMUs reused
            walls, cpus, t_stop = [], [], time.perf_counter() + (1.0 if quick else 4.0)
            while time.perf_counter() < t_stop or len(walls) < 5:
                wall, c, _ = _timed(lambda: unicycle_fmu(t_end=t_run, h=h, fmu_dir=fmu_dir, n_out=201, sim=sim_n))
                walls.append(wall)
                cpus.append(c)
            eco = ecospy_per_step(fmu_dir, tmp, t_py, h)
        finally:
            sim_n.close()
            sim_p.close()
            if sim_3 is not None:
                sim_3.close()
        # whole processes: a 20 s run from a cold Python process vs the C program
        cfg20, _ = limit_config(fmu_dir, tmp / "fmus20", sim_n.connections, P, t_run, h, stride, runs=1)
        (tmp / "limit20.cfg").write_text(cfg20)
        env = dict(os.environ, MPLBACKEND="Agg")
        py_cmd = [sys.executable, "-c", f"from geosmc.cosim import unicycle_fmu; "
                                        f"unicycle_fmu(t_end={t_run!r}, fmu_dir={fmu_dir!r}, n_out=201)"]
        cli_cmd = [sys.executable, "-m", "geosmc.cli", "simulate", "unicycle", "--backend", "fmu", "--t-end",
                   repr(t_run), "--fmu-dir", fmu_dir, "--out", str(tmp / "cli-out")]
        procs = {"python_api": [], "cli_simulate": [], "limit_program": []}
        for _ in range(1 if quick else 3):
            procs["limit_program"].append(_process_time([str(exe), str(tmp / "limit20.cfg")]))
            procs["python_api"].append(_process_time(py_cmd, env))
            procs["cli_simulate"].append(_process_time(cli_cmd, env))
        # issue 12's yardstick: the whole analysis report against one FMU run of the paper scenario (200 s), both as
        # whole processes in the same bench run
        report_cmd = [sys.executable, "-m", "geosmc.cli", "report", "--out", str(tmp / "report-out")]
        if quick:
            report_cmd.append("--quick")
        paper_cmd = [sys.executable, "-c", f"from geosmc.cosim import unicycle_fmu; "
                                           f"unicycle_fmu(t_end=200.0, fmu_dir={fmu_dir!r}, n_out=4001)"]
        report_proc = {"paper_fmu_run": _process_time(paper_cmd, env), "report": _process_time(report_cmd, env)}
    per_step = ("limit_loop", "native_loop", "python_loop", "simulator", "native_fmi3_loop")
    us = {k: (_median(v) * 1e6 if v else None) for k, v in rows.items() if k in per_step}
    us_cpu = {k: (_median(v) * 1e6 if v else None) for k, v in cpu.items() if k in per_step}
    names = {"limit_loop": "compiled_limit_baseline", "native_loop": "master_compiled_loop",
             "native_fmi3_loop": "master_compiled_loop_fmi3", "python_loop": "master_python_loop",
             "simulator": "python_sampled_data_simulator"}

    eco_wall, eco_cpu = (eco if isinstance(eco, tuple) else (None, None))

    def per_step_table(d):
        e = eco_cpu if d is us_cpu else eco_wall
        return dict({names[k]: d[k] for k in per_step}, ecospy=None if e is None else e * 1e6)

    def ratios(d):
        return {names[k]: (d[k] / d["limit_loop"] if d[k] is not None else None) for k in per_step[1:]}

    run_wall, run_cpu = _median(walls), _median(cpus)

    def ms(d, k):
        return _median(d[k]) * 1e3
    report = {
        "system": "unicycle (Lemniscate -> UnicycleSMC <-> Unicycle), FMI 2.0 CS FMUs",
        "machine": {"platform": platform.platform(), "python": platform.python_version(),
                    "cpu_count": os.cpu_count(), "load_average_1min_start_end": [load_start, _loadavg()]},
        "h_s": h, "t_end_s": t_end, "repeat": repeat, "quick": quick,
        "horizons_s": {"limit_and_master": t_end, "python_loop": t_py, "simulator": t_sim, "runs": t_run},
        "us_per_step_cpu": per_step_table(us_cpu),
        "us_per_step_wall": per_step_table(us),
        "ratio_to_compiled_limit": ratios(us_cpu),
        "ratio_to_compiled_limit_wall": ratios(us),
        "ecospy": (eco if isinstance(eco, str) else
                   f"{eco_cpu * 1e6:.3f} µs/step CPU ({eco_cpu * 1e6 / us_cpu['limit_loop']:.2f}× limit), "
                   f"{eco_wall * 1e6:.3f} µs/step wall ({t_py:g} s runs from the exported .ssp; ecos's Jacobi "
                   f"stepping, one-step delay)"),
        "setup_ms_per_run_wall": {"master_fresh_load_instantiate_initialize": ms(rows, "native_setup_fresh"),
                                  "master_fresh_one_step_run_total": ms(rows, "native_oneshot_overhead"),
                                  "master_reused_reset_parameters_initialize": ms(rows, "native_setup_reused"),
                                  "limit_fresh_dlopen_instantiate_initialize": ms(rows, "limit_setup_fresh"),
                                  "limit_reused_reset_parameters_initialize": ms(rows, "limit_setup_reused")},
        "setup_ms_per_run_cpu": {"master_fresh_load_instantiate_initialize": ms(cpu, "native_setup_fresh"),
                                 "master_fresh_one_step_run_total": ms(cpu, "native_oneshot_overhead"),
                                 "master_reused_reset_parameters_initialize": ms(cpu, "native_setup_reused"),
                                 "limit_fresh_dlopen_instantiate_initialize": ms(cpu, "limit_setup_fresh"),
                                 "limit_reused_reset_parameters_initialize": ms(cpu, "limit_setup_reused")},
        "whole_process_s": {f"{k} ({t_run:g} s run)": {"wall": _median([w for w, _ in v]),
                                                      "cpu": _median([c for _, c in v])} for k, v in procs.items()},
        "whole_process_commands": {"python_api": " ".join(py_cmd[:2]) + f" '{py_cmd[2]}'",
                                   "cli_simulate": " ".join(cli_cmd[:-1]) + " TMPDIR",
                                   "limit_program": "unicycle_limit CONFIG (FMU binaries pre-extracted)"},
        "model_evaluations_per_step": evals,
        "report_s": {"command": " ".join(map(str, report_cmd[1:4])) + " TMPDIR" + (" --quick" if quick else ""),
                     "report_wall": report_proc["report"][0], "report_cpu": report_proc["report"][1],
                     "paper_fmu_run_wall": report_proc["paper_fmu_run"][0],
                     "paper_fmu_run_cpu": report_proc["paper_fmu_run"][1],
                     "ratio_wall": report_proc["report"][0] / report_proc["paper_fmu_run"][0],
                     "ratio_cpu": report_proc["report"][1] / report_proc["paper_fmu_run"][1]},
        "reused_20s_runs": {"median_wall_s": run_wall, "median_cpu_s": run_cpu,
                            "runs_per_minute_per_core": 60.0 / run_cpu, "runs_per_minute_wall": 60.0 / run_wall,
                            "n_runs": len(walls),
                            "api": f"unicycle_fmu(t_end={t_run:g}, n_out=201, sim=open unicycle_cosim)"},
        "limit_reproduces_master_bitwise": bitwise,
        "targets": TARGETS,
    }
    report["targets_met"] = {
        "master_over_limit": report["ratio_to_compiled_limit"]["master_compiled_loop"] <= TARGETS[
            "master_over_limit_max"],
        "setup_reused": report["setup_ms_per_run_wall"]["master_reused_reset_parameters_initialize"] <= TARGETS[
            "setup_reused_ms_max"],
        "runs_per_minute": (report["reused_20s_runs"]["runs_per_minute_per_core"] >= TARGETS[
            "runs_per_minute_per_core_min"]) if t_run == 20.0 else None,  # the target is about 20 s runs
        "report_under_10s_wall": None if quick else report["report_s"]["report_wall"] < 10.0}
    report["cli"] = cli_ratios(fmu_dir, repeat=2 if quick else 3)
    if campaign:
        from .campaign_bench import campaign_bench, format_campaign_bench

        report["campaign"] = campaign_bench(fmu_dir, quick=quick)
    (out / "bench.json").write_text(json.dumps(report, indent=2))
    print(format_report(report))
    print(format_cli_ratios(report["cli"]))
    if campaign:
        print(format_campaign_bench(report["campaign"]))
    return report


CLI_TARGETS = {"help_over_bare_python_max": 2.0, "version_over_bare_python_max": 2.0,
               "simulate_over_imports_plus_run_max": 1.5, "report_check_over_simulate_max": 2.0}


def cli_ratios(fmu_dir: str, repeat: int = 3, spec: str = "spacecraft_slew", min_rate: float = 1e-4,
               t_end: float = 200.0) -> dict:
    """The command line's whole-process figures as ratios, each pair measured back to back (interleaved, medians
    of ``repeat``, of 5 × ``repeat`` for the 0.1 s processes; CPU of the child process and wall time):

    - ``geosmc --help`` and ``geosmc --version`` against a bare ``python -c pass``;
    - ``geosmc simulate unicycle --backend fmu --t-end T`` against a bare ``python -c "import numpy, fmpy,
      matplotlib"`` plus the run's own setup and loop time (``wall_time_s`` of its summary.json);
    - ``geosmc report SPEC --check --min-rate R`` against ``geosmc simulate SPEC --backend fmu``.
    """
    env = dict(os.environ, MPLBACKEND="Agg", GEOSMC_FMU_DIR=str(fmu_dir))
    # every process reads compiled bytecode, as in an installed package (the bare imports' numpy, fmpy and matplotlib
    # always do): with PYTHONDONTWRITEBYTECODE set, geosmc's own modules were compiled from source in every
    # process (~0.15-0.3 s of each command); one untimed run of each command below writes the caches
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    py, cli = sys.executable, [sys.executable, "-m", "geosmc.cli"]
    pairs = {"help": (cli + ["--help"], [py, "-c", "pass"]),
             "version": (cli + ["--version"], [py, "-c", "pass"])}
    samples: dict = {k: ([], []) for k in ("help", "version", "simulate", "imports", "report", "simulate_spec",
                                           "simulate_no_figures")}
    run_s = []
    load0 = _loadavg()
    with tempfile.TemporaryDirectory(prefix="geosmc-bench-cli-") as tmp:
        tmp = Path(tmp)
        sim_cmd = cli + ["simulate", "unicycle", "--backend", "fmu", "--t-end", repr(t_end), "--no-progress",
                         "--out", str(tmp / "sim")]
        nofig_cmd = sim_cmd + ["--no-figures"]
        imp_cmd = [py, "-c", "import numpy, fmpy, matplotlib"]
        rep_cmd = cli + ["report", spec, "--check", "--min-rate", repr(min_rate), "--out", str(tmp / "rep")]
        spec_cmd = cli + ["simulate", spec, "--backend", "fmu", "--no-progress", "--out", str(tmp / "spec")]
        for cmd in [a for a, _ in pairs.values()] + [sim_cmd, nofig_cmd, imp_cmd, rep_cmd, spec_cmd]:  # untimed
            _process_time(cmd, env)
        for _ in range(repeat):
            for _ in range(5):  # 0.1 s processes: more pairs for the same noise
                for k, (a, b) in pairs.items():
                    samples[k][0].append(_process_time(a, env))
                    samples[k][1].append(_process_time(b, env))
            samples["simulate"][0].append(_process_time(sim_cmd, env))
            run_s.append(json.loads((tmp / "sim" / "summary.json").read_text())["meta"]["wall_time_s"])
            samples["imports"][0].append(_process_time(imp_cmd, env))
            samples["simulate_no_figures"][0].append(_process_time(nofig_cmd, env))
            samples["report"][0].append(_process_time(rep_cmd, env))
            samples["simulate_spec"][0].append(_process_time(spec_cmd, env))

    def med(xs, i):
        return _median([x[i] for x in xs])

    out = {"commands": {"help": "geosmc --help", "version": "geosmc --version", "bare": "python -c pass",
                        "simulate": f"geosmc simulate unicycle --backend fmu --t-end {t_end:g} --out DIR",
                        "imports": 'python -c "import numpy, fmpy, matplotlib"',
                        "simulate_no_figures": f"geosmc simulate unicycle --backend fmu --t-end {t_end:g} --no-figures "
                                               "--out DIR",
                        "report": f"geosmc report {spec} --check --min-rate {min_rate:g} --out DIR",
                        "simulate_spec": f"geosmc simulate {spec} --backend fmu --out DIR"},
           "repeat": repeat, "targets": CLI_TARGETS,
           "figure_workers": os.environ.get("GEOSMC_FIGURE_WORKERS", "default"),
           "load_average_1min_start_end": [load0, _loadavg()]}
    for k in ("help", "version"):
        a, b = samples[k]
        out[k] = {"wall_s": med(a, 0), "cpu_s": med(a, 1), "bare_wall_s": med(b, 0), "bare_cpu_s": med(b, 1),
                  "ratio_wall": med(a, 0) / med(b, 0), "ratio_cpu": med(a, 1) / max(med(b, 1), 1e-9)}
    run = _median(run_s)
    sw, sc = med(samples["simulate"][0], 0), med(samples["simulate"][0], 1)
    iw, ic = med(samples["imports"][0], 0), med(samples["imports"][0], 1)
    out["simulate"] = {"wall_s": sw, "cpu_s": sc, "imports_wall_s": iw, "imports_cpu_s": ic, "run_wall_s": run,
                       "ratio_wall": sw / (iw + run), "ratio_cpu": sc / (ic + run)}
    nw, nc = med(samples["simulate_no_figures"][0], 0), med(samples["simulate_no_figures"][0], 1)
    out["simulate_no_figures"] = {"wall_s": nw, "cpu_s": nc, "ratio_wall": nw / (iw + run),
                                  "ratio_cpu": nc / (ic + run)}  # (no target: the figures are what costs)
    rw, rc = med(samples["report"][0], 0), med(samples["report"][0], 1)
    pw, pc = med(samples["simulate_spec"][0], 0), med(samples["simulate_spec"][0], 1)
    out["report_check"] = {"wall_s": rw, "cpu_s": rc, "simulate_wall_s": pw, "simulate_cpu_s": pc,
                           "ratio_wall": rw / pw, "ratio_cpu": rc / pc}
    out["targets_met"] = {
        "help": out["help"]["ratio_wall"] <= CLI_TARGETS["help_over_bare_python_max"],
        "version": out["version"]["ratio_wall"] <= CLI_TARGETS["version_over_bare_python_max"],
        "simulate": out["simulate"]["ratio_wall"] <= CLI_TARGETS["simulate_over_imports_plus_run_max"],
        "report_check": out["report_check"]["ratio_wall"] <= CLI_TARGETS["report_check_over_simulate_max"]}
    return out


def format_cli_ratios(c: dict) -> str:
    cm, t = c["commands"], c["targets"]

    def line(label, d, target):
        return (f"  {label:<74} {d['ratio_wall']:6.2f}× wall {d['ratio_cpu']:6.2f}× CPU   target ≤ {target:g}× "
                f"({'met' if d['ratio_wall'] <= target else 'NOT met'})")

    s = c["simulate"]
    return "\n".join([
        f"geosmc bench, command line (whole processes, back to back, medians of {c['repeat']}; of "
        f"{5 * c['repeat']} for --help, --version):",
        line(f"{cm['help']} / {cm['bare']}", c["help"], t["help_over_bare_python_max"])
        + f"  [{c['help']['wall_s']:.3f} s / {c['help']['bare_wall_s']:.3f} s]",
        line(f"{cm['version']} / {cm['bare']}", c["version"], t["version_over_bare_python_max"])
        + f"  [{c['version']['wall_s']:.3f} s / {c['version']['bare_wall_s']:.3f} s]",
        line(f"{cm['simulate']} / (imports + run)", s, t["simulate_over_imports_plus_run_max"])
        + f"  [{s['wall_s']:.2f} s / ({s['imports_wall_s']:.2f} + {s['run_wall_s']:.2f}) s]",
        (f"  {cm['simulate_no_figures'] + ' / (imports + run)':<74} "
         f"{c['simulate_no_figures']['ratio_wall']:6.2f}× wall {c['simulate_no_figures']['ratio_cpu']:6.2f}× CPU   "
         f"(no target; {c['simulate_no_figures']['wall_s']:.2f} s)" if "simulate_no_figures" in c else
         "  (simulate --no-figures: not measured)"),
        line(f"{cm['report']} / {cm['simulate_spec']}", c["report_check"], t["report_check_over_simulate_max"])
        + f"  [{c['report_check']['wall_s']:.2f} s / {c['report_check']['simulate_wall_s']:.2f} s]",
        f"    (imports = {cm['imports']}; run = the run's own setup and loop, summary.json wall_time_s; bytecode "
        f"cached, one untimed run of each command first; figure workers: {c.get('figure_workers', '?')}; load "
        f"average {c.get('load_average_1min_start_end', '?')})"])


def format_report(r: dict) -> str:
    uc, uw = r["us_per_step_cpu"], r["us_per_step_wall"]
    rc, rw = r["ratio_to_compiled_limit"], r["ratio_to_compiled_limit_wall"]
    sw, sc = r["setup_ms_per_run_wall"], r["setup_ms_per_run_cpu"]
    hz = r["horizons_s"]

    def row(label, key, horizon, note=""):
        if uc.get(key) is None:
            return f"  {label:<44} skipped{note}"
        return (f"  {label:<44} {uc[key]:9.3f} {rc.get(key, 1.0):8.2f} {uw[key]:9.3f} {rw.get(key, 1.0):8.2f}"
                f"  ({horizon:g} s runs){note}")

    def setup(label, key):
        return f"    {label:<54} {sc[key]:9.3f} {sw[key]:9.3f}"

    ev = r["model_evaluations_per_step"]
    ev_s = ("n/a (the FMUs do not export geosmc_evaluation_count)" if ev["total"] is None else
            ", ".join(f"{k} {v:.3f}" for k, v in ev.items()))
    tp = r["reused_20s_runs"]
    load = r.get("machine", {}).get("load_average_1min_start_end")
    lines = [
        f"geosmc bench: {r['system']}, h = {r['h_s'] * 1e3:g} ms, medians of {r['repeat']} interleaved repetitions"
        + (f"; load average {load[0]} → {load[1]} on {r['machine']['cpu_count']} cores" if load and None not in load
           else ""),
        f"  {'per step, in-process':<44} {'CPU µs':>9} {'× limit':>8} {'wall µs':>9} {'× limit':>8}",
        row("compiled-limit baseline (C, FMI 2.0 API)", "compiled_limit_baseline", hz["limit_and_master"]),
        row("master, compiled loop", "master_compiled_loop", hz["limit_and_master"],
            f"  target ≤ {r['targets']['master_over_limit_max']}×"),
        row("master, compiled loop, FMI 3.0 FMUs", "master_compiled_loop_fmi3", hz["limit_and_master"],
            "" if uc.get("master_compiled_loop_fmi3") is not None else ": no FMI 3.0 FMUs in <fmu-dir>/fmi3"),
        row("master, Python loop (the old loop)", "master_python_loop", hz["python_loop"]),
        f"  {'ecospy':<44} {r['ecospy']}",
        row("Python sampled-data simulator", "python_sampled_data_simulator", hz["simulator"]),
        f"  {'setup per run (ms)':<58} {'CPU':>9} {'wall':>9}",
        setup("master, fresh (load, instantiate, initialize)", "master_fresh_load_instantiate_initialize"),
        setup("master, fresh one-step run incl. free", "master_fresh_one_step_run_total"),
        setup("master, FMUs reused (fmi2Reset, parameters, init)", "master_reused_reset_parameters_initialize")
        + f"   target ≤ {r['targets']['setup_reused_ms_max']} ms (wall)",
        setup("C baseline, fresh (dlopen, instantiate, initialize)", "limit_fresh_dlopen_instantiate_initialize"),
        setup("C baseline, reused", "limit_reused_reset_parameters_initialize"),
        f"  {'whole process (s)':<58} {'CPU':>9} {'wall':>9}",
    ]
    for k, v in r["whole_process_s"].items():
        lines.append(f"    {k:<54} {v['cpu']:9.3f} {v['wall']:9.3f}")
    rp = r.get("report_s")
    if rp:
        lines += [
            f"    {'report (' + rp['command'] + ')':<54} {rp['report_cpu']:9.3f} {rp['report_wall']:9.3f}"
            f"   = {rp['ratio_cpu']:.1f}× / {rp['ratio_wall']:.1f}× one paper-scenario FMU run (CPU / wall); "
            f"target < 10 s",
            f"    {'one FMU run of the paper scenario (200 s)':<54} {rp['paper_fmu_run_cpu']:9.3f} "
            f"{rp['paper_fmu_run_wall']:9.3f}"]
    lines += [
        f"  model evaluations per step: {ev_s}",
        f"  {hz['runs']:g} s runs, FMUs reused: {tp['runs_per_minute_per_core']:.0f} runs/min per core "
        f"({tp['median_cpu_s'] * 1e3:.2f} ms CPU/run; {tp['runs_per_minute_wall']:.0f} runs/min by wall time, "
        f"{tp['n_runs']} runs)   target ≥ {r['targets']['runs_per_minute_per_core_min']:.0f}",
        "  C baseline reproduces the master's record bitwise: "
        + ("yes" if r["limit_reproduces_master_bitwise"] else "NO"),
        "  targets met: " + ", ".join(f"{k} {'n/a' if v is None else 'yes' if v else 'no'}"
                                      for k, v in r["targets_met"].items()),
    ]
    return "\n".join(lines)
