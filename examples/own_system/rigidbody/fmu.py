"""The rigid body's FMU loop: AttitudeReference (geosmc's) → RigidBodySMC ⇄ RigidBody (the kit's own, ``fmu_src/``),
wired by port name, the result named as the Python run's (the pattern of geosmc/systems/rotor/fmu.py).

The ports are declared once, in each model's ``variables.json``: an output of one model feeds every input of the same
name of another. Both reference kinds map exactly onto AttitudeReference's slew (mode 1, the same quintic profile as
``RestToRestSlew``); ``hold`` is a slew already over (t0 = −1 s, T = 1e−6 s: s = 1 from t = 0), so
R_d = exp(|rotvec| rotvec/|rotvec|), ``SO3.exp(rotvec)`` to rounding.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

ROLES = {"reference": "AttitudeReference", "controller": "RigidBodySMC", "plant": "RigidBody"}
MODELS = (ROLES["reference"], ROLES["controller"], ROLES["plant"])
FMU_SRC = Path(__file__).resolve().parent / "fmu_src"  # the kit's own model folders (package data)
HOLD_T0, HOLD_T = -1.0, 1e-6  # a slew over before t = 0: R_d = exp(angle axis) for every t >= 0

# FMU variable -> result series (the Python run's names)
SERIES = {
    "RigidBodySMC": ("pose_error_fro", "xi_e_norm", "varsigma_norm", "tau_norm", "V_G", "W", "dW_dt_theory", "tau",
                     "xi_e", "varsigma", "xi_aux"),
    "RigidBody": ("R", "Omega"),
    "AttitudeReference": ("R_d", "Omega_d", "Omega_d_dot"),
}


def _kit_error(msg: str):
    from geosmc.systems.kit import KitError

    return KitError(f"system 'rigid_body': {msg}")


def ports(model: str) -> dict:
    """{"inputs": [...], "outputs": [...]} of FMU ``model`` (base names, from its variables.json: the kit's own
    folder, or geosmc's sources for AttitudeReference)."""
    from geosmc.cosim.loops import ports as read_ports
    from geosmc.fmus.sources import model_dir

    folder = FMU_SRC / model
    return read_ports(folder if (folder / "variables.json").is_file() else model_dir(model))


def connections(models=MODELS) -> list:
    """[("Src.var", "Dst.var"), …]: every input of every model fed by the one output of that name of another
    (geosmc.cosim.loops.port_connections)."""
    from geosmc.cosim.loops import port_connections
    from geosmc.systems.kit import KitError

    try:
        return port_connections(models, {m: ports(m) for m in models})
    except KitError as e:
        raise _kit_error(str(e)) from None


def _flat(name: str, values) -> dict:
    """{"name[i]": v} / {"name[i,j]": v} of a vector / 3×3 matrix (the FMUs' scalar names)."""
    a = np.asarray(values, float)
    if a.ndim == 1:
        return {f"{name}[{i + 1}]": float(a[i]) for i in range(a.size)}
    return {f"{name}[{i + 1},{j + 1}]": float(a[i, j]) for i in range(a.shape[0]) for j in range(a.shape[1])}


def reference_parameters(r: dict) -> dict:
    """AttitudeReference's parameters of the [reference] table (slew: as given; hold: a slew that is over)."""
    if r["kind"] == "slew":
        return {"mode": 1, **_flat("axis", r["axis"]), "angle": float(r["angle"]), "t0": float(r["t0"]),
                "T": float(r["T"])}
    if r["kind"] == "hold":
        rv = np.asarray(r["rotvec"], float)
        n = float(np.linalg.norm(rv))
        return {"mode": 1, **_flat("axis", rv if n > 0 else [0.0, 0.0, 1.0]), "angle": n, "t0": HOLD_T0, "T": HOLD_T}
    raise _kit_error(f"reference.kind {r['kind']!r} has no FMU (AttitudeReference runs 'slew' and 'hold')")


def parameters(spec) -> dict:
    """The spec as FMU parameters ({"Inst.var": value}); the instance names are the model names."""
    from geosmc.lie import SO3

    p, c, ini, run = spec["plant"], spec["controller"], spec["initial"], spec["run"]
    ref, ctl, plant = MODELS
    P = {f"{ref}.{k}": v for k, v in reference_parameters(spec["reference"]).items()}
    P.update({f"{ctl}.{k}": v for k, v in _flat("J", p["J"]).items()})
    P.update({f"{ctl}.lambda": c["lambda"], f"{ctl}.k_s": c["k_s"], f"{ctl}.tau_max": p["tau_max"]})
    P.update({f"{plant}.{k}": v for k, v in _flat("J", p["J"]).items()})
    P.update({f"{plant}.{k}": v for k, v in _flat("R0", SO3.exp(np.asarray(ini["rotvec0"], float))).items()})
    P.update({f"{plant}.{k}": v for k, v in _flat("Omega0", ini["Omega0"]).items()})
    P.update({f"{plant}.tau_max": p["tau_max"], f"{plant}.h_int": run["h_int"]})
    return P


def cosimulation(fmu_dir, loop: str = "auto", models=MODELS):
    """The loop as a (not yet opened) ``geosmc.cosim.CoSimulation`` over the FMUs in ``fmu_dir``."""
    from geosmc.cosim.loops import loop_cosimulation

    missing = [m for m in models if not (Path(fmu_dir) / f"{m}.fmu").is_file()]
    if missing:
        raise _kit_error(f"FMUs {', '.join(missing)} not found in {fmu_dir} (geosmc.fmus.ensure_built() builds them "
                         f"with geosmc's, or fmu_src/build.py --model-dir {FMU_SRC})")
    return loop_cosimulation(fmu_dir, models, connections(models), loop)


def _grouped(s: dict, inst: str, name: str, n_rows: int) -> np.ndarray:
    """Series ``inst.name`` as the Python run records it: a scalar (n,), a vector (n, 3), a matrix row-major (n, 9)."""
    if f"{inst}.{name}" in s:
        return np.asarray(s[f"{inst}.{name}"], float)
    pre = f"{inst}.{name}["
    keys = [k for k in s if k.startswith(pre)]
    if not keys:
        raise _kit_error(f"the co-simulation recorded no series {inst}.{name}")

    def index(k):
        return tuple(int(i) for i in k[len(pre):-1].split(","))

    keys.sort(key=index)
    return np.column_stack([np.asarray(s[k], float) for k in keys]).reshape(n_rows, -1)


def simulate_fmu(spec, fmu_dir, loop: str = "auto", *, sim=None, n_out="spec", stride=None):
    """Run ``spec`` on the FMUs in ``fmu_dir`` at run.h for run.t_end, recorded at ≤ run.n_out points (``n_out``
    None: every ``stride``-th step); ``sim``: an open ``cosimulation`` to reuse."""
    run = spec["run"]
    n_out = run["n_out"] if n_out == "spec" else n_out
    raw = (sim or cosimulation(fmu_dir, loop)).run(run["t_end"], run["h"], n_out=n_out, stride=stride,
                                                   parameters=parameters(spec))
    s, n = raw.series, len(raw.t)
    series = {name: _grouped(s, inst, name, n) for inst, names in SERIES.items() for name in names}
    raw.records, raw.series = raw.series, series
    raw.meta.update({"system": "RigidBody", "scenario": getattr(spec, "name", "rigid_body"),
                     "params": {"J": np.asarray(spec["plant"]["J"], float).tolist()},
                     "gains": {"lambda": spec["controller"]["lambda"], "k_s": spec["controller"]["k_s"],
                               "tau_max": spec["plant"]["tau_max"]}, "h_int": run["h_int"]})
    return raw


__all__ = ["MODELS", "ROLES", "connections", "cosimulation", "parameters", "ports", "reference_parameters",
           "simulate_fmu"]
