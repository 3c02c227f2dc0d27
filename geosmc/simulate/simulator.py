"""Closed-loop simulation on scipy's solve_ivp, continuous or sampled-data (zero-order hold).

Continuous: the law is evaluated inside the ODE right-hand side; default method LSODA (switches to a stiff BDF when
the unicycle's gradient term stiffens near convergence), rtol = 1e-9, atol = 1e-12.
Sampled-data: the law is evaluated at t_k = k h and τ held over [t_k, t_k + h) — exactly what an FMU co-simulation
with a direct-feedthrough controller does; the plant is integrated over each step with DOP853 (rtol 1e-10, atol 1e-12), or, with plant_integrator="rk4", by classical RK4 with a fixed substep
(the scheme the plant FMUs use internally in co-simulation).

Controller state (sampled-data only): a law whose ``initial_controller_state()`` returns an array (not None) carries
its own discrete state x_c, e.g. the MRP feedback's integral K∫σ dt. At every sample t_k the simulator calls
``law.evaluate(..., controller_state=x_c,k)`` and then x_c,k+1 = ``law.update_controller_state(x_c,k, diag_k, h)``
— what the controller FMU does in its doStep. A law without that method, or returning None, is memoryless and is
called exactly as before.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

from ..validation import finite_array, positive
from . import group_state
from .result import SimulationResult


@dataclass
class InitialState:
    """The initial state of a closed loop: g0 ∈ G, (r0, ṙ0) ∈ TM and the momentum p0.

    Parameters
    ----------
    g0 : ndarray
        The initial group element (a matrix of the system's group).
    r0 : ndarray, shape (m,)
        The initial shape (wheel angles, joint angles; rad or m).
    rdot0 : ndarray, shape (m,)
        The initial shape velocity (rad/s or m/s).
    p0 : ndarray, shape (n_p,)
        The initial momentum (empty when the system has none). ``InitialState.from_velocity`` computes it from a
        body velocity ξ0.
    """

    g0: np.ndarray
    r0: np.ndarray
    rdot0: np.ndarray
    p0: np.ndarray

    @classmethod
    def from_velocity(cls, system, g0, xi0=None, r0=None, rdot0=None) -> InitialState:
        """The initial state from the body velocity ξ₀ (e.g. the spacecraft's angular rate Ω₀, rad/s) instead of
        the momentum: p₀ solves ξ₀ = −A(r₀)ṙ₀ + I⁻¹(r₀)p₀ (eq. xi). r0, rdot0 default to zero. A nonholonomic
        system has no momentum (ξ = −𝔸ṙ): there ``xi0`` must agree with ``rdot0``.

        >>> from geosmc import Spacecraft, SO3
        >>> sc = Spacecraft()
        >>> x0 = InitialState.from_velocity(sc, SO3.identity(), xi0=[0.01, 0.0, 0.0])
        >>> bool(np.allclose(sc.body_velocity(x0.r0, x0.rdot0, x0.p0), [0.01, 0.0, 0.0]))
        True
        """
        m, k = system.shape_dim, system.momentum_dim
        r0 = np.zeros(m) if r0 is None else finite_array("r0", r0, (m,))
        rdot0 = np.zeros(m) if rdot0 is None else finite_array("rdot0", rdot0, (m,))
        base = np.asarray(system.body_velocity(r0, rdot0, np.zeros(k)), float)
        if xi0 is None:
            return cls(np.asarray(g0, float), r0, rdot0, np.zeros(k))
        xi0 = finite_array("xi0", xi0, base.shape)
        if k == 0:
            if not np.allclose(base, xi0, rtol=1e-12, atol=1e-12):
                raise ValueError(f"xi0: a nonholonomic system's body velocity is −𝔸ṙ = {base.tolist()} (set by "
                                 f"rdot0), not {xi0.tolist()}")
            return cls(np.asarray(g0, float), r0, rdot0, np.zeros(0))
        Iinv = np.column_stack([system.momentum_velocity(r0, e) for e in np.eye(k)])
        p0 = np.linalg.solve(Iinv, xi0 - base)
        return cls(np.asarray(g0, float), r0, rdot0, p0)


class ClosedLoop:
    """Plant (a ReducedSystem) + SlidingModeTracking law + reference, packed as one ODE.

    Parameters
    ----------
    law : SlidingModeTracking or a law with the same interface
        The controller; ``law.system`` is its model of the plant.
    reference : callable
        t -> :class:`geosmc.control.Reference`.
    actuator : callable, optional
        (τ, ṙ) -> the applied τ (saturation), or None.
    disturbance : callable, optional
        (t, g, r, ṙ, ξ, p, τ_applied) -> (shape torque, extra momentum rate): what the plant feels and the law does
        not model (e.g. ``SpacecraftEnvironment``), or None.
    plant : ReducedSystem, optional
        The plant's own model when it differs from the law's (e.g. a dispersed inertia); default ``law.system``.
    measurement : callable, optional
        (t, plant, law_system, g, r, ṙ, p) -> (g, p) the law sees (sensor noise), or None.
    """

    def __init__(self, law, reference, actuator=None, disturbance=None, plant=None, measurement=None):
        self.law = law
        # callable (t, plant, law_system, g, r, rdot, p) -> (g, p) the law sees (sensor noise), or None
        self.measurement = measurement
        # the plant's own model (e.g. a dispersed inertia the law does not know); default: the law's system
        plant = law.system if plant is None else plant
        # callable (t, g, r, rdot, xi, p, tau_applied) -> (shape torque, extra momentum rate): what the plant feels
        # and the law does not model (e.g. SpacecraftEnvironment), or None
        self.disturbance = disturbance
        self.system = plant
        self.reference = reference
        self.actuator = actuator  # callable (tau, rdot) -> applied tau (saturation), or None
        S = self.system
        self.ng = group_state.state_size(S.group)
        self.m = S.shape_dim
        self.np_ = S.momentum_dim

    def pack(self, x0: InitialState) -> np.ndarray:
        S = self.system
        return np.concatenate([group_state.to_state(S.group, x0.g0), np.asarray(x0.r0, float),
                               np.asarray(x0.rdot0, float), np.asarray(x0.p0, float).reshape(self.np_)])

    def unpack(self, y):
        ng, m = self.ng, self.m
        g = group_state.from_state(self.system.group, y[:ng])
        r = y[ng:ng + m]
        rdot = y[ng + m:ng + 2 * m]
        p = y[ng + 2 * m:]
        return g, r, rdot, p

    def control(self, t, y, controller_state=None):
        g, r, rdot, p = self.unpack(y)
        if self.measurement is not None:
            g, p = self.measurement(t, self.system, self.law.system, g, r, rdot, p)
        elif self.system is not self.law.system and self.np_:
            p = self._law_momentum(r, rdot, p)
        if controller_state is None:
            return self.law.evaluate(g, r, rdot, p, self.reference(t), check=False)
        return self.law.evaluate(g, r, rdot, p, self.reference(t), check=False, controller_state=controller_state)

    def initial_controller_state(self):
        """The law's controller state at t = 0, or None for a memoryless law."""
        init = getattr(self.law, "initial_controller_state", None)
        return None if init is None else init()

    def _law_momentum(self, r, rdot, p):
        """The momentum the law's model assigns to the measured body velocity ξ of the plant (the controller
        measures ξ and ṙ, as the FMU controller does, and knows only its model of the inertia)."""
        law_sys = self.law.system
        xi = self.system.body_velocity(r, rdot, p)
        base = np.asarray(law_sys.body_velocity(r, rdot, np.zeros(self.np_)), float)
        Iinv = np.column_stack([law_sys.momentum_velocity(r, e) for e in np.eye(self.np_)])
        return np.linalg.solve(Iinv, xi - base)

    def applied(self, tau, rdot):
        return tau if self.actuator is None else self.actuator(tau, rdot)

    def plant_rhs(self, t, y, tau):
        S = self.system
        g, r, rdot, p = self.unpack(y)
        xi = S.body_velocity(r, rdot, p)
        tau = self.applied(tau, rdot)
        pdot = S.momentum_rate(r, rdot, xi, p)
        if self.disturbance is not None:
            tau, pdot_ext = self.disturbance(t, g, r, rdot, xi, p, tau)
            pdot = pdot + pdot_ext
        return np.concatenate([
            group_state.state_rate(S.group, g, xi),
            rdot,
            S.shape_acceleration(r, rdot, xi, p, tau),
            pdot,
        ])

    def rhs(self, t, y):
        tau, _ = self.control(t, y)
        return self.plant_rhs(t, y, tau)


def simulate(law, reference, x0: InitialState, t_end: float, *, n_out: int = 2001, sample_time: float | None = None,
             method: str = "LSODA", rtol: float = 1e-9, atol: float = 1e-12, actuator=None,
             t_eval=None, plant_integrator: str = "DOP853", substep: float = 1e-3,
             delay_steps: int = 0, progress: bool = False, disturbance=None, plant=None,
             measurement=None) -> SimulationResult:
    """Simulate the closed loop from x0 over [0, t_end] s.

    Parameters
    ----------
    law : SlidingModeTracking or a law with the same interface
        The controller (``law.system`` the plant unless ``plant`` is given).
    reference : callable
        t -> :class:`geosmc.control.Reference`.
    x0 : InitialState
        The initial state.
    t_end : float
        The horizon, s.
    n_out : int, optional
        Output rows: equally spaced points (continuous), or every communication point thinned to ≤ n_out rows
        (sampled-data).
    sample_time : float, optional
        None for the continuous law; h > 0 (s) for sampled-data (zero-order hold) control; t_end must be a multiple.
    method : str, optional
        ``solve_ivp`` method of the continuous law (default LSODA).
    rtol, atol : float, optional
        ``solve_ivp`` tolerances of the continuous law.
    actuator : callable, optional
        (τ, ṙ) -> applied τ (saturation), see :class:`ClosedLoop`.
    t_eval : array_like, optional
        Output times of the continuous law instead of ``n_out`` equally spaced ones, s.
    plant_integrator : {"DOP853", "rk4"}, optional
        The plant's integrator between samples (sampled-data only): DOP853 (rtol 1e-10, atol 1e-12 per step) or
        fixed-step RK4 (substep ≤ ``substep``), the FMUs' scheme.
    substep : float, optional
        The RK4 substep bound, s.
    delay_steps : int, optional
        Apply the law's output computed this many communication steps earlier (0 = none; used to show that a
        co-simulation has no hidden delay).
    progress : bool, optional
        Show a progress bar (tqdm, on stderr) of the sampled-data loop.
    disturbance : callable, optional
        What the plant feels beyond the law's model (see :class:`ClosedLoop`), e.g. a ``SpacecraftEnvironment``.
    plant : ReducedSystem, optional
        The plant's system when it differs from the law's model (default the law's).
    measurement : callable, optional
        What the law sees of the plant's state (see :class:`ClosedLoop`), e.g. an ``AttitudeSensorNoise``.

    Returns
    -------
    SimulationResult
        A law with a controller state (module docstring) records it as the series ``controller_state``.

    Raises
    ------
    ValueError
        ``t_end`` not a multiple of ``sample_time``; a law with a controller state without ``sample_time``.
    RuntimeError
        ``solve_ivp`` failed.
    """
    t_end = positive("t_end", t_end)
    cl = ClosedLoop(law, reference, actuator, disturbance, plant, measurement)
    y0 = finite_array("x0", cl.pack(x0))
    xc = cl.initial_controller_state()
    XC = None
    if xc is not None and sample_time is None:
        raise ValueError("sample_time: this law carries a sampled-data controller state (e.g. an integral term); "
                         "run it with sample_time = h > 0")
    wall0 = time.perf_counter()
    ts: Any  # sample times: an array (continuous) or a growing list (sampled-data)
    Y: Any
    if sample_time is None:
        ts = np.linspace(0.0, t_end, n_out) if t_eval is None else np.asarray(t_eval, float)
        sol = solve_ivp(cl.rhs, (0.0, t_end), y0, method=method, t_eval=ts, rtol=rtol, atol=atol)
        if not sol.success:
            raise RuntimeError(f"solve_ivp failed: {sol.message}")
        Y = sol.y.T
        taus = None
        solver = {"mode": "continuous", "method": method, "rtol": rtol, "atol": atol, "nfev": int(sol.nfev)}
    else:
        h = positive("sample_time", sample_time)
        n_steps = int(round(t_end / h))
        if abs(n_steps * h - t_end) > 1e-9 * t_end:
            raise ValueError(f"sample_time: t_end = {t_end} is not a multiple of h = {h}")
        stride = max(1, n_steps // max(n_out - 1, 1))
        ts, Y, taus = [0.0], [y0], []
        XC = None if xc is None else [np.array(xc, float)]
        y = y0
        n_sub = max(1, int(np.ceil(h / substep - 1e-9)))
        queue = []
        rk4_sub = n_sub if plant_integrator == "rk4" else 1
        bar = _meter(n_steps, progress, rk4_sub)
        tick = None
        if rk4_sub > 256:  # a step of many plant substeps: metered within the step too
            def tick(i):
                bar.update(k + i / rk4_sub)
        for k in range(n_steps):
            bar.update(k)
            tk = k * h
            tau, diag = cl.control(tk, y, xc)
            if xc is not None:
                xc = law.update_controller_state(xc, diag, h)
            queue.append(tau)
            tau = queue.pop(0) if len(queue) > delay_steps else np.zeros_like(tau)
            if plant_integrator == "rk4":
                y = _rk4(cl.plant_rhs, tk, y, h, n_sub, tau, tick)
            else:
                sol = solve_ivp(cl.plant_rhs, (tk, tk + h), y, method=plant_integrator, rtol=1e-10, atol=1e-12,
                                args=(tau,))
                if not sol.success:
                    raise RuntimeError(f"solve_ivp failed at t = {tk}: {sol.message}")
                y = sol.y[:, -1]
            if (k + 1) % stride == 0 or k + 1 == n_steps:
                ts.append((k + 1) * h)
                Y.append(y)
                if XC is not None:
                    XC.append(np.array(xc, float))
            if k % stride == 0:
                taus.append(tau)
        bar.close()
        ts, Y = np.array(ts), np.array(Y)
        solver = {"mode": "sampled", "sample_time": h, "plant_method": plant_integrator, "delay_steps": delay_steps}
        if plant_integrator == "rk4":
            solver["substep"] = h / n_sub
        else:
            solver.update(rtol=1e-10, atol=1e-12)
    wall = time.perf_counter() - wall0
    res = record(cl, ts, Y, XC)
    res.meta.update({"backend": "python", "solver": solver, "wall_time_s": wall, "t_end": t_end,
                     "real_time_factor": t_end / wall if wall > 0 else float("inf")})
    return res


def _meter(n_steps: int, progress: bool, n_sub):
    """The loop's meter (geosmc.runbudget): a bar once the run is projected to last more than a few seconds
    (``progress``, or the command line's setting), and the one-day limit."""
    from ..runbudget import StepMeter

    sub = "" if not n_sub or n_sub == 1 else f" (each {n_sub} plant RK4 substeps at run.h_int)"
    return StepMeter(n_steps, what="sample steps" + sub, unit="sample step", desc="python",
                     progress=True if progress else None)


def _rk4(f, t, y, h, n, tau, tick=None):
    """n RK4 substeps of f over [t, t + h]; ``tick(i)`` every 256 substeps when given (the run's meter)."""
    dt = h / n
    for i in range(n):
        if tick is not None and i and not i & 255:
            tick(i)
        ti = t + i * dt
        k1 = f(ti, y, tau)
        k2 = f(ti + 0.5 * dt, y + 0.5 * dt * k1, tau)
        k3 = f(ti + 0.5 * dt, y + 0.5 * dt * k2, tau)
        k4 = f(ti + dt, y + dt * k3, tau)
        y = y + (dt / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
    return y


def record(cl: ClosedLoop, ts, Y, controller_states=None) -> SimulationResult:
    """Evaluate the law's diagnostics and the system's outputs along a trajectory (with the law's controller state
    at each point when it has one)."""
    S = cl.system
    keys = ("pose_error_fro", "xi_e_norm", "varsigma_norm", "tau_norm", "V_G", "W", "dW_dt_theory")
    ser: dict[str, list] = {k: [] for k in keys}
    ser.update({"tau": [], "xi_e": [], "varsigma": [], "xi_aux": []})
    outs: dict[str, Any] = {}
    XC = [None] * len(ts) if controller_states is None else controller_states
    for t, y, xc in zip(ts, Y, XC):
        tau, d = cl.control(t, y, xc)
        for k in keys:
            ser[k].append(d[k])
        ser["tau"].append(tau)
        ser["xi_e"].append(d["xi_e"])
        ser["varsigma"].append(d["varsigma"])
        ser["xi_aux"].append(d["xi_aux"])
        g, r, rdot, p = cl.unpack(y)
        for k, v in S.outputs(g, r, rdot, p).items():
            outs.setdefault(k, []).append(v)
    series = {k: np.asarray(v) for k, v in ser.items()}
    series.update({k: np.asarray(v) for k, v in outs.items()})
    if controller_states is not None:
        series["controller_state"] = np.asarray(controller_states, float)
    meta = {"system": type(S).__name__, "params": S.params() if hasattr(S, "params") else {},
            "gains": {"lambda": cl.law.gains.lambda_, "k_s": cl.law.gains.k_s, "tau_max": cl.law.gains.tau_max}}
    return SimulationResult(t=np.asarray(ts), series=series, meta=meta)
