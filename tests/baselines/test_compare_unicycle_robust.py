"""geosmc compare on the unicycle with its robustness inputs (the plant's wheel torque limit plant.tau_max and the
PoseSensor's pose noise): which inputs make the robust case, FMU vs Python back-to-back for every unicycle controller
in it, the nominal rows untouched, the applied torque against the limit recovered from the physics, and the true
pose error in the metrics under noise.

Expected values from the equations: σ̈ = 𝕄̄⁻¹ τ_applied (Section 5.2, eq. DynRM) with 𝕄̄ = J_σ I₂ + 𝔸ᵀ diag(μ, μ,
J_R) 𝔸 constant; τ held over a step (ZOH) makes σ̇ exactly linear over it, so τ_applied,k = 𝕄̄ (σ̇_{k+1} − σ̇_k)/h;
‖I − G_d⁻¹G‖_F² = 8 sin²((θ − θ_d)/2) + ‖p − p_d‖² of the true poses."""
import os

import numpy as np
import pytest

from geosmc.compare import build_scenario, compare, make_controllers, run_one
from geosmc.compare.run import StepLog, run_one_fmu
from geosmc.lie import SE2
from geosmc.spec import load_spec
from geosmc.systems.unicycle import TABLE1

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
FMU_DIR = os.path.join(ROOT, "build", "fmus")
NEEDED = ["UnicycleSMC", "UnicycleKanayama", "UnicycleSamson", "Unicycle", "Lemniscate", "PoseSensor"]
UNICYCLE = ("geometric_smc", "kanayama", "samson")
TAU_MAX = 0.5  # N m per wheel; the paper's start commands up to ~0.75 N m (geometric SMC) in the first second
ROBUST = [f"plant.tau_max={TAU_MAX}", "plant.pose_noise=1e-4", "plant.heading_noise=1e-3", "plant.noise_seed=11"]


def mbar(mu, J_R, J_sigma, rho, d):
    """𝕄̄ = J_σ I + μ a₁a₁ᵀ + J_R a₃a₃ᵀ, a₁ = −ρ/2 (1, 1), a₃ = ρ/(2d) (−1, 1) (the columns of 𝔸ᵀ)."""
    a1 = -0.5 * rho * np.array([1.0, 1.0])
    a3 = 0.5 * rho / d * np.array([-1.0, 1.0])
    return J_sigma * np.eye(2) + mu * np.outer(a1, a1) + J_R * np.outer(a3, a3)


def closed_form_error(x, y, theta, x_d, y_d, theta_d):
    e = np.asarray(theta) - np.asarray(theta_d)
    return np.sqrt(8.0 * np.sin(0.5 * e) ** 2 + (np.asarray(x) - x_d) ** 2 + (np.asarray(y) - y_d) ** 2)


def test_the_wheel_torque_limit_and_the_sensor_are_the_unicycles_robustness_inputs():
    """plant.tau_max of the unicycle is a limit of the plant the controllers do not know: a robustness input (robust
    case only), the controllers built without a limit; the spacecraft's plant.tau_max, which its controllers know
    and saturate at, stays in both cases and is no robustness input."""
    sc = build_scenario(load_spec("unicycle", ROBUST))
    assert sc.robustness == {"tau_max": TAU_MAX, "sensor": {"seed": 11, "sigma_p": 1e-4, "sigma_theta": 1e-3}}
    assert sc.tau_max == 0.0 and sc.actuator() is None and sc.torque_limit() == 0.0
    assert sc.robust().torque_limit() == TAU_MAX
    for law in make_controllers(sc).values():
        assert law.gains.tau_max == 0.0
    only = build_scenario(load_spec("unicycle", [f"plant.tau_max={TAU_MAX}"]))
    assert only.robustness == {"tau_max": TAU_MAX}
    assert build_scenario("unicycle").robustness == {}
    sp = build_scenario(load_spec("spacecraft_slew", ["plant.tau_max=0.1"]))
    assert sp.robustness == {} and sp.tau_max == 0.1
    assert all(law.gains.tau_max == 0.1 for law in make_controllers(sp).values())


def test_robust_case_fmu_vs_python_every_unicycle_controller(fmu_dir):
    """Per step, the commanded torques and the true errors of the FMU loop (controller FMU + PoseSensor FMU + the
    Unicycle with its tau_max) equal the Python loop's (PoseSensorNoise, wheel_torque_limit) to rounding, for every
    controller; the noise acts (the law's measured error is not the true one) and the limit binds."""
    sc = build_scenario(load_spec("unicycle", ROBUST))
    rob = sc.robust()
    rob.t_end = 1.0
    laws = make_controllers(sc, UNICYCLE)
    for name, law in laws.items():
        logged = StepLog(law)
        py, fm = run_one(rob, logged), run_one_fmu(rob, law, fmu_dir=fmu_dir)
        tp, tf = py["steps"]["tau"], fm["steps"]["tau"]
        assert tp.shape == tf.shape == (1000, 2)
        assert np.max(np.abs(tf - tp)) <= 1e-11 * np.max(np.abs(tp)), name
        assert np.max(np.abs(fm["steps"]["err"] - py["steps"]["err"])) <= 1e-11, name
        measured = np.array(logged.err[:1000])  # what the law saw: the measured pose's error
        assert np.median(np.abs(measured - py["steps"]["err"])) > 1e-5, name
        assert np.max(np.abs(tp)) > TAU_MAX, name  # the command exceeds the wheel limit: it binds
        for k in ("peak_tau_Nm", "time_in_saturation_s", "final_pose_error", "integral_tau2_N2m2s"):
            assert fm["metrics"][k] == pytest.approx(py["metrics"][k], rel=1e-10, abs=1e-15), (name, k)


@pytest.mark.parametrize("backend", ["python", "fmu"])
def test_nominal_unicycle_rows_do_not_see_the_robustness_inputs(backend, fmu_dir):
    """The nominal rows of the unicycle spec with plant.tau_max and the pose noise on are bitwise the rows of the
    spec without them; the robust rows differ."""
    both = compare(load_spec("unicycle", ROBUST), UNICYCLE, t_end=2.0, backend=backend, fmu_dir=fmu_dir)["rows"]
    ref = compare("unicycle", UNICYCLE, t_end=2.0, backend=backend, fmu_dir=fmu_dir)["rows"]
    assert [r["case"] for r in both] == ["nominal"] * 3 + ["robust"] * 3
    assert [r["case"] for r in ref] == ["nominal"] * 3
    for a, b in zip(both[:3], ref):  # repr: exact for floats, and NaN (never settles in 2 s) equals NaN
        assert {k: repr(v) for k, v in a.items() if k != "wall_time_s"} == {k: repr(v) for k, v in b.items()
                                                                            if k != "wall_time_s"}
        assert b["time_in_saturation_s"] == 0.0  # nominal: no limit at all
    for a, b in zip(both[3:], ref):
        assert a["controller"] == b["controller"] and a["gains"] == b["gains"]  # the same laws, not retuned
        assert a["peak_tau_Nm"] < b["peak_tau_Nm"] and a["final_pose_error"] != b["final_pose_error"]


@pytest.mark.parametrize("backend", ["python", "fmu"])
def test_robust_rows_applied_torque_within_the_limit_from_the_physics(backend, fmu_dir):
    """The applied torque recovered from the plant's wheel rates, 𝕄̄ Δσ̇/h, never exceeds tau_max and reaches it;
    the rows' peak ‖τ‖ is its peak, and time_in_saturation is h times the steps at the limit (> 0)."""
    spec = load_spec("unicycle", [f"plant.tau_max={TAU_MAX}", "run.n_out=2001"])
    sc = build_scenario(spec)
    rob = sc.robust()
    rob.t_end = 2.0
    h = rob.h
    M = mbar(**TABLE1)
    for name, law in make_controllers(sc, UNICYCLE).items():
        r = run_one(rob, law) if backend == "python" else run_one_fmu(rob, law, fmu_dir=fmu_dir)
        res = r["result"]
        assert res.t.size >= 2000 and np.allclose(np.diff(res.t), h)  # every step recorded
        applied = (M @ np.diff(np.asarray(res["sigma_dot"])[:2001], axis=0).T).T / h  # steps 0 … 1999
        cmd = r["steps"]["tau"]
        assert np.max(np.abs(cmd)) > 1.2 * TAU_MAX, name
        assert np.max(np.abs(applied)) <= TAU_MAX * (1 + 1e-8), name
        assert np.max(np.abs(applied)) >= TAU_MAX * (1 - 1e-8), name
        m = r["metrics"]
        assert m["peak_tau_Nm"] == pytest.approx(np.max(np.linalg.norm(applied, axis=1)), rel=1e-8), name
        at_limit = np.any(np.abs(applied) > TAU_MAX * (1 - 1e-8), axis=1)
        assert m["time_in_saturation_s"] > 0.0
        assert m["time_in_saturation_s"] == pytest.approx(h * np.count_nonzero(at_limit), rel=1e-12), name


@pytest.mark.parametrize("backend", ["python", "fmu"])
def test_pose_noise_metrics_use_the_true_error(backend, fmu_dir):
    """Only pose noise, starting on the reference (the lemniscate's pose at t = 0: (a_x, 0, π/2)): the true error
    is 0 at t = 0 while the measured one is ~ σ; every step's error is the closed form of the TRUE poses."""
    spec = load_spec("unicycle", ["plant.pose_noise=1e-3", "plant.heading_noise=1e-2", "initial.x0=0.8",
                                  "initial.y0=0.0", f"initial.theta0={np.pi / 2!r}", "run.n_out=501"])
    sc = build_scenario(spec)
    assert set(sc.robustness) == {"sensor"}
    rob = sc.robust()
    rob.t_end = 0.5
    law = make_controllers(sc, ["kanayama"])["kanayama"]
    logged = StepLog(law)
    r = run_one(rob, logged) if backend == "python" else run_one_fmu(rob, law, fmu_dir=fmu_dir)
    err = r["steps"]["err"]
    assert err[0] < 1e-15
    if backend == "python":  # the poses of every step (Python records the plant's outputs)
        assert logged.err[0] > 1e-4  # what the law measured at t = 0: ~ √(2σ_p² + 2σ_θ²)
        res = r["result"]
        ref = np.array([SE2.to_pose(sc.reference(t).g_d) for t in res.t[:500]])
        e = closed_form_error(res["x"][:500], res["y"][:500], res["theta"][:500], *ref.T)
        assert np.max(np.abs(err - e)) < 1e-12
