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


RATE_KEYS = (("measured_rate", "measured"), ("certified_rate", "certified"), ("bound_state_rate", "bound (state)"))


def _verdict(c) -> str:
    return f"**{c.get('verdict', '—')}**" + (f" ({c['reason']})" if c.get("reason") else "")


_SYM = {"lambda": "λ"}


def summary_markdown(cases: list, title: str = "geosmc analysis: scenario specs") -> str:
    """The page's opening: one line per case — verdict, and the measured, certified and bound rates (1/s)."""
    from .numfmt import num

    L = [f"# {title}", "", "| case | system | gains | verdict | measured (1/s) | certified (1/s) | bound, state (1/s) |",
         "|---|---|---|---|---|---|---|"]
    for c in cases:
        kind = c.get("spec", {}).get("system", {}).get("kind") or c.get("system", "—")
        g = c.get("gains") or {k: v for k, v in c.get("spec", {}).get("controller", {}).items() if k != "kind"}
        gains = ", ".join(f"{_SYM.get(k, k)} = {num(v)}" for k, v in g.items()
                          if k in ("lambda", "k_s") and isinstance(v, (int, float)))
        L.append(f"| {c.get('label', '—')} | {kind} | {gains or '—'} | **{c.get('verdict', '—')}** | "
                 + " | ".join(num(c.get(k)) for k, _ in RATE_KEYS) + " |")
    L += ["", "*measured* = −max Re λ of the linearization at the identity (or, where it has none, the fitted decay "
          "rate of local runs); *certified* = the largest α for which the Lyapunov equation of A + αI has a "
          "positive-definite solution; *bound* = the theorem's rate (state). The verdict holds when measured ≥ "
          "bound.", ""]
    return "\n".join(L)


def _scalars(d: dict) -> str:
    from .numfmt import num

    parts = []
    for k, v in d.items():
        if isinstance(v, bool) or v is None:
            parts.append(f"{k} = {v}")
        elif isinstance(v, (int, float)):
            parts.append(f"{k} = {num(v)}")
        elif isinstance(v, (list, tuple)):
            flat = [x for x in _flatten(v)]
            if all(isinstance(x, (int, float)) for x in flat) and len(flat) <= 12:
                parts.append(f"{k} = [{', '.join(num(x) for x in flat)}]")
    return ", ".join(parts) or "—"


def _flatten(v):
    for x in v:
        if isinstance(x, (list, tuple)):
            yield from _flatten(x)
        else:
            yield x


def details_markdown(cases: list) -> str:
    """Per case: gains, plant, poles (a ± bi), damping, every rate and bound, margin, the time-domain check."""
    from .numfmt import num, poles

    L = ["## Details", ""]
    for c in cases:
        spec = c.get("spec", {})
        L += [f"### {c.get('label', '—')}", ""]
        L.append(f"- verdict: {_verdict(c)}" + (f"; against the local bound: {c['verdict_local']}"
                                                  if c.get("verdict_local") else ""))
        g = c.get("gains") or {k: v for k, v in spec.get("controller", {}).items() if k != "kind"}
        L.append(f"- controller {spec.get('controller', {}).get('kind', '—')}: {_scalars(g)}")
        L.append(f"- plant: {_scalars(c.get('params') or spec.get('plant', {}))}")
        if c.get("poles"):
            L.append(f"- poles of the linearization at the identity (1/s): {poles(c['poles'])}")
        d = c.get("damping")
        if d and d.get("wn"):
            seen, pairs = set(), []
            for wn, z in zip(d["wn"], d["zeta"]):
                key = (num(wn), num(z))
                if key not in seen:
                    seen.add(key)
                    pairs.append(f"ω_n {key[0]} rad/s, ζ {key[1]}")
            L.append(f"- damping: {'; '.join(pairs)}")
        rates = [("measured", "measured_rate"), ("certified", "certified_rate"), ("bound, W", "bound_w_rate"),
                 ("bound, state", "bound_state_rate"), ("paper's bound, state", "paper_state_rate"),
                 ("local min{λ, k_s}, state", "local_state_rate"), ("margin (measured − bound)", "margin")]
        got = [f"{name} {num(c[k])}" for name, k in rates if c.get(k) is not None]
        if got:
            L.append(f"- rates (1/s): {'; '.join(got)}")
        if c.get("measured_rate_kind"):
            L.append(f"- measured rate: {c['measured_rate_kind']}")
        if c.get("y_inf") is not None:
            L.append(f"- inf y over the region: {num(c['y_inf'])}")
        td = c.get("time_domain")
        if td and td.get("fitted_rate") is not None:
            L.append(f"- time domain (reduced closed loop near the identity): fitted rate {num(td['fitted_rate'])} 1/s "
                     f"against the dominant eigenvalue's {num(c.get('measured_rate'))} 1/s")
        for name, s in (c.get("empirical_rates") or {}).items():
            L.append(f"- local runs, {name}: {s.get('n_runs', '—')} runs, rate min {num(s.get('rate_min'))}, median "
                     f"{num(s.get('rate_median'))}, max {num(s.get('rate_max'))} 1/s; max excursion "
                     f"×{num(s.get('excursion_max'))}")
        if c.get("reason"):
            L.append(f"- note: {c['reason']}")
        L.append("")
    ff = [c for c in cases if c.get("from_fmus") and "fmu_poles" in c["from_fmus"]]
    if ff:  # --from-fmus: the exported FMUs' loop (geosmc.analysis.fmu_linear)
        L += ["## The FMUs' closed loop (--from-fmus)", "",
              "| case | FMU poles (1/s) | Python poles (1/s) | max relative difference | verdict |", "|---|---|---|---|---|"]
        for c in ff:
            f = c["from_fmus"]
            L.append(f"| {c['label']} | {poles(f['fmu_poles'])} | {poles(f['python_poles'])} | "
                     f"{f['max_relative_difference']:.2e} | **{'agree' if f['agree'] else 'disagree'}** "
                     f"(≤ {f['rtol']:g}) |")
        L.append("")
    return "\n".join(L)


def spec_figures(cases: list, figures=None) -> dict:
    """name -> base64 PNG: the poles of every linearized case against its bound, the time-domain decay of the cases
    that have one, the local runs of the cases measured empirically. ``figures``: open
    ``geosmc.scenarios.figjobs.FigureWorkers`` that draw them side by side (default: drawn here, in line)."""
    from geosmc.scenarios.figjobs import InLine, by_name

    jobs = []  # (name, function of geosmc.analysis.figures, arguments): imported where the figure is drawn
    lin = [c for c in cases if c.get("poles")]
    if lin:
        jobs.append(("poles", "plot_case_poles", (lin,), {}))
    dec = [c for c in cases if "_sim" in c and c.get("time_domain") and all(
        c.get(k) is not None for k in ("bound_w_rate", "paper_w_rate", "bound_state_rate", "measured_rate"))]
    if dec:
        jobs.append(("decay", "plot_decay", (dec,),
                     {"title": "Time domain near the identity (reduced closed loop, LSODA)"}))
    for c in cases:
        if c.get("_runs") and c.get("empirical_rates"):
            jobs.append((f"local runs: {c.get('label')}", "plot_unicycle_local",
                         (c, f"{c.get('label')}: local runs near the identity (RK4, h = 1 ms)"),
                         {"show_floor": c.get("kind") != "smooth_smc"}))
    fw = InLine() if figures is None else figures
    for _, fn, args, kw in jobs:
        fw.submit(by_name, "geosmc.analysis.figures", fn, *args, **kw)
    return dict(zip((name for name, *_ in jobs), fw.wait()))


def spec_report(cases: list, figures=None) -> tuple:
    """(report.json dict, summary markdown, details markdown, figures) for spec cases; the JSON keeps the full
    report's ``systems`` shape. The markdown is the page's text: the summary, then (after the figures, on the HTML
    page) the details. ``figures``: open figure workers (``spec_figures``)."""
    from .jsonable import to_jsonable as _clean

    from geosmc.systems import kit

    systems = {k: [] for k in kit.names()}
    for c in cases:
        systems.setdefault(c["spec"]["system"]["kind"], []).append(_clean(c))
    return {"systems": systems}, summary_markdown(cases), details_markdown(cases), \
        spec_figures(cases, figures)
