"""The unicycle closed loop on a second importer: libcosim (Open Simulation Platform) through ``libcosimpy``.

Optional (``pip install libcosimpy``; not a dependency of geosmc). libcosim's fixed-step algorithm steps all
slaves and only then transfers outputs to inputs, so a controller's outputs read after its step reflect the inputs
of the *previous* communication point: the loop closes with a one-communication-step delay (a Jacobi scheme), unlike
``geosmc.cosim.master`` (Gauss–Seidel on the direct-feedthrough graph, no delay). The tests show this result equals
the Python sampled-data simulation with ``delay_steps=1``.
"""
from __future__ import annotations

__all__ = ["unicycle_libcosim"]

import time
from pathlib import Path

import numpy as np

from ...simulate.result import SimulationResult
from .defaults import merge_gains as _gains
from .defaults import paper_defaults as _paper_defaults


def unicycle_libcosim(t_end: float = 8.0, h: float = 1e-3, gains=None, fmu_dir=None, stride: int = 1,
                      *, x0=None, h_int: float | None = None, log_level: str = "WARNING") -> SimulationResult:
    """Lemniscate → UnicycleSMC ⇄ Unicycle on libcosim's fixed-step algorithm (step h s, recorded every stride)."""
    from fmpy import read_model_description
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(getattr(CosimLogLevel, log_level.upper()))

    g0, table1, x00, lemniscate = _paper_defaults()
    g = _gains(g0, gains)
    x0 = x00 if x0 is None else x0
    h_int = min(h, 1e-3) if h_int is None else h_int
    names = ("Lemniscate", "UnicycleSMC", "Unicycle")
    if fmu_dir is None:
        from ...fmus.location import default_fmu_dir

        fmu_dir = default_fmu_dir()
    paths = {n: str(Path(fmu_dir, f"{n}.fmu").resolve()) for n in names}
    vr = {n: {v.name: v.valueReference for v in read_model_description(paths[n]).modelVariables} for n in names}
    step_ns = int(round(h * 1e9))
    if abs(step_ns * 1e-9 - h) > 1e-15:
        raise ValueError(f"h = {h} s is not a whole number of nanoseconds")
    n_steps = int(round(t_end / h))

    wall0 = time.perf_counter()
    ex = CosimExecution.from_step_size(step_size=step_ns)
    idx = {n: ex.add_local_slave(CosimLocalSlave(fmu_path=paths[n], instance_name=n)) for n in names}
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)

    def init(inst, var, val):
        if not ex.real_initial_value(idx[inst], vr[inst][var], float(val)):
            raise RuntimeError(f"libcosim: cannot set {inst}.{var}")

    for k, v in lemniscate.items():
        init("Lemniscate", k, v)
    for k, v in table1.items():
        init("Unicycle", k, v)
        init("UnicycleSMC", k, v)
    for k, v in zip(("x0", "y0", "theta0", "h_int"), (*x0, h_int)):
        init("Unicycle", k, v)
    for k in ("lambda", "k_s", "k_b", "k_1", "k_2"):
        init("UnicycleSMC", k, g[k])

    def conn(si, sv, di, dv):
        ex.connect_real_variables(idx[si], vr[si][sv], idx[di], vr[di][dv])

    for v in ("x_d", "y_d", "theta_d", "nu_d", "omega_d", "nu_d_dot", "omega_d_dot"):
        conn("Lemniscate", v, "UnicycleSMC", v)
    for v in ("x", "y", "theta", "sigma_dot[1]", "sigma_dot[2]"):
        conn("Unicycle", v, "UnicycleSMC", v)
    for v in ("tau[1]", "tau[2]"):
        conn("UnicycleSMC", v, "Unicycle", v)

    pv = ["x", "y", "theta", "sigma[1]", "sigma[2]", "sigma_dot[1]", "sigma_dot[2]", "nu", "omega"]
    cv = ["tau[1]", "tau[2]", "V_G", "W", "varsigma_norm", "xi_e_norm", "pose_error_fro"]
    p_vr = [vr["Unicycle"][n] for n in pv]
    c_vr = [vr["UnicycleSMC"][n] for n in cv]
    ts, P, C = [], [], []

    def sample(k):
        ts.append(k * h)
        P.append(obs.last_real_values(idx["Unicycle"], p_vr))
        C.append(obs.last_real_values(idx["UnicycleSMC"], c_vr))

    # the first step initializes the slaves; values observed after step 1 are at t = h
    for k in range(1, n_steps + 1):
        if not ex.step():
            raise RuntimeError(f"libcosim: step {k} failed")
        if k % stride == 0 or k == n_steps:
            sample(k)
    ex.stop()
    wall = time.perf_counter() - wall0
    P, C = np.asarray(P), np.asarray(C)
    tau = C[:, 0:2]
    series = {"pose_error_fro": C[:, 6], "xi_e_norm": C[:, 5], "varsigma_norm": C[:, 4],
              "tau_norm": np.linalg.norm(tau, axis=1), "V_G": C[:, 2], "W": C[:, 3], "tau": tau,
              "x": P[:, 0], "y": P[:, 1], "theta": P[:, 2], "sigma": P[:, 3:5], "sigma_dot": P[:, 5:7],
              "nu": P[:, 7], "omega": P[:, 8]}
    meta = {"backend": "fmu", "importer": "libcosimpy (libcosim fixed-step)", "communication_step": h,
            "t_end": t_end, "wall_time_s": wall, "real_time_factor": t_end / wall if wall > 0 else float("inf"),
            "fmus": paths, "system": "Unicycle", "gains": {"lambda": g["lambda"], "k_s": g["k_s"], "tau_max": 0.0}}
    ex = None  # free the execution (the closures above hold it)
    return SimulationResult(t=np.asarray(ts), series=series, meta=meta)
