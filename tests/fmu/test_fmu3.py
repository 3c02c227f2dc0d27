"""The FMI 3.0 FMUs (build/fmus/fmi3/): validation, every FMU run by fmpy against its FMI 2.0 twin and against
closed forms, both closed loops through a Gauss-Seidel loop on fmpy's FMU3Slave against the same loop on FMI 2.0,
array variables, lazy evaluation, reset and the hardening of fmi3_glue.c."""
import ctypes
import os

import numpy as np
import pytest

from fmutools import FMU_DIR, MODELS, Slave, base_name, gauss_seidel

FMI_ERROR = 3
F2 = lambda m: os.path.join(FMU_DIR, m + ".fmu")          # noqa: E731
F3 = lambda m: os.path.join(FMU_DIR, "fmi3", m + ".fmu")  # noqa: E731


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("model", MODELS)
def test_validate_fmu_clean(fmu_dir, model, version):
    from fmpy.validation import validate_fmu
    assert validate_fmu(F2(model) if version == 2 else F3(model)) == []


@pytest.mark.parametrize("model", MODELS)
def test_fmi3_model_description(fmu_dir, model):
    """Same variables as FMI 2.0 (arrays as one variable with <Dimension>), same defaults, CS and ME."""
    from fmpy import read_model_description
    m2, m3 = read_model_description(F2(model)), read_model_description(F3(model))
    assert m3.fmiVersion == "3.0" and m3.coSimulation is not None and m3.modelExchange is not None
    v3 = {v.name: v for v in m3.modelVariables}
    assert v3["time"].causality == "independent" and v3["time"].valueReference == 0
    scalars = {}
    for v in m2.modelVariables:
        scalars.setdefault(base_name(v.name), []).append(v)
    assert set(scalars) == set(v3) - {"time"}
    for base, sc in scalars.items():
        v = v3[base]
        n = int(np.prod([int(d.start) for d in v.dimensions])) if v.dimensions else 1
        assert n == len(sc), base
        assert v.causality == sc[0].causality and v.variability == sc[0].variability, base
        if sc[0].start is not None:
            s3 = np.atleast_1d(np.array(str(v.start).split(), float)) if isinstance(v.start, str) \
                else np.atleast_1d(np.asarray(v.start, float))
            np.testing.assert_array_equal(s3, [float(x.start) for x in sc])
    assert m3.numberOfContinuousStates == m2.numberOfContinuousStates
    assert m3.defaultExperiment.stopTime == m2.defaultExperiment.stopTime
    assert m3.defaultExperiment.stepSize == m2.defaultExperiment.stepSize
    if "R" in v3:
        assert [int(d.start) for d in v3["R"].dimensions] == [3, 3]


START = {
    "Lemniscate": {},
    "AttitudeReference": {"T": 1.5},
    "Unicycle": {"tau[1]": 0.003, "tau[2]": 0.001},
    "Spacecraft3RW": {"Omega0[1]": 0.05, "Omega0[2]": -0.1, "phi_dot0[3]": 30.0, "tau[1]": 0.05, "h_int": 0.01},
    "UnicycleSMC": {"x": 0.3, "theta": 0.2, "nu_d": 0.1},
    "SpacecraftSMC": {"Omega[1]": 0.01, "phi_dot[2]": 5.0, "R_d[1,1]": 1.0},
    # noise on, a new sample at every output point (h = the output interval)
    "AttitudeSensor": {"Omega[1]": 0.01, "sigma_R": 1e-3, "sigma_Omega": 1e-4, "seed": 3, "h": 0.25},
    "PoseSensor": {"x": 0.3, "theta": 0.2, "sigma_p": 1e-3, "sigma_theta": 1e-2, "seed": 5, "h": 0.25},
}


@pytest.mark.parametrize("fmi_type", ["CoSimulation", "ModelExchange"])
@pytest.mark.parametrize("model", MODELS)
def test_simulate_fmu_fmi3_equals_fmi2(fmu_dir, model, fmi_type):
    """fmpy.simulate_fmu runs each FMI 3.0 FMU (CS, and ME with fmpy's CVode) and gives the FMI 2.0 result."""
    from fmpy import simulate_fmu
    s2 = START[model]
    s3 = {}
    for k, v in s2.items():  # FMI 3.0 start values are given per array variable
        base = k.split("[")[0]
        if "[" in k:
            s3.setdefault(base, {})[k] = v
        else:
            s3[k] = v
    from fmpy import read_model_description
    md3 = {v.name: v for v in read_model_description(F3(model)).modelVariables}
    md2 = read_model_description(F2(model))
    start3 = {}
    for base, v in s3.items():
        if isinstance(v, dict):
            full = [float(x.start) for x in md2.modelVariables if base_name(x.name) == base]
            names = [x.name for x in md2.modelVariables if base_name(x.name) == base]
            for k, val in v.items():
                full[names.index(k)] = val
            start3[base] = full
        else:
            start3[base] = v
    assert set(start3) <= set(md3)
    kw = dict(fmi_type=fmi_type, stop_time=3.0, output_interval=0.25, relative_tolerance=1e-10)
    r2 = simulate_fmu(F2(model), start_values=s2, **kw)
    r3 = simulate_fmu(F3(model), start_values=start3, **kw)
    np.testing.assert_array_equal(r3["time"], r2["time"])
    worst = 0.0
    for name in r3.dtype.names[1:]:
        a = np.asarray(r3[name], float).reshape(len(r3), -1)
        b = np.column_stack([r2[n] for n in r2.dtype.names if base_name(n) == name])
        assert a.shape == b.shape, name
        worst = max(worst, float(np.max(np.abs(a - b))))
    print(f"\n{model} {fmi_type}: max |FMI3 - FMI2| = {worst:.1e}")
    assert worst == 0.0


def test_fmi3_lemniscate_and_unicycle_closed_form(fmu_dir):
    """The FMI 3.0 run itself against the mathematics (not only against FMI 2.0)."""
    from fmpy import simulate_fmu
    r = simulate_fmu(F3("Lemniscate"), stop_time=20.0, output_interval=0.5)
    np.testing.assert_allclose(r["x_d"], 0.8 * np.cos(0.1 * r["time"]), atol=1e-15)
    np.testing.assert_allclose(r["y_d"], 0.6 * np.sin(0.2 * r["time"]), atol=1e-15)
    c = 0.003
    u = simulate_fmu(F3("Unicycle"), stop_time=5.0, output_interval=0.5, start_values={"tau": [c, c]})
    acc = c / (6e-5 + 0.05 ** 2 * 3.0 / 2)
    np.testing.assert_allclose(u["sigma_dot"][:, 0], acc * u["time"], rtol=1e-11, atol=1e-13)
    np.testing.assert_allclose(u["x"], -1 + np.cos(-np.pi / 4) * 0.05 * acc * u["time"] ** 2 / 2, rtol=1e-11)


UNI = (("x", "y", "theta", "sigma_dot"), ("x_d", "y_d", "theta_d", "nu_d", "omega_d", "nu_d_dot", "omega_d_dot"))
SC = (("R", "Omega", "phi_dot"), ("R_d", "Omega_d", "Omega_d_dot"))


def closed_loop(version, system, n):
    f = F2 if version == 2 else F3
    if system in ("unicycle", "unicycle_smooth"):
        insts = (Slave(f("Unicycle"), version, "plant"), Slave(f("Lemniscate"), version, "ref"),
                 Slave(f("UnicycleSMC"), version, "ctl", {"kinematic": 2} if system == "unicycle_smooth" else None))
        outs, h = UNI, 1e-3
        record = [("plant", v) for v in ("x", "y", "theta", "sigma", "sigma_dot")] + \
                 [("ctl", v) for v in ("tau", "W", "pose_error_fro")]
    else:
        insts = (Slave(f("Spacecraft3RW"), version, "plant", {"q0": [0.9, 0.1, -0.3, 0.2]}),
                 Slave(f("AttitudeReference"), version, "ref"), Slave(f("SpacecraftSMC"), version, "ctl"))
        outs, h = SC, 0.1
        record = [("plant", v) for v in ("R", "Omega", "phi_dot", "p")] + \
                 [("ctl", v) for v in ("tau", "W", "attitude_error")]
    try:
        rec = gauss_seidel(*insts, *outs, h, n, record)
        evals = [i.evaluations() for i in insts]
    finally:
        for i in insts:
            i.close()
    return rec, evals


@pytest.mark.parametrize("system,n", [("unicycle", 4000), ("unicycle_smooth", 4000), ("spacecraft", 3000)])
def test_closed_loops_fmi3_equal_fmi2(fmu_dir, system, n):
    """Both closed loops with the built-in scenarios' defaults (unicycle 4 s at 1 ms, spacecraft 300 s at 0.1 s):
    FMI 3.0 through FMU3Slave equals FMI 2.0 through FMU2Slave, and costs the same evaluations (per step 4 m + 1
    for the plant with m = 1 RK4 sub-step, 1 for the reference, 1 for the controller)."""
    r2, e2 = closed_loop(2, system, n)
    r3, e3 = closed_loop(3, system, n)
    dev = {k: float(np.max(np.abs(r3[k] - r2[k]))) for k in r2}
    print(f"\n{system} closed loop FMI3 vs FMI2 max abs deviation: {max(dev.values()):.1e}; evaluations {e3}")
    assert max(dev.values()) == 0.0, dev
    assert e2 == e3
    # initialization: 1 each; at each of the n + 1 communication points the controller is evaluated once (new
    # inputs) and the plant once (new tau: its first RK4 stage, read here before the step); per step the plant
    # adds 3 RK4 stages and 1 output evaluation at the new state, the reference 1 at the new time
    assert e3 == [1 + (n + 1) + 4 * n, 1 + n, 1 + (n + 1)]
    err = r3["ctl.attitude_error"] if system == "spacecraft" else r3["ctl.pose_error_fro"]
    assert np.all(np.isfinite(err))
    if system == "unicycle":
        assert err[-1] < 0.5 * err[0]


def test_fmi3_unicycle_smooth_bad_parameter_is_error(fmu_dir):
    """FMI 3.0 checks the same rules as FMI 2.0 (one model.c): k_12^2 < smooth_k_1 smooth_k_2 with kinematic = 2."""
    from fmpy.fmi3 import FMU3Slave
    from fmpy.fmi1 import FMICallException
    from fmpy import extract, read_model_description
    d = extract(F3("UnicycleSMC"))
    md = read_model_description(d)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    log = []
    fmu = FMU3Slave(guid=md.guid, unzipDirectory=d, modelIdentifier="UnicycleSMC", instanceName="bad")
    fmu.instantiate(loggingOn=True, logMessage=lambda env, st, cat, msg: log.append(msg.decode()))
    try:
        fmu.enterInitializationMode(startTime=0.0)
        fmu.setInt32([vr["kinematic"]], [2])
        fmu.setFloat64([vr["k_12"]], [2e-3])
        with pytest.raises(FMICallException) as e:
            fmu.exitInitializationMode()
        assert e.value.status == FMI_ERROR
        assert any("k_12^2 < smooth_k_1 smooth_k_2" in m for m in log), log
    finally:
        fmu.freeInstance()
        fmu.freeLibrary()


def test_fmi3_reset_reproduces_fresh_instance(fmu_dir):
    a = Slave(F3("Spacecraft3RW"), 3, "a", {"Omega0": [0.1, 0.2, 0.3], "h_int": 0.05})
    for k in range(20):
        a.set("tau", [0.1, -0.1, 0.05])
        a.step(k * 0.1, 0.1)
    a.fmu.reset()
    assert a.evaluations() == 0
    a.initialize({"phi_dot0": [1.0, 2.0, 3.0]})
    b = Slave(F3("Spacecraft3RW"), 3, "b", {"phi_dot0": [1.0, 2.0, 3.0]})
    for k in range(20):
        for s in (a, b):
            s.set("tau", [0.01 * k, 0.0, -0.02])
            s.step(k * 0.1, 0.1)
    for v in ("R", "q", "Omega", "phi", "phi_dot", "p", "h_inertial", "q_raw", "E", "tau_eff", "J", "h_int"):
        np.testing.assert_array_equal(a.get(v), b.get(v))
    assert a.evaluations() == b.evaluations()
    a.close()
    b.close()


# ------------------------------------------------------------------ array access and hardening of fmi3_glue.c
class Raw:
    """Raw ctypes calls into an FMI 3.0 instance (no argtypes: NULL pointers and wrong counts get through)."""

    def __init__(self, model, kind="CS", params=None):
        self.s = Slave(F3(model), 3, "raw", params) if kind == "CS" else None
        self.lib = ctypes.CDLL(self.s.fmu.dll._name)
        self.c = ctypes.c_void_p(self.s.fmu.component)

    def __call__(self, fname, *args):
        f = getattr(self.lib, fname)
        f.restype = ctypes.c_int
        return f(self.c, *args)

    def msg(self):
        return " | ".join(self.s.log)


def vrs(*v):
    return (ctypes.c_uint32 * len(v))(*v)


def test_fmi3_array_access(fmu_dir):
    r = Raw("SpacecraftSMC")
    vr = {v.name: v.valueReference for v in r.s.md.modelVariables}
    out = (ctypes.c_double * 10)()
    # R (3x3) and time in one call: 9 + 1 values, row-major
    assert r("fmi3GetFloat64", vrs(vr["R"], 0), ctypes.c_size_t(2), out, ctypes.c_size_t(10)) == 0
    np.testing.assert_array_equal(list(out), [1, 0, 0, 0, 1, 0, 0, 0, 1, 0.0])
    # wrong nValues
    assert r("fmi3GetFloat64", vrs(vr["R"]), ctypes.c_size_t(1), out, ctypes.c_size_t(3)) == FMI_ERROR
    assert "nValues = 3, but the value references have 9 values" in r.msg()


def test_fmi3_setting_time_or_output_rejected(fmu_dir):
    r = Raw("Lemniscate")
    one = (ctypes.c_double * 1)(1.0)
    assert r("fmi3SetFloat64", vrs(0), ctypes.c_size_t(1), one, ctypes.c_size_t(1)) == FMI_ERROR
    assert "variable time is not an input or parameter" in r.msg()


def test_fmi3_int32_parameter_and_type_check(fmu_dir):
    from fmpy.fmi3 import FMU3Slave  # noqa: F401
    s = Slave(F3("AttitudeReference"), 3, "att", {"mode": 2, "amp": [0.2, 0.2, 0.2], "freq": [0.05, 0.07, 0.03]})
    vr = s.vrs["mode"]
    assert s.fmu.getInt32([vr]) == [2]
    r = Raw.__new__(Raw)
    r.s, r.lib, r.c = s, ctypes.CDLL(s.fmu.dll._name), ctypes.c_void_p(s.fmu.component)
    out = (ctypes.c_double * 1)()
    assert r("fmi3GetFloat64", vrs(vr), ctypes.c_size_t(1), out, ctypes.c_size_t(1)) == FMI_ERROR
    assert "variable mode (value reference" in r.msg() and "has another type" in r.msg()


@pytest.mark.parametrize("fname", ["fmi3GetFloat64", "fmi3SetFloat64", "fmi3GetInt32", "fmi3SetInt32",
                                   "fmi3GetBoolean", "fmi3SetBoolean", "fmi3GetString", "fmi3SetString",
                                   "fmi3GetUInt64", "fmi3SetFloat32"])
def test_fmi3_null_arrays(fmu_dir, fname):
    for null_vr in (True, False):
        r = Raw("AttitudeReference")
        buf = (ctypes.c_double * 16)()
        args = (None, ctypes.c_size_t(1), buf, ctypes.c_size_t(1)) if null_vr else \
            (vrs(1), ctypes.c_size_t(1), None, ctypes.c_size_t(9))
        assert r(fname, *args) == FMI_ERROR
        assert (f"{fname}: valueReferences is NULL" if null_vr else f"{fname}: values is NULL") in r.msg()


def test_fmi3_do_step_null_outputs_and_hardening(fmu_dir):
    r = Raw("Unicycle", params={"h_int": 1e-9})
    b = ctypes.c_bool()
    t = ctypes.c_double()
    assert r("fmi3DoStep", ctypes.c_double(0.0), ctypes.c_double(1e-3), ctypes.c_bool(True), None,
             ctypes.byref(b), ctypes.byref(b), ctypes.byref(t)) == FMI_ERROR
    assert "fmi3DoStep: an output argument is NULL" in r.msg()
    r = Raw("Unicycle", params={"h_int": 1e-9})
    assert r("fmi3DoStep", ctypes.c_double(0.0), ctypes.c_double(1.0), ctypes.c_bool(True), ctypes.byref(b),
             ctypes.byref(b), ctypes.byref(b), ctypes.byref(t)) == FMI_ERROR
    assert "h_int=1e-09" in r.msg() and "cap 100000" in r.msg()
    assert t.value == 0.0    # lastSuccessfulTime: the step did not advance


def test_fmi3_time_grid_at_large_t(fmu_dir):
    s = Slave(F3("Lemniscate"), 3, "lem", start_time=1e6)
    s.step(1e6, 1e-3)
    from fmpy.fmi1 import FMICallException
    with pytest.raises(FMICallException):
        s.step(1e6 + 3e-3, 1e-3)       # skips a step
    assert "does not match the FMU time" in " ".join(s.log)


def test_fmi3_nonfinite_derivative_is_error(fmu_dir):
    from fmpy.fmi3 import FMU3Model
    from fmpy import extract, read_model_description
    d = extract(F3("Unicycle"))
    md = read_model_description(d)
    log = []
    m = FMU3Model(guid=md.guid, unzipDirectory=d, modelIdentifier="Unicycle", instanceName="me")
    m.instantiate(logMessage=lambda env, st, cat, msg: log.append(msg.decode()))
    m.enterInitializationMode()
    m.exitInitializationMode()
    vr = {v.name: v.valueReference for v in md.modelVariables}
    m.setFloat64([vr["tau"]], [1e308, 0.0])
    dx = (ctypes.c_double * 7)()
    f = ctypes.CDLL(m.dll._name).fmi3GetContinuousStateDerivatives
    f.restype = ctypes.c_int
    assert f(ctypes.c_void_p(m.component), dx, ctypes.c_size_t(7)) == FMI_ERROR
    assert any("non-finite value (Inf) for der(sigma_dot[1])" in x for x in log)
    assert all(np.isfinite(list(dx)))
    m.freeInstance()


@pytest.mark.parametrize("model", MODELS)
def test_fmi3_header_and_xml_agree(unzipped, model):
    """The VAR3 tables compiled into the FMI 3.0 glue (vr.h) match the FMI 3.0 modelDescription: names, value
    references (row = vr), element counts, Float64/Int32."""
    import re
    import zipfile
    from fmpy import read_model_description
    with zipfile.ZipFile(F3(model)) as z:
        hdr = z.read("sources/vr.h").decode()
    names = re.findall(r'"([^"]*)"', re.search(r"VAR3_NAME\[N_VAR3\] = \{(.*?)\};", hdr).group(1))
    sizes = [int(x) for x in re.search(r"VAR3_SIZE\[N_VAR3\] = \{(.*?)\};", hdr).group(1).split(",")]
    types = [x.strip() for x in re.search(r"VAR3_TYPE\[N_VAR3\] = \{(.*?)\};", hdr).group(1).split(",")]
    md = read_model_description(F3(model))
    rows = {v.valueReference: v for v in md.modelVariables}
    assert sorted(rows) == list(range(len(names)))
    for vr, (n, size, typ) in enumerate(zip(names, sizes, types)):
        v = rows[vr]
        assert v.name == n
        assert size == (int(np.prod([int(d.start) for d in v.dimensions])) if v.dimensions else 1), n
        assert typ == {"time": "V3_TIME"}.get(n, {"Float64": "V3_FLOAT64", "Int32": "V3_INT32"}[v.type]), n


def test_fmi3_cs_with_event_mode(fmu_dir):
    """eventModeUsed = true: after initialization the instance is in Event Mode (doStep is illegal there) until
    fmi3EnterStepMode; fmi3UpdateDiscreteStates reports no discrete-state change (the models have none)."""
    from fmpy import extract, read_model_description
    from fmpy.fmi1 import FMICallException
    from fmpy.fmi3 import FMU3Slave
    d = extract(F3("Lemniscate"))
    md = read_model_description(d)
    log = []
    s = FMU3Slave(guid=md.guid, unzipDirectory=d, modelIdentifier="Lemniscate", instanceName="ev")
    s.instantiate(eventModeUsed=True, logMessage=lambda env, st, cat, msg: log.append(msg.decode()))
    s.enterInitializationMode()
    s.exitInitializationMode()
    with pytest.raises(FMICallException):
        s.doStep(0.0, 0.5)
    assert any("fmi3DoStep: illegal call sequence" in m for m in log)
    s2 = FMU3Slave(guid=md.guid, unzipDirectory=d, modelIdentifier="Lemniscate", instanceName="ev2")
    s2.instantiate(eventModeUsed=True)
    s2.enterInitializationMode()
    s2.exitInitializationMode()
    assert s2.updateDiscreteStates() == (False, False, False, False, False, 0.0)
    s2.enterStepMode()
    s2.doStep(0.0, 0.5)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    assert s2.getFloat64([vr["x_d"]]) == [pytest.approx(0.8 * np.cos(0.05), abs=1e-15)]
    s2.freeInstance()
    s.freeInstance()
