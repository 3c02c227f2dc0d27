"""Scenario specs: every validation rule with the key its error names, overrides, resolution and round trips."""
import json
import math

import numpy as np
import pytest

from geosmc.spec import SpecError, builtin_names, builtin_text, load_spec, parse_override

CASES = [
    # (spec, overrides, expected start of the message)
    ("spacecraft_slew", ["plant.JJ=1"], "plant.JJ: unknown key"),
    ("spacecraft_slew", ["controller.lamda=0.1"], "controller.lamda: unknown key"),
    ("spacecraft_slew", ["reference.amp=[0.1,0.1,0.1]"], "reference.amp: unknown key for reference.kind = 'slew'"),
    ("spacecraft_slew", ["plant.J=[[1,0],[0,1]]"], "plant.J: expected an array of shape [3, 3]"),
    ("spacecraft_slew", ["plant.J=[[1,2,0],[0,1,0],[0,0,1]]"], "plant.J: must be symmetric"),
    ("spacecraft_slew", ["plant.J=[[1,2,0],[2,1,0],[0,0,1]]"], "plant.J: must be positive definite"),
    ("spacecraft_slew", ["plant.J=[[1,0,0],[0,nan,0],[0,0,1]]"], "plant.J[2,2]: must be finite"),
    ("spacecraft_slew", ["plant.Js=[0.1,0.0,0.1]"], "plant.Js[2]: must be > 0"),
    ("spacecraft_slew", ["plant.tau_max=-0.1"], "plant.tau_max: must be ≥ 0"),
    ("spacecraft_slew", ["plant.tau_max=inf"], "plant.tau_max: must be finite"),
    ("spacecraft_slew", ["controller.lambda=0"], "controller.lambda: must be > 0"),
    ("spacecraft_slew", ["controller.k_s=-2"], "controller.k_s: must be > 0"),
    ("spacecraft_slew", ['controller.k_s="fast"'], "controller.k_s: must be a number"),
    ("spacecraft_slew", ["controller.kind=pid"], "controller.kind: must be one of"),
    ("spacecraft_slew", ["reference.kind=lemniscate"], "reference.kind: must be one of 'slew', 'track', 'hold'"),
    ("spacecraft_slew", ["reference.axis=[0,0,0]"], "reference.axis: must be a nonzero vector"),
    ("spacecraft_slew", ["reference.T=0"], "reference.T: must be > 0"),
    ("spacecraft_slew", ["reference.kind=hold", "reference.R=[[1,0,0],[0,1,0],[0,0,2]]"],
     "reference.R: must be a rotation matrix"),
    ("spacecraft_slew", ["initial.q0=[0,0,0,0]"], "initial.q0: must be a nonzero vector"),
    ("spacecraft_slew", ["initial.Omega0=[1,2]"], "initial.Omega0: expected an array of shape [3]"),
    ({"system": {"kind": "spacecraft"}, "initial": {"q0": [1, 0, 0, 0], "rotvec0": [0, 0, 0.1]}}, [],
     "initial.rotvec0: give either"),
    ("spacecraft_slew", ["run.h=0"], "run.h: must be > 0"),
    ("spacecraft_slew", ["run.h_int=0.2"], "run.h_int: must be ≤ run.h"),
    ("spacecraft_slew", ["run.t_end=900.05"], "run.t_end: must be a positive multiple of run.h"),
    ("spacecraft_slew", ["run.backend=gpu"], "run.backend: must be one of 'fmu', 'python'"),
    ("spacecraft_slew", ["run.n_out=1"], "run.n_out: must be ≥ 2"),
    ("spacecraft_slew", ["run.n_out=10.5"], "run.n_out: must be an integer"),
    ("unicycle", ["controller.k_b=2.0"], "controller.k_b: must be > 2"),
    ("unicycle", ["controller.k_1=0"], "controller.k_1: must be > 0"),
    ("unicycle", ["plant.mu=-3"], "plant.mu: must be > 0"),
    # smooth_smc: its own keys (the paper's k_1, k_2, k_b weight other terms and are not accepted there) and V > 0
    ("unicycle", ["controller.kind=smooth_smc", "controller.k_2=0.1"],
     "controller.k_2: unknown key for controller.kind = 'smooth_smc'"),
    ("unicycle", ["controller.kind=smooth_smc", "controller.k_b=10"],
     "controller.k_b: unknown key for controller.kind = 'smooth_smc'"),
    ("unicycle", ["controller.k_12=8e-4"], "controller.k_12: unknown key for controller.kind = 'geometric_smc'"),
    ("unicycle", ["controller.kind=smooth_smc", "controller.c_omega=0"], "controller.c_omega: must be > 0"),
    ("unicycle", ["controller.kind=smooth_smc", "controller.smooth_k_2=-1e-4"], "controller.smooth_k_2: must be > 0"),
    # 0.01 · 1.25e-4 = 1.25e-6 < (2e-3)² = 4e-6
    ("unicycle", ["controller.kind=smooth_smc", "controller.k_12=2e-3"],
     "controller.k_12: must satisfy k_12² < smooth_k_1 smooth_k_2 = 1.25e-06"),
    ("unicycle", ["controller.kind=smooth_smc", "controller.smooth_k_1=0.005", "controller.smooth_k_2=1e-4",
                  "controller.k_12=8e-4"], "controller.k_12: must satisfy k_12²"),
    ("unicycle", ["controller.kind=smooth", "run.backend=python"], "controller.kind: must be one of 'geometric_smc', "
     "'smooth_smc'"),
    ("unicycle", ["plant.J=[[1,0,0],[0,1,0],[0,0,1]]"], "plant.J: unknown key"),
    ("unicycle", ["reference.kind=slew"], "reference.kind: must be one of 'lemniscate', 'line', 'circle'"),
    ("unicycle", ["reference.kind=line"], "reference.kind: 'line' has no FMU"),
    # ẋ_d = −a_x w_x sin(w_x t) and ẏ_d = a_y w_y cos(w_y t) both vanish at t = 5π s when w_x = 0.2, w_y = 0.1
    ("unicycle", ["reference.w_x=0.2", "reference.w_y=0.1"], "reference.w_y: the lemniscate's speed vanishes near t = 15.70"),
    ("unicycle", ["initial.sigma0=[0,0,0]"], "initial.sigma0: expected an array of shape [2]"),
    ("unicycle", ["initial.theta0=nan"], "initial.theta0: must be finite"),
    ("unicycle", ["system.kind=boat"], "system.kind: must be one of"),
    ("unicycle", ["system.name=x"], "system.name: unknown key"),
    ("unicycle", ["plant.mu"], "--set 'plant.mu': expected KEY=VALUE"),
    ("unicycle", ["mu=3"], "--set 'mu=3': KEY must be table.key"),
    ("unicycle", ["plants.mu=3"], "plants.mu: unknown table"),
    ("unicycle", ["plant.mu=[1,"], "plant.mu: cannot parse value"),
]


@pytest.mark.parametrize("name,overrides,message", CASES)
def test_every_rule_names_its_key(name, overrides, message):
    with pytest.raises(SpecError) as exc:
        load_spec(name, overrides)
    assert str(exc.value).startswith(message), str(exc.value)


def test_spec_errors_are_value_errors():
    assert issubclass(SpecError, ValueError)


def test_builtins_load_and_are_the_documented_scenarios():
    from geosmc.systems import kit

    # the built-in specs are exactly those the registered kits declare, each of its kit's system kind
    declared = {name: k.name for k in kit.kits() for name in k.builtin_specs}
    assert sorted(declared) == builtin_names()
    for name, system in declared.items():
        assert load_spec(name).kind == system, name
    u = load_spec("unicycle")
    # Table 1 of the paper and the gains of its simulation (Section 5.2)
    # (and the robustness inputs off: no wheel torque limit, no pose noise)
    assert u["plant"] == {"mu": 3.0, "J_R": 0.025, "J_sigma": 6e-5, "rho": 0.05, "d": 0.165,
                          "tau_max": 0.0, "pose_noise": 0.0, "heading_noise": 0.0, "noise_seed": 0}
    assert {k: u["controller"][k] for k in ("lambda", "k_s", "k_b", "k_1", "k_2")} == \
        {"lambda": 1.5, "k_s": 2.2, "k_b": 10.0, "k_1": 0.01, "k_2": 0.1}
    assert u["initial"]["theta0"] == -math.pi / 4
    s = load_spec("spacecraft_slew")
    assert s["reference"]["angle"] == math.pi / 2
    assert s["plant"]["phi_dot_max"] == 6000 * 2 * math.pi / 60  # 6000 rpm
    t = load_spec("spacecraft_track")
    # 10° about (1, −1, 0.5)/1.5 (a unit vector)
    assert np.linalg.norm(t["initial"]["rotvec0"]) == pytest.approx(math.radians(10.0), rel=1e-15)


def test_overrides_parse_toml_values_and_bare_words():
    assert parse_override("plant.J=[[10,0,0],[0,12,0],[0,0,8]]") == ("plant", "J", [[10, 0, 0], [0, 12, 0], [0, 0, 8]])
    assert parse_override("run.backend=python") == ("run", "backend", "python")
    assert parse_override('run.backend="python"') == ("run", "backend", "python")
    assert parse_override("controller.lambda = 0.05") == ("controller", "lambda", 0.05)
    s = load_spec("spacecraft_slew", ["plant.J=[[10,0,0],[0,12,0],[0,0,8]]", "controller.lambda=0.2"])
    assert s["plant"]["J"] == [[10.0, 0, 0], [0, 12.0, 0], [0, 0, 8.0]]
    assert s["controller"]["lambda"] == 0.2
    assert s["controller"]["k_s"] == 0.02  # untouched keys keep the file's value


def test_changing_a_kind_drops_the_old_kinds_parameters():
    s = load_spec("spacecraft_slew", ["reference.kind=track"])
    assert s["reference"] == {"kind": "track", "amp": [0.1, 0.1, 0.1], "freq": [0.02, 0.03, 0.015]}
    s = load_spec("spacecraft_slew", ["reference.kind=hold"])
    assert s["reference"]["R"] == np.eye(3).tolist()
    s = load_spec("spacecraft_track", ["initial.q0=[2,0,0,0]"])  # q0 replaces the file's rotvec0; normalised
    assert s["initial"]["q0"] == [1.0, 0.0, 0.0, 0.0] and "rotvec0" not in s["initial"]


def test_lemniscate_speed_check_accepts_the_paper_and_other_regular_ratios():
    load_spec("unicycle")  # w_y = 2 w_x: sin(w_x t) = 0 ⇒ cos(w_y t) = 1
    load_spec("unicycle", ["reference.w_x=0.1", "reference.w_y=0.3"])  # sin(0.1t) = 0 ⇒ cos(0.3t) = ±1


def test_python_backend_allows_references_without_fmu():
    s = load_spec("unicycle", ["reference.kind=circle", "run.backend=python"])
    assert s["reference"] == {"kind": "circle", "nu": 0.1, "omega": 0.1}


def test_user_file_with_defaults_filled_in(tmp_path):
    p = tmp_path / "mine.toml"
    p.write_text('[system]\nkind = "spacecraft"\n[plant]\nJ = [[10.0,0,0],[0,12.0,0],[0,0,8.0]]\n'
                 '[controller]\nlambda = 0.2\nk_s = 0.4\n')
    s = load_spec(p)
    assert s.name == "mine" and s["plant"]["Js"] == [0.0796] * 3 and s["reference"]["kind"] == "slew"
    assert s["initial"]["q0"] == [1.0, 0.0, 0.0, 0.0]
    p.write_text('[system]\nkind = "spacecraft"\n[plant]\nJ = [[10.0,0,0],[0,12.0,0],[0,0,8.0]]\ntau_mx = 1\n')
    with pytest.raises(SpecError, match=r"^plant.tau_mx: unknown key"):
        load_spec(p)
    p.write_text("[plant\n")
    with pytest.raises(SpecError, match="invalid TOML"):
        load_spec(p)
    with pytest.raises(SpecError, match="no such file and no built-in spec"):
        load_spec(tmp_path / "absent.toml")


def test_resolved_spec_round_trips_through_toml_and_json(tmp_path):
    s = load_spec("spacecraft_track", ["controller.lambda=0.03", "plant.J=[[10,1,0],[1,12,0],[0,0,8]]"])
    p = tmp_path / "r.toml"
    p.write_text(s.to_toml())
    assert load_spec(p).data == s.data
    j = tmp_path / "summary.json"
    j.write_text(json.dumps({"meta": {}, "spec": s.to_dict()}))
    again = load_spec(j)
    assert again.data == s.data and again.overrides == s.overrides and again.name == s.name


def test_builtin_text_is_the_file_users_copy():
    text = builtin_text("unicycle")
    assert "Table 1" in text and "[controller]" in text
    with pytest.raises(SpecError):
        builtin_text("nope")


def test_smooth_smc_kind_on_both_backends():
    """controller.kind = "smooth_smc" replaces the paper's table by its own (defaults: SE2SmoothController's) and is
    accepted by both backends; the paper's controller stays the default."""
    assert load_spec("unicycle")["controller"]["kind"] == "geometric_smc"
    for backend in ("fmu", "python"):
        s = load_spec("unicycle", ["controller.kind=smooth_smc", f"run.backend={backend}", "controller.k_12=1e-3"])
        assert s["controller"] == {"kind": "smooth_smc", "lambda": 1.5, "k_s": 2.2, "smooth_k_1": 0.01,
                                   "smooth_k_2": 1.25e-4, "k_12": 1e-3, "c_nu": 100.0, "c_omega": 8000.0}
        assert load_spec(s.data).data == s.data  # round trip
    # the resolved TOML loads back to the same spec
    t = load_spec("unicycle", ["controller.kind=smooth_smc"]).to_toml()
    assert 'kind = "smooth_smc"' in t and "smooth_k_2 = 0.000125" in t


def test_smooth_smc_spec_builds_the_python_twin():
    from geosmc.kinematic import SE2LogController, SE2SmoothController
    from geosmc.spec.unicycle import gains, kinematic_controller

    s = load_spec("unicycle", ["controller.kind=smooth_smc", "controller.smooth_k_1=0.02", "controller.c_nu=50"])
    k = kinematic_controller("smooth_smc", gains(s))
    assert isinstance(k, SE2SmoothController)
    assert (k.k_1, k.k_2, k.k_12, k.c_nu, k.c_omega) == (0.02, 1.25e-4, 8e-4, 50.0, 8000.0)
    p = kinematic_controller("geometric_smc", gains(load_spec("unicycle")))
    assert isinstance(p, SE2LogController) and (p.k_b, p.k_1, p.k_2) == (10.0, 0.01, 0.1)


def test_class_defaults_are_the_builtin_specs():
    """The plant classes' constructor defaults (Table 1; docs/specs.md, "The physical setting") are the built-in specs' plants."""
    from geosmc.systems import Spacecraft, Unicycle
    from geosmc.systems.spacecraft import PHI_DOT_MAX_DEFAULT, TAU_MAX_DEFAULT
    from geosmc.systems.unicycle import TABLE1

    u = {k: v for k, v in load_spec("unicycle")["plant"].items() if k in ("mu", "J_R", "J_sigma", "rho", "d")}
    assert TABLE1 == u and Unicycle().params() == u
    s = load_spec("spacecraft_slew")["plant"]
    assert Spacecraft().params() == {"J": s["J"], "Js": s["Js"]}
    assert (TAU_MAX_DEFAULT, PHI_DOT_MAX_DEFAULT) == (s["tau_max"], s["phi_dot_max"])
