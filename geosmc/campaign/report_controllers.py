"""The report of a campaign over several controllers (``geosmc campaign ... --controllers a,b,c``): ``summary.json``
and ``campaign.html`` with, per controller,

- the converged fraction with its 95 % Wilson score interval (failed runs count as not converged);
- the distribution of each metric: quantiles min / 5 / 25 / 50 / 75 / 95 % / max (numpy's default, linear
  interpolation) over the finite values of the runs that did not fail, with the count of non-finite ones (a
  settling time is NaN when the run has not settled at t_end), box plots (whiskers at 5 and 95 %) and the ECDF of
  the settling times;
- the single-controller summary of its rows (geosmc.campaign.report.summarize_rows: by initial angle or distance,
  the worst runs with their re-run commands);

and a paired comparison: the runs of one sample share every sampled input, so per sample which controller settles
first (to 1e-3 and to 1e-6; a run that does not settle, or failed, is last), which uses the least ∫‖τ‖²dt and
peak ‖τ‖ and which ends with the least error (``first``: samples with a unique best; ``ties``; ``none``: no
controller has a value), and for each pair of controllers the number of samples where one beats the other,
``equal`` (both values, equal), ``neither`` (no value for both) and the median of the per-sample difference
(settling time) or ratio (the others) where both have a value.
"""
from __future__ import annotations

import html
import itertools
import json
import math
from pathlib import Path

import numpy as np

from .report import _fmt, _png, _py, _table, html_page, summarize_rows, wilson
from .storage import read_runs, write_atomic

QUANTILES = (("min", 0.0), ("p5", 0.05), ("p25", 0.25), ("p50", 0.5), ("p75", 0.75), ("p95", 0.95), ("max", 1.0))
METRICS = {  # column -> label (SI units)
    "t_settle_1e-3": "settling time to ‖I − g_e‖_F < 1e-3 (s)",
    "t_settle_1e-6": "settling time to 1e-6 (s)",
    "peak_tau": "peak ‖τ‖ (N m)",
    "tau_sq_integral": "∫‖τ‖²dt (N² m² s)",
    "peak_wheel_speed": "peak wheel speed (rad/s)",
    "saturation_time": "time in torque saturation (s)",
    "final_pose_error": "final ‖I − g_e‖_F",
    "final_xi_e": "final ‖ξ_e‖",
}
PAIRED = (("t_settle_1e-3", "settles first to 1e-3"), ("t_settle_1e-6", "settles first to 1e-6"),
          ("tau_sq_integral", "least ∫‖τ‖²dt"), ("peak_tau", "least peak ‖τ‖"),
          ("final_pose_error", "least final ‖I − g_e‖_F"))


def metric_labels(kind: str) -> dict:
    from ..systems import kit

    return {**METRICS, **kit.get(kind).campaign_metric_labels}


def quantiles(x) -> dict:
    """n (finite values), not_finite, the QUANTILES and the mean of the finite values of ``x``."""
    x = np.asarray(x, float)
    fin = x[np.isfinite(x)]
    out = {"n": int(fin.size), "not_finite": int(x.size - fin.size)}
    if fin.size:
        q = np.quantile(fin, [p for _, p in QUANTILES])
        out.update({k: float(v) for (k, _), v in zip(QUANTILES, q)})
        out["mean"] = float(np.mean(fin))
    return out


def _subset(cols: dict, mask) -> dict:
    return {k: v[mask] for k, v in cols.items()}


def by_sample(cols: dict, controllers, metric: str) -> tuple[np.ndarray, np.ndarray]:
    """(samples, values[sample, controller]) of ``metric`` over the samples that have a row of every controller;
    a failed run's value is NaN."""
    samples = np.unique(cols["sample"])
    idx = {int(s): j for j, s in enumerate(samples)}
    vals = np.full((samples.size, len(controllers)), np.nan)
    seen = np.zeros((samples.size, len(controllers)), bool)
    for s, c, v, f in zip(cols["sample"], cols["controller"], cols[metric], cols["failed"]):
        k = list(controllers).index(str(c))
        vals[idx[int(s)], k] = math.nan if f else v
        seen[idx[int(s)], k] = True
    full = seen.all(axis=1)
    return samples[full], vals[full]


def paired(cols: dict, controllers) -> dict:
    """Per-sample winners and pairwise comparisons (smaller is better for every metric of PAIRED; NaN = ∞)."""
    controllers = list(controllers)
    out = {}
    for metric, label in PAIRED:
        samples, v = by_sample(cols, controllers, metric)
        w = np.where(np.isfinite(v), v, np.inf)
        best = np.min(w, axis=1)
        winners = w == best[:, None]
        none = ~np.isfinite(best)
        unique = (winners.sum(axis=1) == 1) & ~none
        first = {c: int(np.sum(unique & winners[:, k])) for k, c in enumerate(controllers)}
        pairs = {}
        for (a, ca), (b, cb) in itertools.combinations(enumerate(controllers), 2):
            both = np.isfinite(v[:, a]) & np.isfinite(v[:, b])
            neither = ~np.isfinite(v[:, a]) & ~np.isfinite(v[:, b])
            p = {"n": int(samples.size), f"{ca}_better": int(np.sum(w[:, a] < w[:, b])),
                 f"{cb}_better": int(np.sum(w[:, b] < w[:, a])), "equal": int(np.sum(both & (v[:, a] == v[:, b]))),
                 "neither": int(np.sum(neither)), "both_finite": int(np.sum(both))}
            if np.any(both):
                if metric.startswith("t_settle"):
                    p[f"median_{ca}_minus_{cb}"] = float(np.median(v[both, a] - v[both, b]))
                else:
                    pos = both & (v[:, b] > 0)
                    p[f"median_{ca}_over_{cb}"] = float(np.median(v[pos, a] / v[pos, b])) if np.any(pos) else None
            pairs[f"{ca} vs {cb}"] = p
        out[metric] = {"label": label, "samples": int(samples.size), "first": first,
                       "ties": int(np.sum(~unique & ~none)), "none": int(np.sum(none)), "pairwise": pairs}
    return out


def summarize(out) -> dict:
    out = Path(out)
    manifest = json.loads((out / "campaign.json").read_text())
    cols = read_runs(out)
    kind = manifest["spec"]["system"]["kind"]
    controllers = manifest["controllers"]
    n = len(cols.get("sample", []))
    s = {"spec": manifest["spec"]["name"], "kind": kind, "seed": manifest["seed"], "samples": manifest["samples"],
         "controllers": controllers, "gain_rule": manifest.get("gain_rule"), "gains": manifest.get("gains"),
         "runs": n, "t_end": manifest["spec"]["run"]["t_end"],
         "converged_tol": manifest["spec"]["campaign"]["converged_tol"], "by_controller": {}}
    samples_done = len(np.unique(cols["sample"])) if n else 0
    s["complete"] = samples_done == manifest["samples"] and n == manifest["samples"] * len(controllers)
    if not n:
        return s
    ctl = cols["controller"].astype(str)
    for c in controllers:
        sub = _subset(cols, ctl == c)
        m = len(sub["sample"])
        conv, failed = sub["converged"].astype(bool), sub["failed"].astype(bool)
        k = int(np.sum(conv))
        b = {"runs": m, "failed": int(np.sum(failed)), "converged": k, "converged_fraction": k / m if m else None,
             "converged_ci95_wilson": list(wilson(k, m)),
             "metrics": {name: quantiles(sub[name][~failed]) for name in metric_labels(kind)}}
        if m:
            b["gains"] = json.loads(str(sub["gains"][0]))
            b["gains_vary"] = bool(len(set(sub["gains"].tolist())) > 1)  # a campaign sampling gains or the plant
            b["detail"] = summarize_rows(manifest, sub, out)
        s["by_controller"][c] = b
    s["paired"] = paired(cols, controllers)
    return s


# ----------------------------------------------------------------------------------------------------- figures
def figures(out, s) -> dict:
    from matplotlib.figure import Figure

    cols = read_runs(out)
    if not cols:
        return {}
    controllers = s["controllers"]
    ctl = cols["controller"].astype(str)
    ok = ~cols["failed"].astype(bool)
    labels = metric_labels(s["kind"])
    figs = {}
    names = list(labels)
    nc = 3
    nr = math.ceil(len(names) / nc)
    fig = Figure(figsize=(4.2 * nc, 3.3 * nr))
    axes = fig.subplots(nr, nc, squeeze=False).ravel()
    for a, m in zip(axes, names):
        data = []
        for c in controllers:
            x = cols[m][(ctl == c) & ok].astype(float)
            data.append(x[np.isfinite(x)])
        pos = [d for d in data if d.size]
        if pos:
            a.boxplot([d if d.size else np.array([np.nan]) for d in data], whis=(5, 95), showfliers=True,
                      flierprops={"markersize": 2})
            a.set_xticks(range(1, len(controllers) + 1), controllers, fontsize=7)
            allv = np.concatenate(pos)
            if np.all(allv > 0) and allv.max() / allv.min() > 10:
                a.set_yscale("log")
        else:
            a.text(0.5, 0.5, "no finite value\n(no run settled)" if m.startswith("t_settle") else "no finite value",
                   ha="center", va="center", transform=a.transAxes)
            a.set_xticks([])
            a.set_yticks([])
        a.set_title(labels[m], fontsize=8)
    for a in axes[len(names):]:
        a.set_visible(False)
    fig.suptitle(f"{s['spec']}: {s['samples']} samples × {len(controllers)} controllers, seed {s['seed']} "
                 f"(boxes 25–75 %, whiskers 5–95 %)")
    fig.tight_layout()
    figs["boxes"] = _png(fig)
    fig = Figure(figsize=(11, 4))
    ax = fig.subplots(1, 2)
    for a, m in zip(ax, ("t_settle_1e-3", "t_settle_1e-6")):
        for c in controllers:
            x = cols[m][ctl == c].astype(float)
            x = np.where(ok[ctl == c], x, np.nan)
            n = x.size
            fin = np.sort(x[np.isfinite(x)])
            if n and fin.size:  # ECDF over all runs: a run that never settled keeps the curve below 1
                a.step(np.concatenate([[0.0], fin]), np.arange(fin.size + 1) / n, where="post", label=c)
        a.set_xlabel(labels[m])
        a.set_ylabel("fraction of runs settled")
        a.set_ylim(0, 1.02)
        if a.get_lines():
            a.legend(fontsize=8)
    fig.tight_layout()
    figs["ecdf"] = _png(fig)
    return figs


def write_report(out) -> dict:
    """Write DIR/summary.json and DIR/campaign.html (atomically) and return the summary."""
    out = Path(out)
    s = summarize(out)
    figs = figures(out, s) if s["runs"] else {}
    write_atomic(out / "summary.json", json.dumps(s, indent=2, ensure_ascii=False, default=_py))
    e = html.escape
    parts = [f"<h1>Campaign {e(s['spec'])}: {len(s['controllers'])} controllers</h1>",
             f"<p>{s['samples']} samples (seed {s['seed']}, t_end {s['t_end']:g} s), every sample run with each of "
             f"{e(', '.join(s['controllers']))} on the same sampled inputs; {s['runs']} rows"
             f"{'' if s['complete'] else ' (incomplete: resume with --resume)'}. Baseline gains: geosmc compare's "
             f"rule {e(str(s['gain_rule']))!r} (geosmc.baselines.gains).</p>"]
    rows = []
    for c, b in s["by_controller"].items():
        lo, hi = b["converged_ci95_wilson"]
        rows.append({"controller": c, "runs": b["runs"], "failed": b["failed"], "converged": b["converged"],
                     "fraction": b["converged_fraction"], "Wilson 95 %": f"[{lo:.4f}, {hi:.4f}]",
                     "gains": json.dumps(b.get("gains"), default=_py) + (" (vary per sample)" if b.get("gains_vary")
                                                                          else "")})
    parts.append(f"<h2>Converged (final ‖I − g_e‖_F &lt; {s['converged_tol']:g})</h2>")
    parts.append(_table(rows, ["controller", "runs", "failed", "converged", "fraction", "Wilson 95 %", "gains"]))
    if s["runs"]:
        parts.append("<h2>Distributions</h2><p>Quantiles over the finite values of the runs that did not fail; "
                     "not_finite: runs without a value (a settling time is NaN when the run has not settled).</p>")
        keys = ["controller", "n", "not_finite", *[k for k, _ in QUANTILES], "mean"]
        for m, label in metric_labels(s["kind"]).items():
            parts.append(f"<h3>{e(label)}</h3>")
            parts.append(_table([{"controller": c, **b["metrics"][m]} for c, b in s["by_controller"].items()], keys))
        for name, png in figs.items():
            parts.append(f'<p><img alt="{name}" src="data:image/png;base64,{png}"></p>')
        parts.append("<h2>Paired comparison (per sample, the same inputs)</h2>")
        rows = []
        for p in s["paired"].values():
            r = {"metric": p["label"], "samples": p["samples"], **{c: p["first"][c] for c in s["controllers"]},
                 "ties": p["ties"], "none": p["none"]}
            rows.append(r)
        parts.append(_table(rows, ["metric", "samples", *s["controllers"], "ties", "none"]))
        rows = [{"metric": p["label"], "pair": pair, "result": ", ".join(f"{k} {_fmt(v)}" for k, v in q.items())}
                for p in s["paired"].values() for pair, q in p["pairwise"].items()]
        parts.append(_table(rows, ["metric", "pair", "result"]))
        for c, b in s["by_controller"].items():
            d = b.get("detail", {})
            for key, label in (("not_converged", "not converged or failed"), ("slowest", "slowest converged")):
                cases = d.get(key, [])[:10]
                if cases:
                    parts.append(f"<h3>{e(c)}: {label} ({len(d.get(key, []))} listed in summary.json)</h3>")
                    ks = [k for k in ("sample", "initial_angle", "initial_distance", "initial_heading_error",
                                      "converged", "failed", "failure", "final_pose_error", "t_settle_1e-3",
                                      "peak_tau") if k in cases[0]]
                    parts.append(_table(cases, ks))
                    parts.append("<p>Re-run one:</p><pre>" + e(cases[0]["rerun"]) + "</pre>")
    write_atomic(out / "campaign.html", html_page(parts, max_width=1300))
    return s
