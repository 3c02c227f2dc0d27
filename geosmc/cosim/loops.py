"""What every system's FMU loop needs from the master, and nothing about any system: where a model's FMU file is,
a model's ports and the wiring of a loop by port name, the co-simulation of a loop of models, a result's series of
one instance, and a controller instance replaced by another controller FMU."""
from __future__ import annotations

import json
from pathlib import Path

from .master import CoSimulation, group_series


def fmu_path(fmu_dir, name: str) -> str:
    """The FMU file of model ``name`` in the folder ``fmu_dir`` (a kit resolves a default folder itself:
    ``geosmc.fmus.default_fmu_dir``)."""
    return str(Path(fmu_dir) / f"{name}.fmu")


def ports(folder) -> dict:
    """{"inputs": [...], "outputs": [...]} of the FMU model whose folder (``<Model>/``, its variables.json) is
    ``folder``: the base names of its inputs and outputs (a kit finds the folder: geosmc.fmus.sources.model_dir)."""
    doc = json.loads((Path(folder) / "variables.json").read_text())
    out: dict = {"inputs": [], "outputs": []}
    for v in doc["variables"]:
        if v["causality"] in ("input", "output"):
            out[v["causality"] + "s"].append(v["name"])
    return out


def port_connections(models, decl: dict) -> list:
    """[("Src.var", "Dst.var"), …]: every input of every model in ``models`` fed by the one output of that name of
    another (the Drake-diagram rule); ``decl``: model -> :func:`ports`. Raises KitError when an input is fed by no
    output or by more than one."""
    from ..systems.kit import KitError

    conns = []
    for dst in models:
        for var in decl[dst]["inputs"]:
            srcs = [src for src in models if src != dst and var in decl[src]["outputs"]]
            if len(srcs) != 1:
                raise KitError(f"FMU loop {', '.join(models)}: input {dst}.{var} is fed by {len(srcs)} outputs "
                               f"({', '.join(srcs) or 'none'}); need exactly one")
            conns.append((f"{srcs[0]}.{var}", f"{dst}.{var}"))
    return conns


def loop_cosimulation(fmu_dir, models, connections: list, loop: str = "auto") -> CoSimulation:
    """The (not yet opened) ``CoSimulation`` of FMU ``models`` in the folder ``fmu_dir``, each instance named as its
    model, wired by ``connections`` [("Inst.output", "Inst.input"), …], with the master's step loop ``loop``."""
    return CoSimulation({m: fmu_path(fmu_dir, m) for m in models}, connections, loop=loop)


def instance_series(res, inst: str) -> dict:
    """The series of instance ``inst`` of a co-simulation result, without the ``inst.`` prefix and with array
    variables ``v[1]``, ``v[2]``, … grouped into one (n, k) array ``v`` (``group_series``)."""
    pre = inst + "."
    return group_series({k[len(pre):]: v for k, v in res.series.items() if k.startswith(pre)})


def swap_controller(P: dict, own: str, controller_fmu) -> tuple[str, dict]:
    """(controller instance, parameters) with the parameters of instance ``own`` replaced by ``controller_fmu`` =
    (model, {parameter: value}) of another controller FMU (None: unchanged)."""
    if controller_fmu is None:
        return own, P
    model, cpar = controller_fmu
    out = {k: v for k, v in P.items() if not k.startswith(own + ".")}
    out.update({f"{model}.{k}": v for k, v in cpar.items()})
    return model, out
