"""One loaded FMU: fmpy loads the binary and reads the model description; this wrapper names the variables, sets and
gets values with status checks, collects the FMU's log, resets a used instance for another run (``fmi2Reset``) and
frees everything on close.

FMI 2.0 (``FMU2Slave``, ``FMU2Model``) and FMI 3.0 Co-Simulation (``FMU3Slave``). Names are the same for both: an FMI
3.0 array variable ``R`` with dimensions (3, 3) has the elements ``R[1,1]`` … ``R[3,3]`` (row-major, 1-based), as
the FMI 2.0 FMUs name their scalar variables, so connections, parameters and result series read alike. FMI 3.0 sets
whole array variables only (the standard has no element access).

``FMUError`` is what every failing FMI call becomes (the FMU's own log messages are appended to the message).
"""
from __future__ import annotations

import ctypes
import shutil
from pathlib import Path

import numpy as np
import itertools

from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi2 import (FMU2Model, FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)

_STATUS = {0: "OK", 1: "Warning", 2: "Discard", 3: "Error", 4: "Fatal", 5: "Pending"}


def status_name(status: int) -> str:
    return _STATUS.get(status, str(status))


class FMUError(RuntimeError):
    """An FMI call returned Error/Fatal (or Discard where a value was required).

    Parameters
    ----------
    message : str
        What failed, with the FMU's own logged message.
    partial : SimulationResult, optional
        When a co-simulation run stopped: the points recorded before the failing call (None otherwise); kept as
        ``self.partial``.
    """

    def __init__(self, message: str, partial=None):
        super().__init__(message)
        self.partial = partial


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

        self._add = logger
        self.callbacks = fmi2CallbackFunctions()
        self._logger = fmi2CallbackLoggerTYPE(logger)  # keep the ctypes callback alive
        self.callbacks.logger = self._logger
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)

    def fmi3_callback(self, instance_name: str):
        """An FMI 3.0 logMessage callback for one instance (FMI 3.0 passes no instance name; the messages read as
        those of FMI 2.0)."""
        name = instance_name.encode()
        return lambda env, status, category, message: self._add(env, name, status, category, message)

    def tail(self, n: int = 10) -> str:
        return "\n".join(self.messages[-n:])

    def clear(self) -> None:
        self.messages.clear()


REAL_TYPES = ("Real", "Float64")


def _element_names(v, fmi3: bool) -> list:
    """Scalar element names of a model variable: FMI 2.0 and FMI 3.0 scalars their name, FMI 3.0 arrays
    ``name[i,j,…]`` row-major, 1-based."""
    if not fmi3 or not v.dimensions:
        return [v.name]
    shape = []
    for d in v.dimensions:
        if d.start is None:
            raise TypeError(f"variable {v.name}: dimensions set by structural parameters are not supported")
        shape.append(int(d.start))
    return [f"{v.name}[{','.join(str(i + 1) for i in idx)}]" for idx in itertools.product(*map(range, shape))]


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
    """One loaded FMU (Co-Simulation by default, Model Exchange with ``kind='me'``; FMI 2.0 or, Co-Simulation only,
    FMI 3.0 — from the model description).

    ``vars``: scalar element name → model variable (FMI 3.0: an array's elements all map to the array variable);
    ``variables``: variable name → model variable.

    Parameters
    ----------
    name : str
        The instance name.
    path : str or Path
        The ``.fmu`` file.
    kind : {"cs", "me"}, optional
        Co-Simulation or Model Exchange.
    log : _Log, optional
        A shared collector of the FMUs' log messages (default: its own).

    Raises
    ------
    FileNotFoundError
        No such file (the message says how to build or export the FMUs).
    """

    def __init__(self, name: str, path, *, kind: str = "cs", log: _Log | None = None):
        self.name = name
        self.path = str(path)
        if not Path(self.path).is_file():
            raise FileNotFoundError(f"FMU {self.path!r} not found (in a checkout: `make fmus`; "
                                    f"elsewhere `geosmc fmus --out DIR` writes them)")
        self.md = read_model_description(self.path)
        self.kind = kind
        self.fmi_version = str(self.md.fmiVersion)
        self.fmi3 = self.fmi_version.startswith("3")
        self.log = log or _Log()
        self.variables = {v.name: v for v in self.md.modelVariables}
        self.vars, self._index = {}, {}
        for v in self.md.modelVariables:
            for i, e in enumerate(_element_names(v, self.fmi3)):
                self.vars[e] = v
                self._index[e] = i
        self.order = list(self.vars)
        self.unzip = None
        self.fmu = None
        self._instantiated = False
        self._initialized = False
        self.failed = False  # a call returned Error: fmi2Terminate is not allowed any more, only fmi2FreeInstance
        self.unzip = extract(self.path)
        try:
            if kind not in ("cs", "me"):
                raise ValueError(f"kind: 'cs' or 'me', got {kind!r}")
            if self.fmi3:
                if kind != "cs":
                    raise ValueError(f"{name}: FMI 3.0 Model Exchange is not supported (kind='cs' only)")
                from fmpy.fmi3 import FMU3Slave

                self.fmu = FMU3Slave(guid=self.md.guid, unzipDirectory=self.unzip,
                                     modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
            elif kind == "cs":
                ident = self.md.coSimulation.modelIdentifier
                self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzip, modelIdentifier=ident,
                                     instanceName=name)
            else:
                ident = self.md.modelExchange.modelIdentifier
                self.fmu = FMU2Model(guid=self.md.guid, unzipDirectory=self.unzip, modelIdentifier=ident,
                                     instanceName=name)
            if self.fmi3:
                self.fmu.instantiate(logMessage=self.log.fmi3_callback(name))
            else:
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
        """Value references of the scalar elements ``names`` (FMI 2.0)."""
        return [self.vars[n].valueReference for n in names]

    def value_refs(self, names) -> tuple:
        """(value references, order) to get/set the elements ``names`` in one call: the values go in the order
        ``[names[i] for i in order]``. FMI 2.0: one reference per element, order unchanged. FMI 3.0: one reference
        per variable, its elements in row-major order; every element of an array must be among ``names``."""
        if not self.fmi3:
            return tuple(self.vrs(names)), tuple(range(len(names)))
        groups: dict = {}
        for pos, n in enumerate(names):
            groups.setdefault(self.vars[n].name, []).append(pos)
        vrs, order = [], []
        for vname, positions in groups.items():
            size = sum(1 for e in self.vars if self.vars[e].name == vname)
            idx = sorted(positions, key=lambda p: self._index[names[p]])
            if [self._index[names[p]] for p in idx] != list(range(size)):
                raise ValueError(f"{self.name}.{vname}: FMI 3.0 arrays are read and set as a whole; "
                                 f"{len(positions)} of its {size} elements given")
            vrs.append(self.variables[vname].valueReference)
            order += idx
        return tuple(vrs), tuple(order)

    def names_by_causality(self, causality: str) -> list:
        """Scalar element names of the variables of this causality, in modelDescription order."""
        return [n for n, v in self.vars.items() if v.causality == causality]

    def is_real(self, name: str) -> bool:
        return self.vars[name].type in REAL_TYPES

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
        if self.fmi3:
            vr, order = self.value_refs(names)
            vals = vals[list(order)]
            self._check_call(f"set {name}", lambda: self._set_typed3(typ, list(vr), vals))
            return
        vr = self.vrs(names)
        self._check_call(f"set {name}", lambda: self._set_typed(typ, vr, vals))

    def _set_typed3(self, typ, vr, vals):
        if typ == "Float64":
            self.fmu.setFloat64(vr, [float(v) for v in vals])
        elif typ in ("Int32", "Enumeration"):
            self.fmu.setInt32(vr, [int(v) for v in vals])
        elif typ == "Boolean":
            self.fmu.setBoolean(vr, [bool(v) for v in vals])
        else:
            raise TypeError(f"{self.name}: cannot set a {typ} variable")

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
        if self.fmi3:
            var = self.vars[names[0]]
            size = sum(1 for e in self.vars if self.vars[e] is var)
            fn = self.fmu.getFloat64 if typ == "Float64" else self.fmu.getInt32
            whole = np.asarray(self._check_call(f"get {name}", lambda: fn([var.valueReference], size)), float)
            if len(names) == size:
                return whole if size > 1 or name not in self.vars else whole[:1].copy()
            return whole[[self._index[n] for n in names]]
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

    def fail(self, function: str, status: int, t: float, partial=None) -> FMUError:
        """The error for a raw FMI call in the step loop that returned ``status`` > Warning at time t."""
        self.failed = True
        return FMUError(f"{self.name}: {function} returned {status_name(status)} at t = {t!r}\n{self.log.tail()}",
                        partial)

    def initialize(self, parameters: dict | None = None, start_time: float = 0.0) -> None:
        if not self.fmi3:
            self._check_call("setupExperiment", lambda: self.fmu.setupExperiment(startTime=start_time))
        for k, v in (parameters or {}).items():
            self.set(k, v)
        if self.fmi3:
            self._check_call("enterInitializationMode",
                             lambda: self.fmu.enterInitializationMode(startTime=start_time))
        else:
            self._check_call("enterInitializationMode", self.fmu.enterInitializationMode)
        self._check_call("exitInitializationMode", self.fmu.exitInitializationMode)
        self._initialized = True

    def reset(self) -> None:
        """``fmi2Reset`` / ``fmi3Reset``: back to the state right after instantiation (start values), ready for
        ``initialize``."""
        self._check_call("reset", self.fmu.reset)
        self._initialized = False
        self.failed = False

    def function_address(self, fname: str) -> int:
        """The address of the FMU's own C function ``fname`` (e.g. ``fmi2DoStep``) in the library fmpy loaded."""
        return ctypes.cast(self._raw[fname], ctypes.c_void_p).value

    def evaluation_count(self) -> int | None:
        """Model evaluations so far, from the FMU's optional export
        ``unsigned long long geosmc_evaluation_count(void *component)``; None when the FMU does not export it."""
        try:
            f = self.fmu.dll.geosmc_evaluation_count
        except AttributeError:
            return None
        f.restype, f.argtypes = ctypes.c_ulonglong, [ctypes.c_void_p]
        return int(f(self.comp))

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
                    if self.fmi3:
                        fmu.fmi3FreeInstance(fmu.component)
                    else:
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


