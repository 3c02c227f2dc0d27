"""Measured dependencies of the FMUs' unknowns (imported as `depmeasure`; issue 17).

Through an FMI 2.0 Model-Exchange instance (scalar variables):

- runtime(model): in Continuous-Time Mode, each input and each continuous state is perturbed in turn at several
  generic operating points; an Output or a state derivative depends on it where its value changes;
- initial(model): each parameter and input is perturbed in turn before Initialization Mode; an InitialUnknown
  (output, state or derivative with initial = "calculated") depends on it where its value after
  fmi2ExitInitializationMode changes.

A dependency is counted when the change exceeds 1e-13 (1 + |value|) for a perturbation of 1e-7 (1 + |known|) of an
input or parameter (1e-7 keeps a perturbed rotation matrix within the FMUs' 1e-6 orthogonality check), 1e-4 (1 + |x|)
of a state; the union over the operating
points is returned, {unknown name: set of known names}."""
import ctypes

import numpy as np

from fmutools import Inst, expm_so3

REL = 1e-7
REL_STATE = 1e-4     # states have no validity check: a larger step shows weak couplings (wheel friction via M^-1)
THRESH = 1e-13
START = {"AttitudeReference": 100.0,     # inside the slew (t0 ~ 0, T = 300 s): R_d moves
         "AngleReference": 5.0}        # inside the slew (t0 ~ 1 s, T ~ 10 s): theta_d moves


def _rot(rng):
    return expm_so3(rng.normal(size=3) * 0.8)


def _spd(rng, scale):
    A = rng.normal(size=(3, 3))
    return scale * (np.eye(3) * 3 + 0.3 * (A + A.T))


def operating_points(model, md, rng, n):
    """n dicts {base name: value} of parameters and inputs: generic values (no symmetry that hides a dependency,
    limits both off and active, noise on), valid for the model's checks."""
    names = {}
    for v in md.modelVariables:
        names.setdefault(v.name.split("[")[0], []).append(v)
    pts = []
    for k in range(n):
        p = {}
        for base, vs in names.items():
            v = vs[0]
            if v.causality not in ("input", "parameter"):
                continue
            if base in ("R", "R_d"):
                p[base] = _rot(rng).ravel()
            elif base in ("J", "P"):
                p[base] = _spd(rng, 300.0 if base == "J" else 8.0).ravel()
            elif base == "K_I":                 # on at k = 1 mod 4 (runtime() turns it off: ME refuses it)
                p[base] = _spd(rng, 0.001).ravel() if k % 4 == 1 else np.zeros(9)
            elif base == "q0":
                q = rng.normal(size=4)
                p[base] = q / np.linalg.norm(q)
            elif base in ("tau_max", "phi_dot_max"):
                # off, except at k = 3 mod 4: active (tiny, so that it clips)
                p[base] = [0.0] if k % 4 != 3 else [1e-4 if base == "tau_max" else 1e-3]
            elif v.type == "Integer" and base in ("mode", "kinematic"):
                p[base] = [1 + (k // 2) % 2]    # both laws / both reference modes
            elif v.type == "Integer":
                continue
            elif v.causality == "parameter":
                start = np.array([float(x.start) for x in vs])
                lo = np.array([float(x.min) if x.min is not None else -np.inf for x in vs])
                p[base] = np.clip(start * (1 + 0.2 * rng.uniform(-1, 1, len(vs))) +
                                  (start == 0) * 0.01 * rng.uniform(0.5, 1.0, len(vs)), lo, None)
            else:
                p[base] = rng.normal(size=len(vs)) * 0.3
        if model == "UnicycleSMC" and "k_12" in p:   # smooth_smc's rule k_12^2 < smooth_k_1 smooth_k_2
            p["k_12"] = np.minimum(p["k_12"], 0.5 * np.sqrt(p["smooth_k_1"] * p["smooth_k_2"]))
        if "epsilon" in p and k % 4 == 1:    # inside the boundary layer at k = 1 mod 4
            p["epsilon"] = np.array([10.0])
        if "k_b" in p:
            p["k_b"] = np.maximum(p["k_b"], 2.5)
        if "integral_limit" in p:
            p["integral_limit"] = np.array([0.0])
        if "h_int" in p:
            p["h_int"] = np.array([0.01])
        if "T" in p and model == "AttitudeReference":
            p["T"] = np.array([300.0])
        pts.append(p)
    return pts


class _ME:
    def __init__(self, unzipped, model, point, start_time):
        self.i = Inst(unzipped, model, "ME", "dep")
        self.md = self.i.md
        self.nx = self.md.numberOfContinuousStates
        self.start_time = start_time
        st = self.i.set(**{k: v for k, v in point.items()})
        assert st == 0, (model, self.i.messages())

    def initialize(self):
        f = self.i.fmu
        f.setupExperiment(startTime=self.start_time)
        f.enterInitializationMode()
        st = self.i.call("exitInitializationMode")
        return st

    def states(self):
        x = (ctypes.c_double * max(self.nx, 1))()
        if self.nx:
            self.i.fmu.getContinuousStates(x, self.nx)
        return np.array(x[:self.nx])

    def derivatives(self):
        dx = (ctypes.c_double * max(self.nx, 1))()
        if self.nx:
            st = self.i.raw("fmi2GetDerivatives", dx, ctypes.c_size_t(self.nx))
            assert st == 0, self.i.messages()
        return np.array(dx[:self.nx])

    def free(self):
        self.i.fmu.fmi2FreeInstance(self.i.c)


def _state_names(md):
    return [md.modelVariables[md.derivatives[k].variable.derivative.valueReference].name if False else
            u.variable.derivative.name for k, u in enumerate(md.derivatives)]


def _values(me, outs):
    vals = dict(zip(outs, me.i.fmu.getReal([me.i.vr[n] for n in outs])))
    if me.nx:
        md = me.md
        for u, x in zip(md.derivatives, me.states()):
            vals[u.variable.derivative.name] = x
        for u, d in zip(md.derivatives, me.derivatives()):
            vals[u.variable.name] = d
    return vals


def _changed(a, b):
    return {k for k in a if abs(b[k] - a[k]) > THRESH * (1 + abs(a[k]))}


def runtime(unzipped, model, n_points=8, seed=1):
    md = unzipped[model][1]
    rng = np.random.default_rng(seed)
    outs = [v.name for v in md.modelVariables if v.causality == "output" and v.type == "Real"
            and v.variability == "continuous"]
    inputs = [v.name for v in md.modelVariables if v.causality == "input"]
    dep = {}
    for pt in operating_points(model, md, rng, n_points):
        if "K_I" in pt:
            pt["K_I"] = np.zeros(9)
        if "k_i" in pt:  # the integral SMCs' integral gain: likewise refused by Model Exchange when > 0
            pt["k_i"] = np.zeros(1)
        me = _ME(unzipped, model, pt, START.get(model, 0.7))
        try:
            assert me.initialize() == 0, me.i.messages()
            me.i.fmu.newDiscreteStates()
            me.i.fmu.enterContinuousTimeMode()
            x0 = me.states()
            if me.nx:   # move the states off their initial values (generic point)
                x0 = x0 + 0.1 * rng.normal(size=me.nx) * (1 + np.abs(x0))
                if model == "Spacecraft3RW":
                    x0[-4:] /= np.linalg.norm(x0[-4:]) if False else 1.0
                me.i.fmu.setContinuousStates((ctypes.c_double * me.nx)(*x0), me.nx)
            state_names = [u.variable.derivative.name for u in md.derivatives]
            unknown = outs + [u.variable.name for u in md.derivatives]
            base = _values(me, outs)
            for k in unknown:
                dep.setdefault(k, set())
            for name in inputs:
                u0 = me.i.fmu.getReal([me.i.vr[name]])[0]
                me.i.fmu.setReal([me.i.vr[name]], [u0 + REL * (1 + abs(u0))])
                for c in _changed(base, _values(me, outs)):
                    dep.setdefault(c, set()).add(name)
                me.i.fmu.setReal([me.i.vr[name]], [u0])
            for j, name in enumerate(state_names):
                x = x0.copy()
                x[j] += REL_STATE * (1 + abs(x[j]))
                me.i.fmu.setContinuousStates((ctypes.c_double * me.nx)(*x), me.nx)
                for c in _changed(base, _values(me, outs)):
                    dep.setdefault(c, set()).add(name)
            if me.nx:
                me.i.fmu.setContinuousStates((ctypes.c_double * me.nx)(*x0), me.nx)
        finally:
            me.free()
    return {k: v for k, v in dep.items() if k in set(outs) | {u.variable.name for u in md.derivatives}}


def initial(unzipped, model, n_points=4, seed=2):
    """InitialUnknowns: a Co-Simulation instance (so that parameters Model Exchange refuses, K_I != 0, can be
    perturbed too); every unknown is read by its value reference after fmi2ExitInitializationMode. Each Real
    known is perturbed by 1e-7 (1 + |value|) and by 30 % (a piecewise-constant dependency: the sensors' sample
    period h), an Integer one to its neighbour; a perturbed value that fails the model's rules is skipped."""
    md = unzipped[model][1]
    rng = np.random.default_rng(seed)
    unknown = [u.variable.name for u in md.initialUnknowns]
    dep = {k: set() for k in unknown}

    def run(pt):
        i = Inst(unzipped, model, "CS", "dep0")
        try:
            if i.set(**pt) != 0:
                return None
            i.fmu.setupExperiment(startTime=START.get(model, 0.7))
            i.fmu.enterInitializationMode()
            if i.call("exitInitializationMode") != 0:
                return None
            return dict(zip(unknown, i.fmu.getReal([i.vr[n] for n in unknown])))
        finally:
            i.fmu.fmi2FreeInstance(i.c)

    for pt in operating_points(model, md, rng, n_points):
        base = run(pt)
        assert base is not None, (model, pt)
        for v in md.modelVariables:
            if v.causality not in ("input", "parameter"):
                continue
            b = v.name.split("[")[0]
            elems = [w for w in md.modelVariables if w.name.split("[")[0] == b]
            cur = list(np.atleast_1d(pt[b]).astype(float)) if b in pt else [float(w.start) for w in elems]
            k = [w.name for w in elems].index(v.name)
            if v.type == "Integer":
                hi = int(v.max) if v.max is not None else int(cur[k]) + 1
                lo = int(v.min) if v.min is not None else int(cur[k]) - 1
                trials = [int(cur[k]) + 1 if int(cur[k]) + 1 <= hi else int(cur[k]) - 1]
                trials = [t for t in trials if lo <= t <= hi]
            else:
                trials = [cur[k] + REL * (1 + abs(cur[k])), cur[k] * 1.3 + 0.01]
            for x1 in trials:
                vals = list(cur)
                vals[k] = x1
                if b in ("J", "P", "K_I") and len(vals) == 9:   # symmetric matrices: the transposed element too
                    vals[3 * (k % 3) + k // 3] = x1
                new = run(dict(pt, **{b: vals}))
                if new is None:
                    continue           # outside a rule (a rotation check, a range)
                for c in _changed(base, new):
                    dep[c].add(v.name)
    return dep
