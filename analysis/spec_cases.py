"""Analysis cases built from scenario specs, and the eigenvalue-bound check a user puts in their own CI.

``case_from_spec(spec)`` linearizes the spec's closed loop (its plant and gains) and returns the same case dict as
``analyze_spacecraft`` / ``analyze_unicycle`` with the resolved spec added; ``check_cases`` says which cases fail
(``verdict == "violated"`` or a measured local rate below ``min_rate``).
"""
from __future__ import annotations



def case_from_spec(spec, *, quick: bool = True, progress: bool = False) -> dict:
    """One analysis case for a resolved ``geosmc.spec.Spec``: poles, measured and bound rates, verdict — its system
    kit's ``analysis_case`` (geosmc.systems.kit; a kit without a linearization says so in ``reason``)."""
    from geosmc.spec.baselines import is_baseline
    from geosmc.spec.fields import SpecError
    from geosmc.systems import kit

    c = spec["controller"]
    if is_baseline(c["kind"]):  # the bounds are the geometric laws' (Thm 3.3 / 4.2), not a baseline's
        raise SpecError(f"controller.kind: the report analyses the geometric laws (geometric_smc, smooth_smc), got "
                        f"{c['kind']!r}; compare a baseline with `geosmc compare`")
    k = kit.get(spec.kind)
    case = k.analysis_case(spec, quick=quick, progress=progress)
    if case is None:  # the kit leaves it to the default for its kind of system
        from .generic_linear import default_case

        case = default_case(k, spec)
    case.setdefault("label", spec.name)
    case.setdefault("measured_rate", None)
    case.setdefault("bound_state_rate", None)
    case["spec"] = spec.to_dict()
    return case


def check_cases(cases: list, min_rate: float | None = None) -> list:
    """The failures, one line each: a violated verdict, or a measured local rate (1/s) below ``min_rate``."""
    fails = []
    for c in cases:
        name = c.get("label") or c["spec"]["name"]
        if c.get("verdict") == "unstable":
            fails.append(f"{name}: verdict unstable (a pole of the linearization at the identity has Re ≥ 0)")
        if c.get("verdict") == "violated":
            fails.append(f"{name}: verdict violated (measured rate {c['measured_rate']:.6g} 1/s < bound "
                         f"{c['bound_state_rate']:.6g} 1/s)")
        rate = c.get("measured_rate")
        if min_rate is not None and rate is None:
            fails.append(f"{name}: no measured local rate to hold to --min-rate {min_rate:g} 1/s (verdict "
                         f"{c.get('verdict')}" + (f": {c['reason']}" if c.get("reason") else "") + ")")
        elif min_rate is not None and not rate >= min_rate:
            fails.append(f"{name}: measured local rate {format(rate, '.6g')} 1/s < --min-rate {min_rate:g} 1/s")
    return fails


def spec_report(cases: list) -> tuple:
    """(report.json dict, markdown) for spec cases; the JSON keeps the full report's ``systems`` shape."""
    from .jsonable import to_jsonable as _clean

    from geosmc.systems import kit

    systems = {k: [] for k in kit.names()}
    for c in cases:
        systems.setdefault(c["spec"]["system"]["kind"], []).append(_clean(c))
    L = ["# geosmc analysis: scenario specs", "",
         "| case | system | gains | measured rate (1/s) | bound (1/s) | verdict |", "|---|---|---|---|---|---|"]
    for c in cases:
        kind = c["spec"]["system"]["kind"]
        g = {k: v for k, v in c["spec"]["controller"].items() if k != "kind" and not isinstance(v, list)}
        bound = c.get("bound_state_rate")
        rate = c.get("measured_rate")
        verdict = f"**{c['verdict']}**" + (f" ({c['reason']})" if c.get("reason") else "")
        L.append(f"| {c['label']} | {kind} | {', '.join(f'{k} = {v:g}' for k, v in g.items())} | "
                 f"{'—' if rate is None else format(rate, '.6g')} | {'—' if bound is None else format(bound, '.6g')} | "
                 f"{verdict} |")
    ff = [c for c in cases if c.get("from_fmus") and "fmu_poles" in c["from_fmus"]]
    if ff:  # --from-fmus: the exported FMUs' loop (geosmc.analysis.fmu_linear)
        L += ["", "## The FMUs' closed loop (--from-fmus)", "",
              "| case | FMU poles (1/s) | Python poles (1/s) | max relative difference | verdict |", "|---|---|---|---|---|"]
        for c in ff:
            f = c["from_fmus"]
            fp = ", ".join(f"{a:.6g}" + (f" ± {abs(b):.4g}i" if b else "") for a, b in f["fmu_poles"] if b >= 0)
            pp = ", ".join(f"{a:.6g}" + (f" ± {abs(b):.4g}i" if b else "") for a, b in f["python_poles"] if b >= 0)
            L.append(f"| {c['label']} | {fp} | {pp} | {f['max_relative_difference']:.2e} | "
                     f"**{'agree' if f['agree'] else 'disagree'}** (≤ {f['rtol']:g}) |")
    return {"systems": systems}, "\n".join(L) + "\n"
