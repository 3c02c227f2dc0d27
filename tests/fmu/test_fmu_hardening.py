"""Hardening of the FMI 2.0 glue (issue 8).  Each test failed on the glue before the fix (crash, hang, or OK status
with a non-finite or silently wrong result); calls that used to crash or hang run in a subprocess with a timeout, so
that the old behaviour is a test failure, not a dead test run."""
import json
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from fmutools import FMU_DIR

FMI_ERROR = 3
HERE = os.path.dirname(os.path.abspath(__file__))

PRELUDE = """
import ctypes, json, os, sys
sys.path.insert(0, {here!r})
from fmpy import extract, read_model_description
from fmutools import Inst
def make(model, kind="CS"):
    d = extract(os.path.join({fmu_dir!r}, model + ".fmu"))
    return Inst({{model: (d, read_model_description(d))}}, model, kind)
"""


def run_isolated(code, timeout=20):
    """Run code in a fresh interpreter; returns (returncode, last stdout line parsed as JSON or None, output)."""
    src = PRELUDE.format(here=HERE, fmu_dir=FMU_DIR) + textwrap.dedent(code)
    try:
        r = subprocess.run([sys.executable, "-c", src], capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return "timeout", None, ""
    lines = [l for l in r.stdout.splitlines() if l.strip()]
    try:
        res = json.loads(lines[-1]) if lines else None
    except ValueError:
        res = None
    return r.returncode, res, r.stdout + r.stderr


NULL_FUNCS = ["fmi2GetBoolean", "fmi2SetBoolean", "fmi2GetString", "fmi2SetString",
              "fmi2GetReal", "fmi2SetReal", "fmi2GetInteger", "fmi2SetInteger"]


def test_null_value_reference_array():
    """NULL vr (or NULL values) with nvr = 1: before, fmi2Get/SetBoolean and fmi2Get/SetString read vr[0] (crash).
    One fresh interpreter runs every case (a crash fails the test instead of killing the test run)."""
    rc, res, out = run_isolated(f"""
        res = {{}}
        for fname in {NULL_FUNCS!r}:
            for null_vr in (True, False):
                inst = make("AttitudeReference")
                assert inst.init() == 0
                f = getattr(ctypes.CDLL(inst.fmu.dll._name), fname)   # no argtypes: raw pointers
                f.restype = ctypes.c_int
                buf = (ctypes.c_double * 4)()
                vr = (ctypes.c_uint * 1)(0)
                args = (None, ctypes.c_size_t(1), buf) if null_vr else (vr, ctypes.c_size_t(1), None)
                res[fname + str(null_vr)] = [f(ctypes.c_void_p(inst.c), *args), inst.messages()]
                inst.fmu.fmi2FreeInstance(inst.c)
        print(json.dumps(res))
    """, timeout=60)
    assert rc == 0, out
    for fname in NULL_FUNCS:
        st, msg = res[fname + "True"]
        assert st == FMI_ERROR and f"{fname}: vr is NULL" in msg, (fname, msg)
        st, msg = res[fname + "False"]
        assert st == FMI_ERROR and f"{fname}: value is NULL" in msg, (fname, msg)


def test_null_status_pointer():
    rc, res, out = run_isolated("""
        res = []
        for fname, kind in (("fmi2GetRealStatus", 2), ("fmi2GetStatus", 0), ("fmi2GetBooleanStatus", 3)):
            inst = make("Lemniscate")
            assert inst.init() == 0
            res.append([fname, inst.raw(fname, ctypes.c_int(kind), None), inst.messages()])
        print(json.dumps(res))
    """)
    assert rc == 0, out
    for fname, st, msg in res:
        assert st == FMI_ERROR and f"{fname}: value is NULL" in msg, (fname, msg)


def test_substep_count_capped_tiny_h_int():
    """h_int = 1e-9 s and a 1 s step would be 1e9 RK4 sub-steps: refused at once, naming h_int and the step."""
    rc, res, out = run_isolated("""
        inst = make("Unicycle")
        assert inst.init(h_int=1e-9) == 0
        st = inst.step(0.0, 1.0)
        print(json.dumps([st, inst.messages()]))
    """, timeout=10)
    assert rc == 0, (rc, out)
    st, msg = res
    assert st == FMI_ERROR
    assert "h_int=1e-09" in msg and "step size 1 " in msg and "cap 100000" in msg


def test_substep_count_without_overflow_huge_step():
    """h = 1e300 with h_int = 1e-3: ceil(h/h_int) does not fit a long; before, one RK4 step silently covered the
    whole step and returned OK."""
    from fmutools import Inst  # noqa: F401
    rc, res, out = run_isolated("""
        inst = make("Spacecraft3RW")
        assert inst.init(h_int=1e-3) == 0
        st = inst.step(0.0, 1e300)
        print(json.dumps([st, inst.messages()]))
    """)
    assert rc == 0, out
    assert res[0] == FMI_ERROR and "h_int=0.001" in res[1] and "step size 1e+300" in res[1]


def test_substep_cap_boundary(make):
    """Exactly CS_MAX_SUBSTEPS = 1e5 sub-steps is allowed, one more is not (h_int >= h / 1e5)."""
    inst = make("Unicycle")
    assert inst.init(h_int=1e-5) == 0
    assert inst.step(0.0, 1.0) == 0
    inst2 = make("Unicycle")
    assert inst2.init(h_int=1e-5) == 0
    assert inst2.step(0.0, 1.0 + 2e-5) == FMI_ERROR
    assert "more than the cap 100000" in inst2.messages()


@pytest.mark.parametrize("model", ["Lemniscate", "Unicycle", "AttitudeSensor", "PoseSensor"])
@pytest.mark.parametrize("kind", ["skip", "repeat"])
def test_time_check_absolute_at_large_t(make, model, kind):
    """At t = 1e6 s a step that skips one step of 1 ms (or repeats one) is refused; the grid itself is accepted."""
    inst = make(model)
    inst.fmu.setupExperiment(startTime=1e6)
    inst.fmu.enterInitializationMode()
    assert inst.call("exitInitializationMode") == 0
    h = 1e-3
    for k in range(3):
        assert inst.step(1e6 + k * h, h) == 0, inst.messages()
    t_bad = 1e6 + 4 * h if kind == "skip" else 1e6 + 2 * h
    assert inst.step(t_bad, h) == FMI_ERROR
    assert "does not match the FMU time" in inst.messages()


def test_time_grid_rounding_accepted(make):
    """A master that accumulates t += h (rounding error of a few ulp) is on the grid."""
    inst = make("Lemniscate")
    assert inst.init() == 0
    t, h = 0.0, 0.1
    for _ in range(1000):
        assert inst.step(t, h) == 0
        t += h


def test_step_below_time_resolution(make):
    """Issue 17: a step below the time resolution (here h = 1e-9 s < ulp(1e9 s) / 2) is accepted (it was refused
    before: `below the time resolution`); the FMU time is the master's t + h, i.e. unchanged."""
    inst = make("Lemniscate")
    inst.fmu.setupExperiment(startTime=1e9)
    inst.fmu.enterInitializationMode()
    assert inst.call("exitInitializationMode") == 0
    assert inst.step(1e9, 1e-9) == 0, inst.messages()
    assert inst.step(1e9, 1e-3) == 0, inst.messages()


def outputs(inst):
    names = [v.name for v in inst.md.modelVariables if v.causality == "output"]
    return names, np.array(inst.fmu.getReal([inst.vr[n] for n in names]))


def test_nonfinite_derivative_is_an_error_naming_it(make):
    """tau = 1e308 is finite but Mbar^{-1} tau overflows: an Error naming der(sigma_dot[1]), never Inf with OK."""
    from ctypes import POINTER, c_double
    inst = make("Unicycle", "ME")
    assert inst.init() == 0
    assert inst.set(tau=[1e308, 0.0]) == 0
    dx = np.zeros(inst.md.numberOfContinuousStates)
    st = inst.raw("fmi2GetDerivatives", dx.ctypes.data_as(POINTER(c_double)), __import__("ctypes").c_size_t(len(dx)))
    assert st == FMI_ERROR
    assert "non-finite value (Inf) for der(sigma_dot[1])" in inst.messages()
    assert np.all(np.isfinite(dx))
    # the instance keeps its last finite values (Error state: get without evaluation)
    _, v = outputs(inst)
    assert np.all(np.isfinite(v))


def test_nonfinite_output_in_cs_step_is_an_error(make):
    inst = make("Unicycle")
    assert inst.init() == 0
    assert inst.set(tau=[1e308, -1e308]) == 0
    assert inst.step(0.0, 1e-3) == FMI_ERROR
    assert "non-finite" in inst.messages() and "der(sigma_dot[1])" in inst.messages()
    _, v = outputs(inst)
    assert np.all(np.isfinite(v))


@pytest.mark.parametrize("model,params,name", [
    ("Lemniscate", {"a_x": 1e200}, "a_x"),
    ("Lemniscate", {"w_y": 1e100}, "w_y"),
    ("AttitudeReference", {"angle": 1e308}, "angle"),
    ("AttitudeReference", {"T": 1e-300}, "T"),
    ("Spacecraft3RW", {"Js": [1e-300, 1e-300, 1e-300]}, "Js[1]"),
    ("SpacecraftSMC", {"Js[3]": 1e-300}, "Js[3]"),
    ("Unicycle", {"J_sigma": 1e-300}, "J_sigma"),
    ("UnicycleSMC", {"k_s": 1e300}, "k_s"),
])
def test_extreme_parameters_rejected(make, model, params, name):
    """Finite parameters whose derived quantities overflow (before: NaN/Inf outputs with status OK)."""
    inst = make(model)
    st = inst.init(**params)
    assert st == FMI_ERROR, inst.messages()
    assert f"parameter {name} = " in inst.messages() and "outside its range" in inst.messages()


def test_singular_reduced_inertia_rejected(make):
    """J positive definite and within its entry range, but with an eigenvalue of 1e-300: M^{-1} overflows."""
    inst = make("Spacecraft3RW")
    assert inst.init(J=[1e-300, 0, 0, 0, 800, 0, 0, 0, 600]) == FMI_ERROR
    assert "singular reduced mass matrix" in inst.messages()


def test_ranges_in_model_description(unzipped):
    """The documented ranges are in the modelDescription (min/max) and the defaults lie inside them."""
    for model, (_, md) in unzipped.items():
        for v in md.modelVariables:
            if v.causality == "parameter" and v.type == "Real":
                assert v.min is not None and v.max is not None, (model, v.name)
                assert float(v.min) <= float(v.start) <= float(v.max), (model, v.name)


def test_every_parameter_range_enforced(make, unzipped):
    """For every Real parameter (first element of arrays): a value just outside its documented range, on either
    side, fails initialization with a message naming the parameter; the range ends themselves are accepted
    by the range rule (the model's own rules may still apply)."""
    import re
    checked = 0
    for model, (_, md) in unzipped.items():
        seen = set()
        for v in md.modelVariables:
            base = re.sub(r"\[.*\]", "", v.name)
            if v.causality != "parameter" or v.type != "Real" or base in seen:
                continue
            seen.add(base)
            lo, hi = float(v.min), float(v.max)
            below = lo / 10 if lo > 0 else (lo * 10 if lo < 0 else -1.0)
            for bad in (below, hi * 10):
                inst = make(model, name=f"r{checked}")
                assert inst.init(**{v.name: bad}) == FMI_ERROR, (model, v.name, bad)
                assert f"parameter {v.name} = " in inst.messages() and "outside its range" in inst.messages()
                checked += 1
            for ok in (lo, hi):
                inst = make(model, name=f"ok{checked}")
                inst.init(**{v.name: ok})
                assert f"parameter {v.name} = " not in inst.messages(), (model, v.name, inst.messages())
    # 44 + UnicycleSMC smooth_k_1, smooth_k_2, k_12, c_nu, c_omega + Spacecraft3RW's robustness inputs tau_dist,
    # tau_dist_amp, tau_dist_freq, orbit_rate, friction_coulomb, friction_viscous + Unicycle's tau_max
    # + AttitudeSensor's sigma_R, sigma_Omega, h + PoseSensor's sigma_p, sigma_theta, h
    assert checked == 2 * 62


@pytest.mark.parametrize("model,params", [
    ("Lemniscate", {"a_x": 1e6, "w_x": 1e3, "a_y": -1e6, "w_y": -1e3}),
    ("Lemniscate", {"a_x": 1e-6, "w_x": 1e-3, "a_y": 1e6, "w_y": 1e3}),
    ("AttitudeReference", {"mode": 1, "angle": 1e6, "T": 1e-6, "axis": [1e150, -1e150, 1e150]}),
    ("AttitudeReference", {"mode": 2, "amp": [1e6, -1e6, 1e6], "freq": [1e3, -1e3, 1e3]}),
])
def test_range_ends_keep_outputs_finite(make, model, params):
    """At the ends of the documented ranges the derived quantities stay finite (what the ranges are for)."""
    inst = make(model, "ME")
    assert inst.init(**params) == 0, inst.messages()
    names = [v.name for v in inst.md.modelVariables if v.causality == "output"]
    rng = np.random.default_rng(7)
    for t in np.r_[0.0, 5e-7, rng.uniform(0, 1e4, 40)]:
        inst.fmu.setTime(float(t))
        st, vals = 0, None
        try:
            vals = inst.fmu.getReal([inst.vr[n] for n in names])
        except Exception:
            st = FMI_ERROR
        assert st == 0, (t, inst.messages())
        assert np.all(np.isfinite(vals))


def test_step_that_overflows_a_state_is_rolled_back(make):
    """tau = 3e305: the first RK4 stage is finite (sigma_ddot ~ 8e307) but the RK4 combination k1 + 2 k2 + ...
    overflows: the step is an Error naming the state, and the instance keeps the values and time of before the step
    (rolled back), so no non-finite value is ever readable."""
    from ctypes import byref, c_double, c_int
    inst = make("Unicycle")
    assert inst.init(h_int=1e-3) == 0
    assert inst.set(tau=[3e305, 3e305]) == 0
    assert inst.step(0.0, 1e-3) == FMI_ERROR
    assert "state sigma_dot[1] became non-finite" in inst.messages()
    assert inst.get("x") == -1.0 and inst.get("theta") == -np.pi / 4
    np.testing.assert_array_equal(inst.get("sigma_dot"), [0.0, 0.0])
    t = c_double(-1.0)
    assert inst.raw("fmi2GetRealStatus", c_int(2), byref(t)) == 0 and t.value == 0.0   # fmi2LastSuccessfulTime
    _, v = outputs(inst)
    assert np.all(np.isfinite(v))


def test_instantiate_with_half_of_the_memory_callbacks_refused(unzipped):
    """allocateMemory without freeMemory (or the reverse) would free memory with the wrong allocator: NULL."""
    from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2CallbackAllocateMemoryTYPE
    from fmpy import calloc
    d, md = unzipped["Lemniscate"]
    log = []
    cb = fmi2CallbackFunctions()
    cb.logger = fmi2CallbackLoggerTYPE(lambda env, inst, st, cat, msg: log.append(msg.decode()))
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier="Lemniscate", instanceName="half")
    with pytest.raises(Exception, match="Failed to instantiate model"):  # fmpy raises a bare Exception
        fmu.instantiate(callbacks=cb)
    assert any("allocateMemory and freeMemory must both be given" in m for m in log)
    fmu.freeLibrary()
