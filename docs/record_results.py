"""``make results``: run the commands whose output the docs' results page shows, and stamp each folder.

Each ``docs/results/<name>/`` receives what the command itself wrote (``compare.json``, ``cli_bench.json``, a figure)
and ``stamp.json``: the commit (``git describe --always``, ``-dirty`` for changes outside docs/results), the
machine (``platform.node()``, processor, cores), the UTC date and the exact command. Commit the folder; ``make docs`` renders it (docs/generate.py) without
running anything. ``python docs/record_results.py NAME ...`` records only those.
"""
from __future__ import annotations

import datetime as _dt
import json
import math
import os
import platform
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
RESULTS = DOCS / "results"
PY = sys.executable

# name -> (title, command (argv after the interpreter), files of its output folder to keep)
RECORDS = {
    "quickstart": ("The quick start's spacecraft", ["examples/own_spacecraft.py", "--out", "{out}"],
                   ("my_spacecraft.png", "summary.json")),
    "compare_spacecraft_slew": ("geosmc compare spacecraft_slew",
                                ["-m", "geosmc.cli", "compare", "spacecraft_slew", "--out", "{out}"],
                                ("compare.json",)),
    "compare_spacecraft_track": ("geosmc compare spacecraft_track",
                                 ["-m", "geosmc.cli", "compare", "spacecraft_track", "--out", "{out}"],
                                 ("compare.json",)),
    "compare_unicycle": ("geosmc compare unicycle", ["-m", "geosmc.cli", "compare", "unicycle", "--out", "{out}"],
                         ("compare.json",)),
    "compare_unicycle_peak": ("geosmc compare unicycle --gain-rule peak",
                              ["-m", "geosmc.cli", "compare", "unicycle", "--gain-rule", "peak", "--out", "{out}"],
                              ("compare.json",)),
    "compare_spacecraft_robust": ("geosmc compare spacecraft_robust --backend fmu",
                                  ["-m", "geosmc.cli", "compare", "spacecraft_robust", "--backend", "fmu", "--out",
                                   "{out}"], ("compare.json",)),
    "bench_cli": ("geosmc bench --cli-only (the command line's whole-process ratios)",
                  ["-m", "geosmc.cli", "bench", "--cli-only", "--out", "{out}"], ("cli_bench.json",)),
    "compare_rotor_slew": ("geosmc compare rotor_slew",
                           ["-m", "geosmc.cli", "compare", "rotor_slew", "--out", "{out}"], ("compare.json",)),
}

# docs/comparisons.md's figures (docs/comparisons.md.in refers to these folders)
_SC3 = "geometric_smc,mrp_pd,quaternion_smc"


def _compare(title, spec, sets=(), extra=()):
    argv = ["-m", "geosmc.cli", "compare", spec]
    for s in sets:
        argv += ["--set", s]
    return (title, argv + list(extra) + ["--out", "{out}"], ("compare.json",))


def _rotvec(deg: float) -> str:
    """ϑ₀ about (1, −1, 0.5)/1.5 (a unit axis) as a rotation vector, rad."""
    return json.dumps([math.radians(deg) * c / 1.5 for c in (1.0, -1.0, 0.5)])


for _deg in (30, 90, 150, 179):
    RECORDS[f"compare_hold_{_deg}"] = _compare(
        f"geosmc compare spacecraft_track, hold at R_d = I from {_deg}°, 2000 s", "spacecraft_track",
        ['reference.kind="hold"', f"initial.rotvec0={_rotvec(_deg)}", "run.t_end=2000"], ["--controllers", _SC3])

_SLEW_INPUTS = {  # each robustness input of spacecraft_robust alone on the slew, then all of them
    "const": ["plant.tau_dist=[2e-5,-1e-5,1.5e-5]"],
    "harmonic": ["plant.tau_dist_amp=[5e-5,5e-5,5e-5]", "plant.tau_dist_freq=[0.0011,0.0022,0.0011]"],
    "gravity": ["plant.orbit_rate=0.0011"],
    "friction": ["plant.friction_coulomb=[5e-4,5e-4,5e-4]", "plant.friction_viscous=[2e-6,2e-6,2e-6]"],
    "noise": ["plant.attitude_noise=5e-5", "plant.rate_noise=1e-6"],
    "model": ["controller.J=[[945,0,0],[0,760,0],[0,0,630]]"],
}
for _k, _sets in _SLEW_INPUTS.items():
    RECORDS[f"compare_slew_only_{_k}"] = _compare(f"geosmc compare spacecraft_slew, {_k} input alone",
                                                  "spacecraft_slew", _sets, ["--controllers", _SC3, "--backend", "fmu"])
RECORDS["compare_slew_robust"] = _compare(
    "geosmc compare spacecraft_slew with spacecraft_robust's inputs", "spacecraft_slew",
    [s for k, v in _SLEW_INPUTS.items() if k != "model" for s in v], ["--controllers", _SC3, "--backend", "fmu"])

_UNI_INPUTS = {"taumax": ["plant.tau_max=0.5"], "noise": ["plant.pose_noise=1e-4", "plant.heading_noise=1e-3"]}
for _k, _sets in _UNI_INPUTS.items():
    RECORDS[f"compare_unicycle_only_{_k}"] = _compare(f"geosmc compare unicycle, {_k} input alone", "unicycle",
                                                      _sets, ["--backend", "fmu"])
RECORDS["compare_unicycle_robust"] = _compare("geosmc compare unicycle with unicycle_robust's inputs", "unicycle",
                                              [s for v in _UNI_INPUTS.values() for s in v], ["--backend", "fmu"])

# the time-series figures no command's JSON holds (docs/measure_comparisons.py, FMU backend)
for _m in ("slew_zoh", "unicycle_transient", "unicycle_zoh", "mrp_pid", "spacecraft_robust", "slew_model",
           "unicycle_noise"):
    RECORDS[f"measure_{_m}"] = (f"docs/measure_comparisons.py {_m}",
                                ["docs/measure_comparisons.py", _m, "--out", "{out}"], ("measure.json",))


def _commit() -> str:
    """``git describe --always``, with ``-dirty`` when the checkout has changes outside docs/results (the records
    being written there do not make the code that produced them dirty)."""
    try:
        head = subprocess.run(["git", "describe", "--always"], cwd=ROOT, capture_output=True, text=True,
                              check=True).stdout.strip()
        changes = subprocess.run(["git", "status", "--porcelain", "--", ".", ":(exclude)docs/results"], cwd=ROOT,
                                 capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return head + ("-dirty" if changes else "")


def _machine() -> str:
    return f"{platform.node()} ({platform.machine()}, {os.cpu_count()} cores, {platform.system()} {platform.release()})"


def record(name: str) -> Path:
    title, argv, keep = RECORDS[name]
    dest = RESULTS / name
    commit = _commit()  # the code that runs, before anything is written
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "out"
        cmd = [PY] + [a.replace("{out}", str(out)) for a in argv]
        subprocess.run(cmd, cwd=ROOT, check=True)
        if dest.exists():
            shutil.rmtree(dest)
        dest.mkdir(parents=True)
        for f in keep:
            shutil.copy2(out / f, dest / f)
    shown = " ".join(["python"] + [a.replace("{out}", "OUT") for a in argv])
    stamp = {"title": title, "commit": commit, "machine": _machine(),
             "date": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"), "command": shown}
    (dest / "stamp.json").write_text(json.dumps(stamp, indent=2) + "\n")
    return dest


def main(argv=None) -> int:
    names = (argv if argv is not None else sys.argv[1:]) or list(RECORDS)
    for n in names:
        print(record(n))
    return 0


if __name__ == "__main__":
    sys.exit(main())
