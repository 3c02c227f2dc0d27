"""The rotor's FMU loop: AngleReference → RotorSMC ⇄ PlanarRotor, wired by port name, results named as Python's.

The ports are declared once, in each model's ``fmu_src/<Model>/variables.json``: an output of one model feeds every
input of the same name of another (the Drake-diagram rule). :func:`connections` derives the wiring from those files
and refuses a loop in which an input is fed by no output or by more than one.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ...cosim.loops import port_connections, ports as _ports
from ..kit import KitError
from .kit import INTEGRAL_FMU, REFERENCE_MODES, ROLES, reference_series

MODELS = (ROLES["reference"], ROLES["controller"], ROLES["plant"])


def models_of(spec) -> tuple:
    """The loop's models for ``spec``: RotorISMC in RotorSMC's place for controller.kind = "integral_smc"."""
    if spec["controller"]["kind"] == "integral_smc":
        return (ROLES["reference"], INTEGRAL_FMU, ROLES["plant"])
    return MODELS


def ports(model: str) -> dict:
    """{"inputs": [...], "outputs": [...]} of FMU ``model`` (base names, as in its variables.json)."""
    from ...fmus.sources import model_dir

    return _ports(model_dir(model))


def connections(models=MODELS) -> list:
    """[("Src.var", "Dst.var"), …]: every input of every model fed by the one output of that name of another."""
    return port_connections(models, {m: ports(m) for m in models})


def parameters(spec) -> dict:
    """The spec as FMU parameters ({"Inst.var": value}); the instance names are the model names."""
    p, c, r, ini, run = spec["plant"], spec["controller"], spec["reference"], spec["initial"], spec["run"]
    ref, ctl, plant = models_of(spec)
    P = {f"{ref}.mode": REFERENCE_MODES[r["kind"]]}
    if r["kind"] == "slew":
        P.update({f"{ref}.angle": r["angle"], f"{ref}.t0": r["t0"], f"{ref}.T": r["T"]})
    else:
        P[f"{ref}.theta"] = r["theta"]
    P.update({f"{ctl}.J": p["J"], f"{ctl}.Js": p["Js"], f"{ctl}.lambda": c["lambda"], f"{ctl}.k_s": c["k_s"],
              f"{ctl}.tau_max": p["tau_max"]})
    if ctl == INTEGRAL_FMU:
        from .kit import RotorKit

        g = RotorKit.integral_law(spec).gains
        P.update({f"{ctl}.k_i": g.k_i, f"{ctl}.integral_limit": g.integral_limit})
    P.update({f"{plant}.J": p["J"], f"{plant}.Js": p["Js"], f"{plant}.tau_max": p["tau_max"],
              f"{plant}.theta0": ini["theta0"], f"{plant}.Omega0": ini["Omega0"],
              f"{plant}.phi_dot0": ini["phi_dot0"], f"{plant}.h_int": run["h_int"]})
    return P


def cosimulation(fmu_dir, loop: str = "auto", models=MODELS):
    """The loop as a (not yet opened) ``geosmc.cosim.CoSimulation`` over the FMUs in ``fmu_dir`` (FMI 2.0 or, for
    ``fmu_dir/fmi3``, 3.0); ``models``: e.g. ``models_of(spec)``."""
    from ...cosim.loops import loop_cosimulation

    missing = [m for m in models if not (Path(fmu_dir) / f"{m}.fmu").is_file()]
    if missing:
        raise KitError(f"system 'rotor': FMUs {', '.join(missing)} not found in {fmu_dir} (make fmus)")
    return loop_cosimulation(fmu_dir, models, connections(models), loop)


# FMU variable -> result series (the Python run's names); shape-space quantities are (N, 1) as in Python
SERIES = {
    "RotorSMC": ("pose_error_fro", "xi_e_norm", "varsigma_norm", "tau_norm", "V_G", "W", "theta_e"),
    "PlanarRotor": ("theta", "Omega", "p", "energy"),
}
COLUMN = {("RotorSMC", "tau"): "tau", ("RotorSMC", "xi_e"): "xi_e", ("RotorSMC", "varsigma"): "varsigma",
          ("PlanarRotor", "phi"): "phi", ("PlanarRotor", "phi_dot"): "phi_dot"}


def simulate_fmu(spec, fmu_dir, loop: str = "auto", *, sim=None, n_out="spec", stride=None):
    """Run ``spec`` on the FMUs in ``fmu_dir`` at run.h for run.t_end, recorded at ≤ run.n_out points (``n_out``
    None: every ``stride``-th step); ``sim``: an open ``cosimulation`` to reuse (a campaign worker's)."""
    from .plant import rotation_z
    from .so2 import rotation

    run = spec["run"]
    n_out = run["n_out"] if n_out == "spec" else n_out
    models = models_of(spec)
    raw = (sim or cosimulation(fmu_dir, loop, models)).run(run["t_end"], run["h"], n_out=n_out, stride=stride,
                                                           parameters=parameters(spec))
    s = raw.series
    ctl = {ROLES["controller"]: models[1]}  # RotorISMC has RotorSMC's outputs under the same names
    series = {name: np.asarray(s[f"{ctl.get(m, m)}.{name}"], float) for m, names in SERIES.items() for name in names}
    for (m, var), name in COLUMN.items():
        series[name] = np.asarray(s[f"{ctl.get(m, m)}.{var}"], float).reshape(-1, 1)
    if models[1] == INTEGRAL_FMU:  # the integral z, as the Python run's controller_state
        series["controller_state"] = np.asarray(s[f"{INTEGRAL_FMU}.z"], float).reshape(-1, 1)
    series["R"] = np.array([rotation_z(rotation(t)).reshape(9) for t in series["theta"]])
    ref = MODELS[0]
    series.update(reference_series(s[f"{ref}.theta_d"], s[f"{ref}.omega_d"], s[f"{ref}.omega_d_dot"]))
    raw.records, raw.series = raw.series, series
    raw.meta.update({"system": "PlanarRotor", "scenario": getattr(spec, "name", "rotor"),
                     "params": {"J": spec["plant"]["J"], "Js": spec["plant"]["Js"]},
                     "gains": {"lambda": spec["controller"]["lambda"], "k_s": spec["controller"]["k_s"],
                               "tau_max": spec["plant"]["tau_max"]}, "h_int": run["h_int"]})
    return raw


__all__ = ["MODELS", "connections", "cosimulation", "models_of", "parameters", "ports", "simulate_fmu"]
