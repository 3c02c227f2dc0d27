"""The paper's only simulation (Table 1, lemniscate reference), from the built-in ``unicycle`` spec."""
from __future__ import annotations

__all__ = ["paper_unicycle", "paper_law", "paper_initial_state"]

import numpy as np

from ...control import SlidingModeTracking
from ...lie import SE2
from ...simulate.simulator import InitialState, simulate
from ...spec import load_spec
from . import schema as unicycle_spec
from .kit import KIT
from .plant import Unicycle


def paper_law(params=None, gains=None) -> SlidingModeTracking:
    s = load_spec("unicycle")
    p = dict(unicycle_spec.plant_parameters(s), **(params or {}))
    g = dict(unicycle_spec.gains(s), **(gains or {}))
    return KIT.build_law(Unicycle(**p), g)


def paper_initial_state() -> InitialState:
    x = load_spec("unicycle")["initial"]
    return InitialState(SE2.from_pose(x["x0"], x["y0"], x["theta0"]), np.array(x["sigma0"]),
                        np.array(x["sigma_dot0"]), np.zeros(0))


def paper_unicycle(t_end: float = 200.0, sample_time: float | None = 1e-3, n_out: int = 4001, **kw):
    """Run the paper's scenario in Python. sample_time = None runs the continuous law (LSODA; slow once the error
    reaches the chattering regime, see README.md, section "Where the paper is wrong"); the default is the
    sampled-data law at 1 ms with an RK4 plant at the same step (what the FMU co-simulation does)."""
    s = load_spec("unicycle")
    extra = {} if sample_time is None else {"sample_time": sample_time, "plant_integrator": "rk4",
                                            "substep": sample_time}
    extra.update(kw)
    res = simulate(paper_law(), unicycle_spec.reference(s), paper_initial_state(), t_end, n_out=n_out, **extra)
    res.meta["gains"] = unicycle_spec.gains(s)
    res.meta["initial_state"] = dict(s["initial"])
    res.meta["reference"] = {"name": "lemniscate", **{k: v for k, v in s["reference"].items() if k != "kind"}}
    return res
