"""Campaigns: the [campaign] table, sampling against the measures it claims (Haar on SO(3), uniform ball/box),
and 20-run campaigns on a two-worker LocalCluster: identical rows for 1 and 2 workers and for a plain in-process
loop, resume without losing or repeating a run, an FMU error in a run recorded as failed (the campaign goes on)."""
import json
import math

import numpy as np
import pytest
from fmpy import read_model_description

from geosmc.campaign import read_runs, run_campaign
from geosmc.campaign.report import haar_angle_cdf, wilson, write_report
from geosmc.campaign.running import run_batch, settle_time
from geosmc.campaign.sampling import sample
from geosmc.scenarios.outdir import OutputError
from geosmc.spec import SpecError, load_spec

SHORT = ["run.t_end=300.0"]  # 3000 steps: fast, and far enough into the slew for nonzero metrics


# --------------------------------------------------------------------------------------------------- the table
@pytest.mark.parametrize("name,overrides,message", [
    ("spacecraft_almost_global", ["campaign.attitud=uniform"], "campaign.attitud: unknown key"),
    ("spacecraft_almost_global", ["campaign.attitude=random"], "campaign.attitude: must be one of"),
    ("spacecraft_almost_global", ["campaign.Omega0_max=-1.0"], "campaign.Omega0_max: must be ≥ 0"),
    ("spacecraft_almost_global", ["campaign.J_dispersion=1.0"], "campaign.J_dispersion: must be < 1"),
    ("spacecraft_almost_global", ["campaign.lambda=[0.02, 0.01]"], "campaign.lambda: lo must be ≤ hi"),
    ("spacecraft_almost_global", ["campaign.k_s=[0.0, 0.01]"], "campaign.k_s[1]: must be > 0"),
    ("spacecraft_almost_global", ["campaign.k_s=[0.01]"], "campaign.k_s: expected [] (not sampled) or [lo, hi]"),
    ("unicycle_grid", ["campaign.k_b=[1.5, 20.0]"], "campaign.k_b[1]: must be > 2"),
    ("unicycle_grid", ["campaign.center=[0.0, 0.0]"], "campaign.center: applies only with campaign.region"),
    ("unicycle_grid", ["campaign.Omega0_max=0.1"], "campaign.Omega0_max: unknown key for system.kind = 'unicycle'"),
    ("unicycle", ["campaign.region=disc", "campaign.x0=[0.0, 1.0]"], "campaign.x0: applies only with"),
    # the robustness inputs of the spacecraft plant
    ("spacecraft_robust", ["plant.friction_coulomb=[-1e-3, 0.0, 0.0]"], "plant.friction_coulomb[1]: must be ≥ 0"),
    ("spacecraft_robust", ["plant.orbit_rate=2.0"], "plant.orbit_rate: must be ≤ 1"),
    ("spacecraft_robust", ["plant.tau_dist=[1e-3, 0.0]"], "plant.tau_dist: expected an array of shape [3]"),
    ("spacecraft_robust", ["plant.attitude_noise=-1e-5"], "plant.attitude_noise: must be ≥ 0"),
    ("spacecraft_robust", ["plant.noise_seed=2147483648"], "plant.noise_seed: must be ≤ 2147483647"),
    ("spacecraft_robust", ["plant.noise_seed=1.5"], "plant.noise_seed: must be an integer"),
    ("spacecraft_robust", ["controller.J=[[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]]"],
     "controller.J: must be positive definite"),
])
def test_campaign_table_errors_name_the_key(name, overrides, message):
    with pytest.raises(SpecError) as exc:
        load_spec(name, overrides)
    assert str(exc.value).startswith(message), str(exc.value)


def test_campaign_table_is_optional_and_round_trips(tmp_path):
    assert load_spec("unicycle")["campaign"] == {}
    assert "[campaign]" not in load_spec("unicycle").to_toml()
    s = load_spec("unicycle_grid", ["campaign.region=disc", "campaign.radius=2.0"])
    p = tmp_path / "s.toml"
    p.write_text(s.to_toml())
    assert load_spec(p).data == s.data


# --------------------------------------------------------------------------------------------------- sampling
def test_uniform_attitudes_follow_the_haar_measure():
    """ϑ of a Haar-uniform rotation has CDF (ϑ − sin ϑ)/π (density (1 − cos ϑ)/π) and E[R] = 0: KS distance and
    mean entries against those closed forms (a uniform-angle or uniform-Euler sampler fails both by far)."""
    from geosmc.lie import SO3

    spec = load_spec("spacecraft_almost_global")
    n = 4000
    th, Rs = np.empty(n), np.empty((n, 3, 3))
    for i in range(n):
        s = sample(spec.data, 7, i)
        th[i] = s.inputs["initial_angle"]
        Rs[i] = SO3.from_quaternion(s.data["initial"]["q0"])
    th.sort()
    cdf = haar_angle_cdf(th)
    ks = max(np.max(np.arange(1, n + 1) / n - cdf), np.max(cdf - np.arange(n) / n))
    assert ks < 1.95 / math.sqrt(n)  # 0.1 % level
    assert np.max(np.abs(Rs.mean(axis=0))) < 5 * math.sqrt(1 / 3 / n)  # each entry has variance 1/3
    assert np.mean(th > np.deg2rad(170)) > 0.05  # attitudes near π are sampled (Haar: 11 %)


def test_rates_uniform_in_the_ball_and_streams_paired():
    spec = load_spec("spacecraft_almost_global", ["campaign.Omega0_max=0.02"])
    r = np.array([np.linalg.norm(sample(spec.data, 3, i).data["initial"]["Omega0"]) for i in range(4000)])
    assert r.max() <= 0.02
    assert abs(np.mean(r <= 0.01) - 1 / 8) < 4 * math.sqrt(1 / 8 * 7 / 8 / 4000)  # volume ratio (1/2)³
    # another sampled quantity does not move the attitudes of the same seed (paired campaigns)
    other = load_spec("spacecraft_almost_global", ["campaign.J_dispersion=0.1", "campaign.lambda=[0.005, 0.02]"])
    for i in range(5):
        assert sample(other.data, 3, i).data["initial"]["q0"] == sample(spec.data, 3, i).data["initial"]["q0"]
        assert sample(other.data, 3, i).inputs != sample(spec.data, 3, i).inputs


def test_a_samples_overrides_reproduce_its_run_tables(tmp_path):
    """The `geosmc simulate DIR/spec.toml --set ...` printed for a run loads to exactly the run's tables."""
    for name, extra in (("spacecraft_almost_global", ["campaign.J_dispersion=0.2", "campaign.k_s=[0.01, 0.03]"]),
                        ("unicycle_grid", ["campaign.plant_dispersion=0.1"]),
                        ("unicycle_grid", ["controller.kind=smooth_smc"]),  # a kind without k_b, k_1, k_2
                        ("spacecraft_robust", []),  # controller.J (mismatch) and a per-run noise_seed
                        ("unicycle_robust", [])):  # the unicycle's per-run noise_seed
        spec = load_spec(name, extra)
        p = tmp_path / f"{name}.toml"
        p.write_text(spec.to_toml())
        for i in range(5):
            s = sample(spec.data, 11, i)
            again = load_spec(p, s.overrides)
            for t in ("plant", "controller", "reference", "initial", "run"):
                assert again[t] == s.data[t], (name, i, t)


def test_wilson_interval_closed_forms():
    z = 1.959963984540054
    assert wilson(10, 10)[0] == pytest.approx(10 / (10 + z * z), rel=1e-12)  # k = n: n / (n + z²)
    assert wilson(0, 10)[1] == pytest.approx(z * z / (10 + z * z), rel=1e-12)
    lo, hi = wilson(50, 100)
    assert (lo + hi) / 2 == pytest.approx(0.5, abs=1e-15) and hi - lo < 2 * z * 0.05


def test_settle_time_is_the_last_crossing():
    t = np.arange(6.0)
    assert settle_time(t, np.array([1, 0.1, 1e-4, 2e-3, 1e-4, 1e-5]), 1e-3) == 4.0
    assert settle_time(t, np.full(6, 1e-4), 1e-3) == 0.0
    assert math.isnan(settle_time(t, np.array([1, 1e-4, 1e-4, 1e-4, 1e-4, 2e-3]), 1e-3))


# ---------------------------------------------------------------------------------------------- on Dask
@pytest.fixture(scope="module")
def clusters():
    from distributed import Client

    from geosmc.campaign.engine import local_cluster

    made = {}

    def get(n):  # one cluster of n workers per module (the engine's embedded cluster)
        if n not in made:
            c = local_cluster(n)
            made[n] = (Client(c), c)
        return made[n][0]

    yield get
    for cl, c in made.values():
        cl.close()
        c.close()


def _rows(out):
    return read_runs(out)


def _same(a, b):
    assert list(a) == list(b)
    for k in a:
        if a[k].dtype.kind == "f":
            assert np.array_equal(a[k], b[k], equal_nan=True), k  # bitwise, NaN where NaN
        else:
            assert (a[k] == b[k]).all(), k


def test_twenty_runs_reproducible_resumable_on_dask(tmp_path, clusters, fmu_dir):
    spec = load_spec("spacecraft_almost_global", SHORT)
    two = clusters(2)
    a = tmp_path / "a"
    res = run_campaign(spec, 20, a, seed=5, batch_size=4, fmu_dir=fmu_dir, progress=False, client=two, log=None)
    assert res["ran"] == 20 and res["workers"] == 2
    rows = _rows(a)
    assert list(rows["sample"]) == list(range(20)) and not rows["failed"].any()
    assert np.all(rows["peak_tau"] > 0) and np.all(rows["final_pose_error"] < rows["initial_angle"])
    # each worker process loaded each FMU set once, whatever the number of its batches
    info = [json.loads(l) for l in (a / "batches.jsonl").read_text().splitlines()]
    assert len(info) == 5 and {i["fmu_loads"] for i in info} == {1}
    assert len({i["pid"] for i in info}) == 2
    # the workers' malloc settings are on (geosmc.campaign.malloc), and a worker's batches after its first take no
    # fresh pages (the first loads the FMUs)
    from geosmc.campaign.malloc import glibc_version

    assert {i["malloc_tuned"] for i in info} == {glibc_version() is not None}
    if glibc_version():
        later = [i for k, i in enumerate(info) if any(j["pid"] == i["pid"] for j in info[:k])]
        assert later and all(i["minflt"] / i["runs"] < 5 for i in later), [(i["minflt"], i["runs"]) for i in info]
    # 1 worker, other batches: identical rows; and a plain loop in this process
    one = clusters(1)
    b = tmp_path / "b"
    run_campaign(spec, 20, b, seed=5, batch_size=7, fmu_dir=fmu_dir, progress=False, client=one, log=None)
    _same(rows, _rows(b))
    plain = run_batch(spec.data, 5, range(20), str(fmu_dir))
    for k in rows:
        col = np.array([r[k] for r in plain])
        assert np.array_equal(rows[k], col, equal_nan=True) if col.dtype.kind == "f" else (rows[k] == col).all(), k
    # another seed gives other attitudes
    assert not np.array_equal(rows["q0_0"], np.array([sample(spec.data, 6, i).inputs["q0_0"] for i in range(20)]))

    # interrupted: two finished batches lost, a half-written temporary file left behind -> --resume redoes
    # exactly those 8 runs, keeps the other files untouched, and the rows are the same
    (a / "runs" / "part-000001.parquet").unlink()
    (a / "runs" / "part-000003.parquet").unlink()
    (a / "runs" / ".part-000003.xyz.tmp").write_bytes(b"PAR1 half")
    kept = {p.name: p.stat().st_mtime_ns for p in (a / "runs").glob("part-*.parquet")}
    res = run_campaign(spec, 20, a, seed=5, fmu_dir=fmu_dir, progress=False, client=two, log=None, resume=True)
    assert (res["ran"], res["skipped"]) == (8, 12)
    assert {p.name: p.stat().st_mtime_ns for p in (a / "runs").glob("part-*.parquet") if p.name in kept} == kept
    _same(rows, _rows(a))
    # a resume of another campaign, or a second campaign into the folder, is refused naming what differs
    with pytest.raises(OutputError, match="seed differs"):
        run_campaign(spec, 20, a, seed=6, fmu_dir=fmu_dir, progress=False, client=two, log=None, resume=True)
    with pytest.raises(OutputError, match="--resume"):
        run_campaign(spec, 20, a, seed=5, fmu_dir=fmu_dir, progress=False, client=two, log=None)
    s = write_report(a)
    assert s["runs"] == 20 and s["failed"] == 0 and s["converged"] == int(rows["converged"].sum())
    assert (a / "campaign.html").read_text().count("data:image/png;base64,") == 2
    assert s["not_converged"] and s["not_converged"][0]["rerun"].startswith(f"geosmc simulate {a}/spec.toml")


def test_an_fmu_error_in_a_run_is_a_failed_row(tmp_path, clusters, fmu_dir):
    """Initial rates beyond the plant FMU's documented range of Omega0 (its modelDescription's max) make those
    runs' FMU refuse to initialize: exactly those rows are failed with the FMU's reason, the others ran."""
    md = read_model_description(str(fmu_dir / "Spacecraft3RW.fmu"))
    om_max = max(float(v.max) for v in md.modelVariables if v.name.startswith("Omega0["))
    # 10 steps of 0.1 µs: Ω h ≤ 0.13, a valid (accurate) run for every rate inside the range
    spec = load_spec("spacecraft_almost_global", ["run.t_end=1e-6", "run.h=1e-7", "run.h_int=1e-7",
                                                  f"campaign.Omega0_max={1.3 * om_max!r}"])
    out = tmp_path / "f"
    res = run_campaign(spec, 20, out, seed=1, batch_size=5, fmu_dir=fmu_dir, progress=False, client=clusters(2),
                       log=None)
    assert res["ran"] == 20
    rows = _rows(out)
    beyond = np.max(np.abs(np.column_stack([rows[f"Omega0_{j}"] for j in range(3)])), axis=1) > om_max
    assert 0 < beyond.sum() < 20
    assert (rows["failed"] == beyond).all()
    assert all("Omega0" in r for r in rows["failure"][beyond]) and all(r == "" for r in rows["failure"][~beyond])
    assert np.isnan(rows["peak_tau"][beyond]).all() and np.isfinite(rows["peak_tau"][~beyond]).all()
    s = write_report(out)
    assert s["failed"] == int(beyond.sum()) and len(s["not_converged"]) >= s["failed"]


@pytest.mark.parametrize("argv,message", [
    (["unicycle", "--samples", "5"], "spec 'unicycle' has no [campaign] table"),
    (["unicycle_grid", "--samples", "0"], "--samples: must be ≥ 1, got 0"),
    (["unicycle_grid", "--samples", "5", "--workers", "0"], "--workers: must be ≥ 1"),
    (["unicycle_grid", "--samples", "5", "--set", "run.backend=python"], "run.backend: campaigns run on the FMU"),
    (["unicycle_grid", "--samples", "5", "--set", "campaign.radius=-1.0"], "campaign.radius: must be ≥ 0"),
])
def test_cli_campaign_errors_are_one_line(tmp_path, capsys, argv, message):
    from geosmc import cli

    rc = cli.main(["campaign", *argv, "--out", str(tmp_path / "c")])
    err = capsys.readouterr().err
    assert rc == 2 and len(err.strip().splitlines()) == 1 and message in err, err
    assert not (tmp_path / "c").exists()
