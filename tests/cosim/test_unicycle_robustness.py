"""Robustness inputs of the unicycle (issue 10): the Unicycle plant's wheel torque limit ``tau_max`` and the
PoseSensor FMU's seeded pose noise, FMU (FMI 2.0 and 3.0) against the Python twin, plus what the math says.

Expected values come from the equations, not from the code under test: σ̈ = 𝕄̄⁻¹ clip(τ, ±τ_max) with
𝕄̄ = J_σ I₂ + 𝔸ᵀ diag(μ, μ, J_R) 𝔸 (Section 5.2, eq. DynRM), written out below; with τ held over a step (ZOH) σ̈ is
constant, so σ̇ is exactly linear over the step and the applied torque is 𝕄̄ Δσ̇ / h (RK4 is exact there); the pose
noise is N(0, σ²) per axis, independent between axes and steps.
"""
import math

import numpy as np
import pytest
from test_back_to_back import ME

from geosmc.campaign.running import metrics, run_batch
from geosmc.campaign.sampling import sample
from geosmc.cosim import CoSimulation, FMUError
from geosmc.cosim.scenarios import unicycle_cosim, unicycle_fmu
from geosmc.scenarios.twins import unicycle_python
from geosmc.spec import SpecError, load_spec, simulate_spec
from geosmc.systems.noise import counter_normals
from geosmc.systems.unicycle import TABLE1, PoseSensorNoise

RTOL = 1e-9
VERSIONS = ["fmi2", "fmi3"]
KW = dict(t_end=5.0, h=1e-3)
N_STEPS = 5000
TAU_MAX = 0.1     # N m per wheel; the paper's start commands up to ~0.75 N m in the first second
SENSOR = {"seed": 1234, "sigma_p": 0.005, "sigma_theta": 0.01}   # m, rad


def folder(fmu_dir, version):
    return fmu_dir if version == "fmi2" else fmu_dir / "fmi3"


def mbar(mu, J_R, J_sigma, rho, d):
    """𝕄̄ = J_σ I + μ a₁a₁ᵀ + J_R a₃a₃ᵀ, a₁ = −ρ/2 (1, 1), a₃ = ρ/(2d) (−1, 1) (the columns of 𝔸ᵀ)."""
    a1 = -0.5 * rho * np.array([1.0, 1.0])
    a3 = 0.5 * rho / d * np.array([-1.0, 1.0])
    return J_sigma * np.eye(2) + mu * np.outer(a1, a1) + J_R * np.outer(a3, a3)


def rel(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-12))


def wrap(a):
    return np.arctan2(np.sin(a), np.cos(a))


# ------------------------------------------------------------------------------------------- torque limit
def test_unicycle_derivatives_with_torque_limit(fmu_dir):
    rng = np.random.default_rng(21)
    tmax = 0.3
    me = ME(fmu_dir / "Unicycle.fmu", dict(TABLE1, tau_max=tmax))
    M = mbar(**TABLE1)
    worst, clipped = 0.0, 0
    try:
        for _ in range(500):
            sd = rng.uniform(-50, 50, 2)
            tau = rng.uniform(-3 * tmax, 3 * tmax, 2)
            d = me.derivatives({"x": 0.1, "y": -0.2, "theta": rng.uniform(-5, 5), "sigma": rng.uniform(-9, 9, 2),
                                "sigma_dot": sd}, {"tau": tau})
            applied = np.array([min(max(t, -tmax), tmax) for t in tau])
            clipped += int(np.any(applied != tau))
            assert np.array_equal(me.inst.get("tau_applied"), applied)
            worst = max(worst, rel([d["sigma_dot[1]"], d["sigma_dot[2]"]], np.linalg.solve(M, applied)))
    finally:
        me.close()
    assert worst < RTOL and clipped > 300  # most draws are beyond the limit on at least one wheel


@pytest.mark.parametrize("version", VERSIONS)
def test_closed_loop_with_torque_limit_matches_python(fmu_dir, version):
    f = unicycle_fmu(fmu_dir=folder(fmu_dir, version), n_out=None, tau_max=TAU_MAX, **KW)
    p = unicycle_python(n_out=N_STEPS + 1, tau_max=TAU_MAX, **KW)
    off = unicycle_fmu(fmu_dir=folder(fmu_dir, version), n_out=None, **KW)
    errs = {k: rel(f[k], p[k]) for k in ("x", "y", "theta", "sigma_dot", "tau", "pose_error_fro", "varsigma_norm",
                                         "W")}
    print(version, "FMU vs Python with tau_max (rel):", errs)
    assert max(errs.values()) < RTOL, errs
    assert rel(off["sigma_dot"], f["sigma_dot"]) > 0.1  # the limit acts


def test_torque_limit_binds_and_saturation_time(fmu_dir):
    """The applied torque, recovered from the wheel rates as 𝕄̄ Δσ̇/h, is the command clipped to ±τ_max: its peak is
    τ_max while the command exceeds it; the campaign's saturation_time is the time it spends there."""
    h = KW["h"]
    f = unicycle_fmu(fmu_dir=fmu_dir, n_out=None, tau_max=TAU_MAX, **KW)
    cmd = f["tau"][:-1]
    applied = (mbar(**TABLE1) @ np.diff(f["sigma_dot"], axis=0).T).T / h
    assert np.max(np.abs(cmd)) > 3 * TAU_MAX
    assert abs(np.max(np.abs(applied)) - TAU_MAX) < 1e-8 * TAU_MAX
    assert np.max(np.abs(applied - np.clip(cmd, -TAU_MAX, TAU_MAX))) < 1e-8 * TAU_MAX
    at_limit = np.any(np.abs(applied) > TAU_MAX * (1 - 1e-8), axis=1)
    data = {"plant": {"tau_max": TAU_MAX}, "campaign": {"converged_tol": 1e-3}}
    m = metrics("unicycle", data, f)
    assert 0 < m["saturation_time"] < KW["t_end"]
    assert m["saturation_time"] == pytest.approx(h * np.count_nonzero(at_limit), rel=1e-12)
    assert metrics("unicycle", {"plant": {"tau_max": 0.0}, "campaign": {"converged_tol": 1e-3}},
                   f)["saturation_time"] == 0.0


@pytest.mark.parametrize("version", VERSIONS)
def test_limits_that_never_bind_leave_the_paper_run_bitwise(fmu_dir, version):
    d = folder(fmu_dir, version)
    off = unicycle_fmu(fmu_dir=d, n_out=None, **KW)
    peak = float(np.max(np.abs(off["tau"])))
    high = unicycle_fmu(fmu_dir=d, n_out=None, tau_max=2 * peak, sensor={"seed": 9}, **KW)  # zero noise
    for k in off.series:
        if k != "pose_error_fro":
            assert np.array_equal(off[k], high[k]), k
    # through a sensor the controller's error is pose_error_fro_measured, and pose_error_fro is the closed form
    # sqrt(8 sin²(e_θ/2) + ‖p − p_d‖²) of the true poses: the same numbers to rounding at zero noise
    assert np.array_equal(high["pose_error_fro_measured"], off["pose_error_fro"])
    assert np.max(np.abs(high["pose_error_fro"] - off["pose_error_fro"]) / off["pose_error_fro"]) < 1e-12


# -------------------------------------------------------------------------------------------- pose noise
@pytest.mark.parametrize("version", VERSIONS)
def test_closed_loop_with_pose_noise_matches_python(fmu_dir, version):
    """Plant → PoseSensor FMU → controller against the Python loop measuring through PoseSensorNoise (the same
    counter-based generator), with and without the torque limit."""
    for tau_max in (0.0, TAU_MAX):
        f = unicycle_fmu(fmu_dir=folder(fmu_dir, version), n_out=None, sensor=SENSOR, tau_max=tau_max, **KW)
        p = unicycle_python(n_out=N_STEPS + 1, sensor=SENSOR, tau_max=tau_max, **KW)
        errs = {k: rel(f[k], p[k]) for k in ("x", "y", "theta", "sigma_dot", "tau", "varsigma_norm", "W",
                                             "pose_error_fro", "pose_error_fro_measured", "x_meas", "y_meas")}
        errs["theta_meas"] = float(np.max(np.abs(wrap(f["theta_meas"] - p["theta_meas"]))))
        print(version, tau_max, "FMU vs Python with pose noise (rel):", errs)
        assert max(errs.values()) < RTOL, errs
    off = unicycle_fmu(fmu_dir=folder(fmu_dir, version), n_out=None, **KW)
    assert rel(off["tau"], f["tau"]) > 1e-2  # the noise acts
    # the true pose error is ‖I − G_d⁻¹G‖_F of the plant's pose, not the controller's (measured) one
    assert rel(f["pose_error_fro"], f["pose_error_fro_measured"]) > 1e-3


def test_pose_noise_in_the_loop_has_the_requested_statistics(fmu_dir):
    """measured − true over the 5000 steps of a closed-loop run: mean 0 and standard deviation σ per axis within 4
    standard errors (σ/√m for the mean, σ√(1/(2m)) for the standard deviation), no lag-1 correlation."""
    f = unicycle_fmu(fmu_dir=fmu_dir, n_out=None, sensor=SENSOR, **KW)
    e = np.column_stack([(f["x_meas"] - f["x"]) / SENSOR["sigma_p"], (f["y_meas"] - f["y"]) / SENSOR["sigma_p"],
                         (f["theta_meas"] - f["theta_unwrapped"]) / SENSOR["sigma_theta"]])
    m = len(e)
    assert m == N_STEPS + 1
    assert np.max(np.abs(e.mean(axis=0))) < 4 / math.sqrt(m)
    assert np.max(np.abs(e.std(axis=0) - 1)) < 4 * math.sqrt(1 / (2 * m))
    C = np.corrcoef(np.column_stack([e[1:], e[:-1]]).T)
    assert np.max(np.abs(C - np.eye(6))) < 4 / math.sqrt(m)


@pytest.mark.parametrize("version", VERSIONS)
def test_pose_sensor_alone_is_seeded_reproducible_and_shares_the_attitude_sensors_generator(fmu_dir, version):
    """With x = y = θ = 0 (its start values) the PoseSensor outputs pure noise σ n; the same seed repeats it after a
    reset, another seed does not; n is the Python generator's, and the AttitudeSensor's first three normals of the
    same (seed, k) (one generator, common/noise.h): log(R_meas)/σ_R there."""
    from geosmc.lie import SO3

    d, h, n = folder(fmu_dir, version), 1e-3, 4000
    par = {"S.seed": 77, "S.sigma_p": 2e-3, "S.sigma_theta": 3e-4, "S.h": h}
    with CoSimulation({"S": str(d / "PoseSensor.fmu")}, [], parameters=par) as sim:
        a = sim.run(n * h, h)
        b = sim.run(n * h, h)  # after the reset
        c = sim.run(n * h, h, parameters={"S.seed": 78})
    z = np.column_stack([a.series["S.x_meas"] / 2e-3, a.series["S.y_meas"] / 2e-3, a.series["S.theta_meas"] / 3e-4])
    m = len(z)
    assert np.max(np.abs(z.mean(axis=0))) < 4 / np.sqrt(m)
    assert np.max(np.abs(z.var(axis=0) - 1)) < 4 * np.sqrt(2 / m)
    C = np.corrcoef(np.column_stack([z[1:], z[:-1]]).T)
    assert np.max(np.abs(C - np.eye(6))) < 4 / np.sqrt(m)
    assert all(np.array_equal(a.series[k], b.series[k]) for k in a.series)
    assert not np.array_equal(a.series["S.x_meas"], c.series["S.x_meas"])
    py = PoseSensorNoise(77, 2e-3, 3e-4, h)
    for k in (0, 1, 17, 2500, m - 1):
        meas = np.array([a.series[f"S.{v}_meas"][k] for v in ("x", "y", "theta")])
        assert np.max(np.abs(np.array(py.measure(a.t[k], 0.0, 0.0, 0.0)) - meas) / [2e-3, 2e-3, 3e-4]) < 1e-14
        assert np.max(np.abs(counter_normals(77, a.t[k], h, 3) - z[k])) < 1e-14
    with CoSimulation({"S": str(d / "AttitudeSensor.fmu")}, [],
                      parameters={"S.seed": 77, "S.sigma_R": 1e-3, "S.h": h}) as sim:
        att = sim.run(200 * h, h)
    R = np.column_stack([att.series[f"S.R_meas[{i},{j}]"] for i in (1, 2, 3) for j in (1, 2, 3)]).reshape(-1, 3, 3)
    w = np.array([SO3.log(r) for r in R]) / 1e-3
    assert np.max(np.abs(w - z[:201])) < 1e-9


def test_fmi2_and_fmi3_noisy_loops_are_bitwise_equal(fmu_dir):
    a = unicycle_fmu(fmu_dir=fmu_dir, n_out=None, sensor=SENSOR, tau_max=TAU_MAX, t_end=1.0, h=1e-3)
    b = unicycle_fmu(fmu_dir=fmu_dir / "fmi3", n_out=None, sensor=SENSOR, tau_max=TAU_MAX, t_end=1.0, h=1e-3)
    for k in a.series:
        assert np.array_equal(a[k], b[k]), k


def test_reused_noisy_loop_reproduces_seeds(fmu_dir):
    with unicycle_cosim(fmu_dir, sensor=True) as sim:
        a = unicycle_fmu(sim=sim, n_out=None, sensor=SENSOR, t_end=1.0, h=1e-3)
        b = unicycle_fmu(sim=sim, n_out=None, sensor=dict(SENSOR, seed=4321), t_end=1.0, h=1e-3)
        c = unicycle_fmu(sim=sim, n_out=None, sensor=SENSOR, t_end=1.0, h=1e-3)
    fresh = unicycle_fmu(fmu_dir=fmu_dir, n_out=None, sensor=SENSOR, t_end=1.0, h=1e-3)
    for k in a.series:
        assert np.array_equal(a[k], c[k]) and np.array_equal(a[k], fresh[k]), k
    assert not np.array_equal(a["tau"], b["tau"])


# ---------------------------------------------------------------------------------------- spec and errors
@pytest.mark.parametrize("override,key", [
    ("plant.tau_max=-0.1", "plant.tau_max:"),
    ("plant.tau_max=nan", "plant.tau_max:"),
    ("plant.pose_noise=-1e-3", "plant.pose_noise:"),
    ("plant.pose_noise=inf", "plant.pose_noise:"),
    ("plant.heading_noise=-0.01", "plant.heading_noise:"),
    ("plant.heading_noise=11.0", "plant.heading_noise:"),
    ("plant.noise_seed=-1", "plant.noise_seed:"),
    ("plant.noise_seed=2147483648", "plant.noise_seed:"),
    ("plant.noise_seed=1.5", "plant.noise_seed:"),
    ("plant.noise_seed=true", "plant.noise_seed:"),
    ("plant.tau_max=\"0.1\"", "plant.tau_max:"),
])
def test_spec_errors_name_the_key(override, key):
    with pytest.raises(SpecError) as e:
        load_spec("unicycle", [override])
    assert str(e.value).startswith(key), str(e.value)


def test_spec_keys_reach_both_backends(fmu_dir):
    """plant.tau_max, pose_noise, heading_noise, noise_seed through simulate_spec: the FMU and Python backends agree;
    the controller's model parameters stay the physical five."""
    over = ["run.t_end=2.0", "plant.tau_max=0.1", "plant.pose_noise=0.004", "plant.heading_noise=0.02",
            "plant.noise_seed=99"]
    f = simulate_spec("unicycle", "fmu", fmu_dir=fmu_dir, overrides=over, n_out=None)
    p = simulate_spec("unicycle", "python", overrides=over, n_out=2001)
    assert f.meta["sensor"] == {"seed": 99, "sigma_p": 0.004, "sigma_theta": 0.02} and f.meta["tau_max"] == 0.1
    assert "PoseSensor" in f.meta["fmi_versions"] and f.meta["parameters"]["Unicycle.tau_max"] == 0.1
    assert not any(k.startswith("UnicycleSMC.") and k.split(".")[1] in ("tau_max", "pose_noise", "noise_seed")
                   for k in f.meta["parameters"])
    for k in ("x", "y", "sigma_dot", "tau", "pose_error_fro"):
        assert rel(f[k], p[k]) < RTOL, k
    plain = simulate_spec("unicycle", "fmu", fmu_dir=fmu_dir, overrides=["run.t_end=2.0"], n_out=None)
    assert "PoseSensor" not in plain.meta["fmi_versions"] and "Unicycle.tau_max" not in plain.meta["parameters"]


@pytest.mark.parametrize("model,params,name", [
    ("Unicycle", {"tau_max": -0.5}, "tau_max"),
    ("PoseSensor", {"sigma_p": -1e-3}, "sigma_p"),
    ("PoseSensor", {"sigma_theta": -1e-3}, "sigma_theta"),
    ("PoseSensor", {"h": 0.0}, "h"),
    ("PoseSensor", {"seed": -3}, "seed"),
    ("PoseSensor", {"x": math.nan, "sigma_p": 1e-3}, "non-finite value (NaN) for variable x"),
    ("PoseSensor", {"theta": math.inf}, "variable theta"),
])
@pytest.mark.parametrize("version", VERSIONS)
def test_fmu_rejects_bad_parameters_with_a_message(fmu_dir, version, model, params, name):
    sim = CoSimulation({"M": str(folder(fmu_dir, version) / f"{model}.fmu")}, [],
                       parameters={f"M.{k}": v for k, v in params.items()})
    with pytest.raises(FMUError) as e:
        sim.run(0.01, 1e-3)
    assert name in str(e.value), str(e.value)


def test_python_side_rejects_bad_values():
    from geosmc.systems.unicycle import wheel_torque_limit

    for make, name in ((lambda: wheel_torque_limit(-0.1), "tau_max"), (lambda: unicycle_python(tau_max=-1.0), "tau_max"),
                       (lambda: PoseSensorNoise(1, sigma_p=-1e-3), "sigma_p"),
                       (lambda: PoseSensorNoise(1, sigma_theta=math.nan), "sigma_theta"),
                       (lambda: PoseSensorNoise(1, h=0.0), "h"), (lambda: PoseSensorNoise(-1), "seed"),
                       (lambda: PoseSensorNoise(2**31), "seed"), (lambda: PoseSensorNoise(1.5), "seed")):
        with pytest.raises(ValueError) as e:
            make()
        assert str(e.value).startswith(name + ":"), str(e.value)


# ------------------------------------------------------------------------------------------------ campaign
def test_campaign_gives_each_noisy_run_its_own_seed_and_runs_the_sensor_loop(fmu_dir):
    spec = load_spec("unicycle_grid", ["run.t_end=1.0", "plant.pose_noise=0.01", "plant.tau_max=0.1"])
    seeds = [sample(spec.data, 3, i).inputs["noise_seed"] for i in range(50)]
    assert len(set(seeds)) == 50 and seeds == [sample(spec.data, 3, i).inputs["noise_seed"] for i in range(50)]
    assert all(0 <= s <= 2**31 - 1 for s in seeds)
    assert "noise_seed" not in sample(load_spec("unicycle_grid").data, 3, 0).inputs  # no noise: no seed column
    robust, grid = load_spec("unicycle_robust"), load_spec("unicycle_grid")
    for i in range(20):  # the built-in robust campaign is paired with unicycle_grid: same seed, same initial poses
        a, b = sample(robust.data, 5, i), sample(grid.data, 5, i)
        assert a.data["initial"] == b.data["initial"] and "noise_seed" in a.inputs
    rows = run_batch(spec.data, 3, range(2), str(fmu_dir))
    for i, row in enumerate(rows):
        assert not row["failed"], row["failure"]
        s = sample(spec.data, 3, i)
        assert f"plant.noise_seed={s.inputs['noise_seed']}" in row["overrides"].split("\n")
        # the row is the run `geosmc simulate` repeats from its overrides (true pose error, PoseSensor in the loop)
        again = simulate_spec(load_spec("unicycle_grid", ["run.t_end=1.0", "plant.pose_noise=0.01",
                                                          "plant.tau_max=0.1", *s.overrides]), "fmu",
                              fmu_dir=fmu_dir, n_out=None)
        assert row["final_pose_error"] == float(again["pose_error_fro"][-1])
        assert row["saturation_time"] > 0


# ----------------------------------------------------------------------------------------------------- CLI
def test_cli_needs_the_pose_sensor_only_when_a_noise_is_on(fmu_dir, tmp_path, capsys):
    """A folder without PoseSensor.fmu runs the noise-free spec and refuses a noisy one in one stderr line (exit 2)
    before any run; a bad robustness key is one line too."""
    import shutil

    from geosmc import cli

    d = tmp_path / "fmus"
    d.mkdir()
    for m in ("Lemniscate", "UnicycleSMC", "Unicycle"):
        shutil.copy(fmu_dir / f"{m}.fmu", d / f"{m}.fmu")
    base = ["simulate", "unicycle", "--fmu-dir", str(d), "--set", "run.t_end=0.5"]
    assert cli.main(base + ["--set", "plant.tau_max=0.2", "--out", str(tmp_path / "a")]) == 0
    capsys.readouterr()
    for extra, what in ((["--set", "plant.heading_noise=0.01"], "PoseSensor.fmu: FMU not found"),
                        (["--set", "plant.pose_noise=-1"], "plant.pose_noise: must be ≥ 0")):
        rc = cli.main(base + extra + ["--out", str(tmp_path / "b")])
        err = capsys.readouterr().err.strip().splitlines()
        assert rc == 2 and len(err) == 1 and err[0].startswith("geosmc: error: ") and what in err[0], err
        assert not (tmp_path / "b").exists()


def test_ssp_export_carries_the_torque_limit_and_refuses_a_noisy_loop(fmu_dir):
    from geosmc.fmus.ssp import loop_of

    loop = loop_of(load_spec("unicycle", ["plant.tau_max=0.25"]), fmu_dir)
    assert loop.parameters["plant"]["tau_max"] == 0.25 and "tau_max" not in loop.parameters["controller"]
    assert "tau_max" not in loop_of(load_spec("unicycle"), fmu_dir).parameters["plant"]  # off: the FMU's start 0
    for over, key in (("plant.heading_noise=0.01", "plant.heading_noise:"), ("plant.pose_noise=0.01", "plant.pose_noise:")):
        with pytest.raises(SpecError) as e:
            loop_of(load_spec("unicycle", [over]), fmu_dir)
        assert str(e.value).startswith(key)
