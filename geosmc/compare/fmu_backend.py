"""The FMU backend of compare: every controller as its controller FMU (SpacecraftSMC, SpacecraftMRPFeedback,
SpacecraftQuaternionSMC; UnicycleSMC, UnicycleKanayama, UnicycleSamson) co-simulated by geosmc.cosim with the plant
FMU (Spacecraft3RW / Unicycle) and the reference FMU (AttitudeReference / Lemniscate), recorded at every
communication step so that the metrics see every held torque. In the robust case the loop is the one
``geosmc simulate`` runs, for every controller FMU alike: the spacecraft's (geosmc.cosim.scenarios
spacecraft_connections / spacecraft_robustness_parameters) with the plant's environment parameters, the
AttitudeSensor FMU between plant and controller when sensor noise is on and the controller FMU's J its model
(controller.J); the unicycle's (unicycle_connections / unicycle_robustness_parameters) with the Unicycle's wheel
torque limit tau_max and the PoseSensor FMU between plant and controller when pose noise is on. With a sensor the
recorded error is the true pose's (from the plant's and the reference's outputs), not the controller's."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .scenario import Scenario

DEFAULT_FMU_DIR = Path("build/fmus")


def controller_fmu(law, sc: Scenario) -> tuple[str, dict]:
    """(model name, parameters) of the controller FMU that implements ``law`` (the same gains)."""
    from ..baselines import KanayamaTracking, MRPFeedback, QuaternionSlidingMode, SamsonTracking
    from ..control import SlidingModeTracking

    S = law.system  # the controller's model of the plant (= sc.system)
    if sc.kind == "spacecraft":
        base = {"J": S.J.reshape(9), "Js": list(S.Js), "tau_max": law.gains.tau_max}
        if isinstance(law, SlidingModeTracking):
            return "SpacecraftSMC", dict(base, **{"lambda": law.gains.lambda_, "k_s": law.gains.k_s})
        if isinstance(law, MRPFeedback):
            par = dict(base, K=law.gains.K, P=law.gains.P.reshape(9))
            if np.any(law.gains.K_I):  # the integral term: a discrete state advanced in the FMU's doStep
                par.update(K_I=law.gains.K_I.reshape(9), integral_limit=law.gains.integral_limit)
            return "SpacecraftMRPFeedback", par
        if isinstance(law, QuaternionSlidingMode):
            g = law.gains
            return "SpacecraftQuaternionSMC", dict(base, k=g.k, G=g.G, epsilon=g.epsilon)
    else:
        base = S.params()
        if isinstance(law, SlidingModeTracking):
            if law.gains.tau_max > 0:
                raise ValueError("fmu backend: UnicycleSMC has no torque clip (plant.tau_max must be 0)")
            kin = law.kin
            return "UnicycleSMC", dict(base, **{"lambda": law.gains.lambda_, "k_s": law.gains.k_s, "k_b": kin.k_b,
                                                "k_1": kin.k_1, "k_2": kin.k_2})
        g = law.gains
        inner = {"k_s": g.k_s_inner, "c_V": g.c_V, "tau_max": g.tau_max}
        if isinstance(law, KanayamaTracking):
            return "UnicycleKanayama", dict(base, K_x=g.K_x, K_y=g.K_y, K_theta=g.K_theta, **inner)
        if isinstance(law, SamsonTracking):
            return "UnicycleSamson", dict(base, zeta=g.zeta, b=g.b, **inner)
    raise ValueError(f"fmu backend: no controller FMU for {type(law).__name__} on {sc.kind}")


def _reference_fmu(sc: Scenario) -> tuple[str, dict]:
    from ..lie import SO3
    from ..references import ConstantAttitude, Lemniscate, MultiAxisTracking, RestToRestSlew

    r = sc.reference
    if isinstance(r, ConstantAttitude):  # a slew to R_d that ended before t = 0 (as geosmc.spec does)
        w = SO3.log(np.asarray(r.R_d, float))
        ang = float(np.linalg.norm(w))
        axis = (w / ang).tolist() if ang > 0 else [0.0, 0.0, 1.0]
        return "AttitudeReference", {"mode": 1, "axis": axis, "angle": ang, "t0": -1.0, "T": 1.0}
    if isinstance(r, RestToRestSlew):
        return "AttitudeReference", {"mode": 1, "axis": list(r.axis), "angle": r.angle, "t0": r.t0, "T": r.T}
    if isinstance(r, MultiAxisTracking):
        return "AttitudeReference", {"mode": 2, "amp": list(r.amp), "freq": list(r.freq)}
    if isinstance(r, Lemniscate):
        return "Lemniscate", {"a_x": r.a_x, "w_x": r.w_x, "a_y": r.a_y, "w_y": r.w_y}
    raise ValueError(f"fmu backend: no reference FMU for {type(r).__name__} (slew, track, lemniscate only)")


def run_fmu(sc: Scenario, law, t_end: float, fmu_dir=DEFAULT_FMU_DIR) -> dict:
    """Co-simulate ``law``'s FMU on ``sc``; returns {"t", "tau", "rdot", "err", "series"} at every step t_k."""
    from ..cosim.master import CoSimulation
    from ..lie import SE2, SO3

    ctl, cpar = controller_fmu(law, sc)
    ref, rpar = _reference_fmu(sc)
    fmu_dir = Path(fmu_dir)
    x0 = sc.x0
    inputs = sc.inputs
    extra = {}
    instances = [ref, ctl]
    if sc.kind == "spacecraft":
        from ..cosim.scenarios import spacecraft_connections, spacecraft_robustness_parameters

        plant = "Spacecraft3RW"
        S = sc.system if sc.plant is None else sc.plant  # the true plant
        # the spec's own q0 and Ω₀ when it has them (what geosmc simulate and a campaign pass the plant FMU; the
        # round trip through R₀ and the momentum moves them by an ulp)
        ini = sc.spec.get("initial", {}) if isinstance(sc.spec, dict) else {}
        q0 = list(ini["q0"]) if "q0" in ini else list(SO3.to_quaternion(x0.g0))
        Om0 = list(ini["Omega0"]) if "Omega0" in ini else list(S.body_velocity(None, x0.rdot0, x0.p0))
        ppar = {"J": S.J.reshape(9), "Js": list(S.Js), "q0": q0, "Omega0": Om0,
                "phi_dot0": list(x0.rdot0), "tau_max": sc.tau_max, "phi_dot_max": sc.phi_dot_max, "h_int": sc.h_int}
        sensor = inputs.get("sensor")
        conns = spacecraft_connections(ctl, sensor is not None)
        extra = spacecraft_robustness_parameters(inputs.get("environment"), sensor, sc.h)
        if sensor is not None:
            instances.append("AttitudeSensor")
    else:
        from ..cosim.scenarios import unicycle_connections, unicycle_robustness_parameters

        plant = "Unicycle"
        if np.any(x0.rdot0) or np.any(x0.r0):
            raise ValueError("fmu backend: the Unicycle FMU starts at sigma = sigma_dot = 0")
        if sc.tau_max > 0:  # a limit the controller knows; the plant's own (plant.tau_max) is a robustness input
            raise ValueError("fmu backend: the unicycle's controllers know no torque limit here (Scenario.tau_max "
                             "must be 0; plant.tau_max is the plant's, a robustness input)")
        xx, yy, th = SE2.to_pose(x0.g0)
        ppar = dict(sc.system.params(), x0=xx, y0=yy, theta0=th, h_int=sc.h_int)
        sensor = inputs.get("sensor")
        conns = unicycle_connections(ctl, sensor is not None)
        extra = unicycle_robustness_parameters(inputs.get("tau_max", 0.0), sensor, sc.h)
        if sensor is not None:
            instances.append("PoseSensor")
    instances.insert(2, plant)
    P = {f"{ref}.{k}": v for k, v in rpar.items()}
    P.update({f"{plant}.{k}": v for k, v in ppar.items()})
    P.update({f"{ctl}.{k}": v for k, v in cpar.items()})
    P.update(extra)
    fmus = {n: str(fmu_dir / f"{n}.fmu") for n in instances}
    raw = CoSimulation(fmus, conns, P).run(t_end, sc.h, stride=1)
    n = int(round(t_end / sc.h))

    from ..cosim.master import group_series

    grouped = {}
    for inst in (ref, ctl, plant):
        pre = inst + "."
        grouped[inst] = group_series({k[len(pre):]: v for k, v in raw.series.items() if k.startswith(pre)})

    def ser(inst, name, k):
        v = np.asarray(grouped[inst][name], float)
        return (v.reshape(len(v), -1) if k else v.reshape(-1, 1))[:n]

    tau = ser(ctl, "tau", sc.system.shape_dim)
    if sc.kind == "spacecraft":
        rdot = ser(plant, "phi_dot", 3)
        R = ser(plant, "R", 9).reshape(-1, 3, 3)
        Rd = ser(ref, "R_d", 9).reshape(-1, 3, 3)
        err = np.linalg.norm(np.eye(3) - np.einsum("nji,njk->nik", Rd, R), axis=(1, 2))
    else:
        rdot = ser(plant, "sigma_dot", 2)
        err = ser(ctl, "pose_error_fro", 0)[:, 0]
        if "PoseSensor" in instances:  # the controller's error is the measured pose's: the metrics need the true one
            from ..systems.unicycle import pose_error_fro

            err = pose_error_fro(*(ser(plant, v, 0)[:, 0] for v in ("x", "y", "theta")),
                                 *(ser(ref, v, 0)[:, 0] for v in ("x_d", "y_d", "theta_d")))
    return {"t": np.asarray(raw.t)[:n], "tau": tau, "rdot": rdot, "err": err, "series": raw.series,
            "controller_fmu": ctl, "wall_time_s": raw.meta["wall_time_s"]}
