"""The campaign's ``summary.json`` and self-contained ``campaign.html`` (inline PNGs), from the Parquet rows.

- converged fraction with a 95 % Wilson score interval (failed runs count as not converged);
- settling time to 1e-3 / 1e-6 and peak ‖τ‖ against the initial error angle ϑ₀ (spacecraft) or the initial distance
  and heading error (unicycle), in bins;
- the non-converged, failed and slowest runs with their inputs and the ``geosmc simulate`` command that re-runs one;
- spacecraft: the runs near the singular set ϑ = π, against the Haar density of ϑ, (1 − cos ϑ)/π on [0, π].
"""
from __future__ import annotations

import base64
import html
import io
import json
import math
from pathlib import Path

import numpy as np

from .storage import read_runs, write_atomic

Z95 = 1.959963984540054


def wilson(k: int, n: int, z: float = Z95) -> tuple:
    """95 % Wilson score interval of a binomial proportion k/n."""
    if n == 0:
        return (math.nan, math.nan)
    p = k / n
    den = 1 + z * z / n
    c = (p + z * z / (2 * n)) / den
    h = z / den * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return (max(0.0, c - h), min(1.0, c + h))


def haar_angle_cdf(theta):
    """P(ϑ ≤ θ) for a Haar-uniform rotation: (θ − sin θ)/π."""
    theta = np.asarray(theta, float)
    return (theta - np.sin(theta)) / np.pi


def _stats(x) -> dict:
    x = np.asarray(x, float)
    x = x[np.isfinite(x)]
    if x.size == 0:
        return {"n": 0}
    q = np.quantile(x, [0.0, 0.5, 0.9, 0.99, 1.0])
    return {"n": int(x.size), "min": float(q[0]), "median": float(q[1]), "p90": float(q[2]), "p99": float(q[3]),
            "max": float(q[4]), "mean": float(np.mean(x))}


def rerun_command(spec_toml: str, overrides: str, index: int, controller: str | None = None) -> str:
    """The command that re-runs one row: ``geosmc simulate`` for the spec's own controller, ``geosmc compare
    --backend fmu --controllers NAME`` for a baseline (the same gains rule and FMU; compare runs the nominal plant)."""
    sets = " ".join(f"--set '{o}'" for o in overrides.split("\n") if o)
    if controller and controller != "geometric_smc":
        return (f"geosmc compare {spec_toml} --backend fmu --controllers {controller} --out rerun-{index}-{controller} "
                f"{sets}").strip()
    return f"geosmc simulate {spec_toml} --out rerun-{index} {sets}".strip()


def _case(cols, j, spec_toml, input_names) -> dict:
    c = {"sample": int(cols["sample"][j])}
    for k in input_names:
        c[k] = _py(cols[k][j])
    for k in ("converged", "failed", "failure", "final_pose_error", "t_settle_1e-3", "t_settle_1e-6", "peak_tau"):
        c[k] = _py(cols[k][j])
    ctl = str(cols["controller"][j]) if "controller" in cols else None
    c["rerun"] = rerun_command(spec_toml, str(cols["overrides"][j]), c["sample"], ctl)
    return c


def _py(v):
    if isinstance(v, (np.floating, float)):
        return None if not math.isfinite(float(v)) else float(v)
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, np.bool_):
        return bool(v)
    return v


def _bins(x, edges, cols, mask_all) -> list:
    out = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        m = mask_all & (x >= lo) & ((x < hi) if hi != edges[-1] else (x <= hi))
        n = int(np.sum(m))
        k = int(np.sum(cols["converged"][m]))
        out.append({"lo": float(lo), "hi": float(hi), "n": n, "converged": k, "fraction": k / n if n else None,
                    "ci95": list(wilson(k, n)) if n else None,
                    "t_settle_1e-3": _stats(cols["t_settle_1e-3"][m]), "peak_tau": _stats(cols["peak_tau"][m])})
    return out


def summarize(out) -> dict:
    out = Path(out)
    manifest = json.loads((out / "campaign.json").read_text())
    return summarize_rows(manifest, read_runs(out), out)


def summarize_rows(manifest: dict, cols: dict, out) -> dict:
    """The summary of the rows ``cols`` (one controller's) of the campaign in folder ``out``."""
    out = Path(out)
    kind = manifest["spec"]["system"]["kind"]
    spec_toml = str(out / "spec.toml")
    n = len(cols.get("sample", []))
    metric = {"final_pose_error", "final_xi_e", "t_settle_1e-3", "t_settle_1e-6", "peak_tau", "peak_wheel_speed",
              "tau_sq_integral", "saturation_time", "final_angle", "wheel_limit_time", "final_distance",
              "converged", "failed", "failure", "overrides", "sample", "controller", "gains"}
    input_names = [k for k in cols if k not in metric]
    conv = cols["converged"].astype(bool) if n else np.zeros(0, bool)
    failed = cols["failed"].astype(bool) if n else np.zeros(0, bool)
    k = int(np.sum(conv))
    s = {"spec": manifest["spec"]["name"], "kind": kind, "seed": manifest["seed"], "samples": manifest["samples"],
         "runs": n, "complete": n == manifest["samples"], "failed": int(np.sum(failed)), "converged": k,
         "converged_fraction": k / n if n else None, "converged_ci95_wilson": list(wilson(k, n)),
         "converged_tol": manifest["spec"]["campaign"]["converged_tol"],
         "t_end": manifest["spec"]["run"]["t_end"]}
    if not n:
        return s
    for m in ("t_settle_1e-3", "t_settle_1e-6", "peak_tau", "peak_wheel_speed", "tau_sq_integral",
              "saturation_time", "final_pose_error"):
        s[m] = _stats(cols[m][~failed])
    ok = ~failed
    if kind == "spacecraft":
        th = cols["initial_angle"]
        edges = np.deg2rad([0, 30, 60, 90, 120, 150, 170, 178, 180])
        s["by_initial_angle"] = _bins(th, edges, cols, np.ones(n, bool))
        for b in s["by_initial_angle"]:
            b["expected_fraction_haar"] = float(haar_angle_cdf(b["hi"]) - haar_angle_cdf(b["lo"]))
            b["observed_fraction"] = b["n"] / n
        near = th > np.deg2rad(170)
        j = int(np.argmax(th))
        s["near_pi"] = {
            "definition": "initial error angle ϑ₀ > 170° (Haar: P = %.4f)" % (1 - haar_angle_cdf(np.deg2rad(170))),
            "n": int(np.sum(near)), "converged": int(np.sum(conv & near)), "failed": int(np.sum(failed & near)),
            "t_settle_1e-3": _stats(cols["t_settle_1e-3"][near & ok]),
            "t_settle_1e-3_rest": _stats(cols["t_settle_1e-3"][~near & ok]),
            "peak_tau": _stats(cols["peak_tau"][near & ok]),
            "closest_to_pi": {"initial_angle_deg": float(np.rad2deg(th[j])),
                              "pi_minus_angle_rad": float(np.pi - th[j]), **_case(cols, j, spec_toml, input_names)},
        }
    else:
        d, hd = cols["initial_distance"], np.abs(cols["initial_heading_error"])
        dmax = float(np.max(d)) if n else 1.0
        s["by_initial_distance"] = _bins(d, np.linspace(0.0, dmax, 6), cols, np.ones(n, bool))
        s["by_heading_error"] = _bins(hd, np.deg2rad([0, 45, 90, 135, 180]), cols, np.ones(n, bool))
    bad = np.flatnonzero(~conv)
    s["not_converged"] = [_case(cols, j, spec_toml, input_names) for j in bad[:100]]
    s["not_converged_listed"] = min(100, bad.size)
    t3 = np.where(np.isfinite(cols["t_settle_1e-3"]), cols["t_settle_1e-3"], -np.inf)
    slow = [j for j in np.argsort(-t3, kind="stable") if conv[j]][:10]
    s["slowest"] = [_case(cols, j, spec_toml, input_names) for j in slow]
    return s


# ------------------------------------------------------------------------------------------------------ figures
def _png(fig) -> str:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    return base64.b64encode(buf.getvalue()).decode()


def figures(out, s) -> dict:
    from matplotlib.figure import Figure

    cols = read_runs(out)
    if not cols:
        return {}
    conv = cols["converged"].astype(bool)
    failed = cols["failed"].astype(bool)
    figs = {}
    title = f"{s['spec']}: {s['runs']} runs, seed {s['seed']}"
    if s["kind"] == "spacecraft":
        x = np.rad2deg(cols["initial_angle"])
        xl = "initial error angle ϑ₀ (deg)"
        fig = Figure(figsize=(11, 8))
        ax = fig.subplots(2, 2)
        for a, m, yl, log in ((ax[0, 0], "t_settle_1e-3", "settling time to ‖I − R_e‖_F < 1e-3 (s)", False),
                              (ax[0, 1], "t_settle_1e-6", "settling time to 1e-6 (s)", False),
                              (ax[1, 0], "peak_tau", "peak ‖τ‖ (N m)", False),
                              (ax[1, 1], "final_pose_error", "final ‖I − R_e‖_F", True)):
            y = cols[m]
            a.scatter(x[conv], y[conv], s=6, label="converged")
            a.scatter(x[~conv & ~failed], np.nan_to_num(y[~conv & ~failed]), s=14, marker="x", c="r",
                      label="not converged")
            a.set_xlabel(xl)
            a.set_ylabel(yl)
            if log:
                a.set_yscale("log")
            a.axvline(180.0, c="k", lw=0.5)
        ax[0, 0].legend(fontsize=8)
        fig.suptitle(title)
        fig.tight_layout()
        figs["vs_angle"] = _png(fig)
        fig = Figure(figsize=(6, 4))
        a = fig.subplots()
        a.hist(x, bins=36, range=(0, 180), density=True, alpha=0.6, label="sampled ϑ₀")
        th = np.linspace(0, np.pi, 200)
        a.plot(np.rad2deg(th), (1 - np.cos(th)) / np.pi * np.pi / 180, "k", label="Haar density (1 − cos ϑ)/π")
        a.set_xlabel(xl)
        a.set_ylabel("density (1/deg)")
        a.legend(fontsize=8)
        a.set_title("initial attitudes against the Haar measure")
        fig.tight_layout()
        figs["angle_hist"] = _png(fig)
    else:
        d, h = cols["initial_distance"], np.rad2deg(cols["initial_heading_error"])
        fig = Figure(figsize=(11, 8))
        ax = fig.subplots(2, 2)
        t3 = cols["t_settle_1e-3"]
        sc = ax[0, 0].scatter(d[conv], t3[conv], c=np.abs(h[conv]), s=8, cmap="viridis")
        fig.colorbar(sc, ax=ax[0, 0], label="|heading error| (deg)")
        ax[0, 0].set_xlabel("initial distance to the reference (m)")
        ax[0, 0].set_ylabel("settling time to 1e-3 (s)")
        sc = ax[0, 1].scatter(h[conv], t3[conv], c=d[conv], s=8, cmap="plasma")
        fig.colorbar(sc, ax=ax[0, 1], label="initial distance (m)")
        ax[0, 1].set_xlabel("initial heading error θ₀ − θ_d(0) (deg)")
        ax[0, 1].set_ylabel("settling time to 1e-3 (s)")
        ax[1, 0].scatter(d[~failed], cols["peak_tau"][~failed], s=8)
        ax[1, 0].set_xlabel("initial distance (m)")
        ax[1, 0].set_ylabel("peak ‖τ‖ (N m)")
        ax[1, 0].set_yscale("log")  # isolated spikes (‖v_z‖ → 0 in the gradient term) next to ~0.5 N m
        x0, y0 = cols["x0"], cols["y0"]
        sc = ax[1, 1].scatter(x0[conv], y0[conv], c=t3[conv], s=8, cmap="viridis")
        ax[1, 1].scatter(x0[~conv], y0[~conv], marker="x", c="r", s=20, label="not converged")
        fig.colorbar(sc, ax=ax[1, 1], label="settling time to 1e-3 (s)")
        ax[1, 1].set_xlabel("x₀ (m)")
        ax[1, 1].set_ylabel("y₀ (m)")
        ax[1, 1].set_aspect("equal")
        ax[1, 1].legend(fontsize=8)
        fig.suptitle(title)
        fig.tight_layout()
        figs["vs_initial"] = _png(fig)
    return figs


def _table(rows, keys) -> str:
    head = "".join(f"<th>{html.escape(k)}</th>" for k in keys)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(_fmt(r.get(k)))}</td>" for k in keys) + "</tr>"
                   for r in rows)
    return f"<table><tr>{head}</tr>{body}</table>"


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, dict):
        return ", ".join(f"{k} {_fmt(x)}" for k, x in v.items() if k in ("n", "median", "max"))
    return "" if v is None else str(v)


def write_report(out) -> dict:
    """Write DIR/summary.json and DIR/campaign.html (atomically) and return the summary (a campaign over several
    controllers: geosmc.campaign.report_controllers)."""
    out = Path(out)
    if "controllers" in json.loads((out / "campaign.json").read_text()):
        from .report_controllers import write_report as write_controllers

        return write_controllers(out)
    s = summarize(out)
    figs = figures(out, s)
    write_atomic(out / "summary.json", json.dumps(s, indent=2, ensure_ascii=False))
    lo, hi = s["converged_ci95_wilson"]
    parts = [f"<h1>Campaign {html.escape(s['spec'])}</h1>",
             f"<p>{s['runs']} of {s['samples']} runs (seed {s['seed']}, t_end {s['t_end']:g} s); failed: "
             f"{s['failed']}; converged (final ‖I − g_e‖_F &lt; {s['converged_tol']:g}): {s['converged']} = "
             f"{(s['converged_fraction'] or 0):.4f}, 95 % Wilson interval [{lo:.4f}, {hi:.4f}].</p>"]
    if s["runs"]:
        parts.append(_table([{"metric": m, **s[m]} for m in ("t_settle_1e-3", "t_settle_1e-6", "peak_tau",
                                                              "peak_wheel_speed", "saturation_time")],
                            ["metric", "n", "min", "median", "p90", "p99", "max"]))
    for name, png in figs.items():
        parts.append(f'<p><img alt="{name}" src="data:image/png;base64,{png}"></p>')
    if s["kind"] == "spacecraft" and s["runs"]:
        parts.append("<h2>By initial error angle</h2>")
        rows = [{"ϑ₀ (deg)": f"{np.rad2deg(b['lo']):.0f}–{np.rad2deg(b['hi']):.0f}", **b} for b in
                s["by_initial_angle"]]
        parts.append(_table(rows, ["ϑ₀ (deg)", "n", "observed_fraction", "expected_fraction_haar", "fraction",
                                   "t_settle_1e-3", "peak_tau"]))
        np_ = s["near_pi"]
        parts.append(f"<h2>Near the singular set ϑ = π</h2><p>{html.escape(np_['definition'])}: {np_['n']} runs, "
                     f"{np_['converged']} converged, {np_['failed']} failed. Settling time to 1e-3: median "
                     f"{_fmt(np_['t_settle_1e-3'].get('median'))} s (other runs "
                     f"{_fmt(np_['t_settle_1e-3_rest'].get('median'))} s), max "
                     f"{_fmt(np_['t_settle_1e-3'].get('max'))} s. Closest to π: ϑ₀ = "
                     f"{np_['closest_to_pi']['initial_angle_deg']:.4f}° (π − ϑ₀ = "
                     f"{np_['closest_to_pi']['pi_minus_angle_rad']:.2e} rad), converged "
                     f"{np_['closest_to_pi']['converged']}.</p>")
    elif s["runs"]:
        for key, label in (("by_initial_distance", "initial distance (m)"),
                           ("by_heading_error", "|heading error| (rad)")):
            parts.append(f"<h2>By {label}</h2>")
            rows = [{label: f"{b['lo']:.2f}–{b['hi']:.2f}", **b} for b in s[key]]
            parts.append(_table(rows, [label, "n", "fraction", "t_settle_1e-3", "peak_tau"]))
    for key, label in (("not_converged", "Not converged or failed"), ("slowest", "Slowest converged runs")):
        rows = s.get(key, [])
        parts.append(f"<h2>{label} ({len(rows)} listed)</h2>")
        if rows:
            keys = [k for k in rows[0] if k != "rerun"]
            parts.append(_table(rows, keys))
            parts.append("<p>Re-run one:</p><pre>" + html.escape(rows[0]["rerun"]) + "</pre>")
    write_atomic(out / "campaign.html", html_page(parts))
    return s


def html_page(parts, max_width: int = 1200) -> str:
    """The self-contained campaign.html around its ``parts`` (HTML fragments; the figures are inline PNGs)."""
    return ("<!DOCTYPE html><html><head><meta charset='utf-8'><title>geosmc campaign</title><style>"
            f"body{{font-family:sans-serif;max-width:{int(max_width)}px;margin:auto}}"
            "table{border-collapse:collapse;font-size:12px}"
            "td,th{border:1px solid #ccc;padding:2px 5px}pre{white-space:pre-wrap;font-size:11px}</style></head>"
            "<body>" + "\n".join(parts) + "</body></html>")
