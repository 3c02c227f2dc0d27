"""The report's figures, each returned as a base64 PNG (the HTML page embeds them). matplotlib's object API only
(no pyplot: importing the analysis does not switch the user's backend)."""
from __future__ import annotations

import base64
import io
import math

import numpy as np
import matplotlib.ticker
from matplotlib.figure import Figure

W_LABEL = "W = V_G + ½𝕄(ς, ς)  (J; V_G dimensionless)"
POSE_LABEL = "‖I − g_e‖_F  (–; m and rad mixed)"


def _png(fig, dpi: int = 72) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return base64.b64encode(buf.getvalue()).decode("ascii")


def _log_ticks(ax):
    """At most ~5 labelled decades and no minor ticks on a log y axis (tick layout dominated the render time)."""
    ax.yaxis.set_major_locator(matplotlib.ticker.LogLocator(numticks=5))
    ax.yaxis.set_minor_locator(matplotlib.ticker.NullLocator())
    ax.yaxis.set_major_formatter(matplotlib.ticker.LogFormatter())  # plain "1e-08" labels: no mathtext layout


def _positive(t, y, n_max: int = 400):
    """(t, y) where y > 0 (a log axis shows what was computed, no clamp), thinned to ≤ n_max points (a figure
    of this size cannot show more; rendering time grows with the point count)."""
    t, y = np.asarray(t), np.asarray(y, float)
    k = max(1, len(t) // n_max)
    t, y = t[::k], y[::k]
    m = y > 0
    return t[m], y[m]


def plot_pole_maps(sc_cases) -> str:
    n = len(sc_cases)
    cols = 3
    rows = int(math.ceil(n / cols))
    fig = Figure(figsize=(15, 3.4 * rows + 0.6))
    axes = fig.subplots(rows, cols, squeeze=False)
    fig.subplots_adjust(left=0.05, right=0.99, bottom=0.07, top=0.92, hspace=0.45, wspace=0.25)
    for ax, c in zip(axes.flat, sc_cases):
        P = np.array(c["poles"])
        ax.plot(P[:, 0], P[:, 1], "x", ms=9, mew=2, label="poles (linearization)")
        ax.axvline(-c["bound_state_rate"], color="r", ls="-", label="−bound (Thm 3.3, state)")
        ax.axvline(-c["paper_state_rate"], color="m", ls=":", label="−paper bound (state)")
        ax.axvline(-c["local_state_rate"], color="g", ls="--", label="−local bound min{λ,k_s}")
        ax.axvline(0, color="k", lw=0.5)
        ax.set_title(f"{c['label']}: λ={c['gains']['lambda']}, k_s={c['gains']['k_s']} (1/s) → {c['verdict']}",
                     fontsize=9)
        ax.set_xlabel("Re λ (1/s)")
        ax.set_ylabel("Im λ (1/s)")
        ax.grid(alpha=0.3)
        ax.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(4))
    axes.flat[0].legend(fontsize=8)
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    fig.suptitle("Spacecraft: closed-loop poles at the identity and the Lyapunov bounds (all poles must lie left of "
                 "the red line)", fontsize=10)
    return _png(fig)


def plot_case_poles(cases) -> str:
    """Per case, its closed-loop poles at the identity and, where the case has them, −bound (state) and −local bound:
    every pole must lie left of the red line. For any system's spec case (the keys a case has decide the lines)."""
    cols = min(3, len(cases))
    rows = int(math.ceil(len(cases) / cols))
    fig = Figure(figsize=(5 * cols, 3.4 * rows + 0.6))
    axes = fig.subplots(rows, cols, squeeze=False)
    fig.subplots_adjust(left=0.09 if cols == 1 else 0.07, right=0.99, bottom=0.12 if rows == 1 else 0.07,
                        top=0.85 if rows == 1 else 0.92, hspace=0.45, wspace=0.25)
    for ax, c in zip(axes.flat, cases):
        P = np.array(c["poles"], float).reshape(-1, 2)
        ax.plot(P[:, 0], P[:, 1], "x", ms=9, mew=2, label="poles (linearization)")
        for key, style, label in (("bound_state_rate", dict(color="r", ls="-"), "−bound (state)"),
                                  ("local_state_rate", dict(color="g", ls="--"), "−local bound min{λ, k_s}")):
            if c.get(key) is not None:
                ax.axvline(-c[key], label=label, **style)
        ax.axvline(0, color="k", lw=0.5)
        ax.set_title(f"{c.get('label', '')} → {c.get('verdict', '—')}", fontsize=9)
        ax.set_xlabel("Re λ (1/s)")
        ax.set_ylabel("Im λ (1/s)")
        ax.grid(alpha=0.3)
        ax.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(4))
        ax.legend(fontsize=8)
    for ax in list(axes.flat)[len(cases):]:
        ax.axis("off")
    fig.suptitle("Closed-loop poles at the identity and the Lyapunov bounds", fontsize=10)
    return _png(fig)


def plot_decay(sc_cases, title: str | None = None) -> str:
    """Per case, W(t)/W(0) and ‖x(t)‖/‖x(0)‖ (x = log R_e^∨, rad) with their Lyapunov envelopes, on one axes."""
    cs = [c for c in sc_cases if "_sim" in c]
    cols = min(3, len(cs))
    rows = int(math.ceil(len(cs) / cols))
    fig = Figure(figsize=(15, 3.3 * rows + 0.6))
    axes = fig.subplots(rows, cols, squeeze=False)
    fig.subplots_adjust(left=0.05, right=0.99, bottom=0.06, top=0.92, hspace=0.5, wspace=0.22)
    for ax, c in zip(axes.flat, cs):
        res = c["_sim"]
        k = max(1, len(res.t) // 300)
        t = res.t[::k]
        W = np.asarray(res["W"])[::k]
        x = np.asarray(res["pose_error_fro"])[::k] / math.sqrt(2)  # ‖I − R_e‖_F ≈ √2‖x‖
        ax.semilogy(*_positive(t, W / W[0]), "C0", label="W/W(0)")
        ax.semilogy(t, np.exp(-c["bound_w_rate"] * t), "r--", label="e^{−bound_w t}")
        ax.semilogy(t, np.exp(-c["paper_w_rate"] * t), "m:", label="paper: e^{−min{λy,k_s} t}")
        ax.semilogy(*_positive(t, x / x[0]), "C1", label="‖x‖/‖x(0)‖")
        ax.semilogy(t, np.exp(-c["bound_state_rate"] * t), "r-.", label="e^{−bound_state t}")
        ax.semilogy(t, np.exp(-c["measured_rate"] * t), "g:", label="e^{−(dominant eigenvalue) t}")
        ax.grid(alpha=0.3, which="both")
        ax.set_xlabel("t (s)")
        ax.set_ylabel("W/W(0), ‖x‖/‖x(0)‖ (–)")
        _log_ticks(ax)
        ax.set_title(f"{c['label']}, λ={c['gains']['lambda']}, k_s={c['gains']['k_s']} (1/s)\n‖x‖ fitted "
                     f"{c['time_domain']['fitted_rate']:.4g}/s vs eigenvalue {c['measured_rate']:.4g}/s", fontsize=9)
    axes.flat[0].legend(fontsize=8)
    for ax in list(axes.flat)[len(cs):]:
        ax.axis("off")
    fig.suptitle(f"{title or 'Spacecraft time domain near the identity (reduced closed loop, LSODA)'}; {W_LABEL}, "
                 "x in rad", fontsize=9)
    return _png(fig)


def plot_spacecraft_sweeps(sweeps) -> str:
    n = len(sweeps)
    fig = Figure(figsize=(5.2 * n, 4.6), layout="constrained")
    axes = fig.subplots(1, n, squeeze=False)
    for ax, (name, s) in zip(axes[0], sweeps.items()):
        L, K = np.array(s["lambda"]), np.array(s["k_s"])
        R = np.asarray(s["ratio"])
        im = ax.pcolormesh(L, K, R, shading="nearest", cmap="viridis", vmin=min(1.0, R.min()), vmax=R.max())
        if R.min() < 1.0 < R.max():
            ax.contour(L, K, R, levels=[1.0], colors="r")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.plot(L, L, "w--", lw=0.8)
        ax.set_xlabel("λ (1/s)")
        ax.set_ylabel("k_s (1/s)")
        ax.set_title(f"{name}\nmeasured / bound (min {R.min():.3f})", fontsize=9)
        fig.colorbar(im, ax=ax, label="measured rate / bound (–)")
    fig.suptitle("Spacecraft gain sweep: measured rate over the Thm 3.3 state-rate bound (≥ 1: bound holds; "
                 "white dashed λ = k_s)", fontsize=9)
    return _png(fig)


def plot_unicycle_sweep(usweep) -> str:
    fig = Figure(figsize=(6.5, 4.8), layout="constrained")
    ax = fig.subplots()
    L, K = np.array(usweep["lambda"]), np.array(usweep["k_s"])
    R = np.asarray(usweep["measured_rate"], float)
    im = ax.pcolormesh(L, K, R, shading="nearest", cmap="magma")
    for i in range(len(K)):
        for j in range(len(L)):
            ax.text(L[j], K[i], "n/a" if not np.isfinite(R[i, j]) else f"{R[i, j]:.2f}", ha="center", va="center",
                    color="c", fontsize=7)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("λ (1/s)")
    ax.set_ylabel("k_s (1/s)")
    fig.colorbar(im, ax=ax, label="empirical local rate (1/s)")
    ax.set_title("Unicycle, paper's controller: empirical local rate, straight line\n(Thm 4.2 gives no finite "
                 "bound: b₁ = 0)", fontsize=9)
    return _png(fig)


def plot_unicycle_local(case, title: str, show_floor: bool = True) -> str:
    runs = case["_runs"]
    fig = Figure(figsize=(4.6 * len(runs), 3.9), layout="constrained")
    axes = fig.subplots(1, len(runs), squeeze=False)
    for ax, (name, r) in zip(axes[0], runs.items()):
        k = max(1, len(r["t"]) // 300)
        t, pe = r["t"][::k], r["pose_error_fro"][::k]
        ax.semilogy(t, pe, lw=0.7, alpha=0.7)
        s = case["empirical_rates"][name]
        if show_floor and s["floor_median"] > 0:
            ax.axhline(s["floor_median"], color="k", ls=":", label=f"floor ≈ {s['floor_median']:.1e}")
        tt = np.linspace(0, t[-1], 50)
        ax.semilogy(tt, r["r0"] * np.exp(-s["rate_median"] * tt), "r--", lw=2,
                    label=f"median fitted rate {s['rate_median']:.3g}/s")
        ax.set_ylim(max(1e-16, float(np.min(pe[pe > 0]))), 10)
        _log_ticks(ax)
        ax.set_title(f"{name}: start {r['r0']:g}, max excursion ×{s['excursion_max']:.3g}", fontsize=9)
        ax.set_xlabel("t (s)")
        ax.set_ylabel(POSE_LABEL)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
    fig.suptitle(title, fontsize=9)
    return _png(fig)


def plot_paper_figure(results: dict) -> str:
    """The paper's 4-panel figure; ``results`` = {label: SimulationResult} drawn in distinguishable styles."""
    fig = Figure(figsize=(12, 7), layout="constrained")
    axes = fig.subplots(2, 2)
    data = [("pose_error_fro", "(a) ‖I₃ − g_e‖_F", "– (m, rad mixed)"), ("xi_e_norm", "(b) ‖ξ_e‖", "m/s, rad/s"),
            ("varsigma_norm", "(c) ‖ς̄‖", "rad/s"), ("tau_norm", "(d) ‖τ‖", "N m")]
    styles = ["-", "--", ":"]
    for ax, (k, title, unit) in zip(axes.flat, data):
        for (label, res), st in zip(results.items(), styles):
            ax.semilogy(*_positive(res.t, res[k]), st, lw=0.9, label=label)
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("t (s)")
        ax.set_ylabel(unit)
        _log_ticks(ax)
        ax.grid(alpha=0.3, which="both")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle("Unicycle, paper scenario (Table 1, λ = 1.5, k_s = 2.2 1/s, lemniscate, start (−1 m, −1 m, −π/4))",
                 fontsize=10)
    return _png(fig)
