"""controller.kind = a baseline (mrp_pd, mrp_pid, quaternion_smc; kanayama, samson) in a scenario spec: both backends
back to back (the C controller FMU in the spec's loop against the Python law in the simulator), the gains of
compare's matching rule (checked against its closed forms, geosmc.baselines.gains), explicit gains overriding it,
validation naming the key, and a summary.json that repeats the run."""
import json
import math
import shutil

import numpy as np
import pytest

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

from clitools import one_line_error, run
from geosmc.spec import SpecError, load_spec, simulate_spec

# (built-in spec, kind, t_end s): 30 s of the spacecraft at h = 0.1 s, 0.5 s of the unicycle at h = 1 ms
CASES = [("spacecraft_track", "mrp_pd", 30.0), ("spacecraft_track", "mrp_pid", 30.0),
         ("spacecraft_track", "quaternion_smc", 30.0), ("unicycle", "kanayama", 0.5), ("unicycle", "samson", 0.5)]
FMUS = {"mrp_pd": "SpacecraftMRPFeedback", "mrp_pid": "SpacecraftMRPFeedback",
        "quaternion_smc": "SpacecraftQuaternionSMC", "kanayama": "UnicycleKanayama", "samson": "UnicycleSamson"}


def controller_law(spec):
    from geosmc.spec.baselines import controller_law as law

    return law(spec)


def back_to_back(spec, fmu_dir):
    """(FMU run, Python run) of a spec; asserts they agree as the existing closed-loop back-to-back tests require
    (tests/baselines/test_baselines_fmu.py: per-step torque within 1e-11 of its peak, error within 1e-11)."""
    f = simulate_spec(spec, "fmu", fmu_dir=fmu_dir)
    p = simulate_spec(spec, "python")
    assert np.array_equal(f.t, p.t)
    tau_f, tau_p = np.asarray(f["tau"]), np.asarray(p["tau"])
    assert np.max(np.abs(tau_f - tau_p)) <= 1e-11 * np.max(np.abs(tau_p))
    assert np.max(np.abs(np.asarray(f["pose_error_fro"]) - np.asarray(p["pose_error_fro"]))) <= 1e-11
    return f, p


@pytest.mark.parametrize("base, kind, t_end", CASES)
def test_baseline_kind_back_to_back(fmu_dir, base, kind, t_end):
    """The spec's kind runs the baseline on both backends (its controller FMU in place of SpacecraftSMC /
    UnicycleSMC; its law in the simulator), and they agree; it is not the geometric law's run."""
    spec = load_spec(base, [f"controller.kind={kind}", f"run.t_end={t_end}"])
    f, p = back_to_back(spec, fmu_dir)
    assert f.meta["controller_fmu"] == FMUS[kind] and p.meta["controller_info"]["kind"] == kind
    # another law than the geometric one: matched to the same rates it stays close (quaternion SMC: 6.5e-4 of the
    # peak torque), but far above the back-to-back round-off
    geo = simulate_spec(load_spec(base, [f"run.t_end={t_end}"]), "python")
    assert np.max(np.abs(np.asarray(geo["tau"]) - np.asarray(p["tau"]))) > 1e-5 * np.max(np.abs(p["tau"]))
    if kind == "mrp_pd":  # the MRP feedback has no sliding variable: NaN on both sides, as the law's diagnostics
        assert np.all(np.isnan(f["varsigma_norm"])) and np.all(np.isnan(p["varsigma_norm"]))


@pytest.mark.parametrize("base, kind", [("unicycle_robust", "kanayama"), ("unicycle_robust", "samson"),
                                        ("spacecraft_robust", "mrp_pid"), ("spacecraft_robust", "quaternion_smc")])
def test_baseline_kind_with_the_robustness_inputs(fmu_dir, base, kind):
    """The robust specs' wiring (torque limit, pose / attitude sensor FMU and its seed, disturbances) is the spec's
    loop for a baseline too: the held torques agree. The spacecraft's Python error series is the measured pose's
    (as for the geometric law), so only the torques are held together there."""
    t_end = 0.5 if base.startswith("unicycle") else 30.0
    spec = load_spec(base, [f"controller.kind={kind}", f"run.t_end={t_end}"])
    if base.startswith("unicycle"):
        back_to_back(spec, fmu_dir)
        return
    f, p = simulate_spec(spec, "fmu", fmu_dir=fmu_dir), simulate_spec(spec, "python")
    assert np.max(np.abs(np.asarray(f["tau"]) - np.asarray(p["tau"]))) <= 1e-11 * np.max(np.abs(p["tau"]))


def test_kind_swap_keeps_lambda_k_s_and_J():
    """lambda, k_s (the rates the baselines are matched to) and the spacecraft's model J carry over a kind change,
    in either order of the overrides; the old kind's other keys do not."""
    a = load_spec("unicycle", ["controller.lambda=2.0", "controller.kind=kanayama"])
    b = load_spec("unicycle", ["controller.kind=kanayama", "controller.lambda=2.0"])
    assert a["controller"] == b["controller"] == {"kind": "kanayama", "lambda": 2.0, "k_s": 2.2}
    J = "[[900,0,0],[0,810,0],[0,0,590]]"
    s = load_spec("spacecraft_slew", [f"controller.J={J}", "controller.kind=mrp_pd"])
    assert s["controller"]["J"][1][1] == 810.0


SC_OVER = ["plant.J=[[10,1,0],[1,12,0],[0,0,8]]", "controller.lambda=0.2", "controller.k_s=0.4"]


@pytest.mark.parametrize("kind", ["mrp_pd", "mrp_pid", "quaternion_smc"])
def test_spacecraft_rule_gains_equal_compare_and_the_closed_forms(kind):
    """The gains derived for the spec equal geosmc compare's for the same scenario (the geometric spec with the
    same lambda, k_s), and the rule's closed forms (geosmc.baselines.gains) in its (α, β): MRP K = 4αβλ_max(J),
    P = αJ + βλ_max(J)I; quaternion k = 2α, G = τ_max/(2λ_max(J)), ε = G/β; α, β ≈ λ, k_s."""
    from geosmc.compare import build_scenario, make_controllers
    from geosmc.compare.scenario import gains_dict

    _, info = controller_law(load_spec("spacecraft_slew", SC_OVER + [f"controller.kind={kind}"]))
    law = make_controllers(build_scenario(load_spec("spacecraft_slew", SC_OVER)), [kind])[kind]
    ref = gains_dict(law)
    g = info["gains"]
    for k in g:
        np.testing.assert_array_equal(np.asarray(g[k]), np.asarray(ref[k]), err_msg=k)
    assert set(info["gain_source"].values()) == {"rule"}
    a, b = info["rule"]["alpha"], info["rule"]["beta"]
    assert a == pytest.approx(0.2, rel=0.05) and b == pytest.approx(0.4, rel=0.05)
    J = np.array([[10.0, 1, 0], [1, 12, 0], [0, 0, 8]])
    jmax = float(np.max(np.linalg.eigvalsh(J)))
    if kind.startswith("mrp"):
        assert g["K"] == pytest.approx(4 * a * b * jmax, rel=1e-14)
        np.testing.assert_allclose(g["P"], a * J + b * jmax * np.eye(3), rtol=1e-14)
    else:
        assert g["k"] == pytest.approx(2 * a, rel=1e-15) and g["G"] == pytest.approx(0.2 / (2 * jmax), rel=1e-14)
        assert g["epsilon"] == pytest.approx(g["G"] / b, rel=1e-14)
    if kind == "mrp_pid":  # one pole of every principal axis at −α/4 (gains.py): (s + c) divides the cubic
        lam, V = np.linalg.eigh(J)
        kI = np.diag(V.T @ np.asarray(g["K_I"]) @ V)
        c, K4 = a / 4, g["K"] / 4
        for j, ki in zip(lam, kI):
            p = a * j + b * jmax
            assert abs(-j * c**3 + p * (1 + ki * j) * c**2 - K4 * c + p * ki * K4) < 1e-12 * p * K4


@pytest.mark.parametrize("kind", ["kanayama", "samson"])
def test_unicycle_rule_gains_equal_compare_and_the_closed_forms(kind):
    """ν̄ is the RMS of the lemniscate's speed over [0, run.t_end] (from ẋ_d, ẏ_d in closed form, the rule's
    2001-point grid); Kanayama K_x = α, K_y = (α/ν̄)², K_θ = 2α/ν̄; Samson ζ = 1, b = (α/ν̄)²; α = λ, inner k_s = β;
    c_V = the geometric law's k₁ (0.01)."""
    from geosmc.compare import build_scenario, make_controllers
    from geosmc.compare.scenario import gains_dict

    over = ["controller.lambda=1.2", "controller.k_s=3.0", "run.t_end=60"]
    _, info = controller_law(load_spec("unicycle", over + [f"controller.kind={kind}"]))
    ref = gains_dict(make_controllers(build_scenario(load_spec("unicycle", over)), [kind])[kind])
    g = info["gains"]
    for k in g:
        assert g[k] == ref[k], k
    t = np.linspace(0.0, 60.0, 2001)
    nu = np.hypot(-0.8 * 0.1 * np.sin(0.1 * t), 0.6 * 0.2 * np.cos(0.2 * t))
    nu_bar = math.sqrt(np.mean(nu * nu))
    assert info["rule"]["nu_bar"] == pytest.approx(nu_bar, rel=1e-13)
    assert g["k_s"] == 3.0 and g["c_V"] == 0.01
    if kind == "kanayama":
        assert g["K_x"] == 1.2 and g["K_y"] == pytest.approx((1.2 / nu_bar) ** 2, rel=1e-13)
        assert g["K_theta"] == pytest.approx(2 * 1.2 / nu_bar, rel=1e-13)
    else:
        assert g["zeta"] == 1.0 and g["b"] == pytest.approx((1.2 / nu_bar) ** 2, rel=1e-13)


def test_explicit_gains_override_the_rule(fmu_dir):
    """A gain key given in the spec replaces the rule's, key by key, on both backends (the FMU gets it: the runs
    still agree), and the run changes."""
    P = "[[20,1,0],[1,25,0],[0,0,18]]"
    spec = load_spec("spacecraft_track", ["controller.kind=mrp_pid", "controller.K=1.5", f"controller.P={P}",
                                          "controller.integral_limit=0.05", "run.t_end=30"])
    law, info = controller_law(spec)
    assert law.gains.K == 1.5 and law.gains.P.tolist() == [[20.0, 1.0, 0.0], [1.0, 25.0, 0.0], [0.0, 0.0, 18.0]]
    assert law.gains.integral_limit == 0.05
    assert info["gain_source"] == {"K": "spec", "P": "spec", "K_I": "rule", "integral_limit": "spec"}
    rule = controller_law(load_spec("spacecraft_track", ["controller.kind=mrp_pid", "run.t_end=30"]))[1]["gains"]
    assert info["gains"]["K_I"] == rule["K_I"] and rule["K"] != 1.5
    f, p = back_to_back(spec, fmu_dir)
    assert f.meta["gains"]["K"] == 1.5 and f.meta["gains"]["integral_limit"] == 0.05
    q = simulate_spec(load_spec("spacecraft_track", ["controller.kind=mrp_pid", "run.t_end=30"]), "python")
    assert np.max(np.abs(np.asarray(q["tau"]) - np.asarray(p["tau"]))) > 1e-3 * np.max(np.abs(p["tau"]))

    spec = load_spec("unicycle", ["controller.kind=kanayama", "controller.K_x=0.7", "controller.K_y=50",
                                  "controller.K_theta=12", "controller.c_V=0", "run.t_end=0.5"])
    law, info = controller_law(spec)
    assert (law.gains.K_x, law.gains.K_y, law.gains.K_theta, law.gains.c_V) == (0.7, 50.0, 12.0, 0.0)
    assert set(info["gain_source"].values()) == {"spec"}
    f, _ = back_to_back(spec, fmu_dir)
    assert (f.meta["gains"]["K_x"], f.meta["gains"]["K_y"], f.meta["gains"]["c_V"]) == (0.7, 50.0, 0.0)


@pytest.mark.parametrize("base, over, msg", [
    ("spacecraft_slew", ["controller.kind=mrp_pd", "controller.K=-1"], "controller.K: must be > 0"),
    ("spacecraft_slew", ["controller.kind=mrp_pd", "controller.P=[[1,2,0],[2,1,0],[0,0,1]]"],
     "controller.P: must be positive definite"),
    ("spacecraft_slew", ["controller.kind=mrp_pd", "controller.P=[[1,0.5,0],[0,1,0],[0,0,1]]"],
     "controller.P: must be symmetric"),
    ("spacecraft_slew", ["controller.kind=mrp_pd", "controller.K_I=[[0,0,0],[0,0,0],[0,0,0]]"],
     "controller.K_I: unknown key for controller.kind = 'mrp_pd'"),
    ("spacecraft_slew", ["controller.kind=mrp_pid", "controller.K_I=[[-1e-4,0,0],[0,1e-4,0],[0,0,1e-4]]"],
     "controller.K_I: must be positive semidefinite"),
    ("spacecraft_slew", ["controller.kind=mrp_pid", "controller.K_I=[1e-4,1e-4,1e-4]"],
     "controller.K_I: expected an array of shape [3, 3]"),
    ("spacecraft_slew", ["controller.kind=mrp_pid", "controller.integral_limit=-0.1"],
     "controller.integral_limit: must be ≥ 0"),
    ("spacecraft_slew", ["controller.kind=quaternion_smc", "controller.epsilon=0"],
     "controller.epsilon: must be > 0"),
    ("spacecraft_slew", ["controller.kind=quaternion_smc", "controller.G=nan"], "controller.G: must be finite"),
    ("spacecraft_slew", ["controller.kind=quaternion_smc", "controller.lambda=0"], "controller.lambda: must be > 0"),
    ("unicycle", ["controller.kind=kanayama", "controller.K_y=0"], "controller.K_y: must be > 0"),
    ("unicycle", ["controller.kind=kanayama", "controller.c_V=-0.01"], "controller.c_V: must be ≥ 0"),
    ("unicycle", ["controller.kind=kanayama", "controller.k_b=10"],
     "controller.k_b: unknown key for controller.kind = 'kanayama'"),
    ("unicycle", ["controller.kind=samson", "controller.zeta=-1"], "controller.zeta: must be > 0"),
    ("unicycle", ["controller.kind=samson", "controller.K_x=1"],
     "controller.K_x: unknown key for controller.kind = 'samson'"),
    ("unicycle", ["controller.kind=mrp_pd"], "controller.kind: must be one of"),
])
def test_validation_names_the_key(base, over, msg):
    with pytest.raises(SpecError) as e:
        load_spec(base, over)
    assert str(e.value).startswith(msg), str(e.value)


def test_simulate_summary_records_the_gains_and_repeats_the_run(tmp_path, capsys, fmu_dir):
    """geosmc simulate with a baseline kind: --compare (FMU vs Python, the MRP's NaN sliding variable counts as
    agreement), summary.json records kind, FMU, gains and their source; `simulate summary.json` repeats the run
    (the same result.csv)."""
    out = tmp_path / "mrp"
    rc, line, err = run(capsys, "simulate", "spacecraft_track", "--set", "controller.kind=mrp_pd", "--set",
                        "controller.K=0.9", "--t-end", "20", "--compare", "--out", out)
    assert rc == 0, err
    dev = float(line.split("max|dev| vs python=")[1].split()[0])
    assert dev < 1e-12, line
    s = json.loads((out / "summary.json").read_text())
    c = s["controller"]
    assert c["kind"] == "mrp_pd" and c["fmu"] == "SpacecraftMRPFeedback" and c["gains"]["K"] == 0.9
    assert c["gain_source"] == {"K": "spec", "P": "rule"} and c["rule"]["name"] == "rate"
    assert s["spec"]["controller"] == {"kind": "mrp_pd", "lambda": 0.01, "k_s": 0.02, "K": 0.9}
    assert s["max_deviation_from_python"]["varsigma_norm"] == 0.0
    again = tmp_path / "again"
    rc, _, err = run(capsys, "simulate", out / "summary.json", "--out", again)
    assert rc == 0, err
    assert (again / "result.csv").read_bytes() == (out / "result.csv").read_bytes()
    assert json.loads((again / "summary.json").read_text())["controller"] == c

    out = tmp_path / "samson"
    rc, _, err = run(capsys, "simulate", "unicycle", "--set", "controller.kind=samson", "--t-end", "0.5",
                     "--backend", "python", "--out", out)
    assert rc == 0, err
    s = json.loads((out / "summary.json").read_text())
    assert s["controller"]["kind"] == "samson" and set(s["controller"]["gain_source"].values()) == {"rule"}
    rc, _, err = run(capsys, "simulate", out / "summary.json", "--out", tmp_path / "samson2")
    assert rc == 0, err
    assert (tmp_path / "samson2" / "result.csv").read_bytes() == (out / "result.csv").read_bytes()


def test_cli_one_line_errors(tmp_path, capsys, fmu_dir):
    """A missing baseline FMU, a bad gain, a campaign or report of a baseline kind: one line, exit 2."""
    part = tmp_path / "fmus"
    part.mkdir()
    for m in ("Lemniscate", "UnicycleSMC", "Unicycle"):
        shutil.copy(fmu_dir / f"{m}.fmu", part)
    rc, _, err = run(capsys, "simulate", "unicycle", "--set", "controller.kind=kanayama", "--t-end", "0.1",
                     "--fmu-dir", part, "--out", tmp_path / "x")
    one_line_error(rc, err, "UnicycleKanayama.fmu: FMU not found")
    rc, _, err = run(capsys, "simulate", "spacecraft_slew", "--set", "controller.kind=mrp_pd", "--set",
                     "controller.P=[[1,2,0],[2,1,0],[0,0,1]]", "--out", tmp_path / "x")
    one_line_error(rc, err, "controller.P: must be positive definite")
    rc, _, err = run(capsys, "simulate", "spacecraft_slew", "--set", "controller.kind=mrp_pd", "--backend", "python",
                     "--sample-time", "0", "--out", tmp_path / "x")
    one_line_error(rc, err, "--sample-time 0", "'mrp_pd'")
    rc, _, err = run(capsys, "campaign", "unicycle_grid", "--set", "controller.kind=kanayama", "--samples", "1",
                     "--out", tmp_path / "c")
    one_line_error(rc, err, "controller.kind: a campaign runs the spec's geometric law", "--controllers")
    rc, _, err = run(capsys, "report", "spacecraft_slew", "--set", "controller.kind=mrp_pd", "--quick",
                     "--out", tmp_path / "r")
    one_line_error(rc, err, "controller.kind: the report analyses the geometric laws")
    assert not (tmp_path / "x").exists()


def test_spec_show_lists_the_keys_of_every_kind(capsys):
    rc, out, _ = run(capsys, "spec", "show", "spacecraft_slew")
    assert rc == 0
    assert ("#   mrp_pid (FMU SpacecraftMRPFeedback): lambda = 0.01, k_s = 0.02, J (optional), K (rule), P (rule), "
            "K_I (rule), integral_limit (rule)") in out
    assert "#   quaternion_smc (FMU SpacecraftQuaternionSMC):" in out and "epsilon (rule)" in out
    assert load_spec(tomllib.loads(out)).data == load_spec("spacecraft_slew").data  # still the spec's TOML
    rc, out, _ = run(capsys, "spec", "show", "unicycle", "--set", "controller.kind=samson")
    assert rc == 0 and 'kind = "samson"' in out
    assert "#   kanayama (FMU UnicycleKanayama): lambda = 1.5, k_s = 2.2, K_x (rule), K_y (rule), K_theta (rule), " \
           "c_V (rule)" in out
    assert "#   samson (FMU UnicycleSamson): lambda = 1.5, k_s = 2.2, zeta (rule), b (rule), c_V (rule)" in out


@pytest.mark.parametrize("base, kind, t_end", [("spacecraft_track", "mrp_pid", 10.0), ("unicycle", "samson", 0.2)])
def test_ssp_export_of_a_baseline_spec_is_its_loop(fmu_dir, base, kind, t_end):
    """`geosmc fmus --spec` exports the baseline's loop: its controller FMU in the controller role, and the spec's
    parameter set, which the master runs to the FMU backend's record bitwise (not the geometric law's)."""
    from geosmc.cosim import spacecraft_cosim, unicycle_cosim
    from geosmc.cosim.loops import instance_series as _strip
    from geosmc.fmus.ssp import loop_of, spec_parameters

    spec = load_spec(base, [f"controller.kind={kind}", f"run.t_end={t_end}"])
    loop = loop_of(spec, fmu_dir)
    assert loop.models["controller"] == FMUS[kind]
    cosim = spacecraft_cosim if base.startswith("spacecraft") else unicycle_cosim
    raw = cosim(fmu_dir, controller=FMUS[kind]).run(t_end, spec["run"]["h"], n_out=None,
                                                     parameters=spec_parameters(spec))
    res = simulate_spec(spec, "fmu", fmu_dir=fmu_dir, n_out=None)
    np.testing.assert_array_equal(_strip(raw, FMUS[kind])["tau"], res["tau"])


def test_the_continuous_runner_never_runs_the_geometric_law_in_a_baselines_name():
    """The kit's continuous runner (the API behind --sample-time 0) refuses a baseline kind instead of running the
    geometric law under its name."""
    from geosmc.systems import kit

    with pytest.raises(kit.KitError, match="'mrp_pd' runs sampled-data only"):
        kit.get("spacecraft").simulate_continuous(load_spec("spacecraft_slew", ["controller.kind=mrp_pd"]))
