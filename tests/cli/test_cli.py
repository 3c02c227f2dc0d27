"""The command line: specs and overrides, exit codes, one-line errors, atomic output folders."""
import json
import os
from pathlib import Path

import pytest

from clitools import one_line_error, run
from geosmc import cli

USER_J = "plant.J=[[10,0,0],[0,12,0],[0,0,8]]"


def test_version_and_help(capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(["--version"])
    assert e.value.code == 0 and capsys.readouterr().out.startswith("geosmc 0.")
    with pytest.raises(SystemExit):
        cli.main(["simulate", "--help"])
    text = capsys.readouterr().out
    for opt in ("--set", "--backend", "--out", "--sample-time", "--fmu-dir", "--compare", "(default: None)"):
        assert opt in text


def test_spec_list_and_show(capsys):
    rc, out, _ = run(capsys, "spec", "list")
    from geosmc.spec import builtin_names

    assert rc == 0 and [l.split()[0] for l in out.splitlines()] == builtin_names()  # every kit's built-in specs
    rc, out, _ = run(capsys, "spec", "show", "unicycle")
    assert rc == 0 and "Table 1" in out and "k_b = 10.0" in out
    rc, out, _ = run(capsys, "spec", "show", "spacecraft_slew", "--set", "controller.lambda=0.5")
    assert rc == 0 and "lambda = 0.5" in out
    rc, _, err = run(capsys, "spec", "show", "nonexistent")
    one_line_error(rc, err, "nonexistent")


def test_simulate_with_overrides_records_the_resolved_spec_and_repeats(tmp_path, capsys, fmu_dir):
    out = tmp_path / "run"
    rc, line, err = run(capsys, "simulate", "spacecraft_slew", "--set", USER_J, "--set", "controller.lambda=0.2",
                        "--set", "controller.k_s=0.4", "--set", "run.t_end=60", "--backend", "python", "--out", out)
    assert rc == 0, err
    s = json.loads((out / "summary.json").read_text())
    assert s["spec"]["plant"]["J"] == [[10.0, 0, 0], [0, 12.0, 0], [0, 0, 8.0]]
    assert s["spec"]["controller"] == {"kind": "geometric_smc", "lambda": 0.2, "k_s": 0.4}
    assert s["spec"]["run"]["backend"] == "python" and s["spec"]["run"]["t_end"] == 60.0
    assert {"result.csv", "tracking.png", "attitude_error.png", "wheel_speeds.png"} <= {p.name for p in out.iterdir()}
    again = tmp_path / "again"
    rc, _, err = run(capsys, "simulate", out / "summary.json", "--out", again)
    assert rc == 0, err
    assert json.loads((again / "summary.json").read_text())["final"] == s["final"]


def test_options_that_do_not_apply_are_errors(tmp_path, capsys):
    rc, _, err = run(capsys, "simulate", "unicycle", "--mode", "slew", "--out", tmp_path / "x")
    one_line_error(rc, err, "--mode")
    rc, _, err = run(capsys, "simulate", "unicycle", "--set", USER_J, "--out", tmp_path / "x")
    one_line_error(rc, err, "plant.J: unknown key")
    rc, _, err = run(capsys, "simulate", "unicycle", "--sample-time", "0", "--out", tmp_path / "x")
    one_line_error(rc, err, "--sample-time 0", "FMU backend")
    rc, _, err = run(capsys, "report", "--set", "controller.lambda=1", "--out", tmp_path / "x")
    one_line_error(rc, err, "--set needs at least one SPEC")
    rc, _, err = run(capsys, "report", "unicycle", "--min-rate", "1", "--out", tmp_path / "x")
    one_line_error(rc, err, "--min-rate needs --check")
    assert not (tmp_path / "x").exists()


def test_bad_output_folders_are_one_line_errors(tmp_path, capsys):
    f = tmp_path / "afile"
    f.write_text("x")
    rc, _, err = run(capsys, "simulate", "unicycle", "--out", f)
    one_line_error(rc, err, "exists and is not a folder")
    rc, _, err = run(capsys, "simulate", "unicycle", "--out", f / "sub")
    one_line_error(rc, err, "cannot write there")
    user = tmp_path / "user_data"
    user.mkdir()
    (user / "thesis.tex").write_text("precious")
    rc, _, err = run(capsys, "simulate", "unicycle", "--out", user)
    one_line_error(rc, err, "not a geosmc output folder")
    assert (user / "thesis.tex").read_text() == "precious"
    if os.geteuid() != 0:  # root ignores permission bits
        ro = tmp_path / "ro"
        ro.mkdir(mode=0o500)
        rc, _, err = run(capsys, "simulate", "unicycle", "--out", ro / "run")
        one_line_error(rc, err, "cannot write there")


def test_bad_fmu_files_are_one_line_errors(tmp_path, capsys, fmu_dir):
    bad = tmp_path / "fmus"
    bad.mkdir()
    for p in Path(fmu_dir).glob("*.fmu"):
        (bad / p.name).write_bytes(p.read_bytes())
    (bad / "Unicycle.fmu").write_bytes(b"")
    rc, _, err = run(capsys, "simulate", "unicycle", "--fmu-dir", bad, "--out", tmp_path / "o")
    one_line_error(rc, err, "Unicycle.fmu", "not a valid FMU")
    (bad / "Unicycle.fmu").write_bytes(b"PK\x03\x04 this is not a zip archive")
    rc, _, err = run(capsys, "simulate", "unicycle", "--fmu-dir", bad, "--out", tmp_path / "o")
    one_line_error(rc, err, "Unicycle.fmu")
    (bad / "Unicycle.fmu").unlink()
    rc, _, err = run(capsys, "simulate", "unicycle", "--fmu-dir", bad, "--out", tmp_path / "o")
    one_line_error(rc, err, "Unicycle.fmu", "not found")
    assert not (tmp_path / "o").exists() and [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []


def test_failure_while_writing_leaves_no_half_written_folder(tmp_path, capsys, monkeypatch):
    from geosmc.scenarios import plots

    def broken(*a, **k):
        raise RuntimeError("figure failed")

    monkeypatch.setattr(plots, "four_panel", broken)
    out = tmp_path / "run"
    with pytest.raises(RuntimeError, match="figure failed"):
        cli.main(["simulate", "spacecraft_slew", "--backend", "python", "--set", "run.t_end=10", "--out", str(out)])
    assert list(tmp_path.iterdir()) == []  # neither the folder nor its temporary twin


def test_rerun_replaces_an_earlier_output_atomically(tmp_path, capsys):
    out = tmp_path / "run"
    for t_end in (10, 20):
        rc, _, err = run(capsys, "simulate", "spacecraft_slew", "--backend", "python", "--set", f"run.t_end={t_end}",
                         "--out", out)
        assert rc == 0, err
    assert json.loads((out / "summary.json").read_text())["spec"]["run"]["t_end"] == 20.0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


def test_check_kinematic_exit_status_and_json(tmp_path, capsys):
    j = tmp_path / "props.json"
    rc, out, _ = run(capsys, "check-kinematic", "-n", "60", "--json", j)
    # the SE(2) controller violates property (ii) (docs/errata.md, "Where the paper is wrong", item 4)
    assert rc == 1 and "violated: SE2LogController (ii)" in out
    doc = json.loads(j.read_text())
    assert doc["SO3LogController"]["ii"]["holds"] is True and doc["SE2LogController"]["ii"]["holds"] is False
    rc, _, err = run(capsys, "check-kinematic", "-n", "10", "--json", tmp_path / "nodir" / "p.json")
    one_line_error(rc, err, "no such folder")


def test_report_check_exit_status_against_the_measured_rate(tmp_path, capsys):
    args = ["report", "spacecraft_slew", "--set", USER_J, "--set", "controller.lambda=0.2", "--set",
            "controller.k_s=0.4", "--out", tmp_path / "rep", "--check"]
    rc, out, err = run(capsys, *args, "--min-rate", "0.05")
    assert rc == 0, err + out
    rep = json.loads((tmp_path / "rep" / "report.json").read_text())
    case = rep["systems"]["spacecraft"][0]
    measured = case["measured_rate"]
    # the slowest linearized state rate of the Thm 3.3 loop is min(λ, k_s)-like: here near λ = 0.2 (k_s = 0.4)
    assert 0.15 < measured < 0.4 and case["spec"]["plant"]["J"][1][1] == 12.0
    assert case["verdict"] == "holds"
    rc, out, _ = run(capsys, *args, "--min-rate", f"{measured * 1.01}")
    assert rc == 1 and out.strip().splitlines()[-1].startswith("check failed: spacecraft_slew")


def test_simulate_smooth_smc_on_the_fmu_backend_and_compare(tmp_path, capsys, fmu_dir):
    """`--set controller.kind=smooth_smc` runs UnicycleSMC with kinematic = 2; --compare runs the Python twin
    (SE2SmoothController), which agrees to round-off (measured 5e-14 absolute on diagnostics up to ‖ς‖ ≈ 67, i.e. a
    few ulp); a paper key under smooth_smc is a one-line error."""
    out = tmp_path / "smooth"
    rc, line, err = run(capsys, "simulate", "unicycle", "--set", "controller.kind=smooth_smc", "--t-end", "2",
                        "--compare", "--out", out)
    assert rc == 0, err
    s = json.loads((out / "summary.json").read_text())
    assert s["spec"]["controller"]["kind"] == "smooth_smc" and s["spec"]["run"]["backend"] == "fmu"
    dev = float(line.split("max|dev| vs python=")[1].split()[0])
    assert dev < 1e-12, line
    rc, _, err = run(capsys, "simulate", "unicycle", "--set", "controller.kind=smooth_smc", "--set",
                     "controller.k_2=0.1", "--out", tmp_path / "x")
    one_line_error(rc, err, "controller.k_2: unknown key for controller.kind = 'smooth_smc'")
    rc, _, err = run(capsys, "simulate", "unicycle", "--set", "controller.kind=smooth_smc", "--backend", "python",
                     "--sample-time", "0", "--out", tmp_path / "x")
    one_line_error(rc, err, "--sample-time 0")


def test_main_in_process_leaves_the_garbage_collector_alone(capsys):
    """Only the console entry freezes the collector before the process exits; main() called in a process that
    goes on (here: the test run) does not (a frozen heap is never collected again)."""
    import gc

    before = gc.get_freeze_count()
    assert cli.main(["spec", "list"]) == 0
    assert gc.get_freeze_count() == before


def test_the_console_entry_passes_the_exit_status_on(tmp_path):
    import subprocess
    import sys

    p = subprocess.run([sys.executable, "-m", "geosmc.cli", "spec", "show", "no_such_spec"], capture_output=True,
                       text=True)
    assert p.returncode == 2 and "no_such_spec" in p.stderr
    p = subprocess.run([sys.executable, "-c", "import sys; sys.argv = ['geosmc', 'spec', 'list']; "
                        "from geosmc.cli import console; console()"], capture_output=True, text=True)
    assert p.returncode == 0 and "unicycle" in p.stdout


@pytest.mark.parametrize("flag, shown", [([], True), (["--no-progress"], False)])
def test_compare_no_progress_turns_the_runs_bars_off(tmp_path, capsys, monkeypatch, flag, shown):
    """`geosmc compare --no-progress`, as `simulate` and `campaign`: the runs compare starts see progress off."""
    import geosmc.compare
    from geosmc import runbudget

    seen = []

    def fake_compare(*a, **kw):
        seen.append(runbudget.options()["progress"])
        raise SystemExit(0)

    monkeypatch.setattr(geosmc.compare, "compare", fake_compare)
    with pytest.raises(SystemExit):
        cli.main(["compare", "rotor_slew", "--out", str(tmp_path / "c"), *flag])
    assert seen == [shown]


def test_library_compare_on_the_fmu_backend_finds_the_fmus_from_any_folder(tmp_path, monkeypatch, fmu_dir):
    """geosmc.compare.compare(..., backend="fmu") without fmu_dir uses geosmc.fmus.location.default_fmu_dir, not
    build/fmus of the current folder (which a user's own folder does not have)."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("GEOSMC_FMU_DIR", str(fmu_dir))
    from geosmc.compare import compare

    out = compare("spacecraft_slew", ["geometric_smc", "mrp_pd"], t_end=1.0, backend="fmu")
    assert out["backend"] == "fmu" and [r["controller"] for r in out["rows"]] == ["geometric_smc", "mrp_pd"]
    assert not (tmp_path / "build").exists()
