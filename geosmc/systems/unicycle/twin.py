"""The unicycle loop on geosmc's Python simulator: the twin of ``fmu.unicycle_fmu`` (the same problem, the same
sampled-data ZOH at the communication step, an RK4 plant at the same internal step). The back-to-back tests hold
each FMU run to its twin."""
from __future__ import annotations

__all__ = ["unicycle_python", "unicycle_robustness", "UnicycleProblem"]

import numpy as np

from ...lie import SE2
from ...references import Lemniscate
from ...simulate.simulator import InitialState, simulate
from .defaults import paper_defaults, unicycle_gains
from .kit import KIT
from .plant import PoseSensorNoise, Unicycle, pose_error_fro, wheel_torque_limit
from .problem import UnicycleProblem, problem_of


def unicycle_python(t_end: float = 20.0, h: float = 1e-3, gains=None, *, problem: UnicycleProblem | None = None,
                    n_out: int = 2001, plant_integrator: str = "rk4", substep: float | None = None,
                    delay_steps: int = 0, reference=None, progress: bool = False, law=None, **fields):
    """The unicycle problem on geosmc's Python simulator in sampled-data mode (ZOH at h s) for t_end s.

    Parameters
    ----------
    t_end, h, gains, problem, **fields
        As in ``unicycle_fmu`` (smooth_smc: SlidingModeTracking with SE2SmoothController).
    n_out : int
        Rows of the record.
    plant_integrator : str
        The simulator's plant integrator ("rk4").
    substep : float, optional
        The plant's internal step (s); default the problem's ``h_int``, else min(h, 1e-3).
    delay_steps : int
        Communication steps of delay between measurement and torque.
    reference : optional
        Any SE(2) reference object (default: the Lemniscate of the problem's ``lemniscate``).
    progress : bool
        Show a progress bar.
    law : optional
        Any unicycle law (a baseline of this kit: ``kanayama``, ``samson``) run in place of the sliding-mode law (controller,
        gains and params are then ignored: the law brings its own model).

    Returns
    -------
    SimulationResult
        With a sensor ``pose_error_fro`` is the true pose's error and ``pose_error_fro_measured`` the law's, as in
        ``unicycle_fmu``.
    """
    if gains is not None:
        fields["gains"] = gains
    p = problem_of(problem, fields)
    _, p0, x00, l0 = paper_defaults()
    g = unicycle_gains(p.controller, p.gains)
    if law is None:
        uni = Unicycle(**dict(p0, **(p.params or {})))
        law = KIT.build_law(uni, g, kind=p.controller)
    else:
        uni = law.system  # the plant is the law's model (the unicycle has no model-mismatch input)
    ref = Lemniscate(**dict(l0, **(p.lemniscate or {}))) if reference is None else reference
    x0 = x00 if p.x0 is None else p.x0
    ic = InitialState(SE2.from_pose(*x0), np.asarray(p.sigma0, float), np.asarray(p.sigma_dot0, float),
                      np.zeros(0))
    rob = unicycle_robustness(uni, uni, h, p.tau_max, p.sensor)
    noise = rob["measurement"]
    substep = p.h_int if substep is None else substep
    res = simulate(law, ref, ic, t_end, n_out=n_out, sample_time=h, plant_integrator=plant_integrator,
                   substep=min(h, 1e-3) if substep is None else substep, delay_steps=delay_steps,
                   progress=progress, actuator=rob.get("actuator"), measurement=noise)
    if noise is not None:  # the law's diagnostics are of the measured pose; the true pose's error as the FMU run's
        poses = np.array([SE2.to_pose(ref(t).g_d) for t in res.t])
        meas = np.array([noise.measure(t, x, y, th) for t, x, y, th in zip(res.t, res["x"], res["y"], res["theta"])])
        res.series["pose_error_fro_measured"] = res.series["pose_error_fro"]
        res.series["pose_error_fro"] = pose_error_fro(res["x"], res["y"], res["theta"], *poses.T)
        for k, col in zip(("x_meas", "y_meas", "theta_meas"), meas.T):
            res.series[k] = col
    res.meta["controller"] = p.controller
    res.meta.update(tau_max=p.tau_max, sensor=p.sensor)
    return res


def unicycle_robustness(plant, model, h: float, tau_max: float = 0.0, sensor: dict | None = None) -> dict:
    """``simulate`` keyword arguments of the unicycle's robustness inputs, for any law.

    What ``unicycle_fmu`` sets as FMU parameters (``fmu.unicycle_robustness_parameters``).

    Parameters
    ----------
    plant : Unicycle
        The true plant.
    model : Unicycle
        The law's model: the plant itself (the unicycle has no model-mismatch input).
    h : float
        The communication step (s): the sensor draws one sample per step.
    tau_max : float
        Wheel torque limit (N m per wheel, 0 = off): the ``actuator`` ``wheel_torque_limit``, given only when on (the
        controller does not know it).
    sensor : dict, optional
        {seed, sigma_p (m), sigma_theta (rad)}: the ``PoseSensorNoise`` of the PoseSensor FMU (None: the law reads the
        plant).

    Returns
    -------
    dict

    Raises
    ------
    ValueError
        ``model`` is not ``plant``, or a negative ``tau_max``.
    """
    if plant is not model:
        raise ValueError("unicycle: the controller's model is the plant (no model-mismatch input)")
    out = {"measurement": None if sensor is None else PoseSensorNoise(
        int(sensor.get("seed", 0)), sensor.get("sigma_p", 0.0), sensor.get("sigma_theta", 0.0), h)}
    if tau_max != 0:  # a negative value is wheel_torque_limit's ValueError, never silently off
        out["actuator"] = wheel_torque_limit(tau_max)
    return out
