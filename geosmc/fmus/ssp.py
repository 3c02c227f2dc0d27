"""SSP 1.0 files of a scenario spec's closed loop: ``SystemStructure.ssd`` + the FMI 2.0 FMUs in ``resources/`` + the
spec's parameters as one SSV parameter set (``resources/<scenario>.ssv``).

- components ``reference``, ``controller``, ``plant`` (no name a prefix of another: importers that resolve
  parameters by prefix, as fmpy's SSP runner does, cannot confuse them), each with a connector per input, output
  and parameter of its FMU (FMI 2.0 scalar names: ``R[1,1]`` …, ``tau[2]``);
- one ``Connection`` per scalar pair of geosmc's own connection list (``geosmc.cosim.scenarios``);
- the parameter set bound at the system level, parameters named hierarchically (``plant.mu``, ``controller.k_s``,
  ``plant.sigma0[1]``), values from the spec through the same maps the FMU backend uses (``unicycle_parameters``,
  ``spacecraft_parameters``); every parameter the spec sets, the initial state included;
- ``DefaultExperiment`` = [0, run.t_end]; the communication step run.h as the Open Simulation Platform annotation
  (``osp:FixedStepAlgorithm baseStepSize``) that libcosim reads; other importers take the step as an argument.
"""
from __future__ import annotations

import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

NS_SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
NS_SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
NS_SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
NS_OSP = "http://opensimulationplatform.com/SSP/OSPAnnotations"
ROLES = ("reference", "controller", "plant")


def __getattr__(name):
    if name == "MODELS":  # system -> role -> model, from the kits (geosmc.systems.kit; kept for existing callers)
        from ..systems import kit

        return {k.name: dict(k.fmu_roles) for k in kit.kits() if k.fmu_roles}
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


@dataclass
class Loop:
    """One closed loop at scalar level: role → model, [(role, var, role, var)], role → {scalar: value}."""

    name: str
    description: str
    models: dict
    connections: list
    parameters: dict
    t_end: float
    h: float
    variables: dict = field(default_factory=dict)  # role -> [(scalar name, causality, type)] in FMU order


def _scalars(md) -> list:
    return [(v.name, v.causality, v.type) for v in md.modelVariables if v.causality in ("input", "output", "parameter")]


def _expand(var: str, names: list) -> list:
    return [n for n in names if n == var or (n.startswith(var + "[") and n.endswith("]"))]


def spec_parameters(spec) -> dict:
    """{'Model.var': value} of the spec's closed loop (its kit's ``fmu_parameters``: a baseline controller.kind's
    controller FMU in the controller role; arrays flat)."""
    from ..systems import kit

    return kit.get(spec.kind).fmu_parameters(spec, complete=True)


def models_of(spec) -> dict:
    """role -> model of the spec's loop (a baseline controller.kind: its controller FMU; another kind of the kit's
    own with an FMU of its own, e.g. integral_smc: the one its kit's ``controller_info`` names)."""
    from ..spec.baselines import kinds
    from ..systems import kit

    k, kind = kit.get(spec.kind), spec["controller"]["kind"]
    baseline = kinds().get(kind)
    own = (baseline.fmu if baseline else None) or k.controller_info(spec).get("fmu") or k.fmu_roles["controller"]
    return dict(k.fmu_roles, controller=own)


def loop_of(spec, fmu_dir) -> Loop:
    """The scalar-level closed loop of a spec (FMI 2.0 model descriptions read from ``fmu_dir``)."""
    from fmpy import read_model_description

    from ..spec import SpecError
    from ..systems import kit as _kit

    kit = _kit.get(spec.kind)
    if kit.sensor(spec) is not None:  # three components only: no sensor FMU in the exported loop
        on = [k for k in kit.sensor_keys if spec["plant"].get(k, 0) > 0]
        key = f"plant.{on[0] if on else 'noise'}"
        raise SpecError(f"{key}: the SSP export has no sensor component (reference, controller, plant only); "
                        f"set the measurement noise to 0 to export this spec's loop")
    models = models_of(spec)
    role_of = {m: r for r, m in models.items()}
    cosim = kit.cosim(str(fmu_dir), controller=models["controller"])
    mds = {r: read_model_description(str(Path(fmu_dir) / f"{m}.fmu")) for r, m in models.items()}
    variables = {r: _scalars(md) for r, md in mds.items()}
    names = {r: [n for n, _, _ in v] for r, v in variables.items()}
    conns = []
    for src, dst in cosim.connections:
        (sm, sv), (dm, dv) = src.split(".", 1), dst.split(".", 1)
        s, d = _expand(sv, names[role_of[sm]]), _expand(dv, names[role_of[dm]])
        if not s or len(s) != len(d):
            raise ValueError(f"connection {src} -> {dst}: {len(s)} vs {len(d)} scalars")
        conns += [(role_of[sm], a, role_of[dm], b) for a, b in zip(s, d)]
    params = {r: {} for r in ROLES}
    for full, value in spec_parameters(spec).items():
        m, var = full.split(".", 1)
        r = role_of[m]
        scal = _expand(var, [n for n, c, _ in variables[r] if c == "parameter"])
        vals = np.asarray(value, float).reshape(-1)
        if len(vals) == 1 and len(scal) > 1:
            vals = np.repeat(vals, len(scal))
        if not scal or len(scal) != len(vals):
            raise ValueError(f"parameter {full}: {len(vals)} values for {len(scal)} scalars")
        params[r].update(zip(scal, vals.tolist()))
    return Loop(name=spec.name, description=_description(spec),
                models=dict(models), connections=conns, parameters=params, t_end=float(spec["run"]["t_end"]),
                h=float(spec["run"]["h"]), variables=variables)


def _description(spec) -> str:
    what = f"geosmc closed loop {spec.kind}: reference -> controller <-> plant, scenario {spec.name!r} from {spec.source}"
    return what + (f" with {' '.join(spec.overrides)}" if spec.overrides else "")


def _num(x, typ) -> str:
    return str(int(x)) if typ == "Integer" else repr(float(x))


def ssv_text(loop: Loop, role: str | None = None) -> str:
    """The parameter set of the whole loop (hierarchical names ``plant.mu``; role None) or of one component (bare
    names ``mu``, bound on that component)."""
    types = {r: {n: t for n, _, t in loop.variables[r]} for r in ROLES}
    L = ['<?xml version="1.0" encoding="UTF-8"?>',
         f'<ssv:ParameterSet xmlns:ssv="{NS_SSV}" version="1.0" name={quoteattr(loop.name)}>', '  <ssv:Parameters>']
    for r in (ROLES if role is None else (role,)):
        for n, v in loop.parameters[r].items():
            t = types[r][n]
            name = n if role else f"{r}.{n}"
            L.append(f'    <ssv:Parameter name={quoteattr(name)}><ssv:{t} value="{_num(v, t)}"/></ssv:Parameter>')
    L += ['  </ssv:Parameters>', '</ssv:ParameterSet>']
    return "\n".join(L) + "\n"


def ssd_text(loop: Loop, ssv_name: str) -> str:
    from .._version import __version__

    L = ['<?xml version="1.0" encoding="UTF-8"?>',
         f'<ssd:SystemStructureDescription xmlns:ssd="{NS_SSD}" xmlns:ssc="{NS_SSC}" xmlns:osp="{NS_OSP}" '
         f'version="1.0" name={quoteattr(loop.name)} generationTool="geosmc {__version__}">',
         f'  <ssd:System name={quoteattr(loop.name)} description={quoteattr(loop.description)}>',
         '    <ssd:ParameterBindings>',
         f'      <ssd:ParameterBinding type="application/x-ssp-parameter-set" source="resources/{ssv_name}"/>',
         '    </ssd:ParameterBindings>', '    <ssd:Elements>']
    for r in ROLES:
        m = loop.models[r]
        L.append(f'      <ssd:Component name="{r}" type="application/x-fmu-sharedlibrary" source="resources/{m}.fmu">')
        L.append('        <ssd:Connectors>')
        for n, c, t in loop.variables[r]:
            L.append(f'          <ssd:Connector name={quoteattr(n)} kind="{c}"><ssc:{t}/></ssd:Connector>')
        L += ['        </ssd:Connectors>', '        <ssd:ParameterBindings>',
              f'          <ssd:ParameterBinding type="application/x-ssp-parameter-set" source="resources/{loop.name}_{r}.ssv"/>',
              '        </ssd:ParameterBindings>', '      </ssd:Component>']
    L += ['    </ssd:Elements>', '    <ssd:Connections>']
    for sr, sv, dr, dv in loop.connections:
        L.append(f'      <ssd:Connection startElement="{sr}" startConnector={quoteattr(sv)} endElement="{dr}" '
                 f'endConnector={quoteattr(dv)}/>')
    L += ['    </ssd:Connections>', '  </ssd:System>',
          f'  <ssd:DefaultExperiment startTime="0.0" stopTime="{loop.t_end!r}">',
          '    <ssd:Annotations>', '      <ssc:Annotation type="com.opensimulationplatform">',
          f'        <osp:Algorithm><osp:FixedStepAlgorithm baseStepSize="{loop.h!r}"/></osp:Algorithm>',
          '      </ssc:Annotation>', '    </ssd:Annotations>', '  </ssd:DefaultExperiment>',
          '</ssd:SystemStructureDescription>']
    return "\n".join(L) + "\n"


def write_ssp(spec, fmu_dir, path) -> Path:
    """Write the .ssp of ``spec`` to ``path`` (atomically: a temporary file renamed into place)."""
    loop = loop_of(spec, fmu_dir)
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp")
    ssv = f"{loop.name}.ssv"
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("SystemStructure.ssd", ssd_text(loop, ssv))
        z.writestr(f"resources/{ssv}", ssv_text(loop))
        for r in ROLES:
            z.writestr(f"resources/{loop.name}_{r}.ssv", ssv_text(loop, r))
        for m in loop.models.values():
            z.write(Path(fmu_dir) / f"{m}.fmu", f"resources/{m}.fmu")
    tmp.replace(path)
    return path
