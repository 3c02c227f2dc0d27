#!/usr/bin/env python3
"""Generate modelDescription.xml and the C header vr.h from ONE declaration.

Each model folder fmu_src/<Model>/ holds variables.json -- the single source of
truth for the model's variables. From it this script writes

  <out>/<Model>/modelDescription.xml   (FMI 2.0, CS + ME in one binary)
  <out>/<Model>/fmi3/modelDescription.xml, buildDescription.xml
                                       (FMI 3.0, CS + ME; arrays as array
                                        variables with <Dimension>, vr 0 = time)
  <out>/<Model>/vr.h                   (value references, start values, names,
                                        causalities, state/derivative tables)

so the XML and the C code cannot disagree.

variables.json format::

  {
    "name": "Spacecraft3RW", "description": "...",
    "stopTime": 10.0, "stepSize": 0.01,
    "variables": [
      {"name": "tau", "shape": [3], "causality": "input", "start": 0.0,
       "unit": "N.m", "description": "..."},
      {"name": "p", "shape": [3], "causality": "output", "state": true},
      {"name": "mode", "type": "Integer", "causality": "parameter", "start": 1},
      ...
    ]
  }

* shape [n] -> names v[1]..v[n]; shape [n,m] -> v[1,1]..v[n,m] (row-major).
* "start" is a scalar (broadcast) or a flat row-major list.
* "state": true -> a continuous state; the generator adds der(v[i]) locals
  (unit: the state's unit per second, DERIVATIVE_UNIT).
* "unit" must be one of UNITS (written with its <BaseUnit>: SI exponents);
  "displayUnit" one of DISPLAY_UNITS of that unit (deg, deg/s, rpm).
* "discrete": true -> a discrete state of a sampled-data controller (variability
  "discrete", start value at instantiation / reset): not computed by
  model_evaluate but advanced once per co-simulation step by model_sample()
  (vr.h: N_DISCRETE, DISCRETE_VR); give it "depends": [] (it depends on no
  current input).
* Dependencies (ModelStructure, both FMI versions) come from one declaration
  per unknown: "depends" of an output, "der_depends" of a state (for its
  derivative) list every known the value is computed from -- inputs, states
  and parameters -- as tokens "name" (every element), "name[i]" / "name[i,j]"
  with i, j the unknown's own indices, "~i" every index but the unknown's own,
  ":" every index, or a literal 1-based index (e.g. "R[i,:]": row i of R);
  or {"1": [...], "2": [...]}: a list per element of the unknown (row-major).
  A state lists in "init" the parameters its initial value is computed from.
  <Outputs> and <Derivatives> keep the inputs and continuous states of the
  declaration; <InitialUnknowns> (outputs, states and derivatives with
  initial="calculated") depend on its inputs and parameters, with every state
  replaced by its "init" list, unless "init_depends" (outputs) or
  "der_init_depends" (derivatives) gives that list itself (where the initial
  value cancels a dependency, e.g. Omega(0) = Omega0 whatever J).  Without a
  declaration: outputs depend on all states (models with states) or on all
  inputs (without), derivatives on states and inputs.  dependenciesKind is
  "dependent" throughout (correct for any dependency).
* Parameters are causality="parameter", variability="fixed", initial="exact".
* Outputs / states / derivatives without start are initial="calculated".
"""
import argparse
import hashlib
import json
import math
import os
import sys
import threading
from xml.sax.saxutils import quoteattr

# Every unit a variable may have: its SI base-unit exponents (<BaseUnit>, factor 1, offset 0: all SI coherent)
UNITS = {
    "1/s": {"s": -1},
    "J": {"kg": 1, "m": 2, "s": -2},
    "N.m": {"kg": 1, "m": 2, "s": -2},
    "N.m.s": {"kg": 1, "m": 2, "s": -1},
    "kg": {"kg": 1},
    "kg.m2": {"kg": 1, "m": 2},
    "m": {"m": 1},
    "m/s": {"m": 1, "s": -1},
    "m/s2": {"m": 1, "s": -2},
    "rad": {"rad": 1},
    "rad/s": {"rad": 1, "s": -1},
    "rad/s2": {"rad": 1, "s": -2},
    "s": {"s": 1},
}
BASE_ORDER = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")
# display units ("displayUnit" in variables.json): value in the display unit = factor * value in the unit
DISPLAY_UNITS = {
    "deg": ("rad", 180.0 / math.pi),
    "deg/s": ("rad/s", 180.0 / math.pi),
    "rpm": ("rad/s", 30.0 / math.pi),
}
# the unit of der(x) from the unit of x (a state without unit: 1/s)
DERIVATIVE_UNIT = {None: "1/s", "m": "m/s", "m/s": "m/s2", "rad": "rad/s", "rad/s": "rad/s2", "N.m.s": "N.m"}


def check_units(scalars):
    for s in scalars:
        if s.unit is not None and s.unit not in UNITS:
            raise ValueError(f"{s.name}: unit {s.unit!r} is not in generate.UNITS")
        if s.display_unit is not None:
            if s.display_unit not in DISPLAY_UNITS or DISPLAY_UNITS[s.display_unit][0] != s.unit:
                raise ValueError(f"{s.name}: display unit {s.display_unit!r} does not belong to unit {s.unit!r}")


def unit_definitions(scalars, indent):
    """<UnitDefinitions> lines: every unit used, with its <BaseUnit> and the display units the variables use."""
    used = sorted({s.unit for s in scalars if s.unit})
    if not used:
        return []
    L = [f"{indent}<UnitDefinitions>"]
    for u in used:
        base = " ".join(f'{k}="{UNITS[u][k]}"' for k in BASE_ORDER if k in UNITS[u])
        disp = sorted({s.display_unit for s in scalars if s.unit == u and s.display_unit})
        L.append(f"{indent}  <Unit name={quoteattr(u)}>")
        L.append(f"{indent}    <BaseUnit {base}/>")
        L += [f'{indent}    <DisplayUnit name={quoteattr(d)} factor="{fmt_real(DISPLAY_UNITS[d][1])}"/>' for d in disp]
        L.append(f"{indent}  </Unit>")
    L.append(f"{indent}</UnitDefinitions>")
    return L


def expand(var):
    shape = var.get("shape", [])
    base = var["name"]
    if not shape:
        return [(base, base, ())]
    out = []
    if len(shape) == 1:
        for i in range(shape[0]):
            out.append((f"{base}[{i + 1}]", f"{base}_{i + 1}", (i,)))
    elif len(shape) == 2:
        for i in range(shape[0]):
            for j in range(shape[1]):
                out.append((f"{base}[{i + 1},{j + 1}]", f"{base}_{i + 1}_{j + 1}", (i, j)))
    else:
        raise ValueError("only 1-D and 2-D arrays are supported")
    return out


def fmt_real(x):
    if isinstance(x, bool):
        raise ValueError("boolean start for Real")
    x = float(x)
    if not math.isfinite(x):
        raise ValueError("non-finite start value")
    r = repr(x)
    return r


def c_real(x):
    r = fmt_real(x)
    if "e" not in r and "." not in r and "inf" not in r:
        r += ".0"
    return r


class Scalar:
    def __init__(self, **kw):
        self.__dict__.update(kw)


def build(decl):
    scalars = []  # in ModelVariables order
    real_vr = 0
    int_vr = 0
    states = []
    for var in decl["variables"]:
        typ = var.get("type", "Real")
        caus = var["causality"]
        elems = expand(var)
        start = var.get("start")
        if start is not None and not isinstance(start, list):
            start = [start] * len(elems)
        if start is not None and len(start) != len(elems):
            raise ValueError(f"{var['name']}: start has wrong length")
        for k, (name, cname, idx) in enumerate(elems):
            s = Scalar(name=name, cname=cname, base=var["name"], type=typ, flat=k,
                       causality=caus, unit=var.get("unit"), display_unit=var.get("displayUnit"),
                       description=var.get("description", ""),
                       start=None if start is None else start[k],
                       state=bool(var.get("state")), discrete=bool(var.get("discrete")),
                       depends=var.get("depends"), idx=idx,
                       init=var.get("init"), init_depends=var.get("init_depends"),
                       der_init_depends=var.get("der_init_depends"),
                       min=var.get("min"), max=var.get("max"),
                       derivative_of=None, der_depends=var.get("der_depends"))
            if typ == "Real":
                s.vr = real_vr
                real_vr += 1
            elif typ == "Integer":
                s.vr = int_vr
                int_vr += 1
            else:
                raise ValueError("unsupported type " + typ)
            if s.discrete and (s.state or s.start is None or caus not in ("output", "local") or typ != "Real"):
                raise ValueError(f"{var['name']}: a discrete state is a Real output or local with a start value")
            scalars.append(s)
            if s.state:
                states.append(s)
    # derivatives
    ders = []
    for st in states:
        d = Scalar(name=f"der({st.name})", cname=f"der_{st.cname}", base=f"der({st.base})",
                   type="Real", causality="local", unit=DERIVATIVE_UNIT[st.unit], display_unit=None,
                   description=f"derivative of {st.name}", start=None, state=False, discrete=False,
                   min=None, max=None, idx=st.idx, flat=st.flat, init=None, init_depends=st.der_init_depends,
                   der_init_depends=None, depends=st.der_depends, derivative_of=st)
        d.vr = real_vr
        real_vr += 1
        ders.append(d)
    scalars.extend(ders)
    for k, s in enumerate(scalars):
        s.index = k + 1  # 1-based ModelVariables index
    return scalars, states, ders, real_vr, int_vr


def variability(s):
    if s.causality == "parameter":
        return "fixed"
    if s.type == "Integer" or s.discrete:
        return "discrete"
    return "continuous"


def initial(s):
    if s.causality == "parameter":
        return "exact"
    if s.causality == "input":
        return None
    if s.start is None:
        return "calculated"
    return "exact"


def match_token(tok, s, scalars):
    """The scalars a dependency token of unknown s names (see the module docstring)."""
    if "[" not in tok:
        out = [x for x in scalars if x.base == tok and x.derivative_of is None]
        if not out:
            raise ValueError(f"{s.name}: dependency {tok!r} is not a variable")
        return out
    base, spec = tok[:-1].split("[", 1)
    parts = [p.strip() for p in spec.split(",")]
    own = {"i": 0, "j": 1}
    out = []
    for x in scalars:
        if x.base != base or x.derivative_of is not None or len(x.idx) != len(parts):
            continue
        ok = True
        for k, p in enumerate(parts):
            if p == ":":
                continue
            if p.lstrip("~") in own:
                if own[p.lstrip("~")] >= len(s.idx):
                    raise ValueError(f"{s.name}: dependency {tok!r} uses an index the unknown does not have")
                same = x.idx[k] == s.idx[own[p.lstrip("~")]]
                ok &= (not same) if p.startswith("~") else same
            else:
                ok &= x.idx[k] == int(p) - 1
        if ok:
            out.append(x)
    if not out and not any(p.startswith("~") for p in parts):
        raise ValueError(f"{s.name}: dependency {tok!r} names no element")
    return out


def declared(s, scalars):
    """Every known (input, state, parameter) of unknown s's declaration, or None without a declaration."""
    if s.depends is None:
        return None
    toks = s.depends
    if isinstance(toks, dict):   # per element of the unknown: {"1": [...], "2": [...]} (1-based, row-major)
        toks = toks[str(s.flat + 1)]
    out = []
    for tok in toks:
        for x in match_token(tok, s, scalars):
            if x not in out:
                out.append(x)
    return out


def deps_for(s, scalars, states, inputs):
    """<Outputs> / <Derivatives>: the inputs and continuous states s depends on."""
    d = declared(s, scalars)
    if d is not None:
        return sorted([x for x in d if x.causality == "input" or x.state], key=lambda x: x.index)
    if s.derivative_of is not None:
        return states + inputs
    # outputs
    return states if states else inputs


def init_deps_for(s, scalars):
    """<InitialUnknowns>: the inputs and parameters s depends on in Initialization Mode (states replaced by the
    parameters they start from), or None (= depends on everything) without a declaration."""
    if s.init_depends is not None:
        toks = s.init_depends
    elif s.state and s.derivative_of is None:
        if s.init is None:
            return None
        toks = s.init
    else:
        d = declared(s, scalars)
        if d is None:
            return None
        out = []
        for x in d:
            if x.state:
                if x.init is None:
                    return None
                for y in [z for t in x.init for z in match_token(t, x, scalars)]:
                    if y not in out:
                        out.append(y)
            elif x.causality in ("input", "parameter") and x not in out:
                out.append(x)
        return sorted(out, key=lambda x: x.index)
    out = []
    for t in toks:
        for y in match_token(t, s, scalars):
            if y not in out:
                out.append(y)
    return sorted(out, key=lambda x: x.index)


def write_xml(decl, scalars, states, ders, guid, sources):
    name = decl["name"]
    inputs = [s for s in scalars if s.causality == "input"]
    L = []
    L.append('<?xml version="1.0" encoding="UTF-8"?>')
    L.append('<fmiModelDescription fmiVersion="2.0" modelName=%s guid=%s description=%s '
             'generationTool="geosmc fmu_src/tools/generate.py" variableNamingConvention="structured" '
             'numberOfEventIndicators="0">'
             % (quoteattr(name), quoteattr(guid), quoteattr(decl.get("description", ""))))
    src = "".join(f'\n      <File name="{f}"/>' for f in sources)
    for kind, extra in (("ModelExchange", ' completedIntegratorStepNotNeeded="true"'),
                        ("CoSimulation", ' canHandleVariableCommunicationStepSize="true"')):
        L.append(f'  <{kind} modelIdentifier="{name}" canNotUseMemoryManagementFunctions="false"'
                 f'{extra} canGetAndSetFMUstate="true" canSerializeFMUstate="true">')
        L.append(f'    <SourceFiles>{src}\n    </SourceFiles>')
        L.append(f'  </{kind}>')
    L += unit_definitions(scalars, "  ")
    L.append('  <LogCategories>')
    L.append('    <Category name="logStatusError" description="errors (bad input, bad parameters, call sequence)"/>')
    L.append('    <Category name="logStatusWarning" description="warnings"/>')
    L.append('    <Category name="logEvents" description="informational messages"/>')
    L.append('  </LogCategories>')
    L.append('  <DefaultExperiment startTime="0" stopTime="%s" stepSize="%s"/>'
             % (decl.get("stopTime", 10.0), decl.get("stepSize", 0.01)))
    L.append('  <ModelVariables>')
    for s in scalars:
        attrs = f'name={quoteattr(s.name)} valueReference="{s.vr}" causality="{s.causality}" variability="{variability(s)}"'
        ini = initial(s)
        if ini:
            attrs += f' initial="{ini}"'
        if s.description:
            attrs += f' description={quoteattr(s.description)}'
        inner = []
        if s.type == "Real":
            if s.unit:
                inner.append(f'unit={quoteattr(s.unit)}')
            if s.display_unit:
                inner.append(f'displayUnit={quoteattr(s.display_unit)}')
            if s.derivative_of is not None:
                inner.append(f'derivative="{s.derivative_of.index}"')
            if s.min is not None:
                inner.append(f'min="{fmt_real(s.min)}"')
            if s.max is not None:
                inner.append(f'max="{fmt_real(s.max)}"')
            if s.start is not None:
                inner.append(f'start="{fmt_real(s.start)}"')
        else:
            if s.min is not None:
                inner.append(f'min="{int(s.min)}"')
            if s.max is not None:
                inner.append(f'max="{int(s.max)}"')
            if s.start is not None:
                inner.append(f'start="{int(s.start)}"')
        L.append(f'    <!-- index {s.index} -->')
        L.append(f'    <ScalarVariable {attrs}>')
        L.append(f'      <{s.type} {" ".join(inner)}/>')
        L.append('    </ScalarVariable>')
    L.append('  </ModelVariables>')
    L.append('  <ModelStructure>')

    def unknown(s, with_deps=True):
        d = deps_for(s, scalars, states, inputs) if with_deps else init_deps_for(s, scalars)
        if d is None:
            return f'      <Unknown index="{s.index}"/>'
        if not d:
            return f'      <Unknown index="{s.index}" dependencies="" dependenciesKind=""/>'
        dl = " ".join(str(x.index) for x in d)
        kinds = " ".join("dependent" for _ in d)
        return f'      <Unknown index="{s.index}" dependencies="{dl}" dependenciesKind="{kinds}"/>'

    outs = [s for s in scalars if s.causality == "output"]
    if outs:
        L.append('    <Outputs>')
        L += [unknown(s) for s in outs]
        L.append('    </Outputs>')
    if ders:
        L.append('    <Derivatives>')
        L += [unknown(s) for s in ders]
        L.append('    </Derivatives>')
    init = []
    for s in scalars:
        if (s.causality == "output" or s.state or s.derivative_of is not None) and initial(s) == "calculated":
            init.append(s)
    init.sort(key=lambda s: s.index)
    if init:
        L.append('    <InitialUnknowns>')
        L += [unknown(s, with_deps=False) for s in init]
        L.append('    </InitialUnknowns>')
    L.append('  </ModelStructure>')
    L.append('</fmiModelDescription>')
    return "\n".join(L) + "\n"


def group_bases(scalars):
    """[(base name, [scalars])] in ModelVariables order (one FMI 3.0 variable per base)."""
    out, idx = [], {}
    for s in scalars:
        if s.base not in idx:
            idx[s.base] = len(out)
            out.append((s.base, []))
        out[idx[s.base]][1].append(s)
    return out


def fmi3_table(decl, scalars):
    """FMI 3.0 variables: vr 0 = time, then one per (array) variable; rows (vr, base, scalars, shape)."""
    shapes = {v["name"]: v.get("shape", []) for v in decl["variables"]}
    rows = [(0, "time", [], [])]
    for k, (base, sc) in enumerate(group_bases(scalars)):
        shape = shapes.get(base)
        if shape is None:  # der(x): the shape of x
            shape = shapes[sc[0].derivative_of.base]
        rows.append((k + 1, base, sc, shape))
    return rows


def write_xml3(decl, scalars, states, ders, token):
    name = decl["name"]
    inputs = [s for s in scalars if s.causality == "input"]
    rows = fmi3_table(decl, scalars)
    vr_of = {base: vr for vr, base, _, _ in rows}
    L = ['<?xml version="1.0" encoding="UTF-8"?>']
    L.append('<fmiModelDescription fmiVersion="3.0" modelName=%s instantiationToken=%s description=%s '
             'generationTool="geosmc fmu_src/tools/generate.py" variableNamingConvention="structured">'
             % (quoteattr(name), quoteattr(token), quoteattr(decl.get("description", ""))))
    L.append(f'  <ModelExchange modelIdentifier="{name}" needsCompletedIntegratorStep="false" '
             f'canGetAndSetFMUState="true" canSerializeFMUState="true"/>')
    # Event Mode is implemented (fmi3EnterEventMode, fmi3UpdateDiscreteStates, fmi3EnterStepMode; the models have
    # no events, so doStep never asks for it)
    L.append(f'  <CoSimulation modelIdentifier="{name}" canHandleVariableCommunicationStepSize="true" '
             f'hasEventMode="true" canGetAndSetFMUState="true" canSerializeFMUState="true"/>')
    L += unit_definitions(scalars, "  ")
    L.append('  <LogCategories>')
    L.append('    <Category name="logStatusError" description="errors (bad input, bad parameters, call sequence)"/>')
    L.append('    <Category name="logStatusWarning" description="warnings"/>')
    L.append('    <Category name="logEvents" description="informational messages"/>')
    L.append('  </LogCategories>')
    L.append('  <DefaultExperiment startTime="0" stopTime="%s" stepSize="%s"/>'
             % (decl.get("stopTime", 10.0), decl.get("stepSize", 0.01)))
    L.append('  <ModelVariables>')
    L.append('    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" '
             'description="simulation time"/>')
    for vr, base, sc, shape in rows[1:]:
        s0 = sc[0]
        typ = "Float64" if s0.type == "Real" else "Int32"
        attrs = f'name={quoteattr(base)} valueReference="{vr}" causality="{s0.causality}" variability="{variability(s0)}"'
        ini = initial(s0)
        if ini:
            attrs += f' initial="{ini}"'
        desc = s0.description if s0.derivative_of is None else f"derivative of {s0.derivative_of.base}"
        if desc:
            attrs += f' description={quoteattr(desc)}'
        if typ == "Float64":
            if s0.unit:
                attrs += f' unit={quoteattr(s0.unit)}'
            if s0.display_unit:
                attrs += f' displayUnit={quoteattr(s0.display_unit)}'
            if s0.derivative_of is not None:
                attrs += f' derivative="{vr_of[s0.derivative_of.base]}"'
            if s0.min is not None:
                attrs += f' min="{fmt_real(s0.min)}"'
            if s0.max is not None:
                attrs += f' max="{fmt_real(s0.max)}"'
            if s0.start is not None:
                attrs += ' start="%s"' % " ".join(fmt_real(x.start) for x in sc)
        else:
            if s0.min is not None:
                attrs += f' min="{int(s0.min)}"'
            if s0.max is not None:
                attrs += f' max="{int(s0.max)}"'
            if s0.start is not None:
                attrs += ' start="%s"' % " ".join(str(int(x.start)) for x in sc)
        if shape:
            L.append(f'    <{typ} {attrs}>')
            L += [f'      <Dimension start="{n}"/>' for n in shape]
            L.append(f'    </{typ}>')
        else:
            L.append(f'    <{typ} {attrs}/>')
    L.append('  </ModelVariables>')
    L.append('  <ModelStructure>')

    def deps(s, with_deps):
        out = []
        found = deps_for(s, scalars, states, inputs) if with_deps else init_deps_for(s, scalars)
        if found is None:
            return None
        for x in found:
            if vr_of[x.base] not in out:
                out.append(vr_of[x.base])
        return out

    def unknown(tag, base, sc, with_deps=True):
        d = []
        for s in sc:
            ds = deps(s, with_deps)
            if ds is None:
                return f'    <{tag} valueReference="{vr_of[base]}"/>'
            for v in ds:
                if v not in d:
                    d.append(v)
        d.sort()
        if not d:
            return f'    <{tag} valueReference="{vr_of[base]}" dependencies="" dependenciesKind=""/>'
        return (f'    <{tag} valueReference="{vr_of[base]}" dependencies="{" ".join(map(str, d))}" '
                f'dependenciesKind="{" ".join("dependent" for _ in d)}"/>')

    for _vr, base, sc, _ in rows[1:]:
        if sc[0].causality == "output":
            L.append(unknown("Output", base, sc))
    for _vr, base, sc, _ in rows[1:]:
        if sc[0].derivative_of is not None:
            L.append(unknown("ContinuousStateDerivative", base, sc))
    for _vr, base, sc, _ in rows[1:]:
        s0 = sc[0]
        if (s0.causality == "output" or s0.state or s0.derivative_of is not None) and initial(s0) == "calculated":
            L.append(unknown("InitialUnknown", base, sc, with_deps=False))
    L.append('  </ModelStructure>')
    L.append('</fmiModelDescription>')
    return "\n".join(L) + "\n"


def write_build_description(decl, sources):
    L = ['<?xml version="1.0" encoding="UTF-8"?>', '<fmiBuildDescription fmiVersion="3.0">',
         f'  <BuildConfiguration modelIdentifier="{decl["name"]}">', '    <SourceFileSet language="C99">']
    L += [f'      <SourceFile name="{f}"/>' for f in sources]
    L += ['    </SourceFileSet>',
          # the models call sin, atan2, ceil, fmod ...: a shared library built from sources/ by a generic tool
          # only loads in a program that does not link libm itself when it is linked with -lm
          '    <Library name="m" external="true" description="the C math library of the system (libm, -lm)"/>',
          '  </BuildConfiguration>', '</fmiBuildDescription>']
    return "\n".join(L) + "\n"


def write_header3(decl, scalars):
    """FMI 3.0 variable table for fmi3_glue.c: one row per FMI 3.0 value reference."""
    rows = fmi3_table(decl, scalars)
    kind = {"input": "VK_INPUT", "output": "VK_OUTPUT", "parameter": "VK_PARAMETER", "local": "VK_LOCAL"}
    H = ["/* FMI 3.0 variables (value reference = row): type, first index into r[] / i[], element count */",
         f"#define N_VAR3 {len(rows)}",
         "enum { V3_TIME = 0, V3_FLOAT64 = 1, V3_INT32 = 2 };",
         "enum { VK_INDEPENDENT = 5 };"]
    typ, first, size, kinds, names = [], [], [], [], []
    for _vr, base, sc, _shape in rows:
        names.append(base)
        if not sc:
            typ.append("V3_TIME"); first.append(0); size.append(1); kinds.append("VK_INDEPENDENT")
            continue
        typ.append("V3_FLOAT64" if sc[0].type == "Real" else "V3_INT32")
        first.append(sc[0].vr)
        size.append(len(sc))
        kinds.append(kind[sc[0].causality])
        assert [x.vr for x in sc] == list(range(sc[0].vr, sc[0].vr + len(sc)))
    H.append("static const unsigned char VAR3_TYPE[N_VAR3] = {" + ", ".join(typ) + "};")
    H.append("static const unsigned VAR3_FIRST[N_VAR3] = {" + ", ".join(map(str, first)) + "};")
    H.append("static const unsigned VAR3_SIZE[N_VAR3] = {" + ", ".join(map(str, size)) + "};")
    H.append("static const unsigned char VAR3_KIND[N_VAR3] = {" + ", ".join(kinds) + "};")
    H.append("static const char *const VAR3_NAME[N_VAR3] = {" + ", ".join(f'"{n}"' for n in names) + "};")
    return "\n".join(H) + "\n"


def write_header(decl, scalars, states, ders, n_real, n_int, guid, token3):
    name = decl["name"]
    reals = [s for s in scalars if s.type == "Real"]
    ints = [s for s in scalars if s.type == "Integer"]
    kind = {"input": "VK_INPUT", "output": "VK_OUTPUT", "parameter": "VK_PARAMETER", "local": "VK_LOCAL"}
    H = []
    H.append(f"/* GENERATED by fmu_src/tools/generate.py from fmu_src/{name}/variables.json -- do not edit */")
    H.append("#ifndef GEOSMC_VR_H")
    H.append("#define GEOSMC_VR_H")
    H.append(f'#define MODEL_IDENTIFIER_STR "{name}"')
    H.append(f'#define MODEL_GUID "{guid}"')
    H.append(f'#define MODEL_TOKEN3 "{token3}"')
    H.append(f"#define N_REAL {n_real}")
    H.append(f"#define N_INTEGER {n_int}")
    H.append(f"#define N_STATES {len(states)}")
    H.append("#define N_INTEGER_ALLOC (N_INTEGER > 0 ? N_INTEGER : 1)")
    H.append("#define N_STATES_ALLOC (N_STATES > 0 ? N_STATES : 1)")
    H.append("enum { VK_INPUT = 1, VK_OUTPUT = 2, VK_PARAMETER = 3, VK_LOCAL = 4 };")
    H.append("/* Real value references (one per scalar; arrays row-major, VR_<name> = first element) */")
    seen = set()
    for s in reals:
        H.append(f"#define VR_{s.cname} {s.vr}")
        b = s.cname if s.derivative_of is None else None
        if s.base not in seen and s.derivative_of is None and s.name != s.base:
            H.append(f"#define VR_{s.base} {s.vr}")
        seen.add(s.base)
        del b
    H.append("/* Integer value references */")
    for s in ints:
        H.append(f"#define VRI_{s.cname} {s.vr}")
    H.append("static const double REAL_START[N_REAL] = {")
    H.append(",\n".join(f"    {c_real(s.start) if s.start is not None else '0.0'} /* {s.name} */" for s in reals))
    H.append("};")
    big = "1.7976931348623157e+308"
    H.append("/* ranges (min/max of variables.json; checked by the glue when a value is set) */")
    H.append("static const double REAL_MIN[N_REAL] = {")
    H.append(",\n".join(f"    {c_real(s.min) if s.min is not None else '-' + big}" for s in reals))
    H.append("};")
    H.append("static const double REAL_MAX[N_REAL] = {")
    H.append(",\n".join(f"    {c_real(s.max) if s.max is not None else big}" for s in reals))
    H.append("};")
    H.append("static const char *const REAL_NAME[N_REAL] = {")
    H.append(",\n".join(f'    "{s.name}"' for s in reals))
    H.append("};")
    H.append("static const unsigned char REAL_KIND[N_REAL] = {")
    H.append(",\n".join(f"    {kind[s.causality]}" for s in reals))
    H.append("};")
    if ints:
        H.append("static const int INTEGER_START[N_INTEGER_ALLOC] = {")
        H.append(",\n".join(f"    {int(s.start) if s.start is not None else 0} /* {s.name} */" for s in ints))
        H.append("};")
        H.append("static const char *const INTEGER_NAME[N_INTEGER_ALLOC] = {")
        H.append(",\n".join(f'    "{s.name}"' for s in ints))
        H.append("};")
        H.append("static const unsigned char INTEGER_KIND[N_INTEGER_ALLOC] = {")
        H.append(",\n".join(f"    {kind[s.causality]}" for s in ints))
        H.append("};")
    else:
        H.append("static const int INTEGER_START[1] = {0};")
        H.append('static const char *const INTEGER_NAME[1] = {""};')
        H.append("static const unsigned char INTEGER_KIND[1] = {0};")
    computed = [s for s in reals if s.causality in ("output", "local") and not s.state and not s.discrete]
    discrete = [s for s in reals if s.discrete]
    H.append("/* discrete states (advanced by model_sample once per co-simulation step) */")
    H.append(f"#define N_DISCRETE {len(discrete)}")
    H.append("static const unsigned DISCRETE_VR[N_DISCRETE > 0 ? N_DISCRETE : 1] = {"
             + (", ".join(str(s.vr) for s in discrete) or "0") + "};")
    H.append("/* values computed by model_evaluate (outputs and locals that are not states): checked for finiteness */")
    H.append(f"#define N_COMPUTED {len(computed)}")
    H.append("static const unsigned COMPUTED_VR[N_COMPUTED > 0 ? N_COMPUTED : 1] = {"
             + (", ".join(str(s.vr) for s in computed) or "0") + "};")
    if states:
        H.append("static const unsigned STATE_VR[N_STATES_ALLOC] = {" + ", ".join(str(s.vr) for s in states) + "};")
        H.append("static const unsigned DER_VR[N_STATES_ALLOC] = {" + ", ".join(str(s.vr) for s in ders) + "};")
    else:
        H.append("static const unsigned STATE_VR[1] = {0};")
        H.append("static const unsigned DER_VR[1] = {0};")
    H.append(write_header3(decl, scalars))
    H.append("#endif")
    return "\n".join(H) + "\n"


def _token(text, sources):
    h = hashlib.sha1((text + "|" + "|".join(sources)).encode()).hexdigest()
    return "{%s-%s-%s-%s-%s}" % (h[0:8], h[8:12], h[12:16], h[16:20], h[20:32])


def _write_if_changed(p, content):
    old = None
    if os.path.exists(p):
        with open(p) as f:
            old = f.read()
    if old != content:  # keep mtimes stable for incremental builds
        tmp = f"{p}.{os.getpid()}.{threading.get_ident()}.tmp"   # unique per process and thread
        with open(tmp, "w") as f:
            f.write(content)
        os.replace(tmp, p)


def generate(model_dir, out_dir, sources, sources3=None):
    """Write <out>/modelDescription.xml (FMI 2.0), <out>/fmi3/modelDescription.xml and
    <out>/fmi3/buildDescription.xml (FMI 3.0), and <out>/vr.h (both)."""
    with open(os.path.join(model_dir, "variables.json")) as f:
        text = f.read()
    decl = json.loads(text)
    scalars, states, ders, n_real, n_int = build(decl)
    check_units(scalars)
    names = [s.name for s in scalars]
    if len(set(names)) != len(names):
        raise ValueError("duplicate variable names")
    if states and not any(s.name == "h_int" for s in scalars):
        raise ValueError("models with states need the parameter h_int (CS step)")
    if any(s.name == "time" for s in scalars):
        raise ValueError("'time' is the FMI 3.0 independent variable")
    sources3 = sources3 or [("fmi3_glue.c" if f == "fmi2_glue.c" else f) for f in sources]
    guid = _token(text, sources)
    token3 = _token(text, sources3)
    os.makedirs(os.path.join(out_dir, "fmi3"), exist_ok=True)
    _write_if_changed(os.path.join(out_dir, "modelDescription.xml"), write_xml(decl, scalars, states, ders, guid, sources))
    _write_if_changed(os.path.join(out_dir, "vr.h"), write_header(decl, scalars, states, ders, n_real, n_int, guid, token3))
    _write_if_changed(os.path.join(out_dir, "fmi3", "modelDescription.xml"),
                      write_xml3(decl, scalars, states, ders, token3))
    _write_if_changed(os.path.join(out_dir, "fmi3", "buildDescription.xml"), write_build_description(decl, sources3))
    return decl["name"]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("model_dir")
    ap.add_argument("out_dir")
    ap.add_argument("--sources", nargs="*", default=[])
    a = ap.parse_args(argv)
    generate(a.model_dir, a.out_dir, a.sources)


if __name__ == "__main__":
    sys.exit(main())
