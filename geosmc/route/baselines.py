"""The baseline controllers of a scenario spec as laws: each gain the spec leaves out derived by compare's matching
rule (geosmc.baselines.gains, rule "rate"), the law's FMU parameters and what summary.json records. The spec side
(the kinds, their keys, schemas and controller FMUs) is geosmc.spec.baselines."""
from __future__ import annotations

import dataclasses

import numpy as np

from ..spec.baselines import is_baseline, kinds
from ..spec.fields import SpecError

__all__ = ["baseline_fmu", "controller_info", "controller_law", "fmu_parameters", "gains_of", "rule_law"]


def _geometric_data(spec) -> dict:
    """The spec's tables with the geometric law (its lambda, k_s; the spacecraft's J) in place of the baseline: what
    compare reads the matching rule's inputs from. As the campaigns do (geosmc.campaign.controllers.model_data),
    plant.J is the controller's model (controller.J when set): a baseline knows no more than the geometric law."""
    import copy

    d = copy.deepcopy(spec.data)
    c = d["controller"]
    geo = {"kind": "geometric_smc", "lambda": c["lambda"], "k_s": c["k_s"]}
    from ..systems import kit

    for k in kit.get(spec.kind).model_keys:  # the law's model of a plant key (the spacecraft's controller.J)
        if c.get(k):
            d["plant"][k] = c[k]
    d["controller"] = geo
    d["run"]["backend"] = "python"
    d["campaign"] = {}
    return d


def rule_law(spec):
    """The baseline of ``spec``'s controller.kind with every gain from compare's rule (geosmc.compare
    make_controllers, rule "rate"), and the compare Scenario it was tuned on."""
    from ..compare.scenario import build_scenario, make_controllers

    kind = spec["controller"]["kind"]
    sc = build_scenario(_geometric_data(spec), spec.name)
    return make_controllers(sc, [kind], "rate")[kind], sc


def controller_law(spec):
    """(law, info) of a baseline spec: the law on the controller's model of the plant with the rule's gains
    overridden by the keys the spec gives (the keys are the fields of the kit's gains dataclass, e.g. geosmc.systems.<kit>.<law>.*Gains).
    info = {"kind", "fmu", "gains" (the spec's names; plus ``tau_max``, N m, the law's clip = plant.tau_max as in
    compare, and the unicycle's inner-loop ``k_s``), "gain_source" (key -> "spec" | "rule"), "rule" (the matching
    rule's inputs: name, alpha, beta in 1/s, the unicycle's nu_bar in m/s)}."""
    kind = spec["controller"]["kind"]
    if not is_baseline(kind):
        raise SpecError(f"controller.kind: {kind!r} is not a baseline")
    law, sc = rule_law(spec)
    c = spec["controller"]
    keys = kinds()[kind].gain_keys
    given = {k: c[k] for k in keys if c.get(k) is not None}
    rule = {"name": "rate", "alpha": float(law.gains.rates[0]), "beta": float(law.gains.rates[1])}
    from ..systems import kit

    nu = kit.get(spec.kind).linearization_speed(sc)  # the unicycle's ν̄: the reference's RMS speed (m/s)
    if nu:
        rule["nu_bar"] = nu
    if given:
        upd = {k: (np.asarray(v, float) if isinstance(v, list) else v) for k, v in given.items()}
        try:
            law.gains = dataclasses.replace(law.gains, **upd)
        except ValueError as exc:
            raise SpecError(f"controller: {exc}") from None
    info = {"kind": kind, "fmu": kinds()[kind].fmu, "gains": gains_of(kind, law),
            "gain_source": {k: ("spec" if k in given else "rule") for k in keys}, "rule": rule}
    return law, info


def controller_info(spec) -> dict:
    """What summary.json records of the controller: {"kind", "fmu", "gains", "gain_source"} (a baseline: also
    "rule", see controller_law; the geometric kinds' gains are the spec's keys, all "spec")."""
    kind = spec["controller"]["kind"]
    if is_baseline(kind):
        return controller_law(spec)[1]
    gains = {k: v for k, v in spec["controller"].items() if k != "kind" and v is not None}
    return {"kind": kind, "fmu": _own_fmu(spec.kind), "gains": gains, "gain_source": {k: "spec" for k in gains}}


def _own_fmu(system: str):
    """The controller FMU of a system's own (geometric) controller kinds: its kit's ``controller_fmu``."""
    from ..systems import kit

    return kit.get(system).controller_fmu


def __getattr__(name):
    if name == "OWN_FMU":  # system -> its own controller FMU, from the registry (kept for existing callers)
        from ..systems import kit

        return {k.name: k.controller_fmu for k in kit.kits() if k.controller_fmu}
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def gains_of(kind: str, law) -> dict:
    """The law's gains under the spec's (= the FMU's) names, plain numbers and lists (JSON)."""
    g = law.gains
    b = kinds()[kind]
    out = {}
    for k in b.gain_keys:
        v = getattr(g, k)
        out[k] = np.asarray(v, float).tolist() if np.ndim(v) else float(v)
    for k, attr in b.renamed_gains.items():  # (a unicycle baseline's inner-loop k_s: its gains' k_s_inner)
        out[k] = float(getattr(g, attr))
    out["tau_max"] = float(g.tau_max)
    return out


def fmu_parameters(spec, law) -> tuple[str, dict]:
    """(controller FMU, its parameters) of the baseline ``law``: its kit's ``controller_fmu_of``, the map compare's
    FMU backend and the campaigns use."""
    from ..systems import kit

    return kit.get(spec.kind).controller_fmu_of(law)


def baseline_fmu(spec) -> tuple[str, dict]:
    """(controller FMU, its parameters) of the baseline controller.kind of ``spec``: the law
    :func:`controller_law` builds, through its kit's ``controller_fmu_of`` (:func:`fmu_parameters`).

    Parameters
    ----------
    spec : Spec
        A spec whose controller.kind is a baseline (geosmc.spec.baselines).

    Returns
    -------
    (str, dict)
        The controller FMU's model and {parameter: value}.
    """
    return fmu_parameters(spec, controller_law(spec)[0])
