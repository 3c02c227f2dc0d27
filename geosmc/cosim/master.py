"""A fixed-step FMI 2.0 / 3.0 Co-Simulation master: fmpy loads the FMUs (``fmu``), the planner orders the connections
(``schedule``: Gauss–Seidel on the direct-feedthrough graph, no hidden delay), and the step loop runs in compiled code
(``native``) or, when that cannot be built, in Python (``loop_python``) — bitwise the same records either way.

One-shot: ``CoSimulation(fmus, connections, parameters).run(t_end, h)`` loads, runs and frees the FMUs.
Reuse (campaigns, sweeps): ``with CoSimulation(...) as sim: sim.run(t_end, h, parameters={...})`` many times; each
run after the first resets the loaded instances (``fmi2Reset``) and sets the run's parameters instead of
instantiating again, and reproduces a fresh run bitwise.
"""
from __future__ import annotations

import logging
import numbers
import re
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..simulate.result import SimulationResult
from .fmu import FMUError, FMUInstance, _Log  # noqa: F401  (public names of this module, as before the split)
from .loop_python import LoopFailure, PythonLoop
from .schedule import plan, split

logger = logging.getLogger("geosmc.cosim")

LOOPS = ("auto", "native", "python")
CHUNK_S = 0.05  # s of stepping per call of the compiled loop (adaptive), when no chunk_steps is given
_warned: set = set()

_INDEX = re.compile(r"^(.*)\[([0-9,]+)\]$")


def group_series(flat: dict) -> dict:
    """Group flat FMU element series into arrays: ``{'R[1,1]': a, …, 'R[3,3]': b, 'x': c}`` → ``{'R': (N, 9), 'x': (N,)}``.

    Parameters
    ----------
    flat : dict
        Element name -> (N,) series (insertion order kept).

    Returns
    -------
    dict
    """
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


def make_loop(kind: str, insts: dict, schedule):
    """The step loop for ``kind``: 'native' (compiled; NativeUnavailable if it cannot be built), 'python', or
    'auto' (native, else python with a logged warning)."""
    if kind == "python":
        return PythonLoop(insts, schedule)
    from .native import NativeLoop, NativeUnavailable

    try:
        return NativeLoop(insts, schedule)
    except NativeUnavailable as exc:
        if kind == "native":
            raise
        reason = str(exc)
        if reason not in _warned:  # once per process and reason, not once per run of a campaign
            _warned.add(reason)
            logger.warning("geosmc.cosim: compiled step loop unavailable, using the Python loop (%s)", reason)
        loop = PythonLoop(insts, schedule)
        loop.fallback_reason = reason
        return loop


@dataclass
class CoSimulation:
    """A fixed-step co-simulation of several FMUs (Gauss–Seidel along the direct-feedthrough graph).

    ``open()`` (or ``with``) loads the FMUs and plans once; ``run`` then reuses them until ``close()``. Without
    ``open()``, each ``run`` loads, runs and frees. Changing ``fmus``/``connections`` of an open co-simulation has no
    effect until it is closed.

    Parameters
    ----------
    fmus : dict
        Instance name → FMU path.
    connections : list of tuple
        ``[(src 'Inst.var', dst 'Inst.var'), …]``.
    parameters : dict, optional
        ``{'Inst.var': value}`` (arrays as flat lists or a scalar for all elements), for every run.
    echo_log : bool, optional
        Print the FMUs' log messages as they come.
    loop : {"auto", "native", "python"}, optional
        "auto": compiled, Python fallback with a warning; "native": compiled or an error; "python".
    reuse_records : bool, optional
        Record every run into the same buffers (kept while open, grown when a run needs more rows) instead of fresh
        arrays: a run's result is then valid only until the next ``run`` (its series are views into the buffers).
        For campaigns, which reduce each run to metrics before the next: a fresh (n, outputs) float64 record per run
        means fresh pages, i.e. one page fault per 4 KiB written, every run.
    """

    fmus: dict
    connections: list
    parameters: dict = field(default_factory=dict)
    echo_log: bool = False
    loop: str = "auto"
    reuse_records: bool = False

    def __post_init__(self):
        if self.loop not in LOOPS:
            raise ValueError(f"loop: one of {LOOPS}, got {self.loop!r}")
        self._insts: dict | None = None
        self._schedule = None
        self._loop = None
        self._log = None
        self._used = False
        self._records = None  # (ts, rec) buffers of reuse_records
        self.setup_time_s = 0.0  # wall time of the last run's setup (load or reset, parameters, initialization)
        self.setup_cpu_s = 0.0   # and the process CPU time it took

    # -- lifetime ----------------------------------------------------------------------------------------------
    @property
    def is_open(self) -> bool:
        return self._insts is not None

    def open(self) -> CoSimulation:
        if self._insts is not None:
            return self
        if self.loop not in LOOPS:
            raise ValueError(f"loop: one of {LOOPS}, got {self.loop!r}")
        self._log = _Log(echo=self.echo_log)
        insts: dict[str, FMUInstance] = {}
        try:
            for name, path in self.fmus.items():
                insts[name] = FMUInstance(name, path, log=self._log)
            schedule = plan(insts, self.connections)
            loop = make_loop(self.loop, insts, schedule)
        except BaseException:
            for inst in insts.values():
                inst.close()
            raise
        self._insts, self._schedule, self._loop, self._used = insts, schedule, loop, False
        self._fmu_paths = {n: str(Path(p).resolve()) for n, p in self.fmus.items()}
        self._fmi3 = {n: i.fmi3 for n, i in insts.items()}
        return self

    def close(self) -> None:
        insts, self._insts, self._loop, self._schedule = self._insts, None, None, None
        self._records = None
        for inst in (insts or {}).values():
            inst.close()

    def __enter__(self) -> CoSimulation:
        return self.open()

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass

    @property
    def loop_kind(self) -> str | None:
        """'native' or 'python' once open (None when closed)."""
        return None if self._loop is None else self._loop.name

    # -- runs --------------------------------------------------------------------------------------------------
    def run(self, t_end: float, h: float, *, n_out: int | None = None, stride: int | None = None,
            start_time: float = 0.0, parameters: dict | None = None, progress=None,
            chunk_steps: int | None = None) -> SimulationResult:
        """Run [start_time, start_time + t_end] at communication step h (s).

        Records every ``stride``-th communication point (default: thinned to ≤ n_out rows; every point if both
        are None) plus the final one. series: ``'Inst.var'`` → (N,) for every output of every FMU.
        parameters: {'Inst.var': value} for this run, on top of ``self.parameters``.
        progress: called as ``progress(t, t_stop)`` after every chunk of ``chunk_steps`` communication steps
        (default: chunks of about CHUNK_S seconds of stepping, so that Ctrl-C stops the run between two of them; 100
        chunks when ``progress`` is given). Every run is metered (geosmc.runbudget): a run projected beyond one day
        at its measured cost per step raises ``RunTooLong`` (unless forced), a long one shows a bar when progress is
        on; a record buffer that would not fit in memory raises ``ValueError`` before anything is allocated.
        """
        for what, v in (("h", h), ("t_end", t_end), ("start_time", start_time)):
            if not (isinstance(v, numbers.Real) and np.isfinite(v)):
                raise ValueError(f"{what}: must be a finite number, got {v!r}")
        if not h > 0:
            raise ValueError(f"h: must be finite and > 0, got {h}")
        n_steps = int(round(t_end / h))
        if n_steps < 1 or abs(n_steps * h - t_end) > 1e-9 * max(abs(t_end), 1.0):
            raise ValueError(f"t_end = {t_end} is not a positive multiple of h = {h}")
        if stride is None:
            stride = 1 if n_out is None else max(1, n_steps // max(n_out - 1, 1))
        if not (isinstance(stride, (int, np.integer)) and stride >= 1):
            raise ValueError(f"stride: must be an integer >= 1, got {stride!r}")
        if chunk_steps is None and progress is not None:
            chunk_steps = max(1, -(-n_steps // 100))
        if chunk_steps is not None and not (isinstance(chunk_steps, (int, np.integer)) and chunk_steps >= 1):
            raise ValueError(f"chunk_steps: must be an integer >= 1, got {chunk_steps!r}")
        params = dict(self.parameters, **(parameters or {}))
        wall0, cpu0 = time.perf_counter(), time.process_time()
        one_shot = not self.is_open
        if one_shot:
            self.open()
        schedule, loop = self._schedule, self._loop
        try:
            self._setup(params, start_time)
            self.setup_time_s = time.perf_counter() - wall0
            self.setup_cpu_s = time.process_time() - cpu0
            t, rec = self._steps(start_time, h, n_steps, int(stride), progress,
                                 None if chunk_steps is None else int(chunk_steps), params, wall0, t_end)
        finally:
            if one_shot:
                self.close()
        wall = time.perf_counter() - wall0
        return self._result(schedule, loop, t, rec, h, n_steps, stride, t_end, wall, params)

    def _setup(self, params: dict, start_time: float) -> None:
        insts = self._insts
        per_inst: dict[str, dict] = {n: {} for n in insts}
        for full, v in params.items():
            iname, var = split(full, insts)
            per_inst[iname][var] = v
        self._log.clear()  # a reused co-simulation reports only this run's messages
        if self._used:
            for inst in insts.values():
                inst.reset()
        self._used = True
        for name, inst in insts.items():
            inst.initialize(per_inst[name], start_time)

    def _steps(self, t0, h, n_steps, stride, progress, chunk, params, wall0, t_end):
        loop = self._loop
        n_rec = n_steps // stride + (1 if n_steps % stride else 0) + 1
        _check_record_memory(n_rec, loop.V.size + 1)
        if self.reuse_records:
            buf = self._records
            if buf is None or len(buf[0]) < n_rec or buf[1].shape[1] != loop.V.size:
                buf = self._records = (np.empty(n_rec), np.empty((n_rec, loop.V.size)))
            ts, rec = buf[0][:n_rec], buf[1][:n_rec]  # leading rows of C-contiguous arrays: C-contiguous
        else:
            rec = np.empty((n_rec, loop.V.size))
            ts = np.empty(n_rec)
        from ..runbudget import StepMeter

        meter = StepMeter(n_steps, what="communication steps", unit="communication step", desc="fmu")
        j, k = 0, 0
        # adaptive chunks (chunk None): start small and double until a chunk takes about CHUNK_S, so that the
        # compiled loop returns to Python (which then sees a pending SIGINT) several times a second
        size = chunk or 16
        try:
            while k < n_steps:
                k1 = min(k + size, n_steps)
                c0 = time.perf_counter()
                j = loop.run(t0, h, k, k1, stride, rec, ts, j, final=(k1 == n_steps))
                if chunk is None:
                    dt = time.perf_counter() - c0
                    if dt < CHUNK_S / 2:
                        size *= 2
                    elif dt > CHUNK_S * 2 and size > 1:
                        size //= 2
                k = k1
                meter.update(k)
                if progress is not None:
                    progress(t0 + k * h, t0 + n_steps * h)
        except LoopFailure as f:
            partial = self._result(self._schedule, loop, ts[:f.j].copy(), rec[:f.j].copy(), h, n_steps, stride,
                                   t_end, time.perf_counter() - wall0, params)
            raise self._insts[f.inst].fail(f.function, f.status, t0 + f.k * h, partial) from None
        finally:
            meter.close()
        if j < n_rec:  # (not after a complete run, which writes every row)
            return ts[:j].copy(), rec[:j].copy()
        return ts, rec  # no copy (with reuse_records: the buffers, valid until the next run)

    def _result(self, schedule, loop, t, rec, h, n_steps, stride, t_end, wall, params) -> SimulationResult:
        series = {name: rec[:, j] for j, name in enumerate(schedule.out_names)}
        versions = {n: ("3.0" if fmi3 else "2.0") for n, fmi3 in self._fmi3.items()}
        importers = sorted({"fmpy.fmi3.FMU3Slave" if v == "3.0" else "fmpy.fmi2.FMU2Slave" for v in versions.values()})
        meta = {"backend": "fmu", "importer": " + ".join(importers), "fmi_versions": versions, "loop": loop.name,
                "communication_step": h, "n_steps": n_steps, "record_stride": stride, "t_end": t_end,
                "wall_time_s": wall, "setup_time_s": self.setup_time_s,
                "real_time_factor": t_end / wall if wall > 0 else float("inf"),
                "fmus": dict(self._fmu_paths),
                "connections": [list(c) for c in self.connections],
                "parameters": {k: np.asarray(v).tolist() for k, v in params.items()},
                "order": list(schedule.order)}
        if getattr(loop, "fallback_reason", None):
            meta["loop_fallback_reason"] = loop.fallback_reason
        return SimulationResult(t=t, series=series, meta=meta)


def _check_record_memory(n_rows: int, n_cols: int) -> None:
    """Refuse (ValueError, one line) a record buffer larger than half this machine's memory, before allocating."""
    need = 8 * n_rows * n_cols
    total = _physical_memory()
    if total and need > total / 2:
        raise ValueError(f"run.n_out: keeping {n_rows:.4g} rows × {n_cols} values needs {need / 2**30:.3g} GiB, more "
                         f"than half of this machine's {total / 2**30:.3g} GiB; keep fewer rows (run.n_out, the "
                         f"record stride) or shorten run.t_end")


def _physical_memory() -> int:
    import os

    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return 0
