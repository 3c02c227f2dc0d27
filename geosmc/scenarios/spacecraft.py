"""The spacecraft scenarios in the project's physical setting (NOTES.md): a 90° rest-to-rest slew and a smooth
multi-axis tracking run, with gains that keep torque and wheel speed inside the HR16-class limits."""
from __future__ import annotations

import numpy as np

from ..control import SlidingModeGains, SlidingModeTracking
from ..kinematic import SO3LogController
from ..lie import SO3
from ..references import MultiAxisTracking, RestToRestSlew
from ..simulate.simulator import InitialState, simulate
from ..systems import Spacecraft
from ..systems.spacecraft import JS_DEFAULT, J_DEFAULT, PHI_DOT_MAX_DEFAULT, TAU_MAX_DEFAULT, wheel_actuator

# λ (1/s) and k_s (1/s): the commanded torque scales like k_s λ (J + J_φ) ϑ, so k_s λ ≈ 2e-4 keeps |τ| < 0.2 N m.
SPACECRAFT_GAINS = {"lambda": 0.01, "k_s": 0.02}
SLEW = {"axis": (0.0, 0.0, 1.0), "angle": np.pi / 2, "t0": 0.0, "T": 300.0}
TRACK = {"amp": (0.1, 0.1, 0.1), "freq": (0.02, 0.03, 0.015)}
TRACK_INITIAL_ERROR = np.deg2rad(10.0) * np.array([1.0, -1.0, 0.5]) / 1.5  # rotation vector of R(0), rad


def reference(mode: str):
    if mode == "slew":
        return RestToRestSlew(**SLEW)
    if mode == "track":
        return MultiAxisTracking(**TRACK)
    raise ValueError(f"mode: must be 'slew' or 'track', got {mode!r}")


def initial_state(mode: str) -> InitialState:
    R0 = np.eye(3) if mode == "slew" else SO3.exp(TRACK_INITIAL_ERROR)
    return InitialState(R0, np.zeros(3), np.zeros(3), np.zeros(3))


def spacecraft_scenario(mode: str = "slew", t_end: float = 900.0, gains=None, sample_time: float | None = None,
                        n_out: int = 3001, limits: bool = True, **kw):
    """Run a spacecraft scenario in Python; returns a SimulationResult whose meta holds the actuator margins."""
    g = dict(SPACECRAFT_GAINS, **(gains or {}))
    sc = Spacecraft(J_DEFAULT, JS_DEFAULT)
    law = SlidingModeTracking(sc, SO3LogController(), SlidingModeGains(g["lambda"], g["k_s"]))
    act = wheel_actuator(TAU_MAX_DEFAULT, PHI_DOT_MAX_DEFAULT) if limits else None
    extra = {} if sample_time is None else {"sample_time": sample_time, "plant_integrator": "rk4",
                                            "substep": min(sample_time, 0.1)}
    extra.update(kw)
    res = simulate(law, reference(mode), initial_state(mode), t_end, n_out=n_out, actuator=act, **extra)
    res.meta["gains"] = g
    res.meta["scenario"] = {"mode": mode, **(SLEW if mode == "slew" else TRACK)}
    res.meta["margins"] = margins(res)
    return res


def margins(res) -> dict:
    tau_peak = float(np.max(np.abs(res["tau"])))
    wheel_peak = float(np.max(np.abs(res["phi_dot"])))
    return {"tau_peak_Nm": tau_peak, "tau_limit_Nm": TAU_MAX_DEFAULT, "tau_margin": 1 - tau_peak / TAU_MAX_DEFAULT,
            "wheel_speed_peak_rad_s": wheel_peak, "wheel_speed_limit_rad_s": PHI_DOT_MAX_DEFAULT,
            "wheel_speed_margin": 1 - wheel_peak / PHI_DOT_MAX_DEFAULT}
