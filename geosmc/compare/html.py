"""compare.html: one self-contained page (inline base64 PNGs): the robustness inputs of the robust case, the metrics
table (one row per controller and case), gains and the matching rule, linearized poles, overlaid time histories
(nominal solid, robust dashed, one colour per controller)."""
from __future__ import annotations

import base64
import html
import io
import json
import math

import numpy as np


from ..systems import kit as _kit  # noqa: E402  (the registry: no kit is imported until one is asked for)

def _png(fig) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, bbox_inches="tight")
    return base64.b64encode(buf.getvalue()).decode("ascii")


def _positive(t, y):
    """The samples a log axis can show: exact zeros are dropped, not clamped to a floor."""
    y = np.asarray(y, float)
    keep = y > 0
    return np.asarray(t)[keep], y[keep]


# one line style per controller, and widths that decrease in drawing order: a curve drawn over an identical one
# (geometric_smc and mrp_pd coincide on the slew) leaves the wider one visible on both sides
CONTROLLER_STYLES = ("-", "--", "-.", ":", (0, (5, 1, 1, 1, 1, 1)), (0, (1, 2)))


def figure(runs: dict, kind: str, robust_runs: dict | None = None, tau_max: float = 0.0):
    """The overlaid time histories (matplotlib Figure): one colour, line style and width per controller; the robust
    case's curves in the same style, lighter; ‖τ‖ with τ_max dashed when an actuator limit is set; the shape speeds
    (the kit's ``shape_rate_series``, e.g. wheel speeds) in rad/s, or a "not recorded" note in their panel when the
    runs do not have that series."""
    from matplotlib.figure import Figure  # the object API: the user's matplotlib backend is left alone

    from ..scenarios.plots import LEGEND_PT, WHEEL_UNIT, draw_tau_max, log_axis

    fig = Figure(figsize=(11, 7))
    axs = fig.subplots(2, 2)
    names = list(dict.fromkeys(list(runs) + list(robust_runs or {})))
    n = max(len(names), 1)
    look = {c: {"color": f"C{i}", "linestyle": CONTROLLER_STYLES[i % len(CONTROLLER_STYLES)],
                "linewidth": 2.6 - 1.6 * i / max(n - 1, 1)} for i, c in enumerate(names)}
    curves = [(c, runs[c], {}, c) for c in runs]
    curves += [(c, r, {"alpha": 0.5}, f"{c} (robust)") for c, r in (robust_runs or {}).items()]
    k = _kit.get(kind)
    rate, speed = k.shape_rate_series, f"{k.shape_rate_label} speed"
    missing = []
    for c, r, extra, label in curves:
        res = r["result"]
        t = res.t
        kw = dict(look[c], label=label, **extra)
        axs[0, 0].semilogy(*_positive(t, res["pose_error_fro"]), **kw)
        axs[0, 1].semilogy(*_positive(t, res["xi_e_norm"]), **kw)
        axs[1, 0].semilogy(*_positive(t, res["tau_norm"]), **kw)
        if rate not in res.series:
            missing.append(label)
            continue
        wheel = np.asarray(res[rate], float).reshape(len(t), -1)
        axs[1, 1].plot(t, np.max(np.abs(wheel), axis=1), **kw)
    if missing:
        axs[1, 1].text(0.5, 0.5, f"{rate!r} (the kit's shape_rate_series) not recorded by\n" + ", ".join(missing),
                       ha="center", va="center", transform=axs[1, 1].transAxes, fontsize=LEGEND_PT)
    draw_tau_max(axs[1, 0], tau_max, log=True)
    for ax, title in zip(axs.flat, ("Frobenius ‖I − gₑ‖ (–)", "‖ξₑ‖ (1/s, m/s)", "‖τ‖ commanded (N m)",
                                    f"max |{speed}|")):
        ax.set_title(title)
        ax.set_xlabel("t (s)")
        if ax.get_yscale() == "log":
            log_axis(ax)
        ax.grid(True, which="both", alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=LEGEND_PT)
    axs[1, 1].set_ylabel(f"max |{speed}| ({WHEEL_UNIT})")
    fig.tight_layout()
    return fig


def plots(runs: dict, kind: str, robust_runs: dict | None = None, tau_max: float = 0.0) -> str:
    """``figure`` as a base64 PNG."""
    return _png(figure(runs, kind, robust_runs, tau_max))


def robustness_html(inputs: dict, kit=None) -> str:
    """The robust case's inputs as a list (or a sentence saying there is no robust case); ``kit``: the scenario's
    system kit, whose ``robustness_units`` and ``robustness_note`` label them."""
    if not inputs:
        return "<p>The spec sets no robustness input: nominal case only.</p>"
    units = dict(getattr(kit, "robustness_units", {}))
    note = getattr(kit, "robustness_note", "")
    items = []
    for k, v in inputs.items():
        if isinstance(v, dict):
            for kk, vv in v.items():
                unit = units.get(kk, "")
                items.append(f"<li><code>{html.escape(k)}.{html.escape(kk)}</code> = {html.escape(str(vv))} {unit}</li>")
        else:
            items.append(f"<li><code>{html.escape(k)}</code> = {html.escape(str(v))} {units.get(k, '')}</li>")
    return ("<p>Robust case (rows <code>case = robust</code>, dashed curves): every controller again with these "
            "inputs on — what the plant feels and the controllers do not model"
            + (f"; {html.escape(note)}" if note else "")
            + " (the metrics use the true pose error and the applied torque):</p>"
            "<ul>" + "".join(items) + "</ul>")


def _cell(v) -> str:
    if isinstance(v, float):
        return "—" if math.isnan(v) else f"{v:.4g}"
    return html.escape(str(v))


def write_html(out: dict, path) -> None:
    from ..baselines.gains import PEAK_RULE, RULE
    from .metrics import __doc__ as METRICS
    from .run import CSV_COLUMNS

    sc, rows, runs = out["scenario"], out["rows"], out["runs"]
    cols = ["controller", "case"] + [c for c in CSV_COLUMNS if c not in ("controller", "case", "gains", "linear_poles")]
    head = "".join(f"<th>{html.escape(c)}</th>" for c in cols)
    body = "".join("<tr>" + "".join(f"<td>{_cell(r[c])}</td>" for c in cols) + "</tr>" for r in rows)
    poles = "".join(f"<tr><td>{html.escape(r['controller'])}</td><td>{html.escape(r['case'])}</td>"
                    f"<td>{html.escape(r['linear_poles'])}</td></tr>" for r in rows)
    gains = "".join(f"<tr><td>{html.escape(r['controller'])}</td><td>{html.escape(r['case'])}</td>"
                    f"<td><code>{html.escape(r['gains'])}</code></td></tr>" for r in rows)
    nu = runs[rows[0]["controller"]]["linear"].get("nu", 0.0)
    lin_note = ("linearized at the identity with the reference at rest" if not nu else
                f"linearized at the identity along a straight line at ν̄ = {nu:.4g} m/s (the reference's RMS speed)")
    doc = f"""<!doctype html><html><head><meta charset="utf-8"><title>geosmc compare: {html.escape(sc.name)}</title>
<style>body{{font-family:sans-serif;max-width:1200px;margin:auto}}table{{border-collapse:collapse}}
td,th{{border:1px solid #999;padding:3px 6px;font-size:13px}}pre{{background:#f4f4f4;padding:8px;white-space:pre-wrap}}
</style></head><body>
<h1>geosmc compare — {html.escape(sc.name)} ({sc.kind})</h1>
<p>{"FMU co-simulation (geosmc.cosim)" if out.get("backend") == "fmu" else "Python sampled-data simulator"}:
h = {sc.h:g} s, plant RK4 step {sc.h_int:g} s, t_end = {sc.t_end:g} s;
actuator limits τ_max = {sc.tau_max:g} N m, {_kit.get(sc.kind).shape_rate_label} speed limit = {sc.phi_dot_max:g} rad/s (0 = off).</p>
<h2>Cases</h2>{robustness_html(out.get("robustness", {}), _kit.get(sc.kind))}
<h2>Metrics</h2><table><tr>{head}</tr>{body}</table>
<pre>{html.escape(METRICS)}</pre>
<h2>Overlaid time histories</h2><img src="data:image/png;base64,{plots(runs, sc.kind, out.get("robust_runs"),
                                                                 sc.tau_max)}">
<h2>Linearized closed-loop poles (1/s)</h2><p>{html.escape(lin_note)}, no actuator limits.</p>
<table><tr><th>controller</th><th>case</th><th>poles</th></tr>{poles}</table>
<h2>Gains</h2><table><tr><th>controller</th><th>case</th><th>gains</th></tr>{gains}</table>
<h3>Gain-matching rule used: {html.escape(out.get("gain_rule", "rate"))}</h3><pre>{html.escape(RULE + _kit.get(sc.kind).matching_rule)}</pre>
<pre>{html.escape(PEAK_RULE)}</pre>
<h2>Scenario spec</h2><pre>{html.escape(json.dumps(sc.spec, indent=1, default=str))}</pre>
</body></html>"""
    from pathlib import Path

    Path(path).write_text(doc)
