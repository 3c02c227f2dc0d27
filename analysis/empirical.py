"""Empirical decay rates: batch fixed-step RK4 of the error systems and exponential fits above the numerical floor."""
from __future__ import annotations

import sys as _sys

import numpy as np

from geosmc.references import Lemniscate

from . import kernel
from .models import UnicycleErrorModel, rechart_vec, exp_pose_vec


def rk4_batch(f, t0: float, X0, h: float, n_steps: int, every: int = 1, post=None):
    """Classical RK4 with fixed step h on a batch X (N, n). ``post`` maps the state after each step (re-charting).
    Returns (t (K,), X (K, N, n)) sampled every ``every`` steps."""
    X = np.array(X0, float)
    t = float(t0)
    ts, Xs = [t], [X.copy()]
    for k in range(n_steps):
        k1 = f(t, X)
        k2 = f(t + 0.5 * h, X + 0.5 * h * k1)
        k3 = f(t + 0.5 * h, X + 0.5 * h * k2)
        k4 = f(t + h, X + h * k3)
        X = X + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
        if post is not None:
            X = post(X)
        t = t0 + (k + 1) * h
        if (k + 1) % every == 0:
            ts.append(t)
            Xs.append(X.copy())
    return np.array(ts), np.array(Xs)


def se2_pose_error_fro(z) -> np.ndarray:
    """‖I₃ − g_e‖_F for g_e = exp(z): √(4(1 − cos θ) + ‖p‖²), with 1 − cos θ = 2 sin²(θ/2) (no cancellation)."""
    z = np.atleast_2d(z)
    px, py, th = exp_pose_vec(z)
    return np.sqrt(8.0 * np.sin(0.5 * th) ** 2 + px * px + py * py)


def estimate_floor(y, tail: float = 0.25) -> float:
    """The level at which a decaying signal stops decaying: median of the last ``tail`` fraction of the run, or 0 if
    the signal is still decaying there (median of the last tenth < 0.2 × that of the tenth before the tail)."""
    y = np.asarray(y, float)
    n = max(3, int(len(y) * tail))
    m = max(2, int(len(y) * 0.1))
    if np.median(y[-m:]) < 0.2 * np.median(y[-n - m:-n]):
        return 0.0
    return float(np.median(y[-n:]))


def fit_decay_rate(t, y, *, upper: float | None = None, lower: float | None = None, floor: float | None = None,
                   floor_factor: float = 30.0) -> dict:
    """Fit y ≈ c e^{−rate t} by least squares on log y over the segment after y last exceeds ``upper`` and before it
    first falls below ``lower`` (default: floor_factor × the floor, the floor estimated from the tail).

    Returns rate (1/s), the window, the number of points, r² of the fit, and the floor."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    pos = y > 0
    if floor is None:
        floor = estimate_floor(y)
    if lower is None:
        lower = floor_factor * floor
    if upper is None:
        upper = float(y[0])
    above = np.nonzero(y > upper)[0]
    i0 = int(above[-1]) + 1 if above.size else 0
    below = np.nonzero((y < lower) & (np.arange(len(y)) >= i0))[0]
    i1 = int(below[0]) if below.size else len(y)
    idx = np.arange(i0, i1)
    idx = idx[pos[idx]]
    if idx.size < 5:
        return {"rate": float("nan"), "t0": float("nan"), "t1": float("nan"), "n": int(idx.size), "r2": float("nan"),
                "floor": floor, "upper": upper, "lower": lower}
    tt, ly = t[idx], np.log(y[idx])
    A = np.vstack([tt, np.ones_like(tt)]).T
    coef, *_ = np.linalg.lstsq(A, ly, rcond=None)
    resid = ly - A @ coef
    ss = float(np.sum((ly - ly.mean()) ** 2))
    r2 = 1.0 - float(np.sum(resid**2)) / ss if ss > 0 else float("nan")
    return {"rate": float(-coef[0]), "t0": float(tt[0]), "t1": float(tt[-1]), "n": int(idx.size), "r2": r2,
            "floor": floor, "upper": upper, "lower": lower, "log_c": float(coef[1])}


# ---------------------------------------------------------------------------------------------------------------
def unit_directions(n: int, dim: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    D = rng.normal(size=(n, dim))
    return D / np.linalg.norm(D, axis=1, keepdims=True)


def unicycle_local_runs(uni, gains: dict, reference=None, *, xi_d=(0.1, 0.0, 0.0), n_dirs: int = 16, r0: float = 1e-2,
                        h: float = 1e-3, t_end: float = 15.0, t_starts=(0.0,), every: int = 20, seed: int = 0,
                        sigma_scale: float = 1.0, progress: bool = False, kin=None, method: str = "rk4") -> dict:
    """Fixed-step RK4 of the unicycle error system from ‖(z, ς̄)‖ = r0 in ``n_dirs`` random directions (times each
    start time in ``t_starts`` for a time-varying reference). The state is re-charted when θ_e crosses ±π.
    ``kin``: the SE(2) kinematic controller (default: the paper's, from gains k_b, k_1, k_2). ``method``: "rk4"
    (fixed step h, the scheme of the FMUs) or a solve_ivp method (e.g. "DOP853", rtol 1e-11, atol 1e-15) on the
    flattened batch, for smooth closed loops only (no re-charting; output every ``every`` × h)."""
    m = UnicycleErrorModel(uni, gains["lambda"], gains["k_s"], gains.get("k_b", 10.0), gains.get("k_1", 0.01),
                           gains.get("k_2", 0.1), reference=reference, xi_d=xi_d, kin=kin)
    D = unit_directions(n_dirs, 5, seed)
    D[:, 3:] *= sigma_scale
    X0 = np.vstack([r0 * D for _ in t_starts])
    offs = np.repeat(np.asarray(t_starts, float), n_dirs)

    if reference is None:
        f = lambda t, X: m.f_batch(t, X)
    else:
        starts = np.asarray(t_starts, float)

        def f(t, X):
            xds = np.array([np.asarray(reference(t + s).xi_d, float) for s in starts])
            return m.f_batch(t, X, xi_d=np.repeat(xds, n_dirs, axis=0))

    def post(X):
        X[:, :3] = rechart_vec(X[:, :3])
        return X

    n_steps = int(round(t_end / h))
    if method == "rk4" and kernel.available() and (reference is None or isinstance(reference, Lemniscate)):
        rows = kernel.Rows()
        kind = "smooth_smc" if m.smooth else "paper"
        g = dict(gains) if kin is None else {"lambda": gains["lambda"], "k_s": gains["k_s"],
                                             **{k: getattr(kin, k) for k in ("k_1", "k_2", "k_12", "c_nu", "c_omega")}}
        for s0, X in zip(t_starts, np.split(X0, len(t_starts))):
            rows.add(X, g, kin=kind, xi_d=xi_d, lemniscate=reference, t0=s0)
        ts, Xs = kernel.rk4(rows, uni, h, n_steps, every=every)
    elif method == "rk4":
        ts, Xs = rk4_batch(f, 0.0, X0, h, n_steps, every=every, post=post)
    else:
        from scipy.integrate import solve_ivp

        shape = X0.shape
        ts = np.arange(0, n_steps // every + 1) * (every * h)
        sol = solve_ivp(lambda t, y: f(t, y.reshape(shape)).ravel(), (0.0, ts[-1]), X0.ravel(), method=method,
                        t_eval=ts, rtol=1e-11, atol=1e-15)
        if not sol.success:
            raise RuntimeError(f"unicycle_local_runs: {sol.message}")
        Xs = sol.y.T.reshape((len(ts),) + shape)
    K, N = Xs.shape[:2]
    flat = Xs.reshape(K * N, 5)
    pe = se2_pose_error_fro(flat[:, :3]).reshape(K, N)
    W = m.W_batch(flat).reshape(K, N)
    nz = np.linalg.norm(Xs[:, :, :3], axis=2)
    return {"t": ts, "X": Xs, "pose_error_fro": pe, "W": W, "z_norm": nz, "t_starts": offs, "r0": r0, "h": h,
            "method": method}


def chatter_floor(y, i_peak: int = 0, upper_fraction: float = 1e-2) -> float:
    """Floor of a fixed-step run of a discontinuous vector field: the median level after the first upward jump
    (y grows by > 1.5× between samples) once y has decayed below upper_fraction × peak; falls back to
    estimate_floor when there is no jump (still decaying, or a smooth system)."""
    y = np.asarray(y, float)
    peak = y[i_peak]
    for i in range(i_peak, len(y) - 1):
        if y[i] < upper_fraction * peak and y[i + 1] > 1.5 * y[i]:
            return float(np.median(y[i:]))
    return estimate_floor(y)


def summarize_unicycle_runs(runs: dict, floor_factor: float = 30.0, upper_fraction: float = 1e-2) -> dict:
    """Per-direction fits of ‖I − g_e‖_F between upper_fraction × its peak and floor_factor × the floor, plus the transient excursion max‖I − g_e‖_F / initial."""
    t, pe, W = runs["t"], runs["pose_error_fro"], runs["W"]
    fits, wfits = [], []
    for j in range(pe.shape[1]):
        y = pe[:, j]
        i_peak = int(np.argmax(y))
        fl = chatter_floor(y, i_peak, upper_fraction)
        # asymptotic local rate: fit after the excursion has decayed by 100× and above 30× the floor
        fits.append(fit_decay_rate(t, y, upper=upper_fraction * y[i_peak], floor=fl, floor_factor=floor_factor))
        wfits.append(fit_decay_rate(t, W[:, j], upper=upper_fraction * np.max(W[:, j]), floor=estimate_floor(W[:, j]),
                                    floor_factor=floor_factor))
    rates = np.array([f["rate"] for f in fits])
    wr = np.array([f["rate"] for f in wfits])
    excursion = np.max(pe, axis=0) / pe[0]
    floors = np.array([f["floor"] for f in fits])
    ok = np.isfinite(rates)
    return {
        "n_runs": int(pe.shape[1]),
        "rate_min": float(np.nanmin(rates)) if ok.any() else float("nan"),
        "rate_median": float(np.nanmedian(rates)) if ok.any() else float("nan"),
        "rate_max": float(np.nanmax(rates)) if ok.any() else float("nan"),
        "w_rate_median": float(np.nanmedian(wr)) if np.isfinite(wr).any() else float("nan"),
        "floor_median": float(np.median(floors)),
        "floor_max": float(np.max(floors)),
        "excursion_max": float(np.max(excursion)),
        "excursion_median": float(np.median(excursion)),
        "peak_pose_error": float(np.max(pe)),
        "initial_pose_error_median": float(np.median(pe[0])),
        "rates": rates.tolist(),
        "fits": fits,
    }


def log(msg: str) -> None:
    print(msg, file=_sys.stderr, flush=True)
