"""The spacecraft loop on geosmc's Python simulator: the twin of ``fmu.spacecraft_fmu`` (the same problem, the
same sampled-data ZOH at the communication step, an RK4 plant at the same internal step). The back-to-back tests
hold each FMU run to its twin."""
from __future__ import annotations

__all__ = ["spacecraft_python", "spacecraft_robustness", "SpacecraftProblem"]

import numpy as np

from ...lie import SO3
from ...references import MultiAxisTracking, RestToRestSlew
from ...simulate.simulator import InitialState, simulate
from .kit import KIT
from .plant import AttitudeSensorNoise, Spacecraft, SpacecraftEnvironment, tracking_errors, wheel_actuator
from .problem import SpacecraftProblem, _defaults, _env_key, problem_of


def spacecraft_python(mode: str | None = None, t_end: float = 20.0, h: float = 1e-2, *,
                      problem: SpacecraftProblem | None = None, n_out: int = 2001, plant_integrator: str = "rk4",
                      substep: float | None = None, delay_steps: int = 0, progress: bool = False, law=None,
                      **fields):
    """The spacecraft problem on the Python simulator, sampled-data (ZOH at h s) for t_end s.

    Parameters
    ----------
    mode, t_end, h, problem, **fields
        As in ``spacecraft_fmu``.
    n_out : int
        Rows of the record.
    plant_integrator : str
        The simulator's plant integrator ("rk4").
    substep : float, optional
        The plant's internal step (s); default the problem's ``h_int``, else min(h, 1e-3).
    delay_steps : int
        Communication steps of delay between measurement and torque.
    progress : bool
        Show a progress bar.
    law : optional
        Any spacecraft law (a baseline of this kit: ``mrp_feedback``, ``quaternion_smc``) in place of the sliding-mode law (lambda_, k_s,
        J_model are then ignored: its model is ``law.system``).

    Returns
    -------
    SimulationResult
        With a sensor ``pose_error_fro``, ``xi_e`` and ``xi_e_norm`` are the true attitude's errors and
        ``pose_error_fro_measured``, ``xi_e_norm_measured`` the law's, as in ``spacecraft_fmu``.
    """
    if mode is not None:
        fields["mode"] = mode
    p = problem_of(problem, fields)
    J, Js = _defaults(p.J, p.Js)  # the project's HR16 spacecraft when unset
    sc = Spacecraft(J, Js)
    if law is None:
        model = sc if p.J_model is None else Spacecraft(p.J_model, Js)
        law = KIT.build_law(model, {"lambda": p.lambda_, "k_s": p.k_s}, p.tau_max)
    else:
        model = law.system
    if p.mode == "slew":
        ref = RestToRestSlew(tuple(p.axis), p.angle, p.t0, p.T)
    elif p.mode == "track":
        ref = MultiAxisTracking(tuple(p.amp), tuple(p.freq))
    else:
        raise ValueError(f"mode: 'slew' or 'track', got {p.mode!r}")
    q = np.asarray(p.q0, float)
    R0 = SO3.from_quaternion(q / np.linalg.norm(q))
    ic = InitialState(R0, np.zeros(3), np.asarray(p.phi_dot0, float), sc.momentum(p.Omega0, p.phi_dot0))
    act = wheel_actuator(p.tau_max, p.phi_dot_max) if (p.tau_max > 0 or p.phi_dot_max > 0) else None
    substep = p.h_int if substep is None else substep
    res = simulate(law, ref, ic, t_end, n_out=n_out, sample_time=h, actuator=act,
                   plant_integrator=plant_integrator, substep=min(h, 1e-3) if substep is None else substep,
                   delay_steps=delay_steps, progress=progress,
                   **spacecraft_robustness(sc, model, h, p.environment, p.sensor))
    if p.sensor is not None:  # the law's diagnostics are of the measured attitude; the true one's as the FMU run's
        refs = [ref(t) for t in res.t]
        e, xi_e = tracking_errors(res["R"], res["Omega"], [r.g_d for r in refs], [r.xi_d for r in refs])
        res.series["pose_error_fro_measured"] = res.series["pose_error_fro"]
        res.series["xi_e_norm_measured"] = res.series["xi_e_norm"]
        res.series["pose_error_fro"], res.series["xi_e"], res.series["xi_e_norm"] = e, xi_e, np.linalg.norm(xi_e,
                                                                                                             axis=1)
    return res


def spacecraft_robustness(plant, model, h: float, environment: dict | None = None, sensor: dict | None = None) -> dict:
    """``simulate`` keyword arguments (disturbance, plant, measurement) of the spacecraft's robustness inputs.

    What ``spacecraft_fmu`` sets as FMU parameters (``fmu.spacecraft_robustness_parameters``), for any law.

    Parameters
    ----------
    plant : Spacecraft
        The true plant.
    model : Spacecraft
        The law's model of the plant (``plant`` itself when the law knows it).
    h : float
        The communication step (s): the sensor draws one sample per step.
    environment : dict, optional
        The keys of ``SpacecraftEnvironment`` (unset = off).
    sensor : dict, optional
        {seed, sigma_R (rad), sigma_Omega (rad/s)}: the ``AttitudeSensorNoise`` of the AttitudeSensor FMU (None: the
        law reads the plant).

    Returns
    -------
    dict
    """
    env = SpacecraftEnvironment(plant, **{_env_key(k): v for k, v in (environment or {}).items()})
    return {"disturbance": env if env.active else None, "plant": None if model is plant else plant,
            "measurement": None if sensor is None else AttitudeSensorNoise(
                int(sensor.get("seed", 0)), sensor.get("sigma_R", 0.0), sensor.get("sigma_Omega", 0.0), h)}
