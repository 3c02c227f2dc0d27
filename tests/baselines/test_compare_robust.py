"""geosmc compare with the spec's robustness inputs: the robust rows against the closed-form static errors of each law
under a constant body torque, FMU vs Python back-to-back for every controller in the robust case (disturbances,
gravity gradient, friction, sensor noise through the AttitudeSensor FMU, controller.J mismatch), the nominal rows
untouched by the robustness inputs, the outputs (case column, compare.json, compare.html), and compare reading the
spec exactly as geosmc simulate does."""
import copy
import csv
import json
import os

import numpy as np
import pytest

from geosmc.compare import build_scenario, compare, make_controllers, run_one
from geosmc.compare.run import run_one_fmu
from geosmc.lie import SO3
from geosmc.spec import SpecError, load_spec

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
FMU_DIR = os.path.join(ROOT, "build", "fmus")
NEEDED = ["SpacecraftMRPFeedback", "SpacecraftQuaternionSMC", "SpacecraftSMC", "Spacecraft3RW", "AttitudeReference",
          "AttitudeSensor"]


OFF = ["plant.tau_dist_amp=[0.0, 0.0, 0.0]", "plant.orbit_rate=0.0", "plant.friction_coulomb=[0.0, 0.0, 0.0]",
       "plant.friction_viscous=[0.0, 0.0, 0.0]", "plant.attitude_noise=0.0", "plant.rate_noise=0.0"]
D = np.array([2e-3, -1e-3, 1.5e-3])  # N m, constant body torque
J = np.diag([900.0, 800.0, 600.0])  # kg m², the built-in hub inertia
SPACECRAFT = ("geometric_smc", "mrp_pd", "quaternion_smc")  # the laws whose static errors are derived here
JPHI = np.diag([0.0796] * 3)  # kg m², wheel spin inertias


def _static_error(controller, gains):
    """The attitude error x = log(R_dᵀR)^∨ (rad) at which each law's closed loop rests under a constant body torque d
    with Ω = Ω_d = 0, the reference at rest (derived from each law and the plant's body equation
    J Ω̇ = −Ω × p − τ + d: at rest the wheel torque must be τ = d; no law has integral action).

    geometric SMC (Thm 3.3, ς = ṙ + w, w = −A⁻¹(λx + I⁻¹p), ξ_u = x, dV = (sin(ϑ/2)/ϑ)x): at rest ς = −λA⁻¹x and
      τ = 𝕄(k_s λA⁻¹x) + Aᵀ dV = d; with A = (J + J_φ)⁻¹J_φ and 𝕄 = (J⁻¹ + J_φ⁻¹)⁻¹, A𝕄⁻¹ = J⁻¹:
      λk_s x + (sin(ϑ/2)/ϑ) J⁻¹J_φ(J + J_φ)⁻¹ x = J⁻¹d   (solved by fixed point in ϑ = |x|).
    MRP PD (Schaub & Junkins, τ = −L_r, L_r = −Kσ at rest): Kσ = d, ϑ = 4 arctan|σ|.
    quaternion SMC (Crassidis & Markley, τ = J G sat(s/ε) at rest, s = k q₁:₃ inside the layer): q₁:₃ = εJ⁻¹d/(Gk),
      ϑ = 2 arcsin|q₁:₃|."""
    if controller == "geometric_smc":
        rhs = np.linalg.solve(J, D)
        x = rhs / (gains["lambda"] * gains["k_s"])
        for _ in range(20):
            th = np.linalg.norm(x)
            x = np.linalg.solve(gains["lambda"] * gains["k_s"] * np.eye(3)
                                + np.sin(th / 2) / th * np.linalg.solve(J, JPHI) @ np.linalg.inv(J + JPHI), rhs)
        return x
    if controller == "mrp_pd":
        sig = D / gains["K"]
        return sig / np.linalg.norm(sig) * 4.0 * np.arctan(np.linalg.norm(sig))
    q = gains["epsilon"] * np.linalg.solve(J, D) / (gains["G"] * gains["k"])
    return q / np.linalg.norm(q) * 2.0 * np.arcsin(np.linalg.norm(q))


@pytest.fixture(scope="module")
def constant_torque_spec():
    """spacecraft_robust (hold at the identity, starting there) with only the constant torque d on; λ = 0.1,
    k_s = 0.2 1/s so that 300 s is 30 time constants of the slowest pole (−λ for every controller)."""
    return load_spec("spacecraft_robust", OFF + ["plant.tau_dist=[2e-3, -1e-3, 1.5e-3]", "controller.lambda=0.1",
                                                 "controller.k_s=0.2", "run.h=0.5", "run.h_int=0.5",
                                                 "run.t_end=300.0"])


@pytest.mark.parametrize("backend", ["python", "fmu"])
def test_robust_rows_rest_at_the_static_error_of_each_law(constant_torque_spec, backend, fmu_dir):
    out = compare(constant_torque_spec, SPACECRAFT, backend=backend, fmu_dir=fmu_dir)
    rows = {(r["controller"], r["case"]): r for r in out["rows"]}
    assert sorted(rows) == sorted((c, k) for c in ("geometric_smc", "mrp_pd", "quaternion_smc")
                                  for k in ("nominal", "robust"))
    for name in ("geometric_smc", "mrp_pd", "quaternion_smc"):
        # nominal: at the reference from the start, nothing pushes: the error stays exactly zero
        assert rows[name, "nominal"]["final_pose_error"] == 0.0
        x = _static_error(name, json.loads(rows[name, "robust"]["gains"]))
        th = np.linalg.norm(x)
        assert 1e-4 < th < 1e-2  # a real offset, small enough not to saturate (|τ| = |d| ≪ τ_max)
        # ‖I − R_e‖_F = 2√2 sin(ϑ/2)
        assert rows[name, "robust"]["final_pose_error"] == pytest.approx(2 * np.sqrt(2) * np.sin(th / 2), rel=1e-9)
        if backend == "python":  # per body axis, from the plant's final attitude (R_d = I)
            R = out["robust_runs"][name]["result"]["R"][-1].reshape(3, 3)
            np.testing.assert_allclose(SO3.log(R), x, rtol=1e-9)
    # without integral action the offsets of the three laws agree on the axis of largest inertia to the matching rule
    geo = _static_error("geometric_smc", json.loads(rows["geometric_smc", "robust"]["gains"]))
    mrp = _static_error("mrp_pd", json.loads(rows["mrp_pd", "robust"]["gains"]))
    assert mrp[0] == pytest.approx(geo[0], rel=1e-3)


def _robust_spec():
    """Every spacecraft robustness input on: spacecraft_robust's disturbances, gravity gradient, friction and sensor
    noise, a controller.J mismatch, from a 30° initial error with a body rate."""
    return load_spec("spacecraft_robust", ["controller.J=[[950.0, 0, 0], [0, 760.0, 0], [0, 0, 630.0]]",
                                           "initial.rotvec0=[0.3, -0.2, 0.4]", "initial.Omega0=[0.001, 0.0, -0.002]",
                                           "plant.noise_seed=7"])


def test_robust_case_fmu_vs_python_every_controller(fmu_dir):
    """Per step, the commanded torques and the true errors of the FMU loop (controller FMU + AttitudeSensor FMU +
    Spacecraft3RW with its environment parameters) equal the Python loop's (SpacecraftEnvironment,
    AttitudeSensorNoise, plant ≠ model) to rounding, for every controller."""
    sc = build_scenario(_robust_spec())
    assert set(sc.robustness) == {"environment", "sensor", "J_model"}
    rob = sc.robust()
    assert rob.plant is not None and np.allclose(rob.system.J, np.diag([950.0, 760.0, 630.0]))
    laws = make_controllers(rob.design(), SPACECRAFT)
    rob.t_end = 20.0
    for name, law in laws.items():
        assert law.system is rob.system  # tuned on the model
        py, fm = run_one(rob, law), run_one_fmu(rob, law, fmu_dir=fmu_dir)
        tp, tf = py["steps"]["tau"], fm["steps"]["tau"]
        assert tp.shape == tf.shape == (200, 3)
        assert np.max(np.abs(tf - tp)) <= 1e-11 * np.max(np.abs(tp)), name
        assert np.max(np.abs(fm["steps"]["err"] - py["steps"]["err"])) <= 1e-11, name
        # the noise is on: the law's measured error differs from the true one the metrics use
        assert py["metrics"]["final_pose_error"] == pytest.approx(fm["metrics"]["final_pose_error"], rel=1e-10)


def test_sensor_noise_metrics_use_the_true_error():
    """With only sensor noise, from rest at the reference: the law reacts to noise, so the true error grows from 0,
    and it is not the law's own (measured) error, which is ≈ √2 σ_R √3 from the first step on."""
    spec = load_spec("spacecraft_robust", OFF[:4] + ["plant.tau_dist=[0.0, 0.0, 0.0]", "plant.attitude_noise=1e-3",
                                                     "run.t_end=5.0"])
    sc = build_scenario(spec)
    assert set(sc.robustness) == {"sensor"}
    rob = sc.robust()
    law = make_controllers(rob, ["geometric_smc"])["geometric_smc"]
    r = run_one(rob, law)
    assert r["steps"]["err"][0] == 0.0  # the true attitude is R_d at t = 0
    assert 0.0 < r["metrics"]["final_pose_error"] < 1e-4  # the plant barely moves in 5 s
    # the recorded series is the true error too (the measured one would be ~ 2.4e-3 at every point)
    assert np.max(r["result"]["pose_error_fro"]) < 1e-4


def test_nominal_rows_do_not_see_the_robustness_inputs(fmu_dir):
    """The nominal rows of a spec with robustness inputs are bitwise the rows of the same spec with them off (both
    backends); the robust rows differ."""
    spec = _robust_spec()
    plain = load_spec("spacecraft_robust", ["initial.rotvec0=[0.3, -0.2, 0.4]", "initial.Omega0=[0.001, 0.0, -0.002]",
                                            "plant.tau_dist=[0.0, 0.0, 0.0]"] + OFF)
    assert build_scenario(plain).robustness == {}
    for backend in ("python", "fmu"):
        both = compare(spec, SPACECRAFT, t_end=10.0, backend=backend, fmu_dir=fmu_dir)["rows"]
        ref = compare(plain, SPACECRAFT, t_end=10.0, backend=backend, fmu_dir=fmu_dir)["rows"]
        assert [r["case"] for r in both] == ["nominal"] * 3 + ["robust"] * 3
        assert [r["case"] for r in ref] == ["nominal"] * 3
        for a, b in zip(both[:3], ref):
            assert {k: v for k, v in a.items() if k != "wall_time_s"} == {k: v for k, v in b.items()
                                                                           if k != "wall_time_s"}
        for a, b in zip(both[3:], ref):
            assert a["final_pose_error"] != b["final_pose_error"]
            if a["controller"] != "geometric_smc":  # λ, k_s do not depend on J; the baselines' gains do
                assert a["gains"] != b["gains"]  # tuned on controller.J, not on plant.J


def test_outputs_carry_the_case_and_the_robustness_inputs(tmp_path):
    spec = load_spec("spacecraft_slew", ["plant.tau_dist=[1e-3, 0.0, 0.0]", "plant.rate_noise=1e-6"])
    compare(spec, ["geometric_smc", "mrp_pd"], tmp_path, t_end=2.0)
    with (tmp_path / "compare.csv").open() as fh:
        header = next(csv.reader(fh))
    # the columns as before, the case last
    assert header == ["controller", "settling_time_0.001_s", "settling_time_1e-06_s", "rms_error_after_settling",
                      "peak_tau_Nm", "integral_tau2_N2m2s", "peak_wheel_speed_rad_s", "time_in_saturation_s",
                      "chattering_Nm_per_s", "final_pose_error", "slowest_linear_rate_per_s", "linear_poles",
                      "wall_time_s", "gains", "case"]
    rows = list(csv.DictReader((tmp_path / "compare.csv").open()))
    assert [(r["controller"], r["case"]) for r in rows] == [("geometric_smc", "nominal"), ("mrp_pd", "nominal"),
                                                            ("geometric_smc", "robust"), ("mrp_pd", "robust")]
    meta = json.loads((tmp_path / "compare.json").read_text())
    assert meta["cases"] == ["nominal", "robust"]
    assert meta["robustness_inputs"] == {"environment": {"tau_dist": [1e-3, 0.0, 0.0]},
                                         "sensor": {"seed": 0, "sigma_R": 0.0, "sigma_Omega": 1e-6}}
    assert [(r["controller"], r["case"]) for r in meta["rows"]] == [(r["controller"], r["case"]) for r in rows]
    page = (tmp_path / "compare.html").read_text()
    assert "Robust case" in page and "tau_dist" in page and "sigma_Omega" in page and "<th>case</th>" in page


def test_no_robust_rows_without_robustness_inputs(tmp_path):
    # harmonic frequencies without an amplitude are no disturbance
    assert build_scenario(load_spec("spacecraft_track", ["plant.tau_dist_freq=[0.1, 0.2, 0.3]"])).robustness == {}
    out = compare("spacecraft_track", ["geometric_smc"], tmp_path, t_end=1.0)
    assert [r["case"] for r in out["rows"]] == ["nominal"] and out["robust_runs"] == {}
    assert json.loads((tmp_path / "compare.json").read_text())["robustness_inputs"] == {}
    assert "no robustness input" in (tmp_path / "compare.html").read_text()


BAD = [
    (lambda s: s["plant"].update(J=[[1.0, 2.0, 0.0], [2.0, 1.0, 0.0], [0.0, 0.0, 1.0]]), "plant.J"),
    (lambda s: s["plant"].update(tau_dist=[1.0, 2.0]), "plant.tau_dist"),
    (lambda s: s["plant"].update(friction_coulomb=[-1e-3, 0.0, 0.0]), "plant.friction_coulomb[1]"),
    (lambda s: s["plant"].update(attitude_noise=-1.0), "plant.attitude_noise"),
    (lambda s: s["plant"].update(wheel_count=4), "plant.wheel_count"),
    (lambda s: s["controller"].update(J=[[1.0, 0.0], [0.0, 1.0]]), "controller.J"),
    (lambda s: s["controller"].update(k_s=0.0), "controller.k_s"),
    (lambda s: s["initial"].update(rotvec0=[0.1, 0.0, 0.0]), "initial.rotvec0"),
    (lambda s: s["reference"].update(kind="spiral"), "reference.kind"),
    (lambda s: s["run"].update(h_int=1.0), "run.h_int"),
    (lambda s: s["run"].update(t_end=900.05), "run.t_end"),
    (lambda s: s["system"].update(kind="boat"), "system.kind"),
]


@pytest.mark.parametrize("edit, key", BAD)
def test_compare_rejects_bad_specs_as_simulate_does(edit, key):
    """One reading of the spec: compare's scenario from a dict raises the SpecError geosmc.spec raises for it
    (the message starting with the key), word for word."""
    spec = copy.deepcopy(load_spec("spacecraft_robust").data)
    spec.pop("campaign")
    edit(spec)
    with pytest.raises(SpecError) as expected:
        load_spec(spec)
    assert str(expected.value).startswith(key)
    with pytest.raises(SpecError) as got:
        build_scenario(spec)
    assert str(got.value) == str(expected.value)


def test_cli_compare_and_simulate_same_spec_error(tmp_path, capsys):
    from geosmc.cli import main

    bad = tmp_path / "bad.toml"
    bad.write_text('[system]\nkind = "spacecraft"\n[plant]\nfriction_viscous = [0.0, -1.0, 0.0]\n')
    assert main(["simulate", str(bad), "--out", str(tmp_path / "s")]) == 2
    err_sim = capsys.readouterr().err
    assert main(["compare", str(bad), "--out", str(tmp_path / "c")]) == 2
    err_cmp = capsys.readouterr().err
    assert err_sim == err_cmp and err_cmp.count("\n") == 1 and "plant.friction_viscous[2]" in err_cmp


def test_compare_takes_the_geometric_gains_only():
    """compare's own restriction, in the spec's form (a SpecError naming the key): the unicycle's smooth_smc kind is
    a valid spec for simulate, but compare needs the paper's gains."""
    spec = load_spec("unicycle", ["controller.kind=smooth_smc"])
    with pytest.raises(SpecError, match=r"^controller\.kind: compare takes the geometric law's gains"):
        build_scenario(spec)


def test_one_line_registers_a_controller(monkeypatch):
    """An entry in geosmc.baselines.CONTROLLERS is all compare needs (Python backend): here MRP PD tuned at half
    the kinematic rate, whose linearization's slowest pole is then −α/2 (the rule's MRP PD factors as
    (s + α)(Js + βλ_max(J)), geosmc.baselines.gains)."""
    from geosmc.baselines import CONTROLLERS
    from geosmc.systems.spacecraft.gain_rule import mrp_gains
    from geosmc.systems.spacecraft.mrp_feedback import MRPFeedback

    before = list(CONTROLLERS["spacecraft"])
    monkeypatch.setitem(CONTROLLERS["spacecraft"], "mrp_pd_half",
                        lambda S, a, b, tau_max, ctx: MRPFeedback(S, mrp_gains(S.J, a / 2, b, tau_max)))
    rows = {r["controller"]: r for r in compare("spacecraft_track", t_end=1.0)["rows"]}
    assert list(rows) == before + ["mrp_pd_half"] and set(SPACECRAFT) <= set(before)
    assert rows["mrp_pd_half"]["slowest_linear_rate_per_s"] == pytest.approx(
        rows["mrp_pd"]["slowest_linear_rate_per_s"] / 2, rel=1e-6)
