"""Bad input: NaN/Inf inputs and parameters, invalid parameters, non-rotation
attitude inputs.  Each asserts the returned status and that the logged
message names the variable."""
import math

import numpy as np
import pytest

from fmutools import MODELS, expm_so3

FMI_ERROR = 3

FIRST_INPUT = {"Spacecraft3RW": "tau[2]", "SpacecraftSMC": "Omega_d[3]", "Unicycle": "tau[1]",
               "UnicycleSMC": "theta_d", "AttitudeSensor": "Omega[2]", "PoseSensor": "theta"}
A_PARAM = {"Spacecraft3RW": "J[2,2]", "SpacecraftSMC": "k_s", "AttitudeReference": "angle",
           "Unicycle": "rho", "UnicycleSMC": "k_b", "Lemniscate": "w_y", "AttitudeSensor": "sigma_R",
           "PoseSensor": "sigma_p"}


def outputs_finite(inst):
    names = [v.name for v in inst.md.modelVariables if v.causality == "output"]
    vals = inst.fmu.getReal([inst.vr[n] for n in names])
    return all(math.isfinite(v) for v in vals)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
@pytest.mark.parametrize("model", sorted(FIRST_INPUT))
def test_nonfinite_input_rejected(make, model, bad):
    inst = make(model)
    assert inst.init() == 0
    name = FIRST_INPUT[model]
    assert inst.set(**{name: bad}) == FMI_ERROR
    assert name in inst.messages() and "non-finite" in inst.messages()
    assert outputs_finite(inst)          # previous (finite) outputs, no NaN ever
    assert inst.step(0.0, 0.1) == FMI_ERROR  # instance is in the error state


@pytest.mark.parametrize("bad", [math.nan, math.inf])
@pytest.mark.parametrize("model", MODELS)
def test_nonfinite_parameter_rejected(make, model, bad):
    inst = make(model)
    inst.fmu.setupExperiment(startTime=0.0)
    name = A_PARAM[model]
    st = inst.set(**{name: bad})
    assert st == FMI_ERROR
    assert name in inst.messages()


@pytest.mark.parametrize("model,params,expect", [
    ("Spacecraft3RW", {"J[1,2]": 5.0}, ["J", "symmetric"]),
    ("Spacecraft3RW", {"J[3,3]": -600.0}, ["J", "positive definite"]),
    ("Spacecraft3RW", {"J[1,2]": 1000.0, "J[2,1]": 1000.0}, ["J", "positive definite"]),  # symmetric, indefinite
    ("Spacecraft3RW", {"Js[2]": 0.0}, ["Js[2]", "> 0"]),
    ("Spacecraft3RW", {"h_int": 0.0}, ["h_int", "> 0"]),
    ("Spacecraft3RW", {"q0": [0, 0, 0, 0]}, ["q0", "nonzero"]),
    ("SpacecraftSMC", {"J[1,1]": 0.0}, ["J", "positive definite"]),
    ("SpacecraftSMC", {"J[2,3]": 1.0}, ["J", "symmetric"]),
    ("SpacecraftSMC", {"Js[1]": -1.0}, ["Js[1]", "> 0"]),
    ("SpacecraftSMC", {"lambda": 0.0}, ["lambda", "> 0"]),
    ("SpacecraftSMC", {"k_s": -1.0}, ["k_s", "> 0"]),
    ("Unicycle", {"mu": 0.0}, ["mu", "> 0"]),
    ("Unicycle", {"J_R": -1.0}, ["J_R", "> 0"]),
    ("Unicycle", {"J_sigma": 0.0}, ["J_sigma", "> 0"]),
    ("Unicycle", {"rho": 0.0}, ["rho", "> 0"]),
    ("Unicycle", {"d": -0.1}, ["d", "> 0"]),
    ("Unicycle", {"h_int": -1e-3}, ["h_int", "> 0"]),
    ("UnicycleSMC", {"lambda": 0.0}, ["lambda", "> 0"]),
    ("UnicycleSMC", {"k_s": 0.0}, ["k_s", "> 0"]),
    ("UnicycleSMC", {"k_1": 0.0}, ["k_1", "> 0"]),
    ("UnicycleSMC", {"k_2": -0.1}, ["k_2", "> 0"]),
    ("UnicycleSMC", {"k_b": 2.0}, ["k_b", "> 2"]),
    ("UnicycleSMC", {"rho": 0.0}, ["rho", "> 0"]),
    ("UnicycleSMC", {"kinematic": 0}, ["kinematic", "1", "2", "got 0"]),
    ("UnicycleSMC", {"kinematic": 3}, ["kinematic", "got 3"]),
    # k_12^2 = 4e-6 > smooth_k_1 smooth_k_2 = 0.01 * 1.25e-4 = 1.25e-6 (defaults): V not positive definite
    ("UnicycleSMC", {"kinematic": 2, "k_12": 2e-3}, ["k_12", "k_12^2 < smooth_k_1 smooth_k_2", "4e-06", "1.25e-06"]),
    ("UnicycleSMC", {"kinematic": 2, "smooth_k_1": 0.005, "smooth_k_2": 1e-4, "k_12": 8e-4},
     ["k_12^2 < smooth_k_1 smooth_k_2"]),
    ("UnicycleSMC", {"kinematic": 2, "k_12": 0.0}, ["k_12", "> 0"]),
    ("UnicycleSMC", {"kinematic": 2, "smooth_k_2": -1e-4}, ["smooth_k_2", "> 0"]),
    ("UnicycleSMC", {"kinematic": 2, "c_nu": 0.0}, ["c_nu", "> 0"]),
    ("UnicycleSMC", {"kinematic": 2, "c_omega": 1e10}, ["c_omega", "outside its range"]),
    ("AttitudeReference", {"T": 0.0}, ["T", "> 0"]),
    ("AttitudeReference", {"axis": [0, 0, 0]}, ["axis", "nonzero"]),
    ("AttitudeReference", {"mode": 3}, ["mode"]),
])
def test_invalid_parameters_fail_exit_initialization(make, model, params, expect):
    inst = make(model)
    st = inst.init(**params)
    assert st == FMI_ERROR
    msg = inst.messages()
    for e in expect:
        assert e in msg, msg
    assert inst.step(0.0, 0.1) == FMI_ERROR


@pytest.mark.parametrize("kinematic,params", [(1, {"k_12": 2e-3}), (2, {"k_b": 2.0})])
def test_unicycle_rules_of_the_unused_controller_do_not_apply(make, kinematic, params):
    """k_12^2 < smooth_k_1 smooth_k_2 is the smooth controller's rule, k_b > 2 the paper's: each is checked only when
    its controller is selected (the ranges of variables.json always are)."""
    inst = make("UnicycleSMC")
    assert inst.init(kinematic=kinematic, **params) == 0, inst.messages()
    assert inst.step(0.0, 0.1) == 0
    assert np.all(np.isfinite(inst.get("tau")))


@pytest.mark.parametrize("which", ["R", "R_d"])
def test_attitude_input_not_rotation(make, which):
    inst = make("SpacecraftSMC")
    assert inst.init() == 0
    Rt = expm_so3([0.3, -0.2, 0.5]).ravel()
    # within the 1e-6 tolerance: accepted
    R_ok = Rt.copy()
    R_ok[0] += 1e-8
    assert inst.set(**{which: R_ok}) == 0
    assert inst.step(0.0, 0.1) == 0
    assert np.all(np.isfinite(inst.get("tau")))
    # beyond the tolerance: error at evaluation, message names the input
    R_bad = Rt.copy()
    R_bad[4] += 1e-5
    assert inst.set(**{which: R_bad}) == 0
    assert inst.step(0.1, 0.1) == FMI_ERROR
    assert f"input {which} is not a rotation matrix" in inst.messages()


def test_reflection_rejected(make):
    inst = make("SpacecraftSMC", kind="ME")
    assert inst.init() == 0
    inst.set(R_d=np.diag([1.0, 1.0, -1.0]).ravel())   # orthogonal, det = -1
    st, _ = inst.try_get("tau")
    assert st == FMI_ERROR
    assert "input R_d is not a rotation matrix" in inst.messages()
    assert "det = -1" in inst.messages()


def test_not_rotation_at_initialization(make):
    inst = make("SpacecraftSMC")
    st = inst.init(**{"R[1,1]": 2.0})
    assert st == FMI_ERROR
    assert "input R is not a rotation matrix" in inst.messages()
