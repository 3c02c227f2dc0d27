"""The spacecraft's FMU loop: AttitudeReference → SpacecraftSMC ⇄ Spacecraft3RW (Section 5.1), optionally with the
AttitudeSensor between plant and controller. Its Python sampled-data twin is ``twin.spacecraft_python``.

``spacecraft_fmu`` returns a ``SimulationResult`` with the same series names as the Python simulator
(``pose_error_fro``, ``xi_e_norm``, ``varsigma_norm``, ``tau_norm``, ``V_G``, ``W``, ``tau`` and the plant states).
"""
from __future__ import annotations

__all__ = ["spacecraft_cosim", "spacecraft_fmu", "spacecraft_connections", "spacecraft_parameters", "spacecraft_robustness_parameters", "SpacecraftProblem"]

import numpy as np

from ...cosim.loops import instance_series, loop_cosimulation, swap_controller
from ...cosim.master import CoSimulation
from .plant import tracking_errors
from .problem import SpacecraftProblem, _defaults, _env_key, problem_of


def _attitude_reference_params(mode, axis, angle, t0, T, amp, freq) -> dict:
    if mode not in ("slew", "track"):
        raise ValueError(f"mode: 'slew' or 'track', got {mode!r}")
    return {"mode": 1 if mode == "slew" else 2, "axis": list(axis), "angle": angle, "t0": t0, "T": T,
            "amp": list(amp), "freq": list(freq)}


def spacecraft_connections(controller: str = "SpacecraftSMC", sensor: bool = False) -> list:
    """The connections of AttitudeReference → ``controller`` ⇄ Spacecraft3RW.

    Any spacecraft controller FMU fits: they share the plant-facing names R, Omega, phi_dot → tau and the reference
    inputs R_d, Omega_d, Omega_d_dot.

    Parameters
    ----------
    controller : str
        The controller FMU's model (instance) name.
    sensor : bool
        R and Ω reach the controller through the AttitudeSensor FMU (the wheel rates directly).

    Returns
    -------
    list of (str, str)
        ("Instance.output", "Instance.input") pairs.
    """
    conns = [(f"AttitudeReference.{v}", f"{controller}.{v}") for v in ("R_d", "Omega_d", "Omega_d_dot")]
    if sensor:
        conns += [("Spacecraft3RW.R", "AttitudeSensor.R"), ("Spacecraft3RW.Omega", "AttitudeSensor.Omega"),
                  ("AttitudeSensor.R_meas", f"{controller}.R"), ("AttitudeSensor.Omega_meas", f"{controller}.Omega"),
                  ("Spacecraft3RW.phi_dot", f"{controller}.phi_dot")]
    else:
        conns += [(f"Spacecraft3RW.{v}", f"{controller}.{v}") for v in ("R", "Omega", "phi_dot")]
    conns += [(f"{controller}.tau", "Spacecraft3RW.tau")]
    return conns


def spacecraft_robustness_parameters(environment: dict | None = None, sensor: dict | None = None,
                                     h: float = 0.1) -> dict:
    """The FMU parameters of the spacecraft's robustness inputs ({} when both are off).

    Parameters
    ----------
    environment : dict, optional
        Keys of ``SpacecraftEnvironment`` (the Spacecraft3RW parameters of the same names; SI units).
    sensor : dict, optional
        {seed, sigma_R (rad), sigma_Omega (rad/s)}: the AttitudeSensor's.
    h : float
        The communication step (s): the sensor draws one sample per step.

    Returns
    -------
    dict
        {"Instance.variable": value}.
    """
    P = {f"Spacecraft3RW.{_env_key(k)}": v for k, v in (environment or {}).items()}
    if sensor is not None:
        P.update({"AttitudeSensor.seed": int(sensor.get("seed", 0)), "AttitudeSensor.h": h,
                  "AttitudeSensor.sigma_R": sensor.get("sigma_R", 0.0),
                  "AttitudeSensor.sigma_Omega": sensor.get("sigma_Omega", 0.0)})
    return P


def spacecraft_cosim(fmu_dir=None, loop: str = "auto", sensor: bool = False,
                     controller: str = "SpacecraftSMC") -> CoSimulation:
    """AttitudeReference → SpacecraftSMC ⇄ Spacecraft3RW, not yet loaded.

    ``open()`` it (or use ``with``) and pass it to ``spacecraft_fmu(sim=...)`` to reuse the loaded FMUs over many runs.

    Parameters
    ----------
    fmu_dir : path, optional
        The folder of the FMUs (default ``geosmc.fmus.default_fmu_dir()``).
    loop : {"auto", "native", "python"}
        The master's step loop (see ``CoSimulation``).
    sensor : bool
        The controller reads R and Ω through the AttitudeSensor FMU (seeded measurement noise).
    controller : str
        Another spacecraft controller FMU in SpacecraftSMC's place (``spacecraft_connections``).

    Returns
    -------
    CoSimulation
    """
    if fmu_dir is None:
        from ...fmus.location import default_fmu_dir

        fmu_dir = default_fmu_dir()
    names = ["AttitudeReference", controller, "Spacecraft3RW"] + (["AttitudeSensor"] if sensor else [])
    return loop_cosimulation(fmu_dir, names, spacecraft_connections(controller, sensor), loop)


def spacecraft_parameters(h: float = 1e-2, *, problem: SpacecraftProblem | None = None, **fields) -> dict:
    """The FMU parameters of ``spacecraft_fmu`` at communication step h.

    Parameters
    ----------
    h : float
        The communication step (s).
    problem : SpacecraftProblem, optional
        The loop; default ``SpacecraftProblem()``.
    **fields
        Fields of :class:`SpacecraftProblem` set on top of ``problem``.

    Returns
    -------
    dict
        {"Instance.variable": value}; the AttitudeSensor's only when ``sensor`` is given.
    """
    p = problem_of(problem, fields)
    J, Js = _defaults(p.J, p.Js)
    h_int = min(h, 1e-3) if p.h_int is None else p.h_int
    refp = _attitude_reference_params(p.mode, p.axis, p.angle, p.t0, p.T, p.amp, p.freq)
    P = {f"AttitudeReference.{k}": v for k, v in refp.items()}
    P.update({"Spacecraft3RW.J": J.reshape(9), "Spacecraft3RW.Js": list(Js), "Spacecraft3RW.q0": list(p.q0),
              "Spacecraft3RW.Omega0": list(p.Omega0), "Spacecraft3RW.phi_dot0": list(p.phi_dot0),
              "Spacecraft3RW.tau_max": p.tau_max, "Spacecraft3RW.phi_dot_max": p.phi_dot_max,
              "Spacecraft3RW.h_int": h_int,
              "SpacecraftSMC.J": J.reshape(9), "SpacecraftSMC.Js": list(Js), "SpacecraftSMC.lambda": p.lambda_,
              "SpacecraftSMC.k_s": p.k_s, "SpacecraftSMC.tau_max": p.tau_max})
    if p.J_model is not None:  # the controller's model of the inertia (a mismatch)
        P["SpacecraftSMC.J"] = np.asarray(p.J_model, float).reshape(9)
    P.update(spacecraft_robustness_parameters(p.environment, p.sensor, h))
    return P


def spacecraft_fmu(mode: str | None = None, t_end: float = 200.0, h: float = 1e-2, *,
                   problem: SpacecraftProblem | None = None, fmu_dir=None, n_out: int | None = 4001,
                   stride: int | None = None, loop: str = "auto", sim: CoSimulation | None = None,
                   controller_fmu: tuple | None = None, **fields):
    """Run the spacecraft loop for t_end s at communication step h s.

    Parameters
    ----------
    mode : {"slew", "track"}, optional
        Shorthand for the field ``mode`` of the problem.
    t_end, h : float
        Horizon and communication step (s).
    problem : SpacecraftProblem, optional
        The loop (plant, gains, reference, initial state, robustness inputs); default ``SpacecraftProblem()``.
    fmu_dir : path, optional
        The folder of the FMUs (default ``geosmc.fmus.default_fmu_dir()``).
    n_out : int or None
        Thin the record to ≤ n_out rows (None: every communication point, or every ``stride``-th).
    stride : int, optional
        Record every stride-th communication point.
    loop : {"auto", "native", "python"}
        The master's step loop.
    sim : CoSimulation, optional
        An open ``spacecraft_cosim`` to reuse (its FMUs and loop are used; fmu_dir and loop are then ignored;
        with a sensor it must be a ``spacecraft_cosim(sensor=True)``, with ``controller_fmu`` one with that
        controller).
    controller_fmu : (str, dict), optional
        (model, {parameter: value}) of a baseline controller FMU (SpacecraftMRPFeedback, SpacecraftQuaternionSMC;
        geosmc.compare.fmu_backend.controller_fmu) in SpacecraftSMC's place (lambda_, k_s, J_model are then
        ignored). A series that controller does not output (MRP feedback: varsigma_norm) is NaN, as in the Python
        law's diagnostics.
    **fields
        Fields of :class:`SpacecraftProblem` set on top of ``problem`` (q0, Omega0, tau_max, J, sensor, …).

    Returns
    -------
    SimulationResult
        ``pose_error_fro`` and ``xi_e_norm`` are always the true attitude's (the plant's R, Ω against the
        reference); with a sensor ``pose_error_fro_measured`` and ``xi_e_norm_measured`` are those of what the
        controller measured.
    """
    if mode is not None:
        fields["mode"] = mode
    p = problem_of(problem, fields)
    J, Js = _defaults(p.J, p.Js)
    h_int = min(h, 1e-3) if p.h_int is None else p.h_int
    refp = _attitude_reference_params(p.mode, p.axis, p.angle, p.t0, p.T, p.amp, p.freq)
    P = spacecraft_parameters(h, problem=p, J=J, Js=Js, h_int=h_int)
    inst, P = swap_controller(P, "SpacecraftSMC", controller_fmu)
    raw = (sim or spacecraft_cosim(fmu_dir, loop, sensor=p.sensor is not None, controller=inst)).run(
        t_end, h, n_out=n_out, stride=stride, parameters=P)
    plant = instance_series(raw, "Spacecraft3RW")
    ctl, ref = instance_series(raw, inst), instance_series(raw, "AttitudeReference")
    # the true attitude's errors (the plant's R, Ω; the controller's are the measured ones under sensor noise)
    pose_err, xi_e = tracking_errors(plant["R"], plant["Omega"], ref["R_d"], ref["Omega_d"])
    tau = ctl["tau"]
    series = {
        "pose_error_fro": pose_err, "xi_e_norm": np.linalg.norm(xi_e, axis=1),
        "varsigma_norm": ctl["varsigma_norm"] if "varsigma_norm" in ctl else np.full(len(tau), np.nan),
        "tau_norm": np.linalg.norm(tau, axis=1),
        "V_G": ctl["V_G"], "W": ctl["W"], "tau": tau, "attitude_error": ctl["attitude_error"], "xi_e": xi_e,
    }
    if p.sensor is not None:  # the errors of what the controller measured (as the unicycle's pose_error_fro_measured)
        meas = instance_series(raw, "AttitudeSensor")
        e_m, xi_m = tracking_errors(meas["R_meas"], meas["Omega_meas"], ref["R_d"], ref["Omega_d"])
        series["pose_error_fro_measured"], series["xi_e_norm_measured"] = e_m, np.linalg.norm(xi_m, axis=1)
    for k in ("R", "q", "Omega", "phi", "phi_dot", "p", "h_inertial"):
        series[k] = plant[k]
    for k in ("R_d", "Omega_d", "Omega_d_dot"):
        series[k] = ref[k]
    raw.records, raw.series = raw.series, series
    raw.meta.update({"system": "Spacecraft", "scenario": f"spacecraft_{p.mode}", "params": {"J": J.tolist(),
                     "Js": list(Js)}, "reference": refp, "q0": list(p.q0), "Omega0": list(p.Omega0),
                     "phi_dot0": list(p.phi_dot0), "phi_dot_max": p.phi_dot_max, "h_int": h_int,
                     "gains": {"lambda": p.lambda_, "k_s": p.k_s, "tau_max": p.tau_max}})
    if controller_fmu is not None:
        raw.meta.update({"controller_fmu": inst, "gains": dict(controller_fmu[1])})
    return raw
