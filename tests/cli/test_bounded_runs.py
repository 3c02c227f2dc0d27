"""Interruptible, bounded runs (issue 20): Ctrl-C stops an FMU run between two chunks of the compiled loop and
leaves nothing behind; a run this machine would not finish in a day is refused in one line naming the key, from the
run's measured cost per step, unless --force."""
import os
import signal
import subprocess
import sys

import pytest

import clitools
from geosmc import runbudget


def _env(fmu_dir):
    env = dict(os.environ, GEOSMC_FMU_DIR=str(fmu_dir), PYTHONUNBUFFERED="1")
    env.pop("COLUMNS", None)
    return env


@pytest.mark.parametrize("backend", ["fmu", "python"])
def test_sigint_stops_a_long_run_and_leaves_nothing(tmp_path, fmu_dir, backend):
    """A forced 1e9 s run (10^12 steps: days of work) shows its bar, is stopped by a real SIGINT, exits 130 and
    leaves the parent of --out empty (no output folder, no .NAME.tmp-* folder)."""
    parent = tmp_path / "parent"
    parent.mkdir()
    cmd = [sys.executable, "-m", "geosmc.cli", "simulate", "unicycle", "--backend", backend,
           "--set", "run.t_end=1e9", "--force", "--out", str(parent / "run")]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=_env(fmu_dir))
    seen = b""
    try:
        while b"%|" not in seen:  # the progress bar: the run is in its step loop
            ch = p.stderr.read1(4096)
            assert ch, f"the run ended before its progress bar appeared: {seen.decode(errors='replace')}"
            seen += ch
        assert any(n.startswith(".run.tmp-") for n in os.listdir(parent))  # the temporary folder exists now
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=120)  # a hang guard, not a timing assertion
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    assert p.returncode == 130, (seen + err).decode(errors="replace")
    assert b"interrupted" in err
    assert os.listdir(parent) == []


@pytest.mark.parametrize("backend", ["fmu", "python"])
def test_a_run_beyond_a_day_is_refused(capsys, tmp_path, fmu_dir, monkeypatch, backend):
    """run.t_end = 1e9 s at h = 1 ms is 10^12 steps: refused in one line naming run.t_end / run.h, with the measured
    cost per step; no output folder, no temporary folder, no MemoryError."""
    monkeypatch.setenv("GEOSMC_FMU_DIR", str(fmu_dir))
    rc, out, err = clitools.run(capsys, "simulate", "unicycle", "--backend", backend, "--set", "run.t_end=1e9",
                                "--no-progress", "--out", tmp_path / "run")
    clitools.one_line_error(rc, err, "run.t_end / run.h", "1e+12", "measured", "per", "--force")
    assert os.listdir(tmp_path) == []


def test_plant_substeps_count_for_the_python_run(capsys, tmp_path, monkeypatch):
    """t_end / h_int counts too: 1e6 s at h = 1 ms with h_int = 1e-9 s (10^6 RK4 substeps per step) is refused."""
    rc, out, err = clitools.run(capsys, "simulate", "spacecraft_slew", "--backend", "python", "--set",
                                "run.t_end=1e6", "--set", "run.h=1e-3", "--set", "run.h_int=1e-9", "--no-progress",
                                "--out", tmp_path / "run")
    clitools.one_line_error(rc, err, "run.t_end / run.h", "plant RK4 substeps at run.h_int", "--force")
    assert os.listdir(tmp_path) == []


def test_meter_projection_refuses_and_force_lifts(monkeypatch):
    """The meter projects the measured cost per step over the whole run (a fake clock: 1 s per step)."""
    clock = iter(range(0, 10**6))
    monkeypatch.setattr(runbudget.time, "perf_counter", lambda: float(next(clock)))
    with pytest.raises(runbudget.RunTooLong, match=r"run.t_end / run.h: 1e\+06 steps .*measured 1 s per step"):
        m = runbudget.StepMeter(10**6)
        for k in range(1, 10):
            m.update(k)
    with runbudget.run_options(force=True):
        m = runbudget.StepMeter(10**6)
        for k in range(1, 10):
            m.update(k)
        m.close()
    m = runbudget.StepMeter(80000)  # 80 000 s < one day: runs
    for k in range(1, 10):
        m.update(k)
