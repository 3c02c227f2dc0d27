"""FMU vs Python back-to-back for the baseline controller FMUs: outputs at random measurement/reference points,
closed-loop co-simulation (plant and reference FMUs) against the Python sampled-data run, and bad parameters/inputs."""
import os
import shutil
import sys

import numpy as np
import pytest

from geosmc.compare import build_scenario, make_controllers
from geosmc.compare.fmu_backend import controller_fmu, run_fmu
from geosmc.compare.run import StepLog
from geosmc.control import Reference
from geosmc.lie import SE2, SO3
from geosmc.simulate.simulator import simulate

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
FMU_DIR = os.path.join(ROOT, "build", "fmus")
NEEDED = ["SpacecraftMRPFeedback", "SpacecraftQuaternionSMC", "UnicycleKanayama", "UnicycleSamson", "SpacecraftSMC",
          "UnicycleSMC", "Spacecraft3RW", "Unicycle", "AttitudeReference", "Lemniscate"]


def _instance(fmu_dir, model, params):
    from geosmc.cosim.master import FMUInstance

    inst = FMUInstance(model, os.path.join(fmu_dir, model + ".fmu"))
    inst.initialize(params)
    return inst


SPACECRAFT = ("mrp_pd", "quaternion_smc")
UNICYCLE = ("kanayama", "samson")


@pytest.mark.parametrize("name", SPACECRAFT)
def test_spacecraft_fmu_matches_python_at_random_points(fmu_dir, name):
    sc = build_scenario("spacecraft_track")
    law = make_controllers(sc, [name])[name]
    model, params = controller_fmu(law, sc)
    inst = _instance(fmu_dir, model, params)
    rng = np.random.default_rng(11)
    S = sc.system
    try:
        for _ in range(20):
            R_d = SO3.exp(rng.normal(size=3))
            R = R_d @ SO3.exp(rng.normal(size=3) * rng.uniform(0.01, 1.0))
            Om, pd = rng.normal(size=3) * 0.02, rng.normal(size=3) * 100.0
            Od, Odd = rng.normal(size=3) * 0.01, rng.normal(size=3) * 1e-3
            p = S.momentum(Om, pd)
            tau, d = law.evaluate(R, np.zeros(3), pd, p, Reference(R_d, Od, Odd))
            for k, v in (("R", R), ("R_d", R_d), ("Omega", Om), ("phi_dot", pd), ("Omega_d", Od), ("Omega_d_dot", Odd)):
                inst.set(k, np.ravel(v))
            np.testing.assert_allclose(inst.get("tau"), tau, rtol=1e-11, atol=1e-13)
            for k in ("V_G", "W", "pose_error_fro", "xi_e_norm"):
                assert inst.get(k)[0] == pytest.approx(d[k], rel=1e-10, abs=1e-14), k
            if name == "quaternion_smc":
                assert inst.get("varsigma_norm")[0] == pytest.approx(d["varsigma_norm"], rel=1e-10)
            else:
                np.testing.assert_allclose(inst.get("sigma"), d["sigma"], rtol=1e-11, atol=1e-15)
    finally:
        inst.close()


@pytest.mark.parametrize("name", UNICYCLE)
def test_unicycle_fmu_matches_python_at_random_points(fmu_dir, name):
    sc = build_scenario("unicycle")
    law = make_controllers(sc, [name])[name]
    model, params = controller_fmu(law, sc)
    inst = _instance(fmu_dir, model, params)
    rng = np.random.default_rng(12)
    try:
        for _ in range(20):
            pd = rng.normal(size=3) * [1.0, 1.0, 2.0]
            pe = rng.normal(size=3) * [0.5, 0.5, 1.0]
            g_d, g = SE2.from_pose(*pd), SE2.from_pose(*pe)
            sd = rng.normal(size=2) * 3.0
            xi_d = np.array([rng.uniform(0.05, 0.2), 0.0, rng.normal() * 0.2])
            xi_dd = np.array([rng.normal() * 0.01, 0.0, rng.normal() * 0.02])
            tau, d = law.evaluate(g, np.zeros(2), sd, np.zeros(0), Reference(g_d, xi_d, xi_dd))
            vals = {"x": pe[0], "y": pe[1], "theta": pe[2], "sigma_dot": sd, "x_d": pd[0], "y_d": pd[1],
                    "theta_d": pd[2], "nu_d": xi_d[0], "omega_d": xi_d[2], "nu_d_dot": xi_dd[0],
                    "omega_d_dot": xi_dd[2]}
            for k, v in vals.items():
                inst.set(k, v)
            np.testing.assert_allclose(inst.get("tau"), tau, rtol=1e-10, atol=1e-12)
            for k in ("V_G", "W", "varsigma_norm", "pose_error_fro", "xi_e_norm"):
                assert inst.get(k)[0] == pytest.approx(d[k], rel=1e-10, abs=1e-13), k
            np.testing.assert_allclose(inst.get("error_posture"), d["error_posture"], rtol=1e-12, atol=1e-14)
    finally:
        inst.close()


@pytest.mark.parametrize("spec, T", [("spacecraft_track", 20.0), ("unicycle", 0.3)])
def test_closed_loop_fmu_vs_python(fmu_dir, spec, T):
    """Every controller of the spec co-simulated as FMUs vs the Python sampled-data run: the per-step torques and
    errors agree to rounding (same ZOH, same RK4 plant step)."""
    sc = build_scenario(spec)
    for name, law in make_controllers(sc).items():
        f = run_fmu(sc, law, T, fmu_dir)
        log = StepLog(law)
        simulate(log, sc.reference, sc.x0, T, n_out=2, sample_time=sc.h, actuator=sc.actuator(),
                 plant_integrator="rk4", substep=sc.h_int)
        n = len(f["t"])
        tau_py = np.array(log.tau[:n])
        scale = np.max(np.abs(tau_py))
        assert np.max(np.abs(f["tau"] - tau_py)) <= 1e-11 * scale, name
        assert np.max(np.abs(f["err"] - np.array(log.err[:n]))) <= 1e-11, name


@pytest.mark.parametrize("model, params, msg", [
    ("SpacecraftMRPFeedback", {"K": -1.0}, "parameter K must be > 0"),
    ("SpacecraftMRPFeedback", {"P": [1, 2, 0, 2, 1, 0, 0, 0, 1]}, "parameter P must be positive definite"),
    ("SpacecraftQuaternionSMC", {"epsilon": 0.0}, "parameter epsilon must be > 0"),
    ("UnicycleKanayama", {"K_y": 0.0}, "parameter K_y must be > 0"),
    ("UnicycleSamson", {"c_V": -1.0}, "parameter c_V must be >= 0"),
])
def test_fmu_bad_parameters(fmu_dir, model, params, msg):
    from geosmc.cosim.master import FMUError, FMUInstance

    inst = FMUInstance(model, os.path.join(fmu_dir, model + ".fmu"))
    try:
        with pytest.raises(FMUError, match=msg):
            inst.initialize(params)
    finally:
        inst.close()


@pytest.mark.parametrize("model", ["SpacecraftMRPFeedback", "SpacecraftQuaternionSMC"])
def test_fmu_rejects_non_rotation(fmu_dir, model):
    from geosmc.cosim.master import FMUError

    inst = _instance(fmu_dir, model, {})
    try:
        inst.set("R", [1, 0, 0, 0, 1, 0, 0, 0, 2.0])
        with pytest.raises(FMUError, match="input R is not a rotation matrix"):
            inst.get("tau")
    finally:
        inst.close()


def test_short_fuzz_baseline_fmus(tmp_path):
    """The project's FMU fuzz harness (fmu_src/fuzz/run.py: random FMI 2.0 / 3.0 call sequences, hostile values,
    ASan + UBSan, watchdog, non-finite-with-OK check), 3000 calls per baseline FMU and version."""
    import importlib.util

    if shutil.which(os.environ.get("CC", "cc").split()[0]) is None:
        pytest.skip("no C compiler")
    spec = importlib.util.spec_from_file_location("geosmc_fuzz_run", os.path.join(ROOT, "fmu_src", "fuzz", "run.py"))
    run = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(run)
    cc, inc = run.build.find_cc(), run.build.fmi_include_dir()
    out = os.path.join(ROOT, "build", "fuzz")
    for model in run.build.BASELINE_MODELS:
        if hasattr(run, "generate"):  # the harness's generated files (vr.h, …) are written before its builds
            run.generate(model, out)
        for version in (2, 3):
            ok, msg = run.run_fuzz(run.harness(model, version, cc, inc, out), 3000, 20261215)
            assert ok, msg
            import re

            calls = re.search(r"FMI[23]: (\d+) calls", msg)
            assert calls and int(calls.group(1)) >= 3000, msg


@pytest.mark.parametrize("model", ["SpacecraftMRPFeedback", "SpacecraftQuaternionSMC", "UnicycleKanayama",
                                   "UnicycleSamson"])
def test_fmi3_equals_fmi2(fmu_dir, model):
    """The FMI 3.0 build of each baseline FMU (same model.c) returns bitwise the FMI 2.0 outputs at random inputs."""
    sys.path.insert(0, os.path.join(ROOT, "tests", "fmu"))
    from fmutools import Slave

    p3 = os.path.join(fmu_dir, "fmi3", model + ".fmu")
    if not os.path.exists(p3):
        pytest.skip("FMI 3.0 FMUs not built")
    spacecraft = model.startswith("Spacecraft")
    params = {"tau_max": 0.0}  # unclipped, so that every random input gives a different torque
    s2 = Slave(os.path.join(fmu_dir, model + ".fmu"), 2, "a", params)
    s3 = Slave(p3, 3, "b", params)
    rng = np.random.default_rng(5)
    outs = (["tau", "V_G", "W", "pose_error_fro", "xi_e_norm", "attitude_error"] + (["sigma"] if "MRP" in model else [])
            + (["varsigma_norm"] if "Quaternion" in model else [])) if spacecraft else \
        ["tau", "V_G", "W", "varsigma_norm", "pose_error_fro", "xi_e_norm", "error_posture"]
    taus = []
    for _ in range(10):
        if spacecraft:
            R_d = SO3.exp(rng.normal(size=3))
            vals = {"R": (R_d @ SO3.exp(rng.normal(size=3))).ravel(), "R_d": R_d.ravel(),
                    "Omega": rng.normal(size=3) * 0.02, "phi_dot": rng.normal(size=3) * 100,
                    "Omega_d": rng.normal(size=3) * 0.01, "Omega_d_dot": rng.normal(size=3) * 1e-3}
        else:
            vals = {k: rng.normal() for k in ("x", "y", "theta", "x_d", "y_d", "theta_d", "omega_d", "nu_d_dot",
                                              "omega_d_dot")}
            vals.update(nu_d=rng.uniform(0.05, 0.2), sigma_dot=rng.normal(size=2))
        for k, v in vals.items():
            s2.set(k, v)
            s3.set(k, v)
        for k in outs:
            np.testing.assert_array_equal(s3.get(k), s2.get(k), err_msg=k)
        taus.append(s2.get("tau"))
    assert len({tuple(t) for t in taus}) == len(taus)  # the outputs follow the inputs (no stale values compared)
