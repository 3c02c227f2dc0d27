"""Scenario figures: the paper's 4-panel figure (Fig. Sim1 layout), the unicycle's x–y path against the reference,
the spacecraft's attitude error per axis and wheel speeds.

Figures are drawn on ``matplotlib.figure.Figure`` objects (no pyplot): importing geosmc never switches the user's
matplotlib backend.
"""
from __future__ import annotations

import math

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter, MaxNLocator, NullLocator

# plain Unicode labels (no mathtext: its parser and layout were a sixth of a figure's drawing time)
PANELS = [("pose_error_fro", "(a) Frobenius ‖I − gₑ‖ (–)"), ("xi_e_norm", "(b) ‖ξₑ‖"),
          ("varsigma_norm", "(c) ‖ς‖ (rad/s)"), ("tau_norm", "(d) ‖τ‖ (N m)")]
# panel (b)'s unit when the caller does not give the group's (four_panel's xi_units; the kits' callers do): by
# whether the run records shape speeds φ̇ (a rotation group's rad/s) or not (an SE(2) velocity)
XI_UNITS = {True: " (rad/s)", False: " (m/s and rad/s: ξₑ = (v_x, v_y, ω))"}
# the FMU run and its Python twin: different colour, line style and width (the twin's dashes show the FMU curve
# underneath where they coincide)
STYLES = {"fmu": dict(lw=1.6, color="C0"), "python": dict(lw=0.9, ls="--", color="C1")}
LEGEND_PT = 8  # every legend's font size (pt)
WHEEL_UNIT = "rad/s"  # wheel speeds, in every figure (simulate's, compare's)
TAU_MAX_STYLE = dict(color="r", ls="--", lw=0.9)  # the torque limit ±τ_max, where one is set
_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def decade_label(x, pos=None) -> str:
    """Tick label of a log axis: 10ⁿ at the decades (Unicode superscripts), nothing elsewhere."""
    if not (x > 0 and math.isfinite(x)):
        return ""
    e = math.log10(x)
    n = round(e)
    return "10" + str(n).translate(_SUPERSCRIPT) if abs(e - n) < 1e-9 else ""


def log_axis(ax) -> None:
    """Decades only, labelled 10ⁿ (no minor ticks: their artists cost a third of a figure; no mathtext)."""
    ax.yaxis.set_minor_locator(NullLocator())
    ax.yaxis.set_major_formatter(FuncFormatter(decade_label))


def tau_limit(res) -> float:
    """The run's actuator torque limit τ_max (N m; the spec's plant.tau_max, else the run's meta), 0 when off."""
    spec = res.meta.get("spec") or {}
    v = spec.get("plant", {}).get("tau_max", res.meta.get("tau_max", 0.0))
    try:
        v = float(v)
    except (TypeError, ValueError):
        return 0.0
    return v if v > 0 and math.isfinite(v) else 0.0


def draw_tau_max(ax, tau_max: float, log: bool = False) -> None:
    """Dashed lines at ±τ_max (at +τ_max only on a log axis, which shows magnitudes), labelled for the legend."""
    if not tau_max > 0:
        return
    for k, s in enumerate((1.0,) if log else (1.0, -1.0)):
        ax.axhline(s * tau_max, label=f"±τ_max = {tau_max:g} N m" if k == 0 and not log else
                   (f"τ_max = {tau_max:g} N m (per actuator)" if k == 0 else None), **TAU_MAX_STYLE)


def title_of(res, name: str) -> str:
    """Scenario name, backend and gains, for figure titles."""
    spec = res.meta.get("spec") or {}
    c = {k: v for k, v in spec.get("controller", {}).items() if k != "kind"} or res.meta.get("gains", {})
    gains = ", ".join(f"{_sym(k)} = {v:g}" for k, v in c.items() if isinstance(v, (int, float)))
    return f"{name} — {gains}" if gains else name


def _sym(k: str) -> str:
    return {"lambda": "λ", "k_s": "k_s", "k_b": "k_b", "k_1": "k₁", "k_2": "k₂"}.get(k, k)


COLUMNS = 1200  # ≥ the pixel columns of the widest axes drawn here (10 in at 110 dpi)
# fixed margins instead of tight_layout (which measures every text artist of the figure: seconds per figure)
MARGINS = dict(left=0.09, right=0.98, bottom=0.09, top=0.90, wspace=0.22, hspace=0.28)


def envelope(t, y, columns: int = COLUMNS):
    """(t, y) decimated for drawing: the samples split into ``columns`` consecutive groups of m = ⌈n / columns⌉
    (the last one shorter) and each group drawn by its minimum and its maximum, in time order — every extreme (a
    spike, the band of a chattering signal) stays visible, at most 2 × columns points are drawn. Series of at most
    2 × columns samples are returned as they are. A group of NaNs only is drawn as one NaN (a gap)."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    n = len(y)
    if n <= 2 * columns:
        return t, y
    m = -(-n // columns)
    g = -(-n // m)
    Y = np.full(g * m, np.nan)
    Y[:n] = y
    Y = Y.reshape(g, m)
    empty = np.all(np.isnan(Y), axis=1)
    Y[empty, 0] = 0.0  # (nanargmin of an all-NaN row raises; the row is drawn as its first sample, NaN)
    base = np.arange(g) * m
    i, j = base + np.nanargmin(Y, axis=1), base + np.nanargmax(Y, axis=1)
    idx = np.column_stack([np.minimum(i, j), np.maximum(i, j)]).ravel()
    idx = np.where(np.repeat(empty, 2), np.repeat(base, 2), idx)
    keep = np.ones(len(idx), bool)
    keep[1::2] = idx[1::2] != idx[0::2]  # a group whose min and max are one sample: drawn once
    idx = idx[keep]
    return t[idx], y[idx]


DPI = 110
PNG = {"compress_level": 1}  # zlib level 1: the PNG ~15 % larger, its encoding a fifth of tracking.png's drawing less


def save(fig, path) -> None:
    """The figure as a PNG (lossless) at ``DPI``."""
    fig.savefig(path, dpi=DPI, pil_kwargs=PNG)


def warm_up() -> None:
    """Draw a small figure with what the scenario figures use (log and linear axes, mathtext, a legend) to an
    in-memory canvas: the first figure's one-time costs (font files, the mathtext parser, tick machinery) are paid
    here — by a figure worker (geosmc.scenarios.figjobs) while the run is still going."""
    import io

    fig = Figure(figsize=(2, 1.5))
    a, b = fig.subplots(1, 2)
    a.semilogy([0.0, 1.0], [1e-3, 1.0], label="x")
    a.set_title("(a) ‖ς̄‖ (rad/s)", fontsize=10)
    log_axis(a)
    a.legend(fontsize=LEGEND_PT)
    b.plot([0.0, 1.0], [0.0, 1.0], ls="--")
    b.set_xlabel("t (s)")
    fig.suptitle("warm-up — λ = 1", fontsize=10)
    fig.savefig(io.BytesIO(), format="png", dpi=20, pil_kwargs=PNG)


def _positive(t, y):
    """The samples a log axis can show (exact zeros are dropped, not clamped to a floor), decimated (envelope)."""
    y = np.asarray(y, float)
    keep = y > 0
    return envelope(np.asarray(t)[keep], y[keep])


def four_panel(res, path, title: str = "", varsigma_label: str | None = None, reference=None,
               xi_units: str | None = None):
    """The paper's four panels (log scale) of a run and, when given, its reference run; panel (d) with τ_max
    dashed where the run has one; ``xi_units``: the unit of ξ in panel (b) (the plant's group's, e.g. "rad/s"; ""
    for none; None: guessed from the series as XI_UNITS). Returns the Figure (saved to ``path`` when it is not
    None)."""
    fig = Figure(figsize=(10, 6.5))
    axes = fig.subplots(2, 2, sharex=True)
    runs = [res] + ([reference] if reference is not None else [])
    for ax, (key, label) in zip(axes.ravel(), PANELS):
        if key == "varsigma_norm" and varsigma_label:
            label = varsigma_label + " (rad/s)"
        if key == "xi_e_norm":
            label += XI_UNITS["phi_dot" in res.series] if xi_units is None else (f" ({xi_units})" if xi_units else "")
        for r in runs:
            b = r.meta.get("backend", "")
            ax.semilogy(*_positive(r.t, r[key]), label=b, **STYLES.get(b, dict(lw=0.9)))
        if key == "tau_norm":
            draw_tau_max(ax, tau_limit(res), log=True)
        if reference is not None or (key == "tau_norm" and tau_limit(res)):
            ax.legend(fontsize=LEGEND_PT)
        ax.set_title(label, fontsize=10, y=1.0)  # a fixed position: no tight-bbox search per title
        log_axis(ax)
        ax.grid(True, which="major", alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("t (s)")
    axes[1, 0].xaxis.set_major_locator(MaxNLocator(5))  # (shared by the four) ≤ 6 time ticks, not 11: each tick
    fig.suptitle(title_of(res, title))                   # is ~2 ms of the figure's drawing
    fig.subplots_adjust(**MARGINS)
    if path is not None:
        save(fig, path)
    return fig


def xy_path(res, path, title: str = "", reference=None):
    """Unicycle path (x, y) against the reference path (x_d, y_d), m."""
    fig = Figure(figsize=(6.5, 5.5))
    ax = fig.subplots()
    if "x_d" in res.series:
        ax.plot(*_path(res["x_d"], res["y_d"]), color="0.5", lw=2.5, alpha=0.6, label="reference")
    for r in [res] + ([reference] if reference is not None else []):
        b = r.meta.get("backend", "")
        ax.plot(*_path(r["x"], r["y"]), label=f"robot ({b})", **STYLES.get(b, dict(lw=1.0)))
    ax.plot(res["x"][0], res["y"][0], "ko", ms=4, label="start")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=LEGEND_PT)
    fig.suptitle(title_of(res, title), fontsize=10)
    fig.subplots_adjust(left=0.13, right=0.97, bottom=0.10, top=0.90)
    if path is not None:
        save(fig, path)
    return fig


def _path(x, y, points: int = 4 * COLUMNS):
    """A path in the plane thinned to ≤ ``points`` vertices (both coordinates' extremes kept: the union of the
    envelopes' sample indices of x and of y, in time order)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    if len(x) <= points:
        return x, y
    k = np.arange(len(x), dtype=float)
    ix = envelope(k, x, points // 4)[0]
    iy = envelope(k, y, points // 4)[0]
    idx = np.unique(np.concatenate([ix, iy, [0, len(x) - 1]]).astype(np.int64))
    return x[idx], y[idx]


def attitude_error_axes(res, path, title: str = ""):
    """Magnitude of each component of log(R_dᵀR) (rad) per body axis, log scale."""
    R = np.asarray(res["R"]).reshape(-1, 3, 3)
    Rd = np.asarray(res["R_d"]).reshape(-1, 3, 3) if "R_d" in res.series else None
    from ..lie import SO3

    err = np.array([SO3.log(Rd[i].T @ R[i]) if Rd is not None else SO3.log(R[i]) for i in range(len(R))])
    fig = Figure(figsize=(8, 3.8))
    ax = fig.subplots()
    for i, lab in enumerate(("x", "y", "z")):
        ax.semilogy(*_positive(res.t, np.abs(err[:, i])), lw=1.0, label=f"body {lab}")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("|log(R_dᵀR)ᵢ| (rad)")
    log_axis(ax)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=LEGEND_PT)
    fig.suptitle(title_of(res, title), fontsize=10)
    fig.subplots_adjust(left=0.11, right=0.98, bottom=0.14, top=0.88)
    if path is not None:
        save(fig, path)
    return fig


WHEEL_STYLES = ("-", "--", "-.", ":")  # one line style per wheel: overlapping speeds stay distinguishable


def wheel_speeds(res, path, limit: float | None = None, title: str = ""):
    """Wheel speeds φ̇ᵢ (rad/s) with the speed limit ±limit (rad/s, dotted) where set. Returns the Figure."""
    fig = Figure(figsize=(8, 3.5))
    ax = fig.subplots()
    w = np.asarray(res["phi_dot"])
    for i in range(w.shape[1]):
        ax.plot(*envelope(res.t, w[:, i]), lw=0.9, ls=WHEEL_STYLES[i % len(WHEEL_STYLES)],
                label=f"φ̇{str(i + 1).translate(str.maketrans('0123456789', '₀₁₂₃₄₅₆₇₈₉'))}")
    if limit:
        for k, s in enumerate((-1, 1)):
            ax.axhline(s * limit, color="r", ls=":", lw=0.8, label=f"±{limit:.4g} {WHEEL_UNIT} (limit)" if k else None)
    ax.set_xlabel("t (s)")
    ax.set_ylabel(f"wheel speed φ̇ ({WHEEL_UNIT})")
    ax.legend(fontsize=LEGEND_PT)
    ax.grid(alpha=0.3)
    if title:
        fig.suptitle(title_of(res, title), fontsize=10)
    fig.subplots_adjust(left=0.11, right=0.98, bottom=0.15, top=0.87)
    if path is not None:
        save(fig, path)
    return fig
