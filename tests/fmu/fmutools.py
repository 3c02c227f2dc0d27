"""Helpers for the FMU tests (imported as `fmutools`; a unique module name so
that `pytest tests` with several conftest.py files has no import clashes)."""
import os

import numpy as np

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
# GEOSMC_TEST_FMU_DIR: run the FMU tests against another build (e.g. one of an older commit)
FMU_DIR = os.environ.get("GEOSMC_TEST_FMU_DIR") or os.path.join(ROOT, "build", "fmus")
MODELS = ["Spacecraft3RW", "SpacecraftSMC", "AttitudeReference", "Unicycle", "UnicycleSMC", "Lemniscate",
          "AttitudeSensor", "PoseSensor"]


class Inst:
    """One FMU instance (CS or ME) with name-based access and captured log.

    Every wrapper returns the fmi2Status instead of raising."""

    def __init__(self, unzipped, model, kind="CS", name="inst"):
        from fmpy.fmi2 import (FMU2Slave, FMU2Model, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE,
                               fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE, calloc, free)
        d, md = unzipped[model]
        self.md = md
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.types = {v.name: v.type for v in md.modelVariables}
        self.log = []

        def logger(env, inst, status, category, message):
            self.log.append((status, category.decode(), message.decode()))

        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(logger)
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self._cb = cb
        self._logger = logger
        cls = FMU2Slave if kind == "CS" else FMU2Model
        self.fmu = cls(guid=md.guid, unzipDirectory=d, modelIdentifier=model, instanceName=name)
        self.fmu.instantiate(callbacks=cb)
        self.c = self.fmu.component
        self.kind = kind

    # --- status-returning calls
    def call(self, fname, *args):
        from fmpy.fmi1 import FMICallException
        try:
            r = getattr(self.fmu, fname)(*args)
            return 0 if r is None else r
        except FMICallException as e:
            return e.status

    def raw(self, fname, *args):
        """Call an exported fmi2 function directly from the shared library
        (also ones fmpy does not wrap for this FMU kind)."""
        from ctypes import c_int, c_void_p
        f = getattr(self.fmu.dll, fname)
        f.restype = c_int
        return f(c_void_p(self.c), *args)

    def messages(self):
        return " | ".join(m for _, _, m in self.log)

    def names(self, base):
        return [n for n in self.vr if n == base or n.startswith(base + "[")]

    def set(self, **kw):
        from fmpy.fmi1 import FMICallException
        st = 0
        for k, v in kw.items():
            names = self.names(k) if k in self.vr or any(n.startswith(k + "[") for n in self.vr) else [k]
            vals = np.atleast_1d(np.asarray(v, dtype=float)).ravel()
            if len(names) != len(vals):
                names = [k]
            for n, x in zip(names, vals):
                try:
                    if self.types[n] == "Integer":
                        self.fmu.setInteger([self.vr[n]], [int(x)])
                    else:
                        self.fmu.setReal([self.vr[n]], [float(x)])
                except FMICallException as e:
                    st = max(st, e.status)
        return st

    def get(self, base):
        names = self.names(base)
        vals = self.fmu.getReal([self.vr[n] for n in names])
        return np.array(vals) if len(names) > 1 else vals[0]

    def try_get(self, base):
        from fmpy.fmi1 import FMICallException
        try:
            return 0, self.get(base)
        except FMICallException as e:
            return e.status, None

    def init(self, start_time=0.0, **params):
        self.fmu.setupExperiment(startTime=start_time)
        st = self.set(**params)
        assert st == 0, self.messages()
        self.fmu.enterInitializationMode()
        st = self.call("exitInitializationMode")
        if st == 0 and self.kind == "ME":
            self.fmu.newDiscreteStates()
            self.fmu.enterContinuousTimeMode()
        return st

    def step(self, t, h):
        return self.call("doStep", t, h)

    def free(self):
        self.fmu.freeInstance()

    def evaluations(self):
        """geosmc_evaluation_count of this instance (model_evaluate calls)."""
        from ctypes import c_ulonglong, c_void_p
        f = self.fmu.dll.geosmc_evaluation_count
        f.restype, f.argtypes = c_ulonglong, [c_void_p]
        return f(self.c)


def rotx(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def roty(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rotz(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def hat(w):
    return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


def vee(W):
    return np.array([W[2, 1], W[0, 2], W[1, 0]])


def expm_so3(x):
    """Rodrigues' formula (reference implementation for the tests)."""
    x = np.asarray(x, float)
    t = np.linalg.norm(x)
    if t == 0:
        return np.eye(3)
    K = hat(x / t)
    return np.eye(3) + np.sin(t) * K + (1 - np.cos(t)) * K @ K


def run_cs(inst, h, n, inputs, outputs, t0=0.0):
    """Co-simulate n steps of size h; inputs(t) -> dict held on [t, t+h).
    Returns times (n+1) and {name: array (n+1, ...)} sampled at the
    communication points."""
    rec = {o: [inst.get(o)] for o in outputs}
    t = t0
    ts = [t]
    for k in range(n):
        if inputs is not None:
            assert inst.set(**inputs(t)) == 0
        assert inst.step(t, h) == 0, inst.messages()
        t = t0 + (k + 1) * h
        ts.append(t)
        for o in outputs:
            rec[o].append(inst.get(o))
    return np.array(ts), {o: np.array(v) for o, v in rec.items()}


def run_me(inst, h, n, inputs, outputs, t0=0.0, rtol=1e-12, atol=1e-12):
    """Drive a Model-Exchange instance with our own solver (scipy DOP853) and
    the same zero-order-hold inputs as run_cs (integration restarted at every
    communication point, where the input jumps)."""
    from ctypes import POINTER, c_double
    from scipy.integrate import solve_ivp
    fmu = inst.fmu
    nx = inst.md.numberOfContinuousStates
    x = np.zeros(nx)
    dx = np.zeros(nx)
    xp = x.ctypes.data_as(POINTER(c_double))
    dxp = dx.ctypes.data_as(POINTER(c_double))
    fmu.getContinuousStates(xp, nx)

    def rhs(t, y):
        x[:] = y
        fmu.setTime(t)
        fmu.setContinuousStates(xp, nx)
        fmu.getDerivatives(dxp, nx)
        return dx.copy()

    rec = {o: [inst.get(o)] for o in outputs}
    ts = [t0]
    y = x.copy()
    for k in range(n):
        ta, tb = t0 + k * h, t0 + (k + 1) * h
        if inputs is not None:
            assert inst.set(**inputs(ta)) == 0
        sol = solve_ivp(rhs, (ta, tb), y, method="DOP853", rtol=rtol, atol=atol)
        assert sol.success
        y = sol.y[:, -1].copy()
        x[:] = y
        fmu.setTime(tb)
        fmu.setContinuousStates(xp, nx)
        fmu.completedIntegratorStep()
        ts.append(tb)
        for o in outputs:
            rec[o].append(inst.get(o))
    return np.array(ts), {o: np.array(v) for o, v in rec.items()}


def base_name(name):
    """FMI 2.0 scalar name -> FMI 3.0 variable name: R[1,2] -> R, der(p[1]) -> der(p)."""
    import re
    return re.sub(r"\[[^\]]*\]", "", name)


class Slave:
    """A Co-Simulation instance of either FMI version with the same interface: variables by their base name
    (arrays flat, row-major), so that one loop drives FMI 2.0 and FMI 3.0 FMUs alike."""

    def __init__(self, path, version, name, params=None, start_time=0.0):
        from fmpy import extract, read_model_description
        self.version = version
        self.dir = extract(path)
        self.md = read_model_description(self.dir)
        self.log = []

        def logger(*args):
            self.log.append(args[-1].decode())

        if version == 2:
            from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, \
                fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE, calloc, free
            cb = fmi2CallbackFunctions()
            cb.logger = fmi2CallbackLoggerTYPE(lambda env, inst, st, cat, msg: logger(msg))
            cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
            cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
            self._cb = cb
            self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                                 modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
            self.fmu.instantiate(callbacks=cb)
            self.vrs = {}
            for v in self.md.modelVariables:
                self.vrs.setdefault(base_name(v.name), []).append(v.valueReference)
        else:
            from fmpy.fmi3 import FMU3Slave
            self.fmu = FMU3Slave(guid=self.md.guid, unzipDirectory=self.dir,
                                 modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
            self.fmu.instantiate(logMessage=lambda env, st, cat, msg: logger(msg))
            self.vrs = {v.name: v.valueReference for v in self.md.modelVariables}
            self.size = {v.name: int(np.prod([int(d.start) for d in v.dimensions])) if v.dimensions else 1
                         for v in self.md.modelVariables}
        self.types = {base_name(v.name): v.type for v in self.md.modelVariables}
        self.initialize(params or {}, start_time)

    def initialize(self, params, start_time=0.0):
        if self.version == 2:
            self.fmu.setupExperiment(startTime=start_time)
            self.fmu.enterInitializationMode()
        else:
            self.fmu.enterInitializationMode(startTime=start_time)
        for k, v in params.items():
            self.set(k, v)
        self.fmu.exitInitializationMode()

    def get(self, base):
        if self.version == 2:
            return np.array(self.fmu.getReal(self.vrs[base]))
        return np.array(self.fmu.getFloat64([self.vrs[base]], self.size[base]))

    def set(self, base, values):
        vals = np.atleast_1d(np.asarray(values, float)).ravel()
        integer = self.types[base] in ("Integer", "Int32")
        if self.version == 2:
            if integer:
                self.fmu.setInteger(self.vrs[base], [int(x) for x in vals])
            else:
                self.fmu.setReal(self.vrs[base], list(vals))
        elif integer:
            self.fmu.setInt32([self.vrs[base]], [int(x) for x in vals])
        else:
            self.fmu.setFloat64([self.vrs[base]], list(vals))

    def step(self, t, h):
        self.fmu.doStep(t, h)

    def evaluations(self):
        from ctypes import c_ulonglong, c_void_p
        f = self.fmu.dll.geosmc_evaluation_count
        f.restype, f.argtypes = c_ulonglong, [c_void_p]
        return f(self.fmu.component)

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()
        self.fmu.freeLibrary()


def gauss_seidel(plant, ref, ctl, plant_out, ref_out, h, n, record):
    """The master's order at each communication point t_k: plant outputs, reference outputs, controller inputs
    then outputs, plant input tau, doStep of all three. Returns {name: (n + 1, ...)} of record = [(inst, name)]."""
    rec = {f"{i}.{v}": [] for i, v in record}
    insts = {"plant": plant, "ref": ref, "ctl": ctl}
    t = 0.0
    for k in range(n + 1):
        vals = {v: plant.get(v) for v in plant_out}
        vals.update({v: ref.get(v) for v in ref_out})
        for v, x in vals.items():
            ctl.set(v, x)
        plant.set("tau", ctl.get("tau"))
        for i, v in record:
            rec[f"{i}.{v}"].append(insts[i].get(v))
        if k == n:
            break
        for f in (plant, ref, ctl):
            f.step(t, h)
        t = (k + 1) * h
    return {k: np.array(v) for k, v in rec.items()}
