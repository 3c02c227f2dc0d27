"""geosmc command line: simulate scenario specs, show specs, run the demo, write the analysis report, check the
kinematic controllers.

Every I/O, spec or FMU-file problem is one line on stderr and exit status 2; a failed --check is exit status 1.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from ._version import __version__

EXIT_CHECK_FAILED = 1
EXIT_USAGE = 2


class CLIError(Exception):
    """A one-line error for the user (exit status 2)."""


# ------------------------------------------------------------------------------------------------ helpers
def _system_shortcut(name: str):
    """The kit named ``name`` when it is a system name with --mode specs and not a built-in spec, else None."""
    from .spec import builtin_names
    from .systems import kit

    if name in builtin_names() or name not in kit.names():
        return None
    k = kit.get(name)
    return k if k.modes else None


def _load(spec_arg: str, sets, args=None):
    """The spec named on the command line with --set overrides and the shortcut options applied."""
    from .spec import load_spec

    over = list(sets or [])
    if args is not None:
        mode = getattr(args, "mode", None)
        short = _system_shortcut(spec_arg)
        if short is not None:  # `geosmc simulate spacecraft --mode slew|track`: a system name for its SYSTEM_MODE spec
            spec_arg = short.mode_spec(mode)
        elif mode is not None:
            raise CLIError(f"--mode applies only to a system shortcut such as `geosmc simulate spacecraft`, "
                           f"not to {spec_arg!r} (the spec's [reference] table selects the reference)")
        if getattr(args, "backend", None):
            over.append(f"run.backend={args.backend}")
        if getattr(args, "t_end", None) is not None:
            over.append(f"run.t_end={args.t_end!r}")
    spec = load_spec(spec_arg, over)
    h = getattr(args, "sample_time", None) if args is not None else None
    if h is not None:
        if h < 0:
            raise CLIError(f"--sample-time: must be ≥ 0, got {h:g}")
        if h == 0:
            if spec["run"]["backend"] == "fmu":
                raise CLIError("--sample-time 0 (the continuous law) cannot run on the FMU backend, whose "
                               "controller is sampled at the communication step; use --backend python")
        else:
            spec = spec.replace(f"run.h={h!r}", f"run.h_int={min(h, spec['run']['h_int'])!r}")
    return spec


def _check_fmus(fmu_dir: Path, names) -> None:
    """Refuse missing, empty or corrupt FMU files before any run starts."""
    import zipfile

    for n in names:
        p = Path(fmu_dir) / f"{n}.fmu"
        if not p.is_file():
            raise CLIError(f"{p}: FMU not found (build the FMUs with `make fmus` or `geosmc fmus --out DIR`, "
                           f"or point --fmu-dir / $GEOSMC_FMU_DIR at them)")
        if p.stat().st_size == 0 or not zipfile.is_zipfile(p):
            raise CLIError(f"{p}: not a valid FMU (empty or not a zip archive)")
        try:
            with zipfile.ZipFile(p) as z:
                if "modelDescription.xml" not in z.namelist():
                    raise CLIError(f"{p}: not a valid FMU (no modelDescription.xml)")
                z.testzip()
        except zipfile.BadZipFile as exc:
            raise CLIError(f"{p}: corrupt FMU ({exc})") from None


def _fmu_names(spec) -> tuple:
    """The FMUs of the spec's loop (its kit's reference, controller, plant; a baseline controller.kind's controller
    FMU in place of the geometric law's; the kit's sensor FMU when the spec's noise is on)."""
    from .spec.baselines import kinds
    from .systems import kit as _kit

    kit = _kit.get(spec.kind)
    roles = dict(kit.fmu_roles)
    baseline = kinds().get(spec["controller"]["kind"])
    if baseline is not None:
        roles["controller"] = baseline.fmu
    names = tuple(roles[r] for r in ("reference", "controller", "plant") if r in roles)
    return names + ((kit.sensor_fmu,) if kit.sensor_fmu and kit.sensor(spec) else ())


def _fmu_dir(args) -> Path:
    from .fmus.location import default_fmu_dir

    return Path(args.fmu_dir) if getattr(args, "fmu_dir", None) else default_fmu_dir()


def _line(name, res, ref) -> str:
    f = res.final()
    s = (f"{name:<22} backend={res.meta.get('backend', '?'):<6} t_end={res.t[-1]:7.1f}s "
         f"|I-g_e|_F={f['pose_error_fro']:.3e} |xi_e|={f['xi_e_norm']:.3e} |tau|={f['tau_norm']:.3e} "
         f"wall={res.meta.get('wall_time_s', float('nan')):.1f}s")
    if ref is not None:
        from .scenarios.output import max_deviation

        w = ref.meta.get("check_window_s")
        where = "" if w is None else (f" on t ∈ [0, {w:g}] s (the Python twin of the run's first "
                                      f"{w / res.t[-1]:.0%}, at the shared record times)")
        s += f" max|dev| vs python{where}={max(max_deviation(res, ref).values()):.2e}"
    m = res.meta.get("margins")
    if m and m.get("tau_margin") is not None and m.get("wheel_speed_margin") is not None:
        s += f" tau_margin={m['tau_margin']:.0%} wheel_margin={m['wheel_speed_margin']:.0%}"
    return s


def _check_window(spec, fraction: float):
    """(t_end, n_out) of the Python twin of the first ``fraction`` of an FMU run: a whole number of the FMU
    record's strides, so that the twin (the exact prefix of the full Python run: causal, nothing depends on
    run.t_end) records at the same times as the FMU run."""
    r = spec["run"]
    n_steps = int(round(r["t_end"] / r["h"]))
    stride = max(1, n_steps // max(r["n_out"] - 1, 1))
    k = max(1, round(fraction * n_steps / stride))
    if k * stride >= n_steps:
        return None
    return k * stride * r["h"], k + 1


def _simulate_spec(spec, args, *, compare: bool, check_fraction: float | None = None):
    """(result, python twin or None) of a spec; check_fraction: the twin runs only that first part of the run."""
    from .route import simulate_spec

    # the FMU folder only for a run on the FMUs: resolving it may build them (a C compiler, every system's FMUs),
    # which a Python run, and a kit without FMUs, never needs (the Python twin of --compare is a Python run too)
    fmu_dir = None
    if spec["run"]["backend"] == "fmu":
        fmu_dir = _fmu_dir(args)
        _check_fmus(fmu_dir, _fmu_names(spec))
    progress = getattr(args, "progress", True)
    if spec["run"]["backend"] == "python" and getattr(args, "sample_time", None) == 0:
        res = _continuous(spec)
    else:
        res = simulate_spec(spec, fmu_dir=fmu_dir, **({"progress": progress} if progress is not None else {}))
    ref = None
    if compare and spec["run"]["backend"] == "fmu":
        window = _check_window(spec, check_fraction) if check_fraction else None
        if window is None:
            ref = simulate_spec(spec.replace("run.backend=python"), progress=progress)
        else:
            t_w, n_w = window
            ref = simulate_spec(spec.replace("run.backend=python", f"run.t_end={t_w!r}", f"run.n_out={n_w}"),
                                progress=progress)
            ref.meta["check_window_s"] = t_w
    return res, ref


def _continuous(spec):
    from .spec.baselines import is_baseline

    if is_baseline(spec["controller"]["kind"]):
        raise CLIError(f"--sample-time 0 (continuous law) runs the geometric laws only, not controller.kind = "
                       f"{spec['controller']['kind']!r} (the baselines run sampled at run.h, as their FMUs)")
    from .systems import kit

    try:
        return kit.get(spec.kind).simulate_continuous(spec)
    except kit.KitError as exc:
        raise CLIError(str(exc)) from None


# ----------------------------------------------------------------------------------------------- commands
def cmd_simulate(args) -> int:
    from .scenarios.figjobs import FigureWorkers
    from .scenarios.outdir import OutputFolder
    from .scenarios.output import write_scenario  # (numpy: the figure worker inherits it)

    draw = getattr(args, "figures", True)
    # forked before the spec is read: matplotlib is imported while it runs (--no-figures: none, nothing imported)
    with FigureWorkers(None if draw else 0) as figures:
        spec = _load(args.spec, args.set, args)
        if args.compare and spec["run"]["backend"] != "fmu":
            from .systems import kit

            how = "add --backend fmu" if kit.get(spec.kind).fmu_models else f"system {spec.kind!r} has no FMUs"
            raise CLIError(f"--compare checks an FMU run against its Python twin; {spec.name!r} runs on the Python "
                           f"backend (run.backend = \"python\"): drop --compare ({how})")
        folder = OutputFolder(args.out)  # checked before anything runs
        try:
            res, ref = _simulate_spec(spec, args, compare=args.compare)
            with folder as tmp:
                write_scenario(res, tmp, spec.name, reference=ref, figures=figures if draw else False)
        except BaseException:
            figures.abort()  # (kills an unfinished worker: nothing is written after the discard)
            folder.discard()
            raise
    print(_line(spec.name, res, ref))
    return 0


def cmd_spec(args) -> int:
    from .spec import builtin_names, builtin_text, load_spec

    if args.action == "list":
        from .spec.load import missing_builtins

        for kind, n, path in missing_builtins():  # declared by a kit, its file not there: said, not dropped
            print(f"geosmc: warning: system kit {kind!r} declares built-in spec {n!r} at {path}, but the file is "
                  f"missing (not packaged? see the kit package's package-data)", file=sys.stderr)
        for n in builtin_names():
            s = load_spec(n)
            first = builtin_text(n).splitlines()[0].lstrip("# ").strip()
            print(f"{n:<18} {s.kind:<11} {first}")
        return 0
    if args.name is None:
        raise CLIError("spec show: give a built-in name or a .toml file (see `geosmc spec list`)")
    from .spec.common import describe_kinds

    spec = load_spec(args.name, args.set or [])
    if args.set or args.resolved or args.name not in builtin_names():
        print(spec.to_toml(), end="")
    else:
        print(builtin_text(args.name), end="")
    print("\n" + describe_kinds(spec.kind), end="")
    return 0


DEMO_CHECK = 0.05  # the demo's Python cross-check: the first 5 % of each FMU run (make demo ≤ 60 s of CPU)


def cmd_demo(args) -> int:
    from .scenarios.outdir import OutputFolder
    from .scenarios.output import write_scenario
    from .spec import load_spec

    out = Path(args.out)
    from .systems import kit

    names = tuple(n for k in kit.kits() for n in k.demo_specs)  # each kit's demo scenarios
    specs = [load_spec(n, [f"run.backend={args.backend}"]) for n in names]
    folders = {n: OutputFolder(out / n) for n in names}
    report_folder = None if args.no_report else OutputFolder(out / "report")
    try:
        for spec in specs:
            # the FMU runs are the output; the Python twin cross-checks them on the first DEMO_CHECK of each run
            res, ref = _simulate_spec(spec, args, compare=True, check_fraction=DEMO_CHECK)
            extra = None
            if ref is not None and "check_window_s" in ref.meta:
                extra = {"python_check": {"window_s": [0.0, ref.meta["check_window_s"]],
                                          "what": "max |FMU - Python| of pose_error_fro, xi_e_norm, varsigma_norm, "
                                                  "tau_norm at the record times both runs share, over the "
                                                  "window (the Python twin run over the window only)"}}
            with folders[spec.name] as tmp:
                write_scenario(res, tmp, spec.name, reference=ref, extra=extra)
            print(_line(spec.name, res, ref), flush=True)
        if report_folder is not None:
            t0 = time.perf_counter()
            from .analysis.report import write_report  # geosmc.analysis imports geosmc, never the reverse: lazy

            with report_folder as tmp:
                write_report(tmp, quick=True)
            print(f"report                 written to {out / 'report' / 'index.html'} in "
                  f"{time.perf_counter() - t0:.0f}s")
    except BaseException:
        for f in list(folders.values()) + [report_folder]:
            if f is not None:
                f.discard()
        raise
    return 0


def cmd_report(args) -> int:
    from .scenarios.outdir import OutputFolder

    if args.min_rate is not None and not args.check:
        raise CLIError("--min-rate needs --check")
    if args.min_rate is not None and not args.min_rate >= 0:
        raise CLIError(f"--min-rate: must be ≥ 0, got {args.min_rate}")
    if not args.specs and args.set:
        raise CLIError("--set needs at least one SPEC")
    if getattr(args, "from_fmus", False) and not args.specs:
        raise CLIError("--from-fmus needs at least one SPEC")
    from .scenarios.figjobs import FigureWorkers, InLine

    # a spec report's figures: drawn by a worker that imports matplotlib while python-control is imported and
    # the cases computed here
    with FigureWorkers() if args.specs else InLine() as figures:
        specs = [_load(s, args.set) for s in args.specs]
        folder = OutputFolder(args.out)
        try:
            with folder as tmp:
                if not specs:
                    from .analysis.report import write_report

                    report = write_report(tmp, quick=args.quick)
                    cases = [c for cs in report["systems"].values() for c in cs]
                else:
                    fmu = _fmu_dir(args) if getattr(args, "from_fmus", False) else None
                    cases = _spec_report(tmp, specs, quick=args.quick, fmu_dir=fmu, figures=figures)
        except BaseException:
            figures.abort()
            folder.discard()
            raise
    print(f"report written to {Path(args.out) / 'index.html'}")
    fmu_fails = []
    for c in cases:
        f = c.get("from_fmus")
        if f is None:
            continue
        if "reason" in f:
            print(f"  {c.get('label', '?')}: --from-fmus not available: {f['reason']}")
            continue
        fp = ", ".join(_pole(p) for p in f["fmu_poles"])
        pp = ", ".join(_pole(p) for p in f["python_poles"])
        verdict = "agree" if f["agree"] else "DISAGREE"
        print(f"  {c.get('label', '?')}: FMU poles {fp}\n  {' ' * len(c.get('label', '?'))}  Python poles {pp}\n"
              f"  {' ' * len(c.get('label', '?'))}  {verdict}: max relative difference "
              f"{f['max_relative_difference']:.2e} (≤ {f['rtol']:g} required)")
        if not f["agree"]:
            fmu_fails.append(f"{c.get('label', '?')}: FMU poles differ from the Python loop's by "
                             f"{f['max_relative_difference']:.2e} relative")
    if args.check:
        from .analysis.spec_cases import check_cases

        fails = check_cases(cases, args.min_rate) + fmu_fails
        for c in cases:
            rate = c.get("measured_rate")
            if rate is None:  # no linearization (a constrained system without a directional test): say why
                print(f"  {c.get('label', '?')}: verdict {c.get('verdict')}"
                      + (f" ({c['reason']})" if c.get("reason") else "") + ", no measured rate")
            else:
                print(f"  {c.get('label', '?')}: verdict {c.get('verdict')}, measured rate {rate:.6g} 1/s")
        if fails:
            print("check failed: " + "; ".join(fails))
            return EXIT_CHECK_FAILED
        print(f"check passed: {len(cases)} case(s)" + (f", every measured rate ≥ {args.min_rate:g} 1/s"
                                                      if args.min_rate is not None else ""))
    return 0


def _pole(p) -> str:
    re_, im = p
    return f"{re_:.6g}" if im == 0 else f"{re_:.6g} {'+' if im > 0 else '−'} {abs(im):.6g}i"


def _spec_report(out: Path, specs, quick: bool, fmu_dir=None, figures=None) -> list:
    from .analysis.html import html_page as _html
    from .analysis.spec_cases import case_from_spec, spec_report

    cases = [case_from_spec(s, quick=quick) for s in specs]
    if fmu_dir is not None:  # --from-fmus: the exported FMUs' loop linearized too (geosmc.analysis.fmu_linear)
        from .analysis.fmu_linear import fmu_poles_case
        from .systems import kit

        for s, c in zip(specs, cases):
            k = kit.get(s.kind)
            try:
                c["from_fmus"] = fmu_poles_case(k, s, fmu_dir)
            except kit.KitError as exc:
                c["from_fmus"] = {"reason": str(exc)}
    report, summary, details, imgs = spec_report(cases, figures)
    report["meta"] = {"quick": quick, "specs": [s.name for s in specs]}
    import json

    (out / "report.json").write_text(json.dumps(report, indent=2))
    (out / "report.md").write_text(summary + "\n" + details + ("\n## Figures\n\nSee index.html.\n" if imgs else ""))
    (out / "index.html").write_text(_html(summary, imgs, details, title="geosmc analysis: " + ", ".join(
        s.name for s in specs)))
    return cases


def cmd_check_kinematic(args) -> int:
    from .kinematic import SE2LogController, SO3LogController, check_properties

    if args.json:
        p = Path(args.json)
        if p.is_dir():
            raise CLIError(f"{p}: is a folder, expected a file name for --json")
        if not p.parent.is_dir():
            raise CLIError(f"{p.parent}: no such folder for --json")
    from .kinematic import SE2SmoothController
    from .kinematic.scales import check_by_scale, format_scale_table, singular_set

    kins = [SO3LogController(), SE2LogController()]
    reps = [check_properties(k, n=args.n) for k in kins]
    for r in reps:
        print(r.summary())
    # Def. 3.1 over the whole group, scale by scale, and the singular set (the smooth SE(2) controller included for
    # comparison; it does not decide the exit status)
    scales, sing = {}, {}
    for k in kins + [SE2SmoothController()]:
        name = type(k).__name__
        scales[name] = check_by_scale(k, n=max(50, args.n // 10))
        sing[name] = singular_set(k, n_paths=20)
        print(format_scale_table(name, scales[name]))
        print(f"  singular set: ξ_u jumps at {sing[name]['xi_u_jumps']}, V kinks at {sing[name]['V_kinks']} "
              f"(counts over {sing[name]['n_paths']} paths); inf |ξ_u|/|log g| off e = "
              f"{sing[name]['min_xi_u_ratio_off_e']:.3g} ({sing[name]['min_xi_u_where']})")
    violated = [f"{r.controller} ({k})" for r in reps for k, v in r.properties.items()
                if isinstance(v, dict) and not bool(v.get("holds", True))]
    if args.json:
        doc = {r.controller: r.properties for r in reps}
        doc["by_scale"] = scales
        doc["singular_set"] = sing
        try:
            import json

            Path(args.json).write_text(json.dumps(doc, indent=2, default=_json_default))
        except OSError as exc:
            raise CLIError(f"{args.json}: cannot write ({exc.strerror or exc})") from None
    if violated:
        print("violated: " + ", ".join(violated))
        return EXIT_CHECK_FAILED
    return 0


def _json_default(o):
    import numpy as np

    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.bool_):
        return bool(o)
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def benchmarks(name: str):
    """Module ``benchmarks.<name>`` of the source checkout this geosmc runs from (the top-level benchmarks/ folder,
    run by ``make bench``; not part of the installed package): loaded from its path, sys.path unchanged."""
    import importlib
    import importlib.util

    if "benchmarks" not in sys.modules:
        folder = Path(__file__).resolve().parent.parent / "benchmarks"
        if not (folder / "__init__.py").is_file():
            raise CLIError(f"geosmc bench runs from a source checkout (its benchmarks/ folder, `make bench`); "
                           f"{folder} does not exist in this installation")
        spec = importlib.util.spec_from_file_location("benchmarks", folder / "__init__.py",
                                                      submodule_search_locations=[str(folder)])
        mod = importlib.util.module_from_spec(spec)
        sys.modules["benchmarks"] = mod
        spec.loader.exec_module(mod)
    return importlib.import_module(f"benchmarks.{name}")


def cmd_bench(args) -> int:
    if args.cli_only:
        b = benchmarks("bench")
        cli_ratios, format_cli_ratios = b.cli_ratios, b.format_cli_ratios

        out = Path(args.out)
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise CLIError(f"--out: cannot create {out} ({exc.strerror or exc})") from None
        report = cli_ratios(str(_fmu_dir(args)), repeat=2 if args.quick else args.repeat)
        import json

        (out / "cli_bench.json").write_text(json.dumps(report, indent=2))
        print(format_cli_ratios(report))
        return 0
    if args.campaign_only:
        b = benchmarks("campaign_bench")
        campaign_bench, format_campaign_bench = b.campaign_bench, b.format_campaign_bench

        out = Path(args.out)
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise CLIError(f"--out: cannot create {out} ({exc.strerror or exc})") from None
        report = campaign_bench(str(_fmu_dir(args)), quick=args.quick)
        import json

        (out / "campaign_bench.json").write_text(json.dumps(report, indent=2))
        print(format_campaign_bench(report))
        return 0
    benchmarks("bench").run_bench(args.out, t_end=args.t_end, fmu_dir=str(_fmu_dir(args)), repeat=args.repeat, quick=args.quick)
    return 0


def cmd_compare(args) -> int:
    """geosmc compare SPEC --out DIR [--controllers a,b,c] [--t-end T] (geosmc.compare)."""
    from .compare import compare, table_markdown

    names = None if not args.controllers else [c.strip() for c in args.controllers.split(",") if c.strip()]
    spec = _load(args.spec, args.set)
    backend = args.backend or _compare_backend(spec)
    fmu_dir = _fmu_dir(args) if backend == "fmu" else None
    out = compare(spec, names, Path(args.out), t_end=args.compare_t_end, gain_rule=args.gain_rule,
                  backend=backend, fmu_dir=fmu_dir)
    if args.backend is None:
        print(f"backend: {backend} (the default for system {spec.kind!r}; --backend python | fmu chooses)")
    from .systems import kit

    print(table_markdown(out["rows"], kit.get(spec.kind).shape_rate_label))
    print(f"written {Path(args.out) / 'compare.csv'}, {Path(args.out) / 'compare.json'} and "
          f"{Path(args.out) / 'compare.html'}")
    return 0


def _compare_backend(spec) -> str:
    """compare's default backend: the FMUs where the system's kit maps every law to its controller FMU
    (``SystemKit.controller_fmu_of``), else Python."""
    from .systems import kit

    k = kit.get(spec.kind)
    wired = type(k).controller_fmu_of is not kit.SystemKit.controller_fmu_of
    return "fmu" if k.fmu_roles and wired else "python"


def _add_compare(sub, spec_args) -> None:
    c = sub.add_parser("compare", help="geometric SMC vs baselines on one spec, nominal and (when the spec sets "
                       "robustness inputs) robust: compare.csv, compare.json, compare.html")
    c.add_argument("spec", metavar="SPEC", help="built-in name (see `geosmc spec list`) or .toml spec")
    spec_args(c)
    c.add_argument("--out", required=True, metavar="DIR", help="output folder")
    c.add_argument("--controllers", default=None, help="comma-separated subset (default: all for the system)")
    c.add_argument("--t-end", dest="compare_t_end", type=float, default=None, help="override run.t_end, s")
    c.add_argument("--gain-rule", choices=["rate", "peak"], default="rate",
                   help="baseline gains: same local decay rates (default) or same peak torque")
    c.add_argument("--backend", choices=["python", "fmu"], default=None,
                   help="fmu: the controllers' FMUs co-simulated; python: the sampled-data Python simulator "
                        "(default: fmu where the system's kit wires compare's FMU loop, else python)")
    c.add_argument("--fmu-dir", default=None, metavar="DIR", help="folder with the FMUs (fmu backend)")
    c.add_argument("--no-progress", dest="progress", action="store_false",
                   help="no progress bar (a bar appears when a run is projected to last more than a few seconds)")
    c.set_defaults(func=cmd_compare)


def cmd_campaign(args) -> int:
    """geosmc campaign: a Monte-Carlo campaign of a spec's [campaign] table on Dask (geosmc/campaign/)."""
    from .extras import require

    require("campaign", "geosmc campaign")
    from .campaign import run_campaign
    from .campaign.report import write_report

    if args.samples < 1:
        raise CLIError(f"--samples: must be ≥ 1, got {args.samples}")
    if args.workers is not None and args.workers < 1:
        raise CLIError(f"--workers: must be ≥ 1, got {args.workers}")
    if args.batch_size is not None and args.batch_size < 1:
        raise CLIError(f"--batch-size: must be ≥ 1, got {args.batch_size}")
    if args.seed < 0:
        raise CLIError(f"--seed: must be ≥ 0, got {args.seed}")
    spec = _load(args.spec, args.set)
    if not spec.data.get("campaign"):
        raise CLIError(f"spec {spec.name!r} has no [campaign] table: add one or --set campaign.KEY=VALUE "
                       f"(built-in campaigns: spacecraft_almost_global, spacecraft_robust, unicycle_grid, "
                       f"unicycle_robust)")
    if spec["run"]["backend"] != "fmu":
        raise CLIError("run.backend: campaigns run on the FMU backend (--set run.backend=fmu)")
    controllers = None
    if args.controllers is not None:
        from .campaign.controllers import controller_fmu_model, resolve

        try:
            controllers = resolve(spec.kind, args.controllers, spec["controller"]["kind"])
        except ValueError as exc:
            raise CLIError(str(exc)) from None
    fmu_dir = _fmu_dir(args)
    _check_fmus(fmu_dir, _fmu_names(spec) + tuple(controller_fmu_model(spec.data, c) for c in controllers or ()
                                                 if c != spec["controller"]["kind"]))
    res = run_campaign(spec, args.samples, args.out, seed=args.seed, workers=args.workers,
                       scheduler=args.scheduler, batch_size=args.batch_size, resume=args.resume, fmu_dir=fmu_dir,
                       progress=args.progress, controllers=controllers)
    s = write_report(args.out)
    if controllers:
        print(f"{res['ran']} samples × {len(controllers)} controllers in {res['wall_s']:.1f} s on {res['workers']} "
              f"worker(s), {res['skipped']} samples resumed")
        for c in controllers:
            b = s["by_controller"][c]
            lo, hi = b["converged_ci95_wilson"]
            t3 = b["metrics"]["t_settle_1e-3"]
            med = f", median {t3['p50']:.4g} s" if t3["n"] else ""
            print(f"  {c}: converged {b['converged']}/{b['runs']} (95 % CI [{lo:.4f}, {hi:.4f}]), failed "
                  f"{b['failed']}; settled to 1e-3 in {t3['n']} runs{med}")
        print(f"results: {Path(args.out) / 'runs'} (Parquet), {Path(args.out) / 'summary.json'}, "
              f"{Path(args.out) / 'campaign.html'}")
        return 0
    lo, hi = s["converged_ci95_wilson"]
    print(f"{res['ran']} runs in {res['wall_s']:.1f} s ({res['runs_per_s']:.2f} runs/s on {res['workers']} "
          f"worker(s)), {res['skipped']} resumed; converged {s['converged']}/{s['runs']} = "
          f"{s['converged_fraction']:.4f} (95 % CI [{lo:.4f}, {hi:.4f}]), failed {s['failed']}")
    worst = (s.get("not_converged") or s.get("slowest") or [None])[0]
    if worst:
        what = "not converged" if not worst["converged"] else "slowest"
        print(f"{what}: sample {worst['sample']}; re-run it with\n  {worst['rerun']}")
    print(f"results: {Path(args.out) / 'runs'} (Parquet), {Path(args.out) / 'summary.json'}, "
          f"{Path(args.out) / 'campaign.html'}")
    return 0


def _campaign_parser(sub, fmt, spec_args) -> None:
    c = sub.add_parser("campaign", formatter_class=fmt,
                       help="Monte-Carlo campaign of a spec's [campaign] table on Dask (Parquet rows, report)",
                       description="Run N closed-loop co-simulations whose inputs the spec's [campaign] table "
                                   "samples (from --seed and the sample index: identical rows whatever the number "
                                   "of workers), on an embedded Dask LocalCluster or an existing cluster "
                                   "(--scheduler). Writes DIR/runs/*.parquet (one file per finished batch), "
                                   "DIR/summary.json and DIR/campaign.html.")
    c.add_argument("spec", metavar="SPEC", help="built-in campaign (the 'Campaign:' lines of `geosmc spec list`) "
                                                "or a .toml spec with a [campaign] table")
    c.add_argument("--samples", type=int, required=True, metavar="N", help="number of runs")
    c.add_argument("--out", required=True, metavar="DIR", help="campaign folder")
    c.add_argument("--seed", type=int, default=0, metavar="S", help="campaign seed")
    c.add_argument("--workers", type=int, default=None, metavar="W",
                   help="worker processes of the embedded LocalCluster (default: min(2, cores))")
    c.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="an existing Dask scheduler, e.g. tcp://host:8786 (`dask scheduler`, `dask worker`)")
    c.add_argument("--batch-size", type=int, default=None, metavar="B",
                   help="runs per Dask task (default: min(100, ceil(N / (4 W))): ≥ 4 tasks per worker)")
    c.add_argument("--resume", action="store_true", help="finish an interrupted campaign in DIR")
    c.add_argument("--fmu-dir", default=None, metavar="DIR", help="folder with the FMUs (same path on every worker)")
    c.add_argument("--controllers", default=None, metavar="A,B,C",
                   help="run every sample with each of these controllers (names as `geosmc compare` spells them, "
                        "e.g. geometric_smc,mrp_pd,quaternion_smc or geometric_smc,kanayama,samson; geometric = "
                        "geometric_smc; baseline gains by compare's rate rule); rows gain a controller column. "
                        "Default: the spec's own controller")
    c.add_argument("--no-progress", dest="progress", action="store_false", help="no progress bar")
    _force_arg(c, "a campaign whose --samples this machine would not finish in a day (estimated from a measured "
                  "run before the campaign starts)")
    spec_args(c)
    c.set_defaults(func=cmd_campaign)


def _add_fmus_command(sub) -> None:
    """``geosmc fmus --out DIR [--spec FILE ...]``: export the FMUs (FMI 2.0 and 3.0) and the SSP files."""

    def cmd_fmus(args) -> int:
        from .fmus.export import export

        written = export(args.out, args.spec or (), quiet=False)
        for kind, files in written.items():
            print(f"{kind}: " + " ".join(str(f) for f in files))
        return 0

    f = sub.add_parser("fmus", formatter_class=_Help,
                       help="export the FMUs (FMI 2.0 and 3.0, each with its _ref.csv) and the SSP files of the "
                            "closed loops, for other tools",
                       description="Write DIR/fmi2/<Model>.fmu, DIR/fmi3/<Model>.fmu (each with <Model>_ref.csv, "
                                   "its default run) and DIR/ssp/<scenario>.ssp for every built-in scenario and "
                                   "every --spec. The FMUs are built once from the C sources shipped with geosmc "
                                   "into the user cache ($GEOSMC_CACHE_DIR or ~/.cache/geosmc); a C compiler "
                                   "($CC or cc) is the only requirement.")
    f.add_argument("--out", required=True, metavar="DIR", help="output folder (replaced atomically)")
    f.add_argument("--spec", action="append", default=None, metavar="FILE",
                   help="also write DIR/ssp/<name>.ssp for this scenario spec (.toml or summary.json; repeatable)")
    f.set_defaults(func=cmd_fmus)


# -------------------------------------------------------------------------------------------------- parser
class _Help(argparse.ArgumentDefaultsHelpFormatter):
    """argparse's "(default: X)" except for flags (store_true / store_false: the default of --no-progress is not
    "True") and where the help text states its default itself (one default per option)."""

    def _get_help_string(self, action):
        h = action.help or ""
        if action.nargs == 0 or action.default is argparse.SUPPRESS or "default" in h.lower():
            return h
        return super()._get_help_string(action)


def _force_arg(p, what: str = "a run whose step count (run.t_end / run.h) this machine would not finish in a day "
                              "(projected from the run's measured cost per step)") -> None:
    p.add_argument("--force", action="store_true", help=f"run {what}; without it such a run is refused")


def build_parser() -> argparse.ArgumentParser:
    fmt = _Help
    ap = argparse.ArgumentParser(prog="geosmc", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--version", action="version", version=f"geosmc {__version__}")
    sub = ap.add_subparsers(dest="cmd", required=True, metavar="COMMAND")

    def spec_args(p, many=False):
        p.add_argument("--set", action="append", metavar="KEY=VALUE", default=None,
                       help="override a spec key, TOML value syntax, e.g. --set controller.lambda=0.05 "
                            "--set plant.J='[[10,0,0],[0,12,0],[0,0,8]]' (repeatable)")

    s = sub.add_parser("simulate", formatter_class=fmt,
                       help="run one scenario spec and write result.csv, summary.json and figures",
                       description="Run a scenario spec (a built-in name, see `geosmc spec list`, a .toml file, or a "
                                   "summary.json of an earlier run) and write DIR/result.csv, DIR/summary.json "
                                   "(with the resolved spec) and the figures.")
    s.add_argument("spec", metavar="SPEC", help="built-in name, .toml spec, or summary.json to repeat a run")
    s.add_argument("--out", required=True, metavar="DIR", help="output folder (replaced atomically)")
    spec_args(s)
    s.add_argument("--backend", choices=["fmu", "python"], default=None,
                   help="override run.backend (default: the spec's)")
    s.add_argument("--t-end", type=float, default=None, metavar="S", help="override run.t_end, s")
    s.add_argument("--sample-time", type=float, default=None, metavar="H",
                   help="override run.h, s (python backend: 0 = the continuous law)")
    s.add_argument("--mode", default=None,
                   help="only with SPEC = a system name that has modes: its mode's built-in spec (spacecraft: slew "
                        "→ spacecraft_slew, track → spacecraft_track; default the first)")
    s.add_argument("--fmu-dir", default=None, metavar="DIR",
                   help="folder with the FMUs (default: $GEOSMC_FMU_DIR, the checkout's build/fmus, else "
                        "built once into the user cache)")
    s.add_argument("--compare", action="store_true",
                   help="FMU backend: also run the Python twin and report the maximum deviation")
    s.add_argument("--no-progress", dest="progress", action="store_false",
                   help="no progress bar (a bar appears when the run is projected to last more than a few seconds)")
    s.add_argument("--no-figures", dest="figures", action="store_false",
                   help="write result.csv and summary.json only (no figure drawn, matplotlib not imported: the "
                        "fastest run, e.g. in a script or a CI job)")
    _force_arg(s)
    s.set_defaults(func=cmd_simulate)

    sp = sub.add_parser("spec", formatter_class=fmt, help="list or show scenario specs")
    sp.add_argument("action", choices=["list", "show"])
    sp.add_argument("name", nargs="?", default=None, metavar="NAME", help="built-in name or .toml file (show)")
    sp.add_argument("--resolved", action="store_true", help="show the resolved spec (every default filled in)")
    spec_args(sp)
    sp.set_defaults(func=cmd_spec)

    d = sub.add_parser("demo", formatter_class=fmt,
                       help="the three built-in scenarios (FMU co-simulation by default) and the analysis report")
    d.add_argument("--out", default="out", metavar="DIR", help="output folder")
    d.add_argument("--backend", choices=["python", "fmu"], default="fmu", help="backend of every scenario")
    d.add_argument("--fmu-dir", default=None, metavar="DIR", help="folder with the FMUs")
    d.add_argument("--no-report", action="store_true", help="skip the analysis report")
    d.add_argument("--no-progress", dest="progress", action="store_false", help="no progress bar")
    d.set_defaults(func=cmd_demo)

    r = sub.add_parser("report", formatter_class=fmt,
                       help="linearization / Lyapunov-bound report (all the project's cases, or the given specs)",
                       description="Without SPEC: the full analysis report. With SPECs: one case per spec "
                                   "(its plant and gains). --check turns it into a test: exit status 1 when a "
                                   "verdict is 'violated' or a measured local rate is below --min-rate.")
    r.add_argument("specs", nargs="*", metavar="SPEC", help="built-in names or .toml specs")
    r.add_argument("--out", required=True, metavar="DIR", help="output folder (replaced atomically)")
    spec_args(r)
    r.add_argument("--check", action="store_true", help="exit 1 when a case fails (last line says which)")
    r.add_argument("--min-rate", type=float, default=None, metavar="R",
                   help="with --check: fail when a measured local state-decay rate is below R, 1/s")
    r.add_argument("--quick", action="store_true", help="coarser sampling and shorter runs")
    r.add_argument("--from-fmus", action="store_true",
                   help="also linearize the exported plant and controller FMUs' closed loop at the identity (finite "
                        "differences through fmpy) and print its poles next to the Python loop's (agree: ≤ 1e-6 "
                        "relative; a disagreement fails --check)")
    r.add_argument("--fmu-dir", default=None, metavar="DIR", help="folder with the FMUs (--from-fmus)")
    r.set_defaults(func=cmd_report)

    k = sub.add_parser("check-kinematic", formatter_class=fmt,
                       help="measure properties (i)-(iv) of Def. 3.1; exit 1 when one is violated")
    k.add_argument("-n", type=int, default=4000, help="samples per controller")
    k.add_argument("--json", default=None, metavar="FILE", help="also write the measured properties as JSON")
    k.set_defaults(func=cmd_check_kinematic)

    b = sub.add_parser("bench", formatter_class=fmt,
                       help="per-step, setup, whole-process and throughput figures of the unicycle loop, as ratios "
                            "to a compiled-limit C baseline measured in the same run (`make bench`; the code is the "
                            "source checkout's benchmarks/ folder)")
    b.add_argument("--out", default="out/bench", metavar="DIR", help="output folder (bench.json)")
    b.add_argument("--t-end", type=float, default=200.0, metavar="S",
                   help="horizon of the baseline and master runs, s (the Python loop runs ≤ 20 s, the Python "
                        "simulator ≤ 1 s)")
    b.add_argument("--repeat", type=int, default=5, metavar="N", help="interleaved repetitions, medians reported")
    b.add_argument("--quick", action="store_true", help="short horizons and 2 repetitions (smoke test)")
    b.add_argument("--fmu-dir", default=None, metavar="DIR", help="folder with the FMUs")
    b.add_argument("--campaign-only", action="store_true",
                   help="only the Dask campaign figures (throughput, speed-up 1 → 2 workers, overhead against a "
                        "plain loop), written to DIR/campaign_bench.json")
    b.add_argument("--cli-only", action="store_true",
                   help="only the command line's whole-process ratios (--help and --version against a bare python, "
                        "simulate against its imports + run, report --check against simulate), written to "
                        "DIR/cli_bench.json")
    b.set_defaults(func=cmd_bench)
    _add_compare(sub, spec_args)
    _campaign_parser(sub, fmt, spec_args)
    _add_fmus_command(sub)
    return ap


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)  # --help and --version exit here: nothing else imported before
    from .runbudget import run_options

    restore = _terminate_as_exit()
    try:
        # long runs show a bar (unless --no-progress; never while benchmarking); a run beyond a day needs --force
        with run_options(progress=getattr(args, "progress", args.cmd != "bench"),
                         force=getattr(args, "force", False)):
            return args.func(args)  # (nothing heavy imported before: simulate forks its figure worker first)
    except KeyboardInterrupt:
        print("geosmc: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:
        code = _error_exit(exc)
        if code is None:
            raise
        return code
    finally:
        restore()


def console() -> None:
    """The ``geosmc`` command (and ``python -m geosmc.cli``): :func:`main`, then the process's exit. Before it,
    what the command loaded is frozen out of the interpreter's last garbage collection at exit, which otherwise
    traverses every object of python-control, scipy and matplotlib (measured after ``import control``: exit
    0.34 s → 0.05 s). Only here, where the process ends: ``main()`` called in a process that goes on (a test, a
    script) leaves its garbage collector alone."""
    code = main()
    import gc

    gc.freeze()
    sys.exit(code)


def _error_exit(exc: Exception) -> int | None:
    """The exit status of a command that raised ``exc`` after one line on stderr (a usage error, a spec or output
    folder error, a missing extra, an OS error, an FMU error or a numerical failure, the FMU's message kept);
    None: not one of these (the traceback is shown)."""
    from .extras import MissingExtra
    from .scenarios.outdir import OutputError
    from .spec import SpecError
    from .systems.kit import KitError

    if isinstance(exc, (CLIError, SpecError, OutputError, KitError, MissingExtra, OSError)):
        print(f"geosmc: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    import zipfile

    from .cosim import FMUError

    if isinstance(exc, zipfile.BadZipFile):
        print(f"geosmc: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    if isinstance(exc, (FMUError, ValueError)):
        print(f"geosmc: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return EXIT_USAGE
    return None


def _terminate_as_exit():
    """SIGTERM (kill, a job scheduler's timeout) unwinds like Ctrl-C does — the output folders' temporary copies
    are removed — and exits 143. Returns the function that puts the previous handler back."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        return lambda: None
    try:
        previous = signal.getsignal(signal.SIGTERM)
        if previous not in (signal.SIG_DFL, None):
            return lambda: None

        def handler(signum, frame):
            raise SystemExit(128 + signum)

        signal.signal(signal.SIGTERM, handler)
    except (ValueError, OSError, AttributeError):
        return lambda: None
    return lambda: signal.signal(signal.SIGTERM, previous)


if __name__ == "__main__":
    console()
