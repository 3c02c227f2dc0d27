"""The campaign's failure paths on a two-worker LocalCluster: a run that exceeds ``campaign.run_timeout``, and a
run whose worker process dies. Both with a test-only build of the plant FMU (built here, in the test's folder):
the real Spacecraft3RW sources linked with ``-Wl,--wrap=cs_do_step`` and a wrapper that, in the one run whose
initial quaternion is exactly that of a chosen sample, sleeps or calls abort() at the step from t = T_HOOK. No such
code is in the FMUs that `make fmus` builds, so nothing in a spec can reach it.

Expected values: the other runs' rows from a plain loop in this process on the normal FMUs (an independent path:
no Dask, no hook), bitwise."""
import json
import shutil

import numpy as np
import pytest

from buildtools import load_build_module
from geosmc.campaign import read_runs, run_campaign
from geosmc.campaign.engine import local_cluster
from geosmc.campaign.running import run_batch
from geosmc.campaign.sampling import sample
from geosmc.spec import load_spec

# a Dask cluster per module and worker deaths/timeouts: 15 s setup, 10-25 s per test measured (make test-fast skips)
pytestmark = pytest.mark.slow

SPEC = ["run.t_end=300.0"]  # 3000 steps of 0.1 s: the timeout check runs after steps 2000 and 3000
N, BATCH, TARGET = 12, 4, 5  # sample 5: the second of batch 1 (samples 4..7)
T_HOOK = 150.0               # s: the middle of the run

HOOK = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdlib.h>
#include <time.h>
#include <sys/resource.h>
#include "model.h"

int __real_cs_do_step(ModelInstance *M, const char *fname, double t, double h);

/* test only: the run whose q0[1] is TARGET_Q0, at its step from T_HOOK */
int __wrap_cs_do_step(ModelInstance *M, const char *fname, double t, double h) {
    if (M->r[VR_q0_1] == TARGET_Q0 && t >= T_HOOK && t < T_HOOK + 0.5 * h) {
#ifdef HOOK_ABORT
        struct rlimit none = {0, 0};
        setrlimit(RLIMIT_CORE, &none); /* no core file */
        abort();
#else
        struct timespec d = {1, 0};    /* 1 s */
        nanosleep(&d, NULL);
#endif
    }
    return __real_cs_do_step(M, fname, t, h);
}
"""


def _build_module():
    return load_build_module("_fmu_build_hook")


def hooked_fmus(tmp, fmu_dir, target_q0: float, abort: bool):
    """A copy of the FMU folder whose Spacecraft3RW sleeps 1 s (or aborts) in the run with q0[1] == target_q0."""
    build = _build_module()
    out = tmp / ("abort" if abort else "sleep")
    shutil.copytree(fmu_dir, out)
    (out / "Spacecraft3RW.fmu").unlink()
    hook = tmp / "hook.c"
    hook.write_text(HOOK)
    cflags = build.CFLAGS + ["-Wl,--wrap=cs_do_step", str(hook), f"-DTARGET_Q0={target_q0.hex()}",
                             f"-DT_HOOK={T_HOOK!r}"] + (["-DHOOK_ABORT"] if abort else [])
    name, ok, msg = build.build_model("Spacecraft3RW", build.find_cc(), build.fmi_include_dir(), str(tmp / "gen"),
                                      str(out), True, cflags, versions=(2,))
    assert ok, msg
    return out


@pytest.fixture(scope="module")
def cluster():
    from distributed import Client

    c = local_cluster(2)
    client = Client(c)
    yield client
    client.close()
    c.close()


def test_the_embedded_cluster_has_the_engines_settings(cluster):
    """Each key of engine.CLUSTER_CONFIG is a key of Dask's own configuration (a misspelt key would be ignored
    silently), and the running scheduler, nannies and workers apply them."""
    import dask

    from geosmc.campaign.engine import CLUSTER_CONFIG

    for key in CLUSTER_CONFIG:
        dask.config.get(key)  # KeyError if Dask has no such setting
    assert cluster.run_on_scheduler(lambda dask_scheduler: dask_scheduler.allowed_failures) == 0
    nannies = cluster.cluster.workers.values()
    assert nannies and all("MALLOC_TRIM_THRESHOLD_" not in n.pre_spawn_env for n in nannies)
    assert set(cluster.run(lambda: dask.config.get("distributed.worker.profile.enabled")).values()) == {False}
    # the servers' periodic work at the engine's intervals, as the running scheduler, nannies and workers have it
    # (PeriodicCallback periods in ms; Dask's defaults: tick 20, system monitor 500, memory monitor 100)
    assert (CLUSTER_CONFIG["distributed.admin.tick.interval"], CLUSTER_CONFIG["distributed.admin.system-monitor.interval"],
            CLUSTER_CONFIG["distributed.worker.memory.monitor-interval"]) == ("1s", "5s", "1s")

    def periods(server):
        return {k: server.periodic_callbacks[k].callback_time for k in ("tick", "monitor", "memory_monitor")
                if k in server.periodic_callbacks}

    assert cluster.run_on_scheduler(lambda dask_scheduler: periods(dask_scheduler)) == {"tick": 1000, "monitor": 5000}
    want = {"tick": 1000, "monitor": 5000, "memory_monitor": 1000}
    assert list(cluster.run(lambda dask_worker: periods(dask_worker)).values()) == [want] * len(nannies)
    assert [periods(n)["memory_monitor"] for n in nannies] == [1000] * len(nannies)
    # its dashboard (bokeh installed) is printed as served: Dask's page answers the engine's HEAD check with 405
    from geosmc.campaign.engine import _dashboard

    assert cluster.dashboard_link and _dashboard(cluster) == cluster.dashboard_link


def _clean_rows(spec, fmu_dir):
    """The campaign's rows from a plain loop in this process on the normal FMUs."""
    return run_batch(spec.data, 0, range(N), str(fmu_dir))


def _assert_rows_equal(rows, clean, skip):
    for k in rows:
        want = np.array([r[k] for i, r in enumerate(clean) if i != skip])
        got = np.delete(rows[k], skip)
        if want.dtype.kind == "f":
            assert np.array_equal(got, want, equal_nan=True), k  # bitwise, NaN where NaN
        else:
            assert (got == want).all(), k


def test_a_run_over_the_timeout_is_failed_and_the_others_intact(tmp_path, fmu_dir, cluster):
    spec = load_spec("spacecraft_almost_global", SPEC + ["campaign.run_timeout=0.5"])
    q0 = sample(spec.data, 0, TARGET).data["initial"]["q0"][0]
    fmus = hooked_fmus(tmp_path, fmu_dir, q0, abort=False)
    out = tmp_path / "c"
    res = run_campaign(spec, N, out, seed=0, batch_size=BATCH, fmu_dir=fmus, progress=False, client=cluster,
                       log=None)
    assert res["ran"] == N
    rows = read_runs(out)
    assert list(rows["sample"]) == list(range(N))
    assert list(np.flatnonzero(rows["failed"])) == [TARGET]
    # the 1 s sleep at t = 150 s is seen at the first check after it, after step 2000 (t = 200 s)
    assert rows["failure"][TARGET] == ("RunTimeout: timeout: run exceeded campaign.run_timeout = 0.5 s wall at "
                                       "t = 200 s of 300 s"), rows["failure"][TARGET]
    assert np.isnan(rows["peak_tau"][TARGET]) and not rows["converged"][TARGET]
    assert rows["initial_angle"][TARGET] == sample(spec.data, 0, TARGET).inputs["initial_angle"]
    _assert_rows_equal(rows, _clean_rows(spec, fmu_dir), TARGET)
    # the timed-out run's FMUs were discarded: the batch loaded them again for the runs after it
    info = {i["batch"]: i for i in map(json.loads, (out / "batches.jsonl").read_text().splitlines())}
    assert sorted(info) == [0, 1, 2] and not any(i.get("split") for i in info.values())
    assert info[1]["fmu_loads"] >= 2  # (a worker's loads so far: 1 on a fresh worker without a discard)


def test_a_run_that_kills_its_worker_is_failed_and_resume_repeats_nothing(tmp_path, fmu_dir, cluster):
    spec = load_spec("spacecraft_almost_global", SPEC)
    q0 = sample(spec.data, 0, TARGET).data["initial"]["q0"][0]
    fmus = hooked_fmus(tmp_path, fmu_dir, q0, abort=True)
    out = tmp_path / "c"
    res = run_campaign(spec, N, out, seed=0, batch_size=BATCH, fmu_dir=fmus, progress=False, client=cluster,
                       log=None)
    assert res["ran"] == N
    rows = read_runs(out)
    assert list(rows["sample"]) == list(range(N))
    assert list(np.flatnonzero(rows["failed"])) == [TARGET]
    assert rows["failure"][TARGET] == "worker failed: the worker process died during this run (Dask KilledWorker)"
    assert np.isnan(rows["final_pose_error"][TARGET])
    assert rows["initial_angle"][TARGET] == sample(spec.data, 0, TARGET).inputs["initial_angle"]
    _assert_rows_equal(rows, _clean_rows(spec, fmu_dir), TARGET)
    lines = [json.loads(x) for x in (out / "batches.jsonl").read_text().splitlines()]
    assert sorted(i["batch"] for i in lines) == [0, 1, 2]  # each batch written once
    split = {i["batch"]: i for i in lines if i.get("split")}
    assert 1 in split and split[1]["runs"] == BATCH and split[1]["failed_tasks"] == 1
    assert sorted(p.name for p in (out / "runs").iterdir()) == [f"part-{b:06d}.parquet" for b in range(3)]

    # resume of the finished campaign: nothing to do
    res = run_campaign(spec, N, out, seed=0, fmu_dir=fmus, progress=False, client=cluster, log=None, resume=True)
    assert (res["ran"], res["skipped"]) == (0, N)
    # the split batch's file lost: resume redoes that batch only, to the same rows (the failure text included)
    kept = {p.name: p.stat().st_mtime_ns for p in (out / "runs").iterdir() if p.name != "part-000001.parquet"}
    (out / "runs" / "part-000001.parquet").unlink()
    res = run_campaign(spec, N, out, seed=0, fmu_dir=fmus, progress=False, client=cluster, log=None, resume=True)
    assert (res["ran"], res["skipped"]) == (BATCH, N - BATCH)
    assert {p.name: p.stat().st_mtime_ns for p in (out / "runs").iterdir() if p.name in kept} == kept
    again = read_runs(out)
    for k in rows:
        assert np.array_equal(again[k], rows[k], equal_nan=True) if rows[k].dtype.kind == "f" else \
            (again[k] == rows[k]).all(), k
    lines = [json.loads(x) for x in (out / "batches.jsonl").read_text().splitlines()]
    assert sorted(i["batch"] for i in lines) == [0, 1, 1, 2]


def test_bench_campaign_only_bad_out_is_one_line(tmp_path, capsys):
    from geosmc import cli

    (tmp_path / "f").write_text("a file")
    rc = cli.main(["bench", "--campaign-only", "--quick", "--out", str(tmp_path / "f" / "b")])
    err = capsys.readouterr().err
    assert rc == 2 and len(err.strip().splitlines()) == 1 and "--out: cannot create" in err, err


def test_the_printed_dashboard_address_is_checked():
    """A scheduler without a dashboard (``dask scheduler --no-dashboard`` still announces an HTTP port, without
    /status behind it) is said so, instead of printing a dead link; a served page is printed as is, checked with a
    HEAD request without opening the page itself; an unreachable one is printed with the reason."""
    import http.server
    import socket
    import threading
    from types import SimpleNamespace

    from geosmc.campaign.engine import _dashboard

    opened = []

    class Handler(http.server.BaseHTTPRequestHandler):
        """Like Dask's HTTP server: the dashboard's page has no HEAD method (405), a missing page is a 404."""

        def do_HEAD(self):
            opened.append(("HEAD", self.path))
            self.send_response(405 if self.path == "/status" else 404)
            self.end_headers()

        def do_GET(self):
            opened.append(("GET", self.path))
            self.send_response(200)
            self.end_headers()

        def log_message(self, *a):
            pass

    server = http.server.HTTPServer(("127.0.0.1", 0), Handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        base = f"http://127.0.0.1:{server.server_port}"
        assert _dashboard(SimpleNamespace(dashboard_link=base + "/status")) == base + "/status"
        text = _dashboard(SimpleNamespace(dashboard_link=base + "/gone"))
        assert text.startswith("(none: ") and "not served" in text and "no dashboard" in text, text
        assert {m for m, _ in opened} == {"HEAD"}  # never a GET: it would start a dashboard session
    finally:
        server.shutdown()
        server.server_close()
    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    text = _dashboard(SimpleNamespace(dashboard_link=f"http://127.0.0.1:{port}/status"))
    assert text.startswith(f"http://127.0.0.1:{port}/status (not reachable from here: ") and "refused" in text, text
    assert _dashboard(SimpleNamespace(dashboard_link="")).startswith("(none: install bokeh")
