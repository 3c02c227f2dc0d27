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
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def test_jobs_run_in_the_workers(tmp_path):
    with figjobs.FigureWorkers(2) as fw:
        pids = [p[0] for p in fw._procs]
        assert len(pids) == 2 and os.getpid() not in pids
        for i in range(5):
            fw.submit(_touch, tmp_path / f"f{i}", str(i))
        fw.wait()
        assert [(tmp_path / f"f{i}").read_text() for i in range(5)] == [str(i) for i in range(5)]
    assert not any(_alive(p) for p in pids)


def test_a_jobs_exception_is_raised_by_wait():
    with figjobs.FigureWorkers(1) as fw:
        fw.submit(_fail, "drawing failed: no such series 'x'")
        with pytest.raises(ValueError, match="no such series 'x'"):
            fw.wait()


def test_abort_kills_an_unfinished_worker(tmp_path):
    fw = figjobs.FigureWorkers(1).__enter__()
    pid = fw._procs[0][0]
    fw.submit(__import__("time").sleep, 30)
    fw.abort()  # returns at once: the worker is killed, not waited for
    assert not _alive(pid)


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
