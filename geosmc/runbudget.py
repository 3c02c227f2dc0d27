"""Bounded, visible runs: a run that this machine could not finish in a day is refused, and a run that takes more
than a few seconds shows a progress bar — both decided from the run's own measured cost per step.

The step loops (the FMU master's compiled loop, in chunks; the Python simulator's loop) call a :class:`StepMeter`
with the number of steps done. After :data:`MEASURE_S` of stepping (or :data:`MIN_STEPS` steps, whichever comes
later) the meter knows the cost per step on this machine and

- raises :class:`RunTooLong` (one line naming the spec keys, with the measured cost and the projected time) when
  the whole run would take more than :data:`LIMIT_S` (one day), unless the run is forced;
- opens a tqdm bar (on stderr) when the rest of the run would take more than :data:`BAR_AFTER_S` and progress is on.

The command line sets both for its runs (``run_options(progress=..., force=...)``, from ``--no-progress`` and
``--force``); a library call gets no bar and the one-day limit (``run_options(force=True)`` lifts it). The meter
only observes: the steps and their results are those of an unmetered run.
"""
from __future__ import annotations

import contextlib
import contextvars
import time
import types

LIMIT_S = 86400.0      # one day
MEASURE_S = 0.25       # stepping time before the projection is trusted
MIN_STEPS = 3
BAR_AFTER_S = 3.0      # "a run expected to take more than a few seconds"

_OPTIONS = contextvars.ContextVar("geosmc_run_options",
                                  default=types.MappingProxyType({"progress": False, "force": False}))


class RunTooLong(ValueError):
    """A run (or campaign) this machine would not finish within LIMIT_S (the message is one line)."""


@contextlib.contextmanager
def run_options(*, progress: bool | None = None, force: bool | None = None):
    """Within the block, metered runs show a bar when long (``progress``) and may exceed a day (``force``)."""
    cur = dict(_OPTIONS.get())
    if progress is not None:
        cur["progress"] = bool(progress)
    if force is not None:
        cur["force"] = bool(force)
    token = _OPTIONS.set(cur)
    try:
        yield cur
    finally:
        _OPTIONS.reset(token)


def options() -> dict:
    return dict(_OPTIONS.get())


def duration(s: float) -> str:
    """A duration for a person: 0.8 s, 42 s, 3.1 min, 5.2 h, 12 days, 3.2e+07 days."""
    if s < 60:
        return f"{s:.2g} s" if s < 10 else f"{s:.0f} s"
    if s < 3600:
        return f"{s / 60:.2g} min"
    if s < LIMIT_S:
        return f"{s / 3600:.2g} h"
    d = s / LIMIT_S
    return f"{d:.3g} days" if d < 1e6 else f"{d:.2e} days"


def per_unit(s: float) -> str:
    """A small cost: 3.1 µs, 2.4 ms, 1.2 s."""
    if s < 1e-3:
        return f"{s * 1e6:.3g} µs"
    if s < 1:
        return f"{s * 1e3:.3g} ms"
    return f"{s:.3g} s"


def too_long_message(n: int, cost: float, *, what: str, unit: str, keys: str, hint: str) -> str:
    """The one line of a refused run: n units at the measured cost each → projected time > one day."""
    return (f"{keys}: {n:.4g} {what} would take ≈ {duration(n * cost)} on this machine (measured "
            f"{per_unit(cost)} per {unit}; the limit is one day); {hint}, or add --force")


class StepMeter:
    """Watches a loop of ``n_steps`` steps: ``update(k)`` after k steps (cheap; call it as often as convenient),
    ``close()`` at the end. ``what``: what is counted (e.g. "communication steps"); ``keys``: the spec keys that
    set the count (for the refusal's message)."""

    def __init__(self, n_steps: int, *, what: str = "steps", keys: str = "run.t_end / run.h",
                 hint: str = "shorten run.t_end or lengthen run.h", desc: str = "run", unit: str = "step",
                 progress: bool | None = None, force: bool | None = None):
        o = _OPTIONS.get()
        self.n = int(n_steps)
        self.what, self.keys, self.hint, self.desc, self.unit = what, keys, hint, desc, unit
        self.progress = o["progress"] if progress is None else bool(progress)
        self.force = o["force"] if force is None else bool(force)
        self.t0 = time.perf_counter()
        self.k = 0
        self.cost = None  # s per step, once measured
        self.bar = None
        self._checked = False

    def update(self, k: int) -> None:
        self.k = k
        if self.bar is not None:
            if int(k) > self.bar.n:
                self.bar.update(int(k) - self.bar.n)
            return
        if self._checked or k >= self.n:
            return
        el = time.perf_counter() - self.t0
        if el >= MEASURE_S and k > 0 and (k >= MIN_STEPS or el >= 20 * MEASURE_S):
            self._checked = True
            self.cost = el / k
            total = self.cost * self.n
            if total > LIMIT_S and not self.force:
                self.close()
                raise RunTooLong(too_long_message(self.n, self.cost, what=self.what, unit=self.unit,
                                                  keys=self.keys, hint=self.hint))
            if self.progress and total - el > BAR_AFTER_S:
                from tqdm import tqdm

                self.bar = tqdm(total=self.n, initial=int(k), unit="step", unit_scale=True, desc=self.desc,
                                leave=False, mininterval=0.5, dynamic_ncols=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None
