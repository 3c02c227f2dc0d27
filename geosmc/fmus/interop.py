"""The exported closed loops in other importers, and the two orderings they are compared against.

Each ``run_*`` returns ``{scalar output name: (n,) array}`` of the plant's outputs at t_1 … t_n (t_k = k h) of an
n-step run of an ``.ssp`` written by ``geosmc.fmus.ssp``:

- ``run_fmpy_ssp``: fmpy's SSP runner (``fmpy.ssp.simulation.simulate_ssp``, FMI 2.0), parameters from the SSV set;
- ``run_libcosim_ssp``: libcosim (``libcosimpy``) loading the .ssp, fixed step h;
- ``run_ecos_ssp``: ecos (``ecospy``) loading the .ssp, parameter set named after the scenario;
- ``run_fmpy_container``: an fmpy container FMU (FMI 3.0) of the FMI 3.0 FMUs, stepped in sequence (the master's
  order), run by ``fmpy.simulate_fmu``;
- ``run_master``: geosmc's master (Gauss–Seidel on the direct-feedthrough graph: no delay) on the same FMUs;
- ``run_jacobi``: a plain Jacobi loop on the same FMUs (every FMU steps with the inputs transferred after the
  previous step), initialized either with zero inputs (``init="zeros"``, as fmpy's runner, whose connectors start
  at 0) or with one Gauss–Seidel transfer at t_0 (``init="transfer"``): the ordering of the Jacobi importers,
  whose difference from ``run_master`` is the effect of the one-step delay.

The importers are imported only when called (test dependencies, not dependencies of geosmc).
"""
from __future__ import annotations

import zipfile
from pathlib import Path

import numpy as np

from .ssp import ROLES, Loop


def read_loop(ssp) -> tuple:
    """(scenario name, stop time, step, plant output names) from the .ssp's SystemStructure.ssd."""
    from xml.etree import ElementTree as ET

    from .ssp import NS_OSP, NS_SSD

    with zipfile.ZipFile(ssp) as z:
        root = ET.fromstring(z.read("SystemStructure.ssd"))
    ns = {"ssd": NS_SSD, "osp": NS_OSP}
    de = root.find("ssd:DefaultExperiment", ns)
    h = float(root.find(".//osp:FixedStepAlgorithm", ns).get("baseStepSize"))
    plant = [c for c in root.findall("ssd:System/ssd:Elements/ssd:Component", ns) if c.get("name") == "plant"][0]
    outs = [c.get("name") for c in plant.findall("ssd:Connectors/ssd:Connector", ns) if c.get("kind") == "output"]
    return root.get("name"), float(de.get("stopTime")), h, outs


def run_fmpy_ssp(ssp, n: int, h: float) -> dict:
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import read_ssv

    name, _, _, outs = read_loop(ssp)
    ps = read_ssv(str(ssp), resource=f"resources/{name}.ssv")
    # the runner steps while t < stop_time with t accumulated: (n - 1/2) h gives exactly n steps; row k holds the
    # connector values after step k, i.e. the outputs at t_{k+1}
    rows = simulate_ssp(str(ssp), stop_time=(n - 0.5) * h, step_size=h, parameter_set=ps)
    if len(rows) != n:
        raise RuntimeError(f"fmpy simulate_ssp made {len(rows)} steps, expected {n}")
    return {o: np.asarray(rows[f"plant.{o}"], float) for o in outs}


def run_libcosim_ssp(ssp, n: int, h: float) -> dict:
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.WARNING)
    _, _, _, outs = read_loop(ssp)
    step_ns = int(round(h * 1e9))
    ex = CosimExecution.from_ssp_file(ssp_path=str(ssp), step_size=step_ns)
    idx = {s.name.decode(): s.index for s in ex.slave_infos()}
    vr = {v.name.decode(): v.reference for v in ex.slave_variables(idx["plant"])}
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    refs = [vr[o] for o in outs]
    rec = np.empty((n, len(outs)))
    for k in range(n):
        if not ex.step():
            raise RuntimeError(f"libcosim: step {k + 1} failed")
        rec[k] = obs.last_real_values(idx["plant"], refs)
    ex.stop()
    return {o: rec[:, j] for j, o in enumerate(outs)}


def run_ecos_ssp(ssp, n: int, h: float) -> dict:
    from ecospy import EcosSimulation

    name, _, _, outs = read_loop(ssp)
    sim = EcosSimulation(ssp_path=str(ssp), step_size=h)
    try:
        if not sim.init(parameter_set=name):
            raise RuntimeError("ecos: init failed")
        rec = np.empty((n, len(outs)))
        for k in range(n):
            sim.step(1)
            rec[k] = [sim.get_real(f"plant::{o}") for o in outs]
        sim.terminate()
    finally:
        sim.free()
    return {o: rec[:, j] for j, o in enumerate(outs)}


def _instances(loop: Loop, fmu_dir) -> dict:
    from ..cosim.fmu import FMUInstance

    insts = {}
    for r in ROLES:
        insts[r] = FMUInstance(r, Path(fmu_dir) / f"{loop.models[r]}.fmu")
        insts[r].initialize(loop.parameters[r], 0.0)
    return insts


def run_jacobi(loop: Loop, fmu_dir, n: int, init: str = "transfer", role: str = "plant") -> dict:
    """A Jacobi loop on the FMI 2.0 FMUs (see the module docstring); init 'zeros' or 'transfer'; the outputs of
    ``role`` are recorded."""
    if init not in ("zeros", "transfer"):
        raise ValueError(f"init: 'zeros' or 'transfer', got {init!r}")
    insts = _instances(loop, fmu_dir)
    try:
        def transfer():  # Jacobi: read every connected output first, then set the inputs
            values = [insts[sr].get(sv) for sr, sv, _, _ in loop.connections]
            for (_, _, dr, dv), v in zip(loop.connections, values):
                insts[dr].set(dv, v)

        if init == "zeros":
            for _sr, _sv, dr, dv in loop.connections:
                insts[dr].set(dv, 0.0)
        else:  # Gauss–Seidel at t_0: the controller's inputs from the reference and the plant, then the torque
            for r in ("controller", "plant"):
                for sr, sv, dr, dv in loop.connections:
                    if dr == r:
                        insts[dr].set(dv, insts[sr].get(sv))
        outs = [n_ for n_, c, _ in loop.variables[role] if c == "output"]
        rec = np.empty((n, len(outs)))
        t = 0.0
        for k in range(n):
            for r in ROLES:
                insts[r].fmu.doStep(currentCommunicationPoint=t, communicationStepSize=loop.h)
            t += loop.h
            transfer()
            rec[k] = [insts[role].get(o)[0] for o in outs]
        return {o: rec[:, j] for j, o in enumerate(outs)}
    finally:
        for i in insts.values():
            i.close()


def run_master(spec, fmu_dir, n: int, role: str = "plant") -> dict:
    """geosmc's master on the spec, n steps: the outputs of ``role`` at t_1 … t_n."""
    from ..systems import kit as _kit
    from .ssp import spec_parameters

    kit = _kit.get(spec.kind)
    cs = kit.cosim(str(fmu_dir))
    h = float(spec["run"]["h"])
    res = cs.run(n * h, h, stride=1, parameters=spec_parameters(spec))
    pre = kit.fmu_roles[role] + "."
    return {k[len(pre):]: v[1:] for k, v in res.series.items() if k.startswith(pre)}


def run_fmpy_container(kind: str, fmi3_dir, n: int, h: float, workdir) -> dict:
    """The built-in closed loop of system ``kind`` (a kit with FMUs) as an fmpy container FMU (FMI 3.0) of the
    FMI 3.0 FMUs at their defaults (= the built-in unicycle / spacecraft_slew spec), connected array to array,
    sequential ``doStep`` (``parallelDoStep=False``), run by ``fmpy.simulate_fmu``: {output: values at t_1 … t_n}
    of the scalar outputs of the controller (the spacecraft's plant has array outputs only).

    fmpy 0.3.32 writes array connection sizes as numpy integers, which its JSON writer rejects: they are written
    as ints here (the container's own code is not changed)."""
    import json
    import types
    import uuid

    import fmpy.container_fmu as container
    from fmpy import read_model_description, simulate_fmu
    from fmpy.container_fmu.cli import create_container_fmu
    from fmpy.container_fmu.config import Component, Configuration, Connection
    from fmpy.model_description import CoSimulation, DefaultExperiment, ModelDescription, ModelVariable

    from ..systems import kit as _kit

    models = dict(_kit.get(kind).fmu_roles)
    role_of = {m: r for r, m in models.items()}
    comps = {r: Component(name=r, filename=Path(fmi3_dir) / f"{m}.fmu",
                          modelDescription=read_model_description(str(Path(fmi3_dir) / f"{m}.fmu")))
             for r, m in models.items()}
    var = {r: {v.name: v for v in c.modelDescription.modelVariables} for r, c in comps.items()}
    conns = []
    for src, dst in _kit.get(kind).fmu_connections():
        (sm, sv), (dm, dv) = src.split(".", 1), dst.split(".", 1)
        conns.append(Connection(startElement=comps[role_of[sm]], startConnectors=[var[role_of[sm]][sv]],
                                endElement=comps[role_of[dm]], endConnectors=[var[role_of[dm]][dv]]))
    md = ModelDescription()
    md.fmiVersion, md.modelName = "3.0", f"geosmc_{kind}_container"
    md.instantiationToken = "{" + str(uuid.uuid4()) + "}"
    md.coSimulation = CoSimulation()
    md.coSimulation.modelIdentifier, md.coSimulation.fixedInternalStepSize = "container_fmu", h
    md.defaultExperiment = DefaultExperiment()
    md.defaultExperiment.stopTime, md.defaultExperiment.stepSize = repr(n * h), repr(h)
    t = ModelVariable(name="time", causality="independent", variability="continuous")
    t.type = "Float64"
    mvs, maps = [t], {}
    outs = [v for v in comps["controller"].modelDescription.modelVariables
            if v.causality == "output" and not v.dimensions]
    for v in outs:
        c = ModelVariable(name=v.name, causality="output", variability="continuous")
        c.type, c.initial = "Float64", "calculated"
        mvs.append(c)
        maps[c] = [(comps["controller"], v)]
    md.modelVariables = mvs
    cfg = Configuration(parallelDoStep=False, modelDescription=md, components=list(comps.values()),
                        connections=conns, variableMappings=maps)
    workdir = Path(workdir)
    (workdir / "unzip").mkdir(parents=True, exist_ok=True)
    fmu = workdir / f"{kind}_container.fmu"
    saved = container.json
    container.json = types.SimpleNamespace(dump=lambda d, f, **kw: json.dump(d, f, default=int, **kw))
    try:
        create_container_fmu(cfg, workdir / "unzip", fmu)
    finally:
        container.json = saved
    rows = simulate_fmu(str(fmu), stop_time=n * h, output_interval=h)
    if len(rows) != n + 1:
        raise RuntimeError(f"fmpy container: {len(rows)} rows, expected {n + 1}")
    return {v.name: np.asarray(rows[v.name][1:], float) for v in outs}


def deviation(a: dict, b: dict, scale: dict | None = None) -> float:
    """max over outputs and points of |a − b| / max(max|s|, 1e-12), s the same output of ``scale`` (default b)."""
    s = b if scale is None else scale
    return max(float(np.max(np.abs(a[k] - b[k])) / max(float(np.max(np.abs(s[k]))), 1e-12)) for k in b)
