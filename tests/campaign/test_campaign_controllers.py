"""Campaigns over several controllers (--controllers) and sampled disturbance magnitudes.

Expected values come from an independent path: each campaign row against the same run done by geosmc compare's FMU
backend (its own wiring of the controller, plant and reference FMUs, its own gain computation) with the row's
sampled inputs, the metrics recomputed here with numpy from that run's records; the summary's quantiles, Wilson
intervals and paired counts against numpy on the rows; the sampled disturbances against the measures they claim."""
import json
import math

import numpy as np
import pytest

from geosmc.campaign import read_runs, run_campaign
from geosmc.campaign import controllers as ctl
from geosmc.campaign.report import wilson, write_report
from geosmc.campaign.report_controllers import QUANTILES, metric_labels
from geosmc.campaign.running import run_batch, run_sample
from geosmc.campaign.sampling import sample
from geosmc.compare.fmu_backend import run_fmu
from geosmc.compare.metrics import settling_time
from geosmc.compare.scenario import build_scenario, gains_dict, make_controllers
from geosmc.cosim.master import group_series
from geosmc.spec import SpecError, load_spec

CASES = {  # spec, overrides (short runs that still settle to 1e-3 for most samples), controllers
    "spacecraft": ("spacecraft_almost_global", ["run.t_end=1200.0"], ["geometric", "mrp_pd", "mrp_pid", "quaternion_smc"]),
    "unicycle": ("unicycle_grid", ["run.t_end=12.0"], ["geometric_smc", "kanayama", "samson"]),
}
N = 6
SEED = 3


@pytest.fixture(scope="module")
def client():
    from distributed import Client, LocalCluster

    c = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0", silence_logs=40)
    cl = Client(c)
    yield cl
    cl.close()
    c.close()


def _direct(data: dict, name: str, fmu_dir) -> dict:
    """The metrics of the run of controller ``name`` on the run tables ``data`` done by geosmc compare's FMU backend,
    computed here from its full record (t_0 … t_n, every step)."""
    sc = build_scenario(data)
    if sc.kind == "spacecraft" and data["controller"].get("J"):
        raise AssertionError("nominal plants only")
    law = make_controllers(sc, [name])[name]
    f = run_fmu(sc, law, sc.t_end, fmu_dir)
    g = {inst: group_series({k[len(inst) + 1:]: v for k, v in f["series"].items() if k.startswith(inst + ".")})
         for inst in {k.split(".", 1)[0] for k in f["series"]}}
    c = g[f["controller_fmu"]]
    n = len(f["t"])
    t = np.append(f["t"], f["t"][-1] + sc.h)
    tau = np.asarray(c["tau"], float).reshape(n + 1, -1)
    if sc.kind == "spacecraft":
        R = g["Spacecraft3RW"]["R"].reshape(-1, 3, 3)
        Rd = g["AttitudeReference"]["R_d"].reshape(-1, 3, 3)
        err = np.linalg.norm(np.eye(3) - np.einsum("nji,njk->nik", Rd, R), axis=(1, 2))
        wheel = g["Spacecraft3RW"]["phi_dot"]
    else:
        err = np.asarray(c["pose_error_fro"], float)
        wheel = g["Unicycle"]["sigma_dot"]
    assert np.array_equal(err[:n], f["err"])  # compare's own error series, and one more record at t_end
    tn = np.linalg.norm(tau, axis=1)
    return {"final_pose_error": err[-1], "peak_tau": np.max(tn), "tau_sq_integral": np.sum(tn[:-1] ** 2) * sc.h,
            "peak_wheel_speed": np.max(np.abs(wheel)), "t_settle_1e-3": settling_time(t, err, 1e-3),
            "t_settle_1e-6": settling_time(t, err, 1e-6), "gains": gains_dict(law)}


@pytest.mark.parametrize("kind", list(CASES))
def test_campaign_over_controllers_is_paired_and_equals_compare(tmp_path, client, fmu_dir, kind):
    name, sets, listed = CASES[kind]
    spec = load_spec(name, sets)
    names = ctl.resolve(kind, listed)
    out = tmp_path / "c"
    res = run_campaign(spec, N, out, seed=SEED, batch_size=2, fmu_dir=fmu_dir, progress=False, client=client,
                       log=None, controllers=listed)
    assert (res["ran"], res["skipped"]) == (N, 0)
    rows = read_runs(out)
    # one row per (sample, controller), sample-major in the listed order
    assert list(zip(rows["sample"], rows["controller"])) == [(i, c) for i in range(N) for c in names]
    assert not rows["failed"].any()
    # paired: every sampled input is the same for all controllers of a sample, and what the plain sampler gives
    inputs = list(sample(spec.data, SEED, 0).inputs)
    for i in range(N):
        m = rows["sample"] == i
        s = sample(spec.data, SEED, i)
        for k in inputs:
            assert (rows[k][m] == s.inputs[k]).all(), (i, k)
        assert set(rows["overrides"][m]) == {"\n".join(s.overrides)}
    # each row = the same run done by compare's FMU backend with the row's inputs
    manifest = json.loads((out / "campaign.json").read_text())
    for j in range(len(rows["sample"])):
        s = sample(spec.data, SEED, int(rows["sample"][j]))
        d = _direct(s.data, str(rows["controller"][j]), fmu_dir)
        for k in ("final_pose_error", "peak_tau", "peak_wheel_speed"):
            assert rows[k][j] == d[k], (j, k)  # the same FMUs, parameters and records: bitwise
        assert rows["tau_sq_integral"][j] == pytest.approx(d["tau_sq_integral"], rel=1e-12)
        for k in ("t_settle_1e-3", "t_settle_1e-6"):
            assert (math.isnan(rows[k][j]) and math.isnan(d[k])) or rows[k][j] == pytest.approx(d[k], abs=1e-9), k
        assert json.loads(rows["gains"][j]) == json.loads(json.dumps(d["gains"], default=list))
    assert np.isfinite(rows["t_settle_1e-3"]).sum() >= N  # the metrics compared are not all NaN
    # the gains recorded in the manifest are compare's on the spec itself
    sc = build_scenario(spec.data)
    laws = make_controllers(sc, names)
    for c in names:
        assert manifest["gains"][c] == json.loads(json.dumps(gains_dict(laws[c]), default=list))
    # each worker process loaded each controller's FMUs once, whatever the number of its batches: the count of
    # loads (cumulative per process, the module's cluster ran other campaigns before) is the same after every
    # batch of a process
    info = [json.loads(x) for x in (out / "batches.jsonl").read_text().splitlines()]
    assert len(info) == 3 and len({i["pid"] for i in info}) == 2
    for pid in {i["pid"] for i in info}:
        assert len({i["fmu_loads"] for i in info if i["pid"] == pid}) == 1
    assert min(i["fmu_loads"] for i in info) >= len(names)
    # the same rows from a plain loop in this process (whatever the workers)
    plain = ctl.run_batch(spec.data, SEED, range(N), str(fmu_dir), names)
    for k in rows:
        col = np.array([r[k] for r in plain])
        assert np.array_equal(rows[k], col, equal_nan=True) if col.dtype.kind == "f" else (rows[k] == col).all(), k
    # the geometric rows are the rows of a campaign without --controllers (plus two columns)
    own = run_batch(spec.data, SEED, range(N), str(fmu_dir))
    assert "controller" not in own[0]
    geo = [r for r in plain if r["controller"] == "geometric_smc"]
    for a, b in zip(own, geo):
        assert list(a) == [k for k in b if k not in ("controller", "gains")]
        assert all(a[k] == b[k] or (a[k] != a[k] and b[k] != b[k]) for k in a)

    # resume: two lost batches (4 samples × 3 controllers) are run again, nothing else
    (out / "runs" / "part-000000.parquet").unlink()
    (out / "runs" / "part-000002.parquet").unlink()
    res = run_campaign(spec, N, out, seed=SEED, fmu_dir=fmu_dir, progress=False, client=client, log=None,
                       resume=True, controllers=listed)
    assert (res["ran"], res["skipped"]) == (4, 2)
    again = read_runs(out)
    for k in rows:
        assert np.array_equal(rows[k], again[k], equal_nan=True) if rows[k].dtype.kind == "f" else \
            (rows[k] == again[k]).all(), k
    with pytest.raises(Exception, match="controllers differs"):
        run_campaign(spec, N, out, seed=SEED, fmu_dir=fmu_dir, progress=False, client=client, log=None,
                     resume=True, controllers=names[:2])

    # the report: per controller the converged fraction with its Wilson interval, the quantiles (numpy's), and
    # the paired winners counted here
    s = write_report(out)
    assert s["controllers"] == names and s["complete"] and s["runs"] == N * len(names)
    ok = ~rows["failed"]
    for c in names:
        b = s["by_controller"][c]
        m = rows["controller"] == c
        k = int(rows["converged"][m].sum())
        assert (b["runs"], b["converged"]) == (N, k) and b["converged_ci95_wilson"] == list(wilson(k, N))
        for metric in metric_labels(kind):
            x = rows[metric][m & ok].astype(float)
            x = x[np.isfinite(x)]
            q = b["metrics"][metric]
            assert q["n"] == x.size and q["not_finite"] == int((m & ok).sum()) - x.size
            if x.size:
                assert [q[n] for n, _ in QUANTILES] == list(np.quantile(x, [p for _, p in QUANTILES])), metric
    for metric in ("t_settle_1e-3", "tau_sq_integral"):
        v = np.array([[rows[metric][(rows["sample"] == i) & (rows["controller"] == c)][0] for c in names]
                      for i in range(N)])
        v = np.where(np.isfinite(v), v, np.inf)
        first = {c: 0 for c in names}
        for r in v:
            if np.isfinite(r.min()) and (r == r.min()).sum() == 1:
                first[names[int(np.argmin(r))]] += 1
        assert s["paired"][metric]["first"] == first, metric
    assert (out / "campaign.html").read_text().count("data:image/png;base64,") == 2
    summary = json.loads((out / "summary.json").read_text())
    assert summary["gains"] == manifest["gains"]
    base = next(c for c in names if c != "geometric_smc")
    case = summary["by_controller"][base]["detail"]["slowest"][0]
    assert case["rerun"].startswith(f"geosmc compare {out}/spec.toml --backend fmu --controllers {base} ")


def test_controllers_names_and_errors(tmp_path, capsys):
    assert ctl.resolve("spacecraft", "geometric,mrp_pd") == ["geometric_smc", "mrp_pd"]
    for names, msg in (("geometric,kanayama", "--controllers: kanayama not available for spacecraft"),
                       ("mrp_pd,mrp_pd", "--controllers: a controller is listed twice"),
                       (",", "--controllers: empty list")):
        with pytest.raises(ValueError) as exc:
            ctl.resolve("spacecraft", names)
        assert str(exc.value).startswith(msg), str(exc.value)
    from geosmc import cli

    for argv, msg in ((["unicycle_grid", "--controllers", "geometric,mrp_pd"], "--controllers: mrp_pd not available"),
                      (["unicycle_grid", "--controllers", "kanayama", "--set", "controller.kind=smooth_smc"],
                       "--controllers: needs controller.kind = \"geometric_smc\"")):
        rc = cli.main(["campaign", *argv, "--samples", "2", "--out", str(tmp_path / "c")])
        err = capsys.readouterr().err
        assert rc == 2 and len(err.strip().splitlines()) == 1 and msg in err, err
        assert not (tmp_path / "c").exists()


def test_baselines_get_the_controllers_model_of_the_plant(fmu_dir):
    """With a dispersed plant inertia the baseline's gains and its FMU's J are the nominal J (controller.J), as for
    the geometric law; the plant FMU gets the sample's J — the same parameters as the geometric run's."""
    spec = load_spec("spacecraft_almost_global", ["campaign.J_dispersion=0.2", "run.t_end=10.0"])
    s = sample(spec.data, 1, 0)
    nominal = spec["plant"]["J"]
    assert s.data["plant"]["J"] != nominal and s.data["controller"]["J"] == nominal
    P, _ = ctl.parameters(s.data, "mrp_pd")
    assert np.array_equal(P["SpacecraftMRPFeedback.J"], np.asarray(nominal).reshape(9))
    assert np.array_equal(P["Spacecraft3RW.J"], np.asarray(s.data["plant"]["J"]).reshape(9))
    law = make_controllers(build_scenario(spec.data), ["mrp_pd"])["mrp_pd"]
    assert P["SpacecraftMRPFeedback.K"] == law.gains.K  # the nominal spec's gains
    assert not any(k.startswith("SpacecraftSMC.") for k in P)


def test_unicycle_robust_baselines_run_with_the_sensor_and_the_wheel_limit(fmu_dir):
    """unicycle_robust with a baseline: the PoseSensor FMU in its loop (as in the geometric law's) and the plant's
    wheel torque limit, which the baseline does not know; its torques per step are the Python twin's (geosmc compare's
    robust case: PoseSensorNoise and wheel_torque_limit) and its recorded error is the TRUE pose's."""
    from geosmc.compare import run_one

    spec = load_spec("unicycle_robust", ["run.t_end=1.0"])
    s = sample(spec.data, 1, 0)
    sc = build_scenario(s.data)
    for name in ("kanayama", "samson"):
        P, sensor = ctl.parameters(s.data, name)
        assert sensor and P["Unicycle.tau_max"] == 0.5 and P[f"{ctl.BASELINE_FMUS[name]}.tau_max"] == 0.0
        f = ctl.run_baseline(s.data, name, str(fmu_dir))
        py = run_one(sc.robust(), make_controllers(sc, [name])[name])
        n = len(py["steps"]["t"])
        tau = np.asarray(f["tau"]).reshape(-1, 2)[:n]
        assert np.max(np.abs(tau - py["steps"]["tau"])) <= 1e-11 * np.max(np.abs(tau)), name
        assert np.max(np.abs(np.asarray(f["pose_error_fro"])[:n] - py["steps"]["err"])) <= 1e-11, name


# ------------------------------------------------------------------------------------ sampled disturbances
DIST = ["campaign.tau_dist_max=2e-4", "campaign.tau_dist_amp_max=3e-4", "campaign.friction_coulomb=[1e-4, 6e-4]"]


def test_sampled_disturbances_follow_their_measures_and_keep_the_other_streams():
    spec = load_spec("spacecraft_robust", DIST)
    n = 3000
    S = [sample(spec.data, 4, i) for i in range(n)]
    d = np.array([s.data["plant"]["tau_dist"] for s in S])
    a = np.array([s.data["plant"]["tau_dist_amp"] for s in S])
    f = np.array([s.data["plant"]["friction_coulomb"] for s in S])
    r = np.linalg.norm(d, axis=1)
    assert r.max() <= 2e-4 and abs(np.mean(r <= 1e-4) - 1 / 8) < 4 * math.sqrt(1 / 8 * 7 / 8 / n)  # ball volume
    assert np.max(np.abs(d.mean(axis=0))) < 4 * 2e-4 / math.sqrt(5 * n)  # isotropic: each component has var r²/5
    assert a.min() >= 0 and a.max() <= 3e-4 and np.allclose(a.mean(axis=0), 1.5e-4, atol=4 * 3e-4 / math.sqrt(12 * n))
    assert f.min() >= 1e-4 and f.max() <= 6e-4
    assert np.allclose(f.mean(axis=0), 3.5e-4, atol=4 * 5e-4 / math.sqrt(12 * n))  # U[lo, hi]: sd (hi − lo)/√12
    assert abs(np.corrcoef(f[:, 0], f[:, 1])[0, 1]) < 4 / math.sqrt(n)  # the wheels independently
    for j in range(3):  # recorded as input columns
        assert [s.inputs[f"tau_dist_{j}"] for s in S[:5]] == list(d[:5, j])
        assert [s.inputs[f"friction_coulomb_{j}"] for s in S[:5]] == list(f[:5, j])
    # every other quantity of a sample is the same as without the disturbance keys (own streams)
    base = load_spec("spacecraft_robust")
    for i in range(20):
        s0 = sample(base.data, 4, i)
        assert {k: v for k, v in S[i].inputs.items() if k in s0.inputs} == s0.inputs
        assert not any(k.startswith(("tau_dist", "friction")) for k in s0.inputs)  # off: no new columns


def test_sampled_disturbances_reproduce_with_the_printed_overrides(tmp_path, fmu_dir):
    from geosmc.spec.run import simulate_spec

    spec = load_spec("spacecraft_robust", DIST + ["run.t_end=60.0", "campaign.tau_dist_max=0.05"])
    p = tmp_path / "s.toml"
    p.write_text(spec.to_toml())
    for i in range(4):
        s = sample(spec.data, 9, i)
        again = load_spec(p, s.overrides)
        for t in ("plant", "controller", "reference", "initial", "run"):
            assert again[t] == s.data[t], (i, t)
    # the campaign's run of a sample = geosmc simulate with its overrides (the sampled torque reaches the FMU:
    # 0.05 N m moves the result far beyond rounding)
    s = sample(spec.data, 9, 0)
    row = run_sample(spec.data, s, str(fmu_dir))
    res = simulate_spec(load_spec(p, s.overrides), fmu_dir=fmu_dir)
    assert row["final_pose_error"] == res["pose_error_fro"][-1]
    calm = run_sample(spec.data, sample(load_spec(p, ["campaign.tau_dist_max=0.0"]).data, 9, 0), str(fmu_dir))
    assert abs(calm["final_pose_error"] - row["final_pose_error"]) > 1e-6


@pytest.mark.parametrize("overrides,message", [
    (["campaign.tau_dist_max=-1e-4"], "campaign.tau_dist_max: must be ≥ 0"),
    (["campaign.tau_dist_amp_max=-1e-4"], "campaign.tau_dist_amp_max: must be ≥ 0"),
    (["campaign.friction_coulomb=[-1e-4, 1e-4]"], "campaign.friction_coulomb[1]: must be ≥ 0"),
    (["campaign.friction_coulomb=[2e-4, 1e-4]"], "campaign.friction_coulomb: lo must be ≤ hi"),
    (["campaign.tau_dist_amp_max=1e-4", "plant.tau_dist_freq=[0.0, 0.0, 0.0]"],
     "campaign.tau_dist_amp_max: samples amplitudes"),
])
def test_disturbance_keys_errors_name_the_key(overrides, message):
    with pytest.raises(SpecError) as exc:
        load_spec("spacecraft_robust", overrides)
    assert str(exc.value).startswith(message), str(exc.value)
    with pytest.raises(SpecError, match="campaign.tau_dist_max: unknown key"):
        load_spec("unicycle_grid", ["campaign.tau_dist_max=1e-4"])


def test_a_failing_run_is_a_failed_row_for_every_controller_and_the_next_runs_reproduce(fmu_dir):
    """Initial rates beyond Spacecraft3RW's range of Omega0: those samples' runs fail for every controller (the
    plant FMU refuses to initialize) and are rows; the other samples' rows equal those of a loop that never met a
    failure (a baseline's co-simulation in the error state is loaded again, not reused)."""
    from fmpy import read_model_description

    from geosmc.campaign.engine import _failed_row

    md = read_model_description(str(fmu_dir / "Spacecraft3RW.fmu"))
    om_max = max(float(v.max) for v in md.modelVariables if v.name.startswith("Omega0["))
    spec = load_spec("spacecraft_almost_global", ["run.t_end=1e-6", "run.h=1e-7", "run.h_int=1e-7",
                                                  f"campaign.Omega0_max={1.3 * om_max!r}"])
    names = ["geometric_smc", "mrp_pd", "quaternion_smc"]
    rows = ctl.run_batch(spec.data, 1, range(12), str(fmu_dir), names)
    beyond = [max(abs(sample(spec.data, 1, i).inputs[f"Omega0_{j}"]) for j in range(3)) > om_max for i in range(12)]
    assert 0 < sum(beyond) < 12
    for r in rows:
        assert r["failed"] == beyond[r["sample"]], r["sample"]
        assert ("Omega0" in r["failure"]) == r["failed"]
    good = [i for i in range(12) if not beyond[i]]
    fresh = ctl.run_batch(spec.data, 1, good, str(fmu_dir), names)
    assert [r for r in rows if not r["failed"]] == fresh
    # a run whose worker died has the same columns (the engine's row for it)
    dead = _failed_row(spec.data, 1, 0, RuntimeError("worker died"), "mrp_pd")
    assert list(dead) == list(rows[1]) and dead["controller"] == "mrp_pd" and dead["failed"]
