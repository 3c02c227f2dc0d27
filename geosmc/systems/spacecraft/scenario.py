"""The spacecraft scenarios in the project's physical setting (the paper's Section 5.1 with an HR16-class wheel set;
docs/specs.md, "The physical setting"), from the built-in specs ``spacecraft_slew`` (90° rest-to-rest slew) and ``spacecraft_track`` (multi-axis tracking
from a 10° error). The gains keep torque and wheel speed inside the HR16-class limits: the commanded torque scales
like k_s λ (J + J_φ) ϑ, so k_s λ ≈ 2e-4 keeps |τ| < 0.2 N m."""
from __future__ import annotations

__all__ = ["spacecraft_scenario", "continuous"]

from ...references import MultiAxisTracking, RestToRestSlew
from ...simulate.simulator import InitialState, simulate
from ...route import simulate_spec
from ...spec import load_spec
from . import schema as sc_spec
from .kit import KIT
from .plant import Spacecraft, wheel_actuator


def spacecraft_scenario(mode: str = "slew", t_end: float = 900.0, gains=None, sample_time: float | None = None,
                        n_out: int = 3001, limits: bool = True, **kw):
    """Run ``spacecraft_<mode>`` on the Python simulator.

    Parameters
    ----------
    mode : {"slew", "track"}, optional
        The built-in spec ``spacecraft_slew`` or ``spacecraft_track``.
    t_end : float, optional
        Horizon, s.
    gains : dict, optional
        ``[controller]`` keys to override (``{"lambda": 0.05}``).
    sample_time : float, optional
        None runs the continuous law (LSODA); else sampled-data at that step, s, with an RK4 plant.
    n_out : int, optional
        Rows kept.
    limits : bool, optional
        False turns the torque and wheel-speed limits off.
    **kw
        Passed to the simulator.

    Returns
    -------
    SimulationResult
        Its meta holds the actuator margins.

    Raises
    ------
    ValueError
        ``mode`` not "slew" or "track".
    """
    if mode not in ("slew", "track"):
        raise ValueError(f"mode: must be 'slew' or 'track', got {mode!r}")
    over = [f"run.t_end={t_end!r}", "run.backend=python", f"run.n_out={n_out}"]
    over += [f"controller.{k}={v!r}" for k, v in (gains or {}).items()]
    if not limits:
        over += ["plant.tau_max=0.0", "plant.phi_dot_max=0.0"]
    if sample_time is not None:
        over += [f"run.h={sample_time!r}", f"run.h_int={min(sample_time, 0.1)!r}"]
    spec = load_spec(f"spacecraft_{mode}", over)
    if sample_time is None:
        return continuous(spec, **kw)
    return simulate_spec(spec, **kw)


def continuous(spec, **kw):
    """The spec's geometric SMC in continuous time (LSODA; ``simulate`` keywords ``kw``), margins in meta."""
    p, c, r = spec["plant"], spec["controller"], sc_spec.reference_parameters(spec)
    sc = Spacecraft(p["J"], p["Js"])
    law = KIT.build_law(sc, c, p["tau_max"])
    ref = (RestToRestSlew(tuple(r["axis"]), r["angle"], r["t0"], r["T"]) if r["mode"] == "slew"
           else MultiAxisTracking(tuple(r["amp"]), tuple(r["freq"])))
    ini = spec["initial"]
    ic = InitialState(sc_spec.initial_rotation(spec), [0.0] * 3, ini["phi_dot0"],
                      sc.momentum(ini["Omega0"], ini["phi_dot0"]))
    act = wheel_actuator(p["tau_max"], p["phi_dot_max"])
    res = simulate(law, ref, ic, spec["run"]["t_end"], n_out=spec["run"]["n_out"], actuator=act, **kw)
    res.meta["spec"] = spec.to_dict()
    res.meta["margins"] = sc_spec.margins(spec, res)
    return res
