"""A fixed-step FMI 2.0 Co-Simulation master on fmpy's low-level ``FMU2Slave`` API.

Connections are given by variable name, ``("Lemniscate.x_d", "UnicycleSMC.x_d")``; an array name without an index
(``"Plant.R"``) expands to all of its elements (``R[1,1]`` … ``R[3,3]``, in modelDescription order) on both sides.

Ordering at each communication point t_k (Gauss–Seidel in the algebraic loop-free graph of direct feedthrough):

1. read the outputs of every FMU without direct feedthrough (plants: outputs are functions of their states at t_k);
2. FMUs with direct feedthrough (references, controllers) in topological order of the connection graph: set their
   inputs from the values already available at t_k, then read their outputs — in FMI 2.0 CS, outputs read after
   setting inputs reflect those inputs at the current time, so there is no hidden one-step delay;
3. set the inputs of the non-feedthrough FMUs (τ into the plant; held over the step, zero-order hold);
4. record; 5. ``fmi2DoStep(t_k, h)`` on every FMU.

An FMU has direct feedthrough when an output of it depends on an input in ``<ModelStructure><Outputs>``; a missing
dependency list counts as feedthrough unless the FMU has continuous states.

The hot loop calls the raw ctypes functions (``fmi2GetReal``/``fmi2SetReal``/``fmi2DoStep``) on preallocated buffers;
all outputs of all FMUs live in one float64 vector that is copied into the record at recorded steps.
"""
from __future__ import annotations

import ctypes
import re
import shutil
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import (FMU2Model, FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
from fmpy import calloc, free

from ..simulate.result import SimulationResult

_STATUS = {0: "OK", 1: "Warning", 2: "Discard", 3: "Error", 4: "Fatal", 5: "Pending"}


class FMUError(RuntimeError):
    """An FMI call returned Error/Fatal (or Discard where a value was required)."""


class _Log:
    """Collects the FMUs' log messages (the geosmc glue passes fully formatted messages, '%' escaped)."""

    def __init__(self, echo: bool = False, keep: int = 200):
        self.messages: list[str] = []
        self.echo = echo
        self.keep = keep

        def logger(env, name, status, category, message):
            msg = (f"[{(name or b'?').decode(errors='replace')}] {_STATUS.get(status, status)} "
                   f"{(category or b'').decode(errors='replace')}: {(message or b'').decode(errors='replace')}")
            self.messages.append(msg)
            if len(self.messages) > self.keep:
                del self.messages[: len(self.messages) - self.keep]
            if self.echo:
                print(msg)

        self.callbacks = fmi2CallbackFunctions()
        self._logger = fmi2CallbackLoggerTYPE(logger)  # keep the ctypes callback alive
        self.callbacks.logger = self._logger
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)

    def tail(self, n: int = 10) -> str:
        return "\n".join(self.messages[-n:])


def _expand(md_vars: dict, name: str, order: list) -> list:
    """Scalar variable names for ``name``: itself, or all ``name[...]`` elements in modelDescription order."""
    if name in md_vars:
        return [name]
    pre = name + "["
    out = [n for n in order if n.startswith(pre) and n.endswith("]")]
    if not out:
        raise KeyError(f"no variable {name!r}")
    return out


class FMUInstance:
    """One loaded FMU (Co-Simulation by default, Model Exchange with ``kind='me'``)."""

    def __init__(self, name: str, path, *, kind: str = "cs", log: _Log | None = None):
        self.name = name
        self.path = str(path)
        if not Path(self.path).is_file():
            raise FileNotFoundError(f"FMU {self.path!r} not found (build it with "
                                    f"`python fmu_src/build.py --out build/fmus`)")
        self.md = read_model_description(self.path)
        self.kind = kind
        self.log = log or _Log()
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.order = [v.name for v in self.md.modelVariables]
        self.unzip = None
        self.fmu = None
        self._instantiated = False
        self._initialized = False
        self.failed = False  # a call returned Error: fmi2Terminate is not allowed any more, only fmi2FreeInstance
        self.unzip = extract(self.path)
        try:
            if kind == "cs":
                ident = self.md.coSimulation.modelIdentifier
                self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzip, modelIdentifier=ident,
                                     instanceName=name)
            elif kind == "me":
                ident = self.md.modelExchange.modelIdentifier
                self.fmu = FMU2Model(guid=self.md.guid, unzipDirectory=self.unzip, modelIdentifier=ident,
                                     instanceName=name)
            else:
                raise ValueError(f"kind: 'cs' or 'me', got {kind!r}")
            self.fmu.instantiate(callbacks=self.log.callbacks)
            self._instantiated = True
            self._raw = self.fmu._functions
            self.comp = self.fmu.component
        except BaseException:
            self.close()
            raise

    # -- names -----------------------------------------------------------------------------------------------
    def scalars(self, name: str) -> list:
        try:
            return _expand(self.vars, name, self.order)
        except KeyError:
            raise KeyError(f"{self.name}: no variable {name!r}") from None

    def vrs(self, names) -> list:
        return [self.vars[n].valueReference for n in names]

    def names_by_causality(self, causality: str) -> list:
        return [v.name for v in self.md.modelVariables if v.causality == causality]

    @property
    def has_states(self) -> bool:
        return bool(self.md.derivatives)

    @property
    def feedthrough(self) -> bool:
        inputs = {id(v) for v in self.md.modelVariables if v.causality == "input"}
        if not inputs:
            return True  # a pure source (a reference): evaluate it in the feedthrough pass, no inputs to set
        deps_known = all(u.dependencies is not None for u in self.md.outputs) and self.md.outputs
        if not deps_known:
            return not self.has_states
        return any(id(d) in inputs for u in self.md.outputs for d in (u.dependencies or []))

    # -- values ----------------------------------------------------------------------------------------------
    def set(self, name: str, value) -> None:
        """Set a parameter/input by name (arrays: flat value list in modelDescription order, or a scalar for all)."""
        names = self.scalars(name)
        vals = np.ravel(np.asarray(value))
        if vals.size == 1 and len(names) > 1:
            vals = np.full(len(names), vals[0])
        if vals.size != len(names):
            raise ValueError(f"{self.name}.{name}: expected {len(names)} values, got {vals.size}")
        types = {self.vars[n].type for n in names}
        if len(types) != 1:
            raise TypeError(f"{self.name}.{name}: mixed variable types {types}")
        typ = types.pop()
        vr = self.vrs(names)
        self._check_call(f"set {name}", lambda: self._set_typed(typ, vr, vals))

    def _set_typed(self, typ, vr, vals):
        if typ == "Real":
            self.fmu.setReal(vr, [float(v) for v in vals])
        elif typ in ("Integer", "Enumeration"):
            self.fmu.setInteger(vr, [int(v) for v in vals])
        elif typ == "Boolean":
            self.fmu.setBoolean(vr, [bool(v) for v in vals])
        else:
            raise TypeError(f"{self.name}: cannot set a {typ} variable")

    def get(self, name: str) -> np.ndarray:
        names = self.scalars(name)
        typ = self.vars[names[0]].type
        vr = self.vrs(names)
        if typ == "Real":
            v = self._check_call(f"get {name}", lambda: self.fmu.getReal(vr))
        else:
            v = self._check_call(f"get {name}", lambda: self.fmu.getInteger(vr))
        v = np.asarray(v, dtype=float)
        return v if len(names) > 1 or name not in self.vars else v[:1].copy()

    def _check_call(self, what, fn):
        try:
            return fn()
        except Exception as e:  # fmpy raises FMICallException on status > Warning
            self.failed = True
            raise FMUError(f"{self.name}: {what} failed ({e})\n{self.log.tail()}") from e

    def initialize(self, parameters: dict | None = None, start_time: float = 0.0) -> None:
        self._check_call("setupExperiment", lambda: self.fmu.setupExperiment(startTime=start_time))
        for k, v in (parameters or {}).items():
            self.set(k, v)
        self._check_call("enterInitializationMode", self.fmu.enterInitializationMode)
        self._check_call("exitInitializationMode", self.fmu.exitInitializationMode)
        self._initialized = True

    def close(self) -> None:
        """terminate + freeInstance (each attempted even if the previous failed), then unload and delete files."""
        fmu = self.fmu
        if fmu is not None:
            if self._initialized and not self.failed:
                try:
                    fmu.terminate()
                except Exception:
                    pass
            if self._instantiated:
                try:
                    fmu.fmi2FreeInstance(fmu.component)
                except Exception:
                    pass
            try:
                fmu.freeLibrary()
            except Exception:
                pass
        self.fmu = None
        self._instantiated = self._initialized = False
        if self.unzip is not None:
            shutil.rmtree(self.unzip, ignore_errors=True)
            self.unzip = None

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass


_INDEX = re.compile(r"^(.*)\[([0-9,]+)\]$")


def group_series(flat: dict) -> dict:
    """{'R[1,1]': a, …, 'R[3,3]': b, 'x': c} → {'R': (N, 9), 'x': (N,)} (insertion order kept)."""
    out, groups = {}, {}
    for n, v in flat.items():
        m = _INDEX.match(n)
        if m:
            groups.setdefault(m.group(1), []).append(v)
        else:
            out[n] = v
    for n, cols in groups.items():
        out[n] = np.column_stack(cols)
    return out


@dataclass
class CoSimulation:
    """A fixed-step co-simulation of several FMUs.

    fmus : instance name → FMU path. connections : [(src 'Inst.var', dst 'Inst.var'), …].
    parameters : {'Inst.var': value} (arrays as flat lists or a scalar for all elements).
    """

    fmus: dict
    connections: list
    parameters: dict = field(default_factory=dict)
    echo_log: bool = False

    def run(self, t_end: float, h: float, *, n_out: int | None = None, stride: int | None = None,
            start_time: float = 0.0) -> SimulationResult:
        """Run [start_time, start_time + t_end] at communication step h (s).

        Records every ``stride``-th communication point (default: thinned to ≤ n_out rows; every point if both
        are None) plus the final one. series: ``'Inst.var'`` → (N,) for every output of every FMU.
        """
        if not (h > 0 and np.isfinite(h)):
            raise ValueError(f"h: must be finite and > 0, got {h}")
        n_steps = int(round(t_end / h))
        if n_steps < 1 or abs(n_steps * h - t_end) > 1e-9 * max(abs(t_end), 1.0):
            raise ValueError(f"t_end = {t_end} is not a positive multiple of h = {h}")
        if stride is None:
            stride = 1 if n_out is None else max(1, n_steps // max(n_out - 1, 1))
        log = _Log(echo=self.echo_log)
        insts: dict[str, FMUInstance] = {}
        wall0 = time.perf_counter()
        try:
            for name, path in self.fmus.items():
                insts[name] = FMUInstance(name, path, log=log)
            params: dict[str, dict] = {n: {} for n in insts}
            for full, v in self.parameters.items():
                iname, var = self._split(full, insts)
                params[iname][var] = v
            for name, inst in insts.items():
                inst.initialize(params[name], start_time)
            plan = self._plan(insts)
            t, rec = self._loop(insts, plan, start_time, h, n_steps, stride)
        finally:
            for inst in insts.values():
                inst.close()
        wall = time.perf_counter() - wall0
        series = {name: rec[:, j] for j, name in enumerate(plan["out_names"])}
        meta = {"backend": "fmu", "importer": "fmpy.fmi2.FMU2Slave", "communication_step": h,
                "n_steps": n_steps, "record_stride": stride, "t_end": t_end, "wall_time_s": wall,
                "real_time_factor": t_end / wall if wall > 0 else float("inf"),
                "fmus": {n: str(Path(p).resolve()) for n, p in self.fmus.items()},
                "connections": [list(c) for c in self.connections],
                "parameters": {k: np.asarray(v).tolist() for k, v in self.parameters.items()},
                "order": plan["order_names"]}
        return SimulationResult(t=t, series=series, meta=meta)

    @staticmethod
    def _split(full: str, insts) -> tuple:
        iname, _, var = full.partition(".")
        if iname not in insts or not var:
            raise KeyError(f"{full!r}: expected 'Instance.variable' with Instance in {list(insts)}")
        return iname, var

    def _plan(self, insts: dict) -> dict:
        # one output vector: all Real outputs of all instances, contiguous per instance
        out_names, out_slices, off = [], {}, 0
        for name, inst in insts.items():
            outs = [n for n in inst.names_by_causality("output") if inst.vars[n].type == "Real"]
            out_slices[name] = (off, outs)
            out_names += [f"{name}.{n}" for n in outs]
            off += len(outs)
        pos = {n: i for i, n in enumerate(out_names)}
        # inputs per destination instance
        dst_map: dict[str, list] = {n: [] for n in insts}  # (dst scalar name, global output index)
        edges = {n: set() for n in insts}  # src -> dsts
        seen_inputs = set()
        for src, dst in self.connections:
            si, sv = self._split(src, insts)
            di, dv = self._split(dst, insts)
            s_names, d_names = insts[si].scalars(sv), insts[di].scalars(dv)
            if len(s_names) != len(d_names):
                raise ValueError(f"connection {src} -> {dst}: {len(s_names)} vs {len(d_names)} elements")
            for s, d in zip(s_names, d_names):
                if insts[si].vars[s].causality != "output":
                    raise ValueError(f"connection source {si}.{s} is not an output")
                if insts[di].vars[d].causality != "input":
                    raise ValueError(f"connection destination {di}.{d} is not an input")
                if (di, d) in seen_inputs:
                    raise ValueError(f"input {di}.{d} connected twice")
                seen_inputs.add((di, d))
                dst_map[di].append((d, pos[f"{si}.{s}"]))
            edges[si].add(di)
        ft = {n: insts[n].feedthrough for n in insts}
        # topological order of the feedthrough sub-graph
        ft_names = [n for n in insts if ft[n]]
        indeg = {n: 0 for n in ft_names}
        for s in ft_names:
            for d in edges[s]:
                if ft[d]:
                    indeg[d] += 1
        order, ready = [], [n for n in ft_names if indeg[n] == 0]
        while ready:
            n = ready.pop(0)
            order.append(n)
            for d in sorted(edges[n]):
                if ft[d]:
                    indeg[d] -= 1
                    if indeg[d] == 0:
                        ready.append(d)
        if len(order) != len(ft_names):
            raise ValueError(f"algebraic loop among direct-feedthrough FMUs {sorted(set(ft_names) - set(order))}")
        # ctypes buffers
        V = np.zeros(len(out_names))
        c_double_p = ctypes.POINTER(ctypes.c_double)
        base = V.ctypes.data

        def reader(name):
            off, outs = out_slices[name]
            inst = insts[name]
            vr = (ctypes.c_uint * len(outs))(*inst.vrs(outs))
            ptr = ctypes.cast(base + 8 * off, c_double_p)
            return (inst._raw["fmi2GetReal"], inst.comp, vr, len(outs), ptr, name)

        def writer(name):
            conns = dst_map[name]
            if not conns:
                return None
            inst = insts[name]
            vr = (ctypes.c_uint * len(conns))(*inst.vrs([d for d, _ in conns]))
            buf = (ctypes.c_double * len(conns))()
            view = np.ctypeslib.as_array(buf)
            idx = np.array([i for _, i in conns], dtype=np.intp)
            return (inst._raw["fmi2SetReal"], inst.comp, vr, len(conns), buf, view, idx, name)

        plan = {
            "V": V,
            "out_names": out_names,
            "order_names": [n for n in insts if not ft[n]] + order,
            "read_plants": [reader(n) for n in insts if not ft[n] and out_slices[n][1]],
            "ft": [(writer(n), reader(n) if out_slices[n][1] else None) for n in order],
            "write_plants": [w for w in (writer(n) for n in insts if not ft[n]) if w is not None],
            "steppers": [(insts[n]._raw["fmi2DoStep"], insts[n].comp, n) for n in insts],
            "log": next(iter(insts.values())).log if insts else None,
        }
        return plan

    @staticmethod
    def _loop(insts, plan, t0, h, n_steps, stride):
        V = plan["V"]
        read_plants, ft, write_plants, steppers = plan["read_plants"], plan["ft"], plan["write_plants"], \
            plan["steppers"]
        log = plan["log"]
        n_rec = n_steps // stride + (1 if n_steps % stride else 0) + 1
        rec = np.empty((n_rec, V.size))
        ts = np.empty(n_rec)

        def fail(what, name, status, t):
            insts[name].failed = True
            raise FMUError(f"{name}: {what} returned {_STATUS.get(status, status)} at t = {t!r}\n{log.tail()}")

        def evaluate(t):
            for f, c, vr, n, ptr, name in read_plants:
                s = f(c, vr, n, ptr)
                if s > 1:
                    fail("fmi2GetReal", name, s, t)
            for w, r in ft:
                if w is not None:
                    f, c, vr, n, buf, view, idx, name = w
                    view[:] = V[idx]
                    s = f(c, vr, n, buf)
                    if s > 1:
                        fail("fmi2SetReal", name, s, t)
                if r is not None:
                    f, c, vr, n, ptr, name = r
                    s = f(c, vr, n, ptr)
                    if s > 1:
                        fail("fmi2GetReal", name, s, t)
            for f, c, vr, n, buf, view, idx, name in write_plants:
                view[:] = V[idx]
                s = f(c, vr, n, buf)
                if s > 1:
                    fail("fmi2SetReal", name, s, t)

        j = 0
        for k in range(n_steps):
            t = t0 + k * h
            evaluate(t)
            if k % stride == 0:
                rec[j] = V
                ts[j] = t
                j += 1
            for f, c, name in steppers:
                s = f(c, t, h, 1)
                if s > 1:
                    fail("fmi2DoStep", name, s, t)
        t = t0 + n_steps * h
        evaluate(t)
        rec[j] = V
        ts[j] = t
        j += 1
        return ts[:j].copy(), rec[:j].copy()
