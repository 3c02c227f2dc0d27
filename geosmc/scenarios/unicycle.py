"""The paper's only simulation: Table 1, λ = 1.5, k_s = 2.2, k_b = 10, k₁ = 0.01, k₂ = 0.1, lemniscate reference."""
from __future__ import annotations

import numpy as np

from ..control import SlidingModeGains, SlidingModeTracking
from ..kinematic import SE2LogController
from ..lie import SE2
from ..references import Lemniscate
from ..simulate.simulator import InitialState, simulate
from ..systems import Unicycle
from ..systems.unicycle import TABLE1

UNICYCLE_GAINS = {"lambda": 1.5, "k_s": 2.2, "k_b": 10.0, "k_1": 0.01, "k_2": 0.1}
UNICYCLE_X0 = {"x0": -1.0, "y0": -1.0, "theta0": -np.pi / 4, "sigma0": [0.0, 0.0], "sigma_dot0": [0.0, 0.0]}


def paper_law(params=None, gains=None) -> SlidingModeTracking:
    p = dict(TABLE1, **(params or {}))
    g = dict(UNICYCLE_GAINS, **(gains or {}))
    return SlidingModeTracking(Unicycle(**p), SE2LogController(g["k_b"], g["k_1"], g["k_2"]),
                               SlidingModeGains(g["lambda"], g["k_s"]))


def paper_initial_state() -> InitialState:
    x = UNICYCLE_X0
    return InitialState(SE2.from_pose(x["x0"], x["y0"], x["theta0"]), np.array(x["sigma0"]),
                        np.array(x["sigma_dot0"]), np.zeros(0))


def paper_unicycle(t_end: float = 200.0, sample_time: float | None = 1e-3, n_out: int = 4001, **kw):
    """Run the paper's scenario in Python. sample_time = None runs the continuous law (LSODA; slow once the error
    reaches the chattering regime, see README.md, section "Where the paper is wrong"); the default is the sampled-data law at 1 ms with an
    RK4 plant at the same step (what the FMU co-simulation does)."""
    law = paper_law()
    extra = {} if sample_time is None else {"sample_time": sample_time, "plant_integrator": "rk4",
                                            "substep": sample_time}
    extra.update(kw)
    res = simulate(law, Lemniscate(), paper_initial_state(), t_end, n_out=n_out, **extra)
    res.meta["gains"] = dict(UNICYCLE_GAINS)
    res.meta["initial_state"] = dict(UNICYCLE_X0)
    res.meta["reference"] = {"name": "lemniscate", "a_x": 0.8, "w_x": 0.1, "a_y": 0.6, "w_y": 0.2}
    return res
