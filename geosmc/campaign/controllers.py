"""Campaigns over several controllers (``geosmc campaign SPEC ... --controllers a,b,c``): every sample runs with every
listed controller on the same sampled inputs (paired), one row per (sample, controller).

Names are those of ``geosmc compare`` (each kit's ``baselines``, geosmc.baselines.CONTROLLERS:
``geometric_smc``, ``mrp_pd``, ``quaternion_smc``; ``geometric_smc``, ``kanayama``, ``samson``); ``geometric`` is
accepted for ``geometric_smc``.

- ``geometric_smc`` runs exactly as a campaign without ``--controllers`` does (the spec's FMUs; the same row plus a
  ``controller`` and a ``gains`` column).
- A baseline runs as its controller FMU (SpacecraftMRPFeedback, SpacecraftQuaternionSMC, UnicycleKanayama,
  UnicycleSamson) in place of SpacecraftSMC / UnicycleSMC, with *every other* FMU parameter of the sample's run
  unchanged (reference, plant, initial state, robustness inputs, the AttitudeSensor and its noise seed): the
  controllers see bitwise the same plant. Its gains follow ``geosmc compare``'s documented matching rule
  (geosmc.baselines.gains, rule "rate") from the sample's geometric gains, the controller's model of the plant
  (``controller.J`` when the campaign disperses the plant's J: a baseline knows no more than the geometric law) and
  the spec's horizon ``run.t_end`` (the unicycle's ν̄), computed as ``geosmc.compare.make_controllers`` does.
- Each worker process loads each controller's co-simulation once and reuses it (``fmi2Reset``), as for the geometric
  law; the gains are computed once per distinct plant model and gains (a cache), not once per run.

The row's metrics are those of geosmc.campaign.running (the same function for every controller).
"""
from __future__ import annotations

import copy
import json
import math
import threading

import numpy as np

from .running import _cosim, _discard, _Timed, _View, metric_names, metrics, run_sample
from .sampling import Sample, sample

ALIASES = {"geometric": "geometric_smc"}
GAIN_RULE = "rate"


def controller_fmu_model(data: dict, name: str) -> str:
    """The controller FMU that runs controller ``name`` on the run tables ``data``: the one its kit maps the law to
    (``SystemKit.controller_fmu_of``; cached per process with the law's gains)."""
    return baseline(data, name)["fmu"]

_local = threading.local()


def resolve(kind: str, names, spec_controller: str = "geometric_smc") -> list:
    """The canonical controller names of ``names`` (a comma-separated string or a sequence) for a ``kind`` spec;
    ValueError naming ``--controllers`` for an unknown name, a duplicate, an empty list, or a spec whose controller
    is not the geometric law the baselines' gains are matched to."""
    from ..systems import kit

    allowed = tuple(kit.get(kind).baselines)
    if isinstance(names, str):
        names = [n.strip() for n in names.split(",")]
    names = [ALIASES.get(n, n) for n in names if n]
    bad = [n for n in names if n not in allowed]
    if bad or not names:
        raise ValueError(f"--controllers: {', '.join(bad) if bad else 'empty list'} not available for {kind}; "
                         f"choose from {', '.join(allowed)} (geometric = geometric_smc)")
    if len(set(names)) != len(names):
        raise ValueError(f"--controllers: a controller is listed twice in {','.join(names)}")
    if spec_controller != "geometric_smc":
        raise ValueError(f"--controllers: needs controller.kind = \"geometric_smc\" (the baselines' gains are "
                         f"matched to its gains), the spec has {spec_controller!r}")
    return names


# ---------------------------------------------------------------------------------------------------- gains
def model_data(data: dict) -> dict:
    """The spec tables as the controller knows the plant: plant.J replaced by controller.J when that is set (the
    model-mismatch campaigns) — what the baselines' gains and their FMUs' J come from."""
    from ..systems import kit

    d = copy.deepcopy(data)
    for k in kit.get(d["system"]["kind"]).model_keys:  # controller keys that are the law's model of a plant key
        if d["controller"].get(k):
            d["plant"][k] = d["controller"][k]
    return d


def _key(d: dict) -> str:
    """The inputs the gain rule and the controller FMU's parameters read: the plant model, the geometric gains and,
    for the unicycle, the reference over the spec's horizon (ν̄). Not the initial state, the robustness inputs or
    the campaign table (a sampled disturbance does not recompute the gains)."""
    from ..systems import kit as _kit

    kind = d["system"]["kind"]
    kit = _kit.get(kind)
    k = {"kind": kind, "plant": {p: d["plant"][p] for p in kit.rule_plant_keys}, "controller": d["controller"]}
    if kit.rule_reads_reference:
        k.update(reference=d["reference"], t_end=d["run"]["t_end"])
    return json.dumps(k, sort_keys=True)


def baseline(data: dict, name: str) -> dict:
    """{"fmu": model, "parameters": {FMU parameter: value}, "gains": compare's gains dict} of controller ``name``
    (a baseline, or geometric_smc for its gains) on the run tables ``data`` (cached per process on the inputs of the
    rule)."""
    cache = getattr(_local, "gains", None)
    if cache is None:
        cache = _local.gains = {}
    d = model_data(data)
    key = (name, _key(d))
    if key not in cache:
        from ..compare.fmu_backend import controller_fmu
        from ..compare.scenario import build_scenario, gains_dict, make_controllers

        sc = build_scenario(d)
        law = make_controllers(sc, [name], GAIN_RULE)[name]
        model, par = controller_fmu(law, sc)
        cache[key] = {"fmu": model, "parameters": par, "gains": gains_dict(law)}
    return cache[key]


def gains_of(data: dict, name: str) -> dict:
    """The gains of controller ``name`` on the run tables ``data`` (geosmc.compare.scenario.gains_dict, the geometric
    law's included)."""
    return baseline(data, name)["gains"]


def _json(v):
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, (np.floating, np.integer)):
        return v.item()
    raise TypeError(type(v).__name__)


def gains_json(data: dict, name: str) -> str:
    return json.dumps(gains_of(data, name), sort_keys=True, default=_json)


# --------------------------------------------------------------------------------------------- the FMU runs
def _base_parameters(view) -> tuple[dict, bool]:
    """The sample's FMU parameters {'Inst.var': value} of the spec's own loop, and whether the sensor FMU is in it
    (the kit's ``fmu_parameters``: the map its FMU runner builds for the geometric law)."""
    from ..systems import kit as _kit

    kit = _kit.get(view.kind)
    return kit.fmu_parameters(view), kit.sensor(view) is not None


def parameters(data: dict, name: str) -> tuple[dict, bool]:
    """The FMU parameters of baseline ``name``'s run on the tables ``data``: the spec's own map with the controller
    instance's parameters replaced by the baseline's."""
    from ..systems import kit as _kit

    view = _View(data)
    own = _kit.get(view.kind).controller_fmu + "."
    P, sensor = _base_parameters(view)
    b = baseline(data, name)
    P = {k: v for k, v in P.items() if not k.startswith(own)}
    P.update({f"{b['fmu']}.{k}": v for k, v in b["parameters"].items()})
    return P, sensor


def cosim(kind: str, name: str, fmu_dir: str, sensor: bool = False, model: str | None = None):
    """The open co-simulation of baseline ``name`` for this worker thread (loaded on first use, reused after): the
    spec's loop (its kit's ``cosim``) with the controller FMU ``model`` (default: the baseline kind's,
    ``geosmc.spec.baselines.fmu_of(name)``) swapped in."""
    from ..spec.baselines import fmu_of

    return _cosim(kind, fmu_dir, sensor, name=name, controller=model or fmu_of(name))


def _result(kind: str, model: str, raw):
    """The series the campaign's metrics read, from a baseline's raw co-simulation record (the kit's
    ``campaign_result``: the same definitions as its FMU runner)."""
    from ..systems import kit

    return kit.get(kind).campaign_result(raw, model)


def run_baseline(data: dict, name: str, fmu_dir: str, stride: int = 1, sim=None):
    """The co-simulation of baseline ``name`` on the run tables ``data`` (a SimulationResult with pose_error_fro,
    xi_e_norm, tau and the wheel rates, and for the unicycle x, y, x_d, y_d). ``sim``: an open co-simulation of
    ``cosim`` to reuse (default: this thread's)."""
    kind = data["system"]["kind"]
    P, sensor = parameters(data, name)
    model = controller_fmu_model(data, name)
    sim = sim or cosim(kind, name, fmu_dir, sensor, model)
    raw = sim.run(data["run"]["t_end"], data["run"]["h"], stride=stride, parameters=P)
    return _result(kind, model, raw)


# ----------------------------------------------------------------------------------------------- rows
def run_controller(spec_data: dict, s: Sample, fmu_dir: str, name: str) -> dict:
    """The row of sample ``s`` with controller ``name``: the campaign's row (running.run_sample for geometric_smc)
    plus ``controller`` and ``gains``; never raises for a failing run."""
    from .running import MAX_RECORDS, ordered

    kind = spec_data["system"]["kind"]
    if name == "geometric_smc":
        row = run_sample(spec_data, s, fmu_dir)
    else:
        row = {"sample": s.index, **s.inputs}
        n_steps = int(round(s.data["run"]["t_end"] / s.data["run"]["h"]))
        stride = max(1, -(-n_steps // (MAX_RECORDS - 1)))
        sensor = False
        try:
            _, sensor = parameters(s.data, name)
            sim = _Timed(cosim(kind, name, fmu_dir, sensor, controller_fmu_model(s.data, name)),
                         s.data["campaign"]["run_timeout"])
            res = run_baseline(s.data, name, fmu_dir, stride=stride, sim=sim)
            row.update(metrics(kind, s.data, res))
            row.update(failed=False, failure="")
        except Exception as exc:  # an FMU error, a timeout, a numerical failure: recorded, never raised
            _discard(kind, fmu_dir, sensor, name=name)
            row.update({k: math.nan for k in metric_names(kind)})
            row.update(converged=False, failed=True, failure=" ".join(f"{type(exc).__name__}: {exc}".split())[:2000])
        row["overrides"] = "\n".join(s.overrides)
        row = ordered(row, kind, s)
    return with_controller(row, name, spec_data, s)


def with_controller(row: dict, name: str, spec_data: dict, s: Sample) -> dict:
    """``row`` with the columns ``controller`` (after ``sample``) and ``gains`` (JSON, last)."""
    try:
        g = gains_json(s.data, name)
    except Exception as exc:  # the rule cannot give gains for this sample: the row says why
        g = json.dumps({"error": f"{type(exc).__name__}: {exc}"})
    out = {"sample": row["sample"], "controller": name}
    out.update((k, v) for k, v in row.items() if k != "sample")
    out["gains"] = g
    return out


def run_batch(spec_data: dict, seed: int, indices, fmu_dir: str, controllers) -> list:
    """Rows of the runs ``indices`` × ``controllers`` (sample-major: each sample's rows in the listed order)."""
    rows = []
    for i in indices:
        s = sample(spec_data, seed, i)
        rows += [run_controller(spec_data, s, fmu_dir, n) for n in controllers]
    return rows


def nominal_gains(spec_data: dict, controllers) -> dict:
    """{controller: gains} on the spec's own tables (what the manifest and the summary record)."""
    return {n: json.loads(gains_json(spec_data, n)) for n in controllers}


def __getattr__(name):
    if name == "BASELINE_FMUS":  # baseline kind -> its controller FMU model, of every kit (kept for existing callers;
        from ..spec.baselines import kinds  # a run takes the FMU of the law itself: ``controller_fmu_model``)

        return {n: b.fmu for n, b in kinds().items()}
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
