"""The FMUs' start values and default experiments are the built-in specs' values (FMI 2.0 and FMI 3.0).

The mapping below is the contract between a spec and the FMU variables (stated here, independently of the code that
wires a co-simulation): a user who loads an FMU into another tool gets the built-in scenario.
"""
import math

import numpy as np
import pytest
from fmpy import read_model_description

from geosmc.spec import load_spec


def unicycle_contract(s, smooth):
    """``smooth``: the same spec with controller.kind = "smooth_smc" (its defaults are the FMU's smooth_* starts; the
    paper's controller, kinematic = 1, is the FMU's default)."""
    p, c, r, i = s["plant"], s["controller"], s["reference"], s["initial"]
    sc = smooth["controller"]
    assert c["kind"] == "geometric_smc" and (sc["lambda"], sc["k_s"]) == (c["lambda"], c["k_s"])
    phys = {k: p[k] for k in ("mu", "J_R", "J_sigma", "rho", "d")}
    return {
        "Unicycle": {**phys, "x0": i["x0"], "y0": i["y0"], "theta0": i["theta0"], "sigma0": i["sigma0"],
                     "sigma_dot0": i["sigma_dot0"], "h_int": s["run"]["h_int"], "tau_max": p["tau_max"]},
        "UnicycleSMC": {**phys, **{k: c[k] for k in ("lambda", "k_s", "k_b", "k_1", "k_2")}, "kinematic": 1,
                        **{k: sc[k] for k in ("smooth_k_1", "smooth_k_2", "k_12", "c_nu", "c_omega")}},
        "Lemniscate": {k: r[k] for k in ("a_x", "w_x", "a_y", "w_y")},
        # the pose sensor of the noisy loop (plant.pose_noise, heading_noise, noise_seed; 0 = off), sampled every h
        "PoseSensor": {"sigma_p": p["pose_noise"], "sigma_theta": p["heading_noise"], "seed": p["noise_seed"],
                       "h": s["run"]["h"]},
    }


def spacecraft_contract(slew, track):
    p, c, r, i = slew["plant"], slew["controller"], slew["reference"], slew["initial"]
    return {
        "Spacecraft3RW": {"J": p["J"], "Js": p["Js"], "tau_max": p["tau_max"], "phi_dot_max": p["phi_dot_max"],
                          "q0": i["q0"], "Omega0": i["Omega0"], "phi_dot0": i["phi_dot0"],
                          "h_int": slew["run"]["h_int"]},
        "SpacecraftSMC": {"J": p["J"], "Js": p["Js"], "tau_max": p["tau_max"], "lambda": c["lambda"],
                          "k_s": c["k_s"]},
        # the slew is the default mode (1); the track spec's profile is the default of amp and freq
        "AttitudeReference": {"mode": 1, "axis": r["axis"], "angle": r["angle"], "t0": r["t0"], "T": r["T"],
                              "amp": track["reference"]["amp"], "freq": track["reference"]["freq"]},
    }


def start_values(path) -> dict:
    """name -> start value(s) as a flat float array (FMI 2.0 scalars name[i,j] regrouped by array name)."""
    md = read_model_description(str(path))
    out = {}
    for v in md.modelVariables:
        if v.start is None:
            continue
        base = v.name.split("[")[0]
        vals = [float(x) for x in str(v.start).split()]
        out.setdefault(base, []).extend(vals)
    return {k: np.asarray(v) for k, v in out.items()}, md.defaultExperiment


CASES = [("unicycle", lambda: (unicycle_contract(load_spec("unicycle"),
                                                 load_spec("unicycle", ["controller.kind=smooth_smc"])),
                               load_spec("unicycle"))),
         ("spacecraft_slew", lambda: (spacecraft_contract(load_spec("spacecraft_slew"), load_spec("spacecraft_track")),
                                      load_spec("spacecraft_slew")))]


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
@pytest.mark.parametrize("name,make", CASES, ids=[c[0] for c in CASES])
def test_fmu_defaults_are_the_builtin_spec(fmu_dir, version, name, make):
    contract, spec = make()
    folder = fmu_dir if version == "fmi2" else fmu_dir / "fmi3"
    for model, expected in contract.items():
        starts, exp = start_values(folder / f"{model}.fmu")
        for var, value in expected.items():
            want = np.asarray(value, float).reshape(-1)
            assert var in starts, f"{model}.{var} has no start value"
            assert np.array_equal(starts[var], want), f"{model}.{var}: FMU {starts[var]} ≠ spec {want}"
        assert exp.stopTime is not None and math.isclose(float(exp.stopTime), spec["run"]["t_end"], rel_tol=0)
        assert math.isclose(float(exp.stepSize), spec["run"]["h"], rel_tol=0), model


def test_smooth_smc_defaults_are_the_python_class_defaults():
    """The spec's smooth_smc table takes SE2SmoothController's defaults (smooth_k_1, smooth_k_2 are its k_1, k_2)."""
    from geosmc.kinematic import SE2SmoothController

    k = SE2SmoothController()
    c = load_spec("unicycle", ["controller.kind=smooth_smc"])["controller"]
    assert (c["smooth_k_1"], c["smooth_k_2"], c["k_12"], c["c_nu"], c["c_omega"]) == \
        (k.k_1, k.k_2, k.k_12, k.c_nu, k.c_omega) == (0.01, 1.25e-4, 8e-4, 100.0, 8000.0)
