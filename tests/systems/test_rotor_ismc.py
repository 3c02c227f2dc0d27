"""The rotor kit's integral_smc (issue 18, docs/integral_smc.md): the closed-form per-axis cubic against
python-control's linearization with the integral state, the report case, and the RotorISMC FMU loop (FMI 2.0 and
3.0, bitwise equal to each other) against the Python sampled-data run, saturated and across the cut locus."""
import numpy as np
import pytest

from geosmc.spec import load_spec
from geosmc.systems import kit as registry
from geosmc.systems.spacecraft.integral_analysis import closed_form_poles

LOOP_RTOL = 1e-11  # as tests/systems/test_rotor.py's closed loop
SERIES = ("pose_error_fro", "xi_e_norm", "varsigma_norm", "tau_norm", "V_G", "W", "tau", "theta", "theta_e", "Omega",
          "phi_dot", "p", "controller_state")


@pytest.mark.parametrize("gains", [(0.5, 2.0, None), (1.0, 0.3, 2.0), (0.2, 0.2, 0.01)])
def test_poles_with_the_integral_state_match_the_closed_form(gains):
    from analysis.integral_linear import jacobian

    lam, ks, ki = gains
    over = ["controller.kind=integral_smc", f"controller.lambda={lam}", f"controller.k_s={ks}"]
    if ki is not None:
        over.append(f"controller.k_i={ki}")
    kit = registry.get("rotor")
    spec = load_spec("rotor_slew", over)
    law = kit.integral_law(spec)
    assert law.gains.k_i == (ks / 4 if ki is None else ki)
    jac = jacobian(law)
    assert jac["smooth"] and jac["A"].shape == (3, 3)
    S = law.system
    cf = np.sort_complex(closed_form_poles([S.A()[0, 0]], [S.M()[0, 0]], lam, ks, law.gains.k_i))
    num = np.sort_complex(np.linalg.eigvals(jac["A"]))
    assert np.max(np.abs(num - cf) / np.abs(cf)) < 1e-8
    case = kit.analysis_case(spec)
    assert case["verdict"] == "holds" and case["closed_form_max_relative_difference"] < 1e-8
    assert case["measured_rate"] == pytest.approx(float(np.min(-cf.real)), rel=1e-8)


@pytest.mark.parametrize("over", [["plant.tau_max=0.01", "controller.integral_limit=0.01", "run.t_end=8.0"],
                                  ["reference.kind=hold", "reference.theta=2.5", "initial.theta0=-2.9",
                                   "run.t_end=6.0"]], ids=["saturated_ball", "hold_across_pi"])
def test_closed_loop_rotor_ismc_fmu_equals_python(fmu_dir, over):
    kit = registry.get("rotor")
    spec = load_spec("rotor_slew", ["controller.kind=integral_smc"] + over)
    f2 = kit.simulate_fmu(spec, fmu_dir)
    f3 = kit.simulate_fmu(spec, fmu_dir / "fmi3")
    py = kit.simulate_python(spec.replace("run.backend=python"))
    assert np.array_equal(f2.t, py.t)
    dev = {}
    for k in SERIES:
        a = np.asarray(f2[k], float)
        b = np.asarray(py[k], float).reshape(a.shape)
        assert np.array_equal(a, np.asarray(f3[k], float)), k
        dev[k] = float(np.max(np.abs(a - b))) / max(float(np.max(np.abs(b))), 1e-300)
    print(f"rotor ISMC closed loop {over}:", {k: f"{v:.2g}" for k, v in dev.items()})
    assert max(dev.values()) < LOOP_RTOL, dev
    assert np.any(np.asarray(py["controller_state"]) != 0)
    if "controller.integral_limit=0.01" in over:
        assert np.max(np.abs(py["controller_state"])) == pytest.approx(0.01, rel=1e-12)
        assert np.max(np.abs(py["tau"])) == pytest.approx(0.01, rel=1e-15)


def test_compare_linearization_includes_the_integral_state():
    """geosmc.baselines.linear.jacobian (compare's "lin. rate") of the rotor's integral law has the integral state:
    3 poles, those of the closed form."""
    from geosmc.baselines.linear import jacobian

    law = registry.get("rotor").integral_law(load_spec("rotor_slew", ["controller.kind=integral_smc"]))
    j = jacobian(law, nu=0.0)
    S, g = law.system, law.gains
    cf = np.sort_complex(closed_form_poles([S.A()[0, 0]], [S.M()[0, 0]], g.lambda_, g.k_s, g.k_i))
    assert j["smooth"] and j["A"].shape == (3, 3)
    np.testing.assert_allclose(np.sort_complex(j["poles"]), cf, rtol=1e-8)
