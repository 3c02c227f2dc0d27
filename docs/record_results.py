"""``make results``: run the commands whose output the docs' results page shows, and stamp each folder.

Each ``docs/results/<name>/`` receives what the command itself wrote (``compare.json``, ``cli_bench.json``, a figure)
and ``stamp.json``: the commit (``git describe --always --dirty``), the machine (``platform.node()``, processor,
cores), the UTC date and the exact command. Commit the folder; ``make docs`` renders it (docs/generate.py) without
running anything. ``python docs/record_results.py NAME ...`` records only those.
"""
from __future__ import annotations

import datetime as _dt
import json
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


def _commit() -> str:
    try:
        return subprocess.run(["git", "describe", "--always", "--dirty"], cwd=ROOT, capture_output=True, text=True,
                              check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def _machine() -> str:
    return f"{platform.node()} ({platform.machine()}, {os.cpu_count()} cores, {platform.system()} {platform.release()})"


def record(name: str) -> Path:
    title, argv, keep = RECORDS[name]
    dest = RESULTS / name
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
    stamp = {"title": title, "commit": _commit(), "machine": _machine(),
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
