"""The FMU backend of compare: every controller as its controller FMU (the kit's ``controller_fmu_of``: the geometric
law's own, or a baseline's) in the kit's FMU loop, run through the one route from a spec to an FMU run
(``SystemKit.simulate_fmu`` of the scenario's spec, the loop ``geosmc simulate --backend fmu`` runs) with the
controller swapped in and every communication step recorded, so that the metrics see every held torque. The nominal
case turns the spec's robustness inputs off (``SystemKit.robustness_off``); the robust case keeps them (the
sensor FMU between plant and controller when sensor noise is on, the plant's environment or wheel torque limit,
the controller FMU's model its own parameters). With a sensor the recorded error is the true pose's."""
from __future__ import annotations


import numpy as np

from .scenario import Scenario

DEFAULT_FMU_DIR = None  # None: geosmc.fmus.location.default_fmu_dir() ($GEOSMC_FMU_DIR, the checkout's, the cache)


def controller_fmu(law, sc: Scenario) -> tuple[str, dict]:
    """(model name, parameters) of the controller FMU that implements ``law`` (the same gains): the system kit's
    ``controller_fmu_of``."""
    from ..systems import kit

    return kit.get(sc.kind).controller_fmu_of(law)


def run_fmu(sc: Scenario, law, t_end: float, fmu_dir=DEFAULT_FMU_DIR) -> dict:
    """Co-simulate ``law``'s FMU on ``sc`` for t_end s; returns {"t", "tau", "rdot", "err"} at every step t_k
    (k < n = t_end/h), "series" (the co-simulation's records, "Instance.variable" -> array, t_0 … t_n),
    "controller_fmu" and "wall_time_s". ``fmu_dir``: the FMUs' folder (None: geosmc.fmus.location.default_fmu_dir,
    never the current folder)."""
    if fmu_dir is None:
        from ..fmus.location import default_fmu_dir

        fmu_dir = default_fmu_dir()
    from ..spec import load_spec
    from ..systems import kit as _kit

    kit = _kit.get(sc.kind)
    if not sc.spec:
        raise ValueError("fmu backend: the scenario has no spec (build it with geosmc.compare.build_scenario)")
    ctl = controller_fmu(law, sc)
    off = {} if sc.case == "robust" else dict(kit.robustness_off)  # the nominal case: robustness inputs off
    res = kit.simulate_fmu(load_spec(sc.spec), str(fmu_dir), controller_fmu=ctl, t_end=t_end, n_out=None,
                           stride=1, **off)
    n = int(round(t_end / sc.h))
    tau = np.asarray(res["tau"], float).reshape(len(res.t), -1)[:n]
    rdot = kit.shape_rates(res)[:n]
    return {"t": np.asarray(res.t)[:n], "tau": tau, "rdot": rdot, "err": np.asarray(res["pose_error_fro"])[:n],
            "series": res.records, "controller_fmu": ctl[0], "wall_time_s": res.meta["wall_time_s"]}
