"""The unicycle's FMU loop: Lemniscate → UnicycleSMC ⇄ Unicycle (Section 5.2, Table 1), optionally with the
PoseSensor between plant and controller. Its Python sampled-data twin is ``twin.unicycle_python``.

``unicycle_fmu`` returns a ``SimulationResult`` with the same series names as the Python simulator
(``pose_error_fro``, ``xi_e_norm``, ``varsigma_norm``, ``tau_norm``, ``V_G``, ``W``, ``tau`` and the plant states).
"""
from __future__ import annotations

__all__ = ["unicycle_cosim", "unicycle_fmu", "unicycle_connections", "unicycle_parameters", "unicycle_robustness_parameters", "UnicycleProblem"]

import numpy as np

from ...cosim.loops import instance_series, loop_cosimulation, swap_controller
from ...cosim.master import CoSimulation
from .defaults import kinematic_keys, paper_defaults, unicycle_gains
from .problem import UnicycleProblem, problem_of


def unicycle_cosim(fmu_dir=None, loop: str = "auto", sensor: bool = False,
                   controller: str = "UnicycleSMC") -> CoSimulation:
    """Lemniscate → UnicycleSMC ⇄ Unicycle, not yet loaded.

    ``open()`` it (or use ``with``) and pass it to ``unicycle_fmu(sim=...)`` to reuse the loaded FMUs over many runs.

    Parameters
    ----------
    fmu_dir : path, optional
        The folder of the FMUs (default ``geosmc.fmus.default_fmu_dir()``).
    loop : {"auto", "native", "python"}
        The master's step loop (see ``CoSimulation``).
    sensor : bool
        The controller reads x, y, θ through the PoseSensor FMU (seeded measurement noise; σ̇ directly).
    controller : str
        Another unicycle controller FMU in UnicycleSMC's place (UnicycleKanayama, UnicycleSamson: the same plant- and
        reference-facing names).

    Returns
    -------
    CoSimulation
    """
    if fmu_dir is None:
        from ...fmus.location import default_fmu_dir

        fmu_dir = default_fmu_dir()
    names = ["Lemniscate", controller, "Unicycle"] + (["PoseSensor"] if sensor else [])
    return loop_cosimulation(fmu_dir, names, unicycle_connections(controller, sensor), loop)


def unicycle_connections(controller: str = "UnicycleSMC", sensor: bool = False) -> list:
    """The connections of Lemniscate → ``controller`` ⇄ Unicycle.

    Any unicycle controller FMU fits: they share the plant-facing names x, y, theta, sigma_dot → tau and the reference
    inputs x_d … omega_d_dot.

    Parameters
    ----------
    controller : str
        The controller FMU's model (instance) name.
    sensor : bool
        x, y, θ reach the controller through the PoseSensor FMU (σ̇ directly).

    Returns
    -------
    list of (str, str)
        ("Instance.output", "Instance.input") pairs.
    """
    conns = [(f"Lemniscate.{v}", f"{controller}.{v}")
             for v in ("x_d", "y_d", "theta_d", "nu_d", "omega_d", "nu_d_dot", "omega_d_dot")]
    if sensor:
        conns += [(f"Unicycle.{v}", f"PoseSensor.{v}") for v in ("x", "y", "theta")]
        conns += [(f"PoseSensor.{v}_meas", f"{controller}.{v}") for v in ("x", "y", "theta")]
        conns += [("Unicycle.sigma_dot", f"{controller}.sigma_dot")]
    else:
        conns += [(f"Unicycle.{v}", f"{controller}.{v}") for v in ("x", "y", "theta", "sigma_dot")]
    conns += [(f"{controller}.tau", "Unicycle.tau")]
    return conns


def unicycle_robustness_parameters(tau_max: float = 0.0, sensor: dict | None = None, h: float = 1e-3) -> dict:
    """The FMU parameters of the unicycle's robustness inputs ({} when both are off).

    Parameters
    ----------
    tau_max : float
        The Unicycle's wheel torque limit (N m per wheel; set only when on, its start value 0 = off).
    sensor : dict, optional
        {seed, sigma_p (m), sigma_theta (rad)}: the PoseSensor's.
    h : float
        The communication step (s): the sensor draws one sample per step.

    Returns
    -------
    dict
        {"Instance.variable": value} (``twin.unicycle_robustness`` is the Python side).
    """
    P = {}
    if tau_max:
        P["Unicycle.tau_max"] = tau_max
    if sensor is not None:
        P.update({"PoseSensor.seed": int(sensor.get("seed", 0)), "PoseSensor.h": h,
                  "PoseSensor.sigma_p": sensor.get("sigma_p", 0.0),
                  "PoseSensor.sigma_theta": sensor.get("sigma_theta", 0.0)})
    return P


def unicycle_parameters(h: float = 1e-3, gains=None, *, problem: UnicycleProblem | None = None, **fields) -> dict:
    """The FMU parameters of ``unicycle_fmu`` at communication step h.

    Parameters
    ----------
    h : float
        The communication step (s).
    gains : dict or SlidingModeGains, optional
        Shorthand for the problem's field ``gains``.
    problem : UnicycleProblem, optional
        The loop; default ``UnicycleProblem()``.
    **fields
        Fields of :class:`UnicycleProblem` set on top of ``problem``.

    Returns
    -------
    dict
        {"Instance.variable": value}; the PoseSensor's only when ``sensor`` is given.
    """
    from .schema import CONTROLLERS, FMU_KINEMATIC

    if gains is not None:
        fields["gains"] = gains
    p = problem_of(problem, fields)
    _, p0, x00, l0 = paper_defaults()
    g = unicycle_gains(p.controller, p.gains)
    x0 = x00 if p.x0 is None else p.x0
    h_int = min(h, 1e-3) if p.h_int is None else p.h_int
    P = {f"Lemniscate.{k}": v for k, v in dict(l0, **(p.lemniscate or {})).items()}
    for k, v in dict(p0, **(p.params or {})).items():
        P[f"Unicycle.{k}"] = v
        P[f"UnicycleSMC.{k}"] = v
    P.update({"Unicycle.x0": x0[0], "Unicycle.y0": x0[1], "Unicycle.theta0": x0[2], "Unicycle.h_int": h_int})
    if any(p.sigma0) or any(p.sigma_dot0):  # FMU parameters sigma0, sigma_dot0 (set only when used)
        P.update({"Unicycle.sigma0": list(p.sigma0), "Unicycle.sigma_dot0": list(p.sigma_dot0)})
    P.update(unicycle_robustness_parameters(p.tau_max, p.sensor, h))
    if p.controller != "geometric_smc":  # the Integer parameter kinematic (start value 1) is set only when used
        P["UnicycleSMC.kinematic"] = FMU_KINEMATIC[p.controller]
    for k in CONTROLLERS[p.controller]:  # the spec's names are the FMU's
        P[f"UnicycleSMC.{k}"] = g[k]
    return P


def unicycle_fmu(t_end: float = 200.0, h: float = 1e-3, gains=None, *, problem: UnicycleProblem | None = None,
                 fmu_dir=None, n_out: int | None = 4001, stride: int | None = None, loop: str = "auto",
                 sim: CoSimulation | None = None, controller_fmu: tuple | None = None, **fields):
    """Run the unicycle loop for t_end s at communication step h s (default: the paper's scenario, Table 1;
    λ = 1.5, k_s = 2.2, k_b = 10, k₁ = 0.01, k₂ = 0.1; (x0, y0, θ0) = (−1, −1, −π/4) m, m, rad; σ̇(0) = 0).

    Parameters
    ----------
    t_end, h : float
        Horizon and communication step (s).
    gains : dict or SlidingModeGains, optional
        Shorthand for the problem's field ``gains``.
    problem : UnicycleProblem, optional
        The loop (plant, gains, reference, initial state, robustness inputs); default ``UnicycleProblem()``.
    fmu_dir : path, optional
        The folder of the FMUs (default ``geosmc.fmus.default_fmu_dir()``).
    n_out : int or None
        Thin the record to ≤ n_out rows (None: every communication point, or every ``stride``-th).
    stride : int, optional
        Record every stride-th communication point.
    loop : {"auto", "native", "python"}
        The master's step loop.
    sim : CoSimulation, optional
        An open ``unicycle_cosim`` to reuse (its FMUs and loop are used; fmu_dir and loop are then ignored; with a
        sensor it must be a ``unicycle_cosim(sensor=True)``, with ``controller_fmu`` one with that controller).
    controller_fmu : (str, dict), optional
        (model, {parameter: value}) of a baseline controller FMU (UnicycleKanayama, UnicycleSamson;
        geosmc.compare.fmu_backend.controller_fmu) in UnicycleSMC's place (controller and gains are then ignored).
    **fields
        Fields of :class:`UnicycleProblem` set on top of ``problem`` (x0, params, lemniscate, h_int, sigma0,
        sigma_dot0, controller, tau_max, sensor).

    Returns
    -------
    SimulationResult
        With a sensor ``pose_error_fro`` is the true pose's error (from the plant's and the reference's outputs),
        ``pose_error_fro_measured`` the controller's, and ``x_meas``, ``y_meas``, ``theta_meas`` are recorded.
    """
    if gains is not None:
        fields["gains"] = gains
    p = problem_of(problem, fields)
    _, p0, x00, l0 = paper_defaults()
    g = unicycle_gains(p.controller, p.gains)
    par = dict(p0, **(p.params or {}))
    lem = dict(l0, **(p.lemniscate or {}))
    x0 = x00 if p.x0 is None else p.x0
    h_int = min(h, 1e-3) if p.h_int is None else p.h_int
    P = unicycle_parameters(h, problem=p, x0=x0, h_int=h_int)
    inst, P = swap_controller(P, "UnicycleSMC", controller_fmu)
    sensor = p.sensor
    raw = (sim or unicycle_cosim(fmu_dir, loop, sensor=sensor is not None, controller=inst)).run(
        t_end, h, n_out=n_out, stride=stride, parameters=P)
    plant, ctl = instance_series(raw, "Unicycle"), instance_series(raw, inst)
    ref = instance_series(raw, "Lemniscate")
    tau = ctl["tau"]
    series = {
        "pose_error_fro": ctl["pose_error_fro"], "xi_e_norm": ctl["xi_e_norm"],
        "varsigma_norm": ctl["varsigma_norm"], "tau_norm": np.linalg.norm(tau, axis=1),
        "V_G": ctl["V_G"], "W": ctl["W"], "tau": tau,
    }
    for k in ("x", "y", "theta", "sigma", "sigma_dot", "nu", "omega"):
        series[k] = plant[k]
    # the FMU's heading is its (unwrapped) state; the Python result reports atan2 of the attitude, in (−π, π]
    series["theta_unwrapped"] = plant["theta"]
    series["theta"] = np.arctan2(np.sin(plant["theta"]), np.cos(plant["theta"]))
    for k, v in ref.items():
        series[k] = v
    if sensor is not None:
        meas = instance_series(raw, "PoseSensor")
        for k in ("x_meas", "y_meas", "theta_meas"):
            series[k] = meas[k]
        from .plant import pose_error_fro

        series["pose_error_fro_measured"] = series["pose_error_fro"]
        series["pose_error_fro"] = pose_error_fro(plant["x"], plant["y"], plant["theta"], ref["x_d"], ref["y_d"],
                                                  ref["theta_d"])
    raw.records, raw.series = raw.series, series
    raw.meta.update({"system": "Unicycle", "scenario": "unicycle_lemniscate", "params": par, "lemniscate": lem,
                     "x0": list(x0), "h_int": h_int, "tau_max": p.tau_max, "sensor": sensor,
                     "gains": {"lambda": g["lambda"], "k_s": g["k_s"], "tau_max": 0.0}, "controller": p.controller,
                     "kinematic": {k: g[k] for k in kinematic_keys(p.controller)}})
    if controller_fmu is not None:
        raw.meta.update({"controller_fmu": inst, "gains": dict(controller_fmu[1])})
        for k in ("controller", "kinematic"):
            raw.meta.pop(k)
    return raw
