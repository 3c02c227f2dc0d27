"""Gain sweep: margin of the Lyapunov bound over a grid of (λ, k_s)."""
from __future__ import annotations

import numpy as np

from .bounds import spacecraft_bounds, so3_y_inf
from .empirical import log
from .linear import poles_and_damping, linearize_analytic
from .models import spacecraft_closed_loop


def spacecraft_gain_sweep(sc, lambdas, k_ss, *, y_info=None, gradient_sign: float = 1.0, progress: bool = True) -> dict:
    """For each (λ, k_s): measured rate −max Re λ(A_cl), the state-rate bound min{λ y_inf, 2k_s}/2, the margin
    (measured − bound, 1/s) and the ratio measured/bound."""
    y_info = y_info or so3_y_inf()
    lambdas, k_ss = np.asarray(lambdas, float), np.asarray(k_ss, float)
    meas = np.zeros((len(k_ss), len(lambdas)))
    bnd = np.zeros_like(meas)
    for i, ks in enumerate(k_ss):
        if progress:
            log(f"[sweep] spacecraft k_s = {ks:.4g} ({i + 1}/{len(k_ss)})")
        for j, lam in enumerate(lambdas):
            sys = spacecraft_closed_loop(sc, lam, ks, gradient_sign=gradient_sign)
            meas[i, j] = poles_and_damping(linearize_analytic(sys))["measured_rate"]
            bnd[i, j] = spacecraft_bounds(sc, lam, ks, y_info=y_info)["bound_state_rate"]
    return {"lambda": lambdas.tolist(), "k_s": k_ss.tolist(), "measured_rate": meas, "bound_state_rate": bnd,
            "margin": meas - bnd, "ratio": meas / bnd}
