"""The figure workers (geosmc.scenarios.figjobs): figures drawn in forked processes beside the run are the files
the in-line path writes, a job's exception reaches the caller, and an abort leaves no worker behind."""
import os
import sys

import pytest

from geosmc.scenarios import figjobs
from geosmc.scenarios.output import write_scenario
from geosmc.spec import load_spec, simulate_spec

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the workers fork (Linux)")


def _touch(path, text):
    with open(path, "w") as fh:
        fh.write(text)


def _fail(message):
    raise ValueError(message)


def _alive(pid) -> bool:
    """True while the process runs (a zombie, killed but not yet reaped, is not running)."""
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def _pid_into(path):
    """Write this process's pid to ``path`` atomically: a reader polling for the file never sees it empty."""
    tmp = f"{path}.{os.getpid()}.tmp"
    with open(tmp, "w") as fh:
        fh.write(str(os.getpid()))
    os.replace(tmp, path)


def _gone_soon(pid, seconds=10.0) -> bool:
    import time

    end = time.monotonic() + seconds
    while _alive(pid):
        if time.monotonic() > end:
            return False
        time.sleep(0.01)
    return True


def test_jobs_run_in_the_workers(tmp_path):
    with figjobs.FigureWorkers(2) as fw:
        lead = fw._procs[0][0]
        assert len(fw._procs) == 1 and lead != os.getpid()  # one lead (one matplotlib import), however many jobs
        for i in range(5):
            fw.submit(_touch, tmp_path / f"f{i}", str(i))
            fw.submit(_pid_into, tmp_path / f"pid{i}")
        fw.wait()
        assert [(tmp_path / f"f{i}").read_text() for i in range(5)] == [str(i) for i in range(5)]
    pids = {int((tmp_path / f"pid{i}").read_text()) for i in range(5)}
    assert os.getpid() not in pids and lead not in pids  # each job in a child forked from the lead
    assert not any(_alive(p) for p in pids | {lead})  # the lead reaps its children, the caller the lead


def _rendezvous(mine, other):
    """Wait (at most 60 s) until ``other`` exists, after creating ``mine``: returns only when both jobs run at
    the same time."""
    import time

    mine.write_text("here")
    end = time.monotonic() + 60
    while not other.exists():
        if time.monotonic() > end:
            raise TimeoutError(f"{other.name} never appeared: the jobs did not run side by side")
        time.sleep(0.005)


def test_jobs_are_drawn_side_by_side(tmp_path):
    """Two jobs of FigureWorkers(2) run at the same time: each waits for the other to start."""
    a, b = tmp_path / "a", tmp_path / "b"
    with figjobs.FigureWorkers(2) as fw:
        fw.submit(_rendezvous, a, b)
        fw.submit(_rendezvous, b, a)
        fw.wait()


def _check_array(path, x, expect_sum):
    import numpy as np

    assert float(np.sum(x)) == expect_sum, "the job's array differs from the one submitted"
    x[0] = -1.0  # writable (copy-on-write: the caller's array is not touched)
    path.write_text(f"{x.flags.c_contiguous} {x.ctypes.data % 8}")


@pytest.mark.parametrize("memfd", [True, False])
def test_arrays_reach_the_job_whole(tmp_path, monkeypatch, memfd):
    """A job's arrays arrive equal, writable and aligned, through the shared-memory file (written once for two
    jobs that share it) or, without memfd, in band through the pipe."""
    import numpy as np

    if not memfd:
        monkeypatch.delattr(os, "memfd_create", raising=False)
    x = np.random.default_rng(0).standard_normal(300_001)
    s = float(np.sum(x))
    with figjobs.FigureWorkers(2) as fw:
        fw.submit(_check_array, tmp_path / "1", x, s)
        fw.submit(_check_array, tmp_path / "2", x, s)
        fw.wait()
        assert fw._end == (x.nbytes if memfd else 0)  # one copy of the shared array
    assert (tmp_path / "1").read_text() == (tmp_path / "2").read_text() == "True 0"
    assert float(np.sum(x)) == s  # the caller's array unchanged


def test_a_job_that_cannot_be_pickled_runs_in_line(tmp_path):
    with figjobs.FigureWorkers(1) as fw:
        fw.submit(lambda: _pid_into(tmp_path / "pid"))
        fw.wait()
    assert int((tmp_path / "pid").read_text()) == os.getpid()


def test_a_jobs_exception_is_raised_by_wait():
    with figjobs.FigureWorkers(1) as fw:
        fw.submit(_fail, "drawing failed: no such series 'x'")
        with pytest.raises(ValueError, match="no such series 'x'"):
            fw.wait()


def _pid_then_sleep(path):
    _pid_into(path)
    __import__("time").sleep(30)


def test_abort_kills_an_unfinished_worker(tmp_path):
    """abort() kills the lead and the job's child at once (their own process group), without waiting for the job."""
    fw = figjobs.FigureWorkers(1).__enter__()
    lead = fw._procs[0][0]
    fw.submit(_pid_then_sleep, tmp_path / "pid")
    import time

    end = time.monotonic() + 60
    while not (tmp_path / "pid").exists() and time.monotonic() < end:
        time.sleep(0.01)
    child = int((tmp_path / "pid").read_text())
    fw.abort()  # returns at once: the lead and the job are killed, not waited for
    assert not _alive(lead)
    assert _gone_soon(child)


def test_bad_worker_count_is_one_line(monkeypatch):
    monkeypatch.setenv(figjobs.ENV, "two")
    with pytest.raises(ValueError, match="GEOSMC_FIGURE_WORKERS: must be an integer >= 0, got 'two'"):
        figjobs.FigureWorkers()


def test_worker_figures_are_the_in_line_files(tmp_path, fmu_dir):
    """write_scenario with workers writes byte for byte the files the in-line path writes."""
    res = simulate_spec(load_spec("unicycle", ["run.backend=fmu", "run.t_end=2.0"]), fmu_dir=fmu_dir, progress=False)
    write_scenario(res, tmp_path / "inline", "unicycle")
    with figjobs.FigureWorkers(2) as fw:
        write_scenario(res, tmp_path / "workers", "unicycle", figures=fw)
    names = sorted(p.name for p in (tmp_path / "inline").iterdir())
    assert names == sorted(p.name for p in (tmp_path / "workers").iterdir())
    assert {"result.csv", "summary.json", "tracking.png", "path.png"} <= set(names)
    for n in names:
        if n != "summary.json":  # (its meta holds the run's wall time)
            assert (tmp_path / "inline" / n).read_bytes() == (tmp_path / "workers" / n).read_bytes(), n


def test_no_fork_while_another_thread_runs(monkeypatch):
    """A process with other threads draws in line (a forked child could wait forever on a lock one of them held)."""
    import threading

    monkeypatch.delenv(figjobs.ENV, raising=False)
    stop = threading.Event()
    th = threading.Thread(target=stop.wait)
    th.start()
    try:
        with figjobs.FigureWorkers() as fw:
            assert fw._procs == []
    finally:
        stop.set()
        th.join()
    monkeypatch.setenv(figjobs.ENV, "1")
    with figjobs.FigureWorkers() as fw:
        assert len(fw._procs) == (1 if threading.active_count() == 1 else 0)


def _import_missing():
    import importlib

    importlib.import_module("geosmc_no_such_module_for_the_test")


def test_a_jobs_import_error_reaches_the_caller_with_its_message():
    with figjobs.FigureWorkers(1) as fw:
        fw.submit(_import_missing)
        with pytest.raises(ModuleNotFoundError, match="geosmc_no_such_module_for_the_test"):
            fw.wait()


def _check_columns(path, cols, expect):
    import numpy as np

    for c, e in zip(cols, expect):
        assert np.array_equal(c, e), "a column differs from the one submitted"
    path.write_text("ok")


def test_strided_columns_go_once_through_shared_memory(tmp_path):
    """Columns of one record array (the FMU master's result series are such views) reach the job equal, and
    their base is written to the shared-memory file once, for every column and both jobs."""
    import numpy as np

    rec = np.random.default_rng(1).standard_normal((100_001, 7))
    cols = [rec[:, j] for j in range(7)]
    expect = [c.copy() for c in cols]
    with figjobs.FigureWorkers(2) as fw:
        if fw._shm is None:
            pytest.skip("no memfd on this system")
        fw.submit(_check_columns, tmp_path / "1", cols, expect[:3])
        fw.submit(_check_columns, tmp_path / "2", cols[3:], expect[3:])
        fw.wait()
        # the base once, then each job's contiguous expected copies, each at a 64-byte boundary
        sizes = [rec.nbytes] + [e.nbytes for e in expect]
        assert fw._end <= sum(-(-n // 64) * 64 for n in sizes)
        assert fw._end >= sum(sizes)
    assert (tmp_path / "1").read_text() == (tmp_path / "2").read_text() == "ok"


def _square_later(x, pause):
    __import__("time").sleep(pause)
    return x * x


@pytest.mark.parametrize("workers", [0, 1, 3])
def test_wait_returns_the_values_in_submission_order(workers):
    """Values come back in the order the jobs were submitted, whatever the order they finish in (the first job
    sleeps longest), in line and in workers; each wait() answers for the jobs since the previous one."""
    with figjobs.FigureWorkers(workers) as fw:
        for i, pause in enumerate((0.3, 0.0, 0.1)):
            fw.submit(_square_later, i + 2, pause)
        assert fw.wait() == [4, 9, 16]
        fw.submit(_square_later, 5, 0.0)
        assert fw.wait() == [25]


@pytest.mark.parametrize("workers", [0, 2])
def test_the_first_failing_job_in_submission_order_is_raised(workers):
    with figjobs.FigureWorkers(workers) as fw:
        fw.submit(_square_later, 2, 0.0)
        fw.submit(_fail, "first")
        fw.submit(_fail, "second")
        with pytest.raises(ValueError, match="^first$"):
            fw.wait()


def test_report_figures_from_workers_are_the_in_line_ones():
    """The report's figures (analysis.spec_cases.spec_figures) drawn by the workers are byte for byte the
    in-line ones, under the same names."""
    from geosmc.analysis.spec_cases import case_from_spec, spec_figures

    cases = [case_from_spec(load_spec("spacecraft_slew"), quick=True)]
    inline = spec_figures(cases)
    assert set(inline) >= {"poles"}
    with figjobs.FigureWorkers(2) as fw:
        assert spec_figures(cases, fw) == inline


def _shapes(path, *arrays):
    path.write_text(" ".join(str(a.shape) for a in arrays))


def test_empty_arrays_reach_the_job(tmp_path):
    """Empty arrays, alone in the shared-memory file or beside others, arrive as empty arrays."""
    import numpy as np

    with figjobs.FigureWorkers(1) as fw:
        fw.submit(_shapes, tmp_path / "1", np.zeros(0), np.zeros((0, 3)))
        fw.wait()  # (the file is still empty when the first job maps it)
        fw.submit(_shapes, tmp_path / "2", np.zeros(0), np.ones(5))
        fw.wait()
    assert (tmp_path / "1").read_text() == "(0,) (0, 3)"
    assert (tmp_path / "2").read_text() == "(0,) (5,)"


def test_no_figures_writes_the_same_files_without_drawing(tmp_path, fmu_dir):
    """`geosmc simulate --no-figures` writes result.csv and summary.json byte for byte as a run with figures does
    (summary.json's wall-clock fields aside), no PNG, and never imports matplotlib."""
    import json
    import subprocess

    code = ("import sys; from geosmc.cli import main; rc = main(sys.argv[1:]); "
            "print('matplotlib' in sys.modules, rc)")
    common = ["simulate", "unicycle", "--backend", "fmu", "--t-end", "2", "--fmu-dir", str(fmu_dir), "--no-progress"]
    env = dict(os.environ, GEOSMC_FIGURE_WORKERS="0")  # (the figures in line: matplotlib would be in this process)
    runs = {}
    for name, extra in (("plain", []), ("fast", ["--no-figures"])):
        p = subprocess.run([sys.executable, "-c", code] + common + ["--out", str(tmp_path / name)] + extra,
                           capture_output=True, text=True, env=env, check=True)
        runs[name] = p.stdout.strip().splitlines()[-1]
    assert runs == {"plain": "True 0", "fast": "False 0"}
    plain, fast = tmp_path / "plain", tmp_path / "fast"
    assert sorted(p.name for p in fast.iterdir() if not p.name.startswith(".")) == ["result.csv", "summary.json"]
    assert {"tracking.png", "path.png"} <= {p.name for p in plain.iterdir()}
    assert (plain / "result.csv").read_bytes() == (fast / "result.csv").read_bytes()
    a, b = (json.loads((d / "summary.json").read_text()) for d in (plain, fast))
    clock = ("wall_time_s", "setup_time_s", "real_time_factor", "cpu_time_s", "setup_cpu_s")
    for s in (a, b):
        for k in clock:
            s.get("meta", {}).pop(k, None)
            s.pop(k, None)
    assert a == b
