"""Analysis cases built from scenario specs, and the eigenvalue-bound check a user puts in their own CI.

``case_from_spec(spec)`` linearizes the spec's closed loop (its plant and gains) and returns the same case dict as
``analyze_spacecraft`` / ``analyze_unicycle`` with the resolved spec added; ``check_cases`` says which cases fail
(``verdict == "violated"`` or a measured local rate below ``min_rate``).
"""
from __future__ import annotations

import numpy as np

from .cases import analyze_spacecraft, analyze_unicycle


def case_from_spec(spec, *, quick: bool = True, progress: bool = False) -> dict:
    """One analysis case for a resolved ``geosmc.spec.Spec``: poles, measured and bound rates, verdict."""
    c = spec["controller"]
    p = spec["plant"]
    from geosmc.spec.baselines import is_baseline
    from geosmc.spec.fields import SpecError

    if is_baseline(c["kind"]):  # the bounds are the geometric laws' (Thm 3.3 / 4.2), not a baseline's
        raise SpecError(f"controller.kind: the report analyses the geometric laws (geometric_smc, smooth_smc), got "
                        f"{c['kind']!r}; compare a baseline with `geosmc compare`")
    if spec.kind == "unicycle":  # the physical parameters only (not tau_max, the sensor noise)
        from geosmc.spec.unicycle import plant_parameters

        p = plant_parameters(spec)
    if spec.kind == "spacecraft":
        case = analyze_spacecraft(np.asarray(p["J"]), np.asarray(p["Js"]), lambda_=c["lambda"], k_s=c["k_s"],
                                  label=spec.name)
    else:
        if c.get("kind") == "smooth_smc":  # geosmc.kinematic.SE2SmoothController (README, "A smooth unicycle controller")
            from geosmc.spec.unicycle import SMOOTH_ARGS  # spec key (smooth_k_1, ...) -> the class's argument (k_1, ...)

            gains = {"lambda": c["lambda"], "k_s": c["k_s"], **{arg: c[key] for key, arg in SMOOTH_ARGS.items()}}
            case = analyze_unicycle(dict(p), gains, quick=quick, progress=progress, kind="smooth_smc")
        else:
            gains = {k: c[k] for k in ("lambda", "k_s", "k_b", "k_1", "k_2")}
            case = analyze_unicycle(dict(p), gains, quick=quick, progress=progress)
        case["label"] = spec.name
    case["spec"] = spec.to_dict()
    return case


def check_cases(cases: list, min_rate: float | None = None) -> list:
    """The failures, one line each: a violated verdict, or a measured local rate (1/s) below ``min_rate``."""
    fails = []
    for c in cases:
        name = c.get("label") or c["spec"]["name"]
        if c.get("verdict") == "violated":
            fails.append(f"{name}: verdict violated (measured rate {c['measured_rate']:.6g} 1/s < bound "
                         f"{c['bound_state_rate']:.6g} 1/s)")
        rate = c.get("measured_rate")
        if min_rate is not None and (rate is None or not rate >= min_rate):
            fails.append(f"{name}: measured local rate {rate if rate is None else format(rate, '.6g')} 1/s "
                         f"< --min-rate {min_rate:g} 1/s")
    return fails


def spec_report(cases: list) -> tuple:
    """(report.json dict, markdown) for spec cases; the JSON keeps the full report's ``systems`` shape."""
    from .jsonable import to_jsonable as _clean

    systems = {"spacecraft": [], "unicycle": []}
    for c in cases:
        systems[c["spec"]["system"]["kind"]].append(_clean(c))
    L = ["# geosmc analysis: scenario specs", "",
         "| case | system | gains | measured rate (1/s) | bound (1/s) | verdict |", "|---|---|---|---|---|---|"]
    for c in cases:
        kind = c["spec"]["system"]["kind"]
        g = {k: v for k, v in c["spec"]["controller"].items() if k != "kind" and not isinstance(v, list)}
        bound = c.get("bound_state_rate")
        L.append(f"| {c['label']} | {kind} | {', '.join(f'{k} = {v:g}' for k, v in g.items())} | "
                 f"{c['measured_rate']:.6g} | {'—' if bound is None else format(bound, '.6g')} | "
                 f"**{c['verdict']}** |")
    return {"systems": systems}, "\n".join(L) + "\n"
