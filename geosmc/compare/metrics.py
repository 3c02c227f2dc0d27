"""Comparison metrics on the per-step log of a sampled-data run (t_k = k h, τ_k held over [t_k, t_k + h)).

e_k = ‖I − g_e(t_k)‖_F (dimensionless), τ_k the applied wheel torque (after the actuator limits), N m.
  settling_time(δ)   the first t_k after which e stays ≤ δ up to t_end (NaN: never settles; 0: always below)
  rms_after_settling √mean(e_k²) over t_k ≥ settling_time(1e-3) (NaN when it never settles)
  peak_tau           max_k ‖τ_k‖₂, N m;   integral_tau2 = Σ_k ‖τ_k‖₂² h = ∫‖τ‖²dt (exact under the ZOH), N² m² s
  peak_wheel_speed   max_k max_i |ṙ_i(t_k)| (spacecraft φ̇, unicycle σ̇), rad/s
  time_in_saturation h · #{k : some |τ_k,i| ≥ τ_max or the wheel-speed cut is active}, s (0 without limits)
  chattering         Σ_{k ≥ k_s} ‖τ_{k+1} − τ_k‖₁ / (t_end − t_s): total variation of τ per second after settling
                     (t_s = settling_time(1e-3)), N m/s; NaN when it never settles
"""
from __future__ import annotations

import math

import numpy as np

THRESHOLDS = (1e-3, 1e-6)


def settling_time(t, e, delta: float) -> float:
    """The first sample time after which ``e`` stays ≤ ``delta`` up to the end.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times t_k, s.
    e : array_like, shape (N,)
        The error e_k = ‖I − g_e(t_k)‖_F.
    delta : float
        The threshold.

    Returns
    -------
    float
        s; 0 when e is always below, NaN when it never settles.

    Examples
    --------
    >>> settling_time([0.0, 1.0, 2.0, 3.0], [1.0, 0.5, 1e-4, 1e-5], 1e-3)
    2.0
    """
    t, e = np.asarray(t, float), np.asarray(e, float)
    above = np.nonzero(e > delta)[0]
    if above.size == 0:
        return 0.0
    k = int(above[-1]) + 1
    return float(t[k]) if k < t.size else math.nan


def metrics(t, e, tau_cmd, tau_applied, rdot, h: float, tau_max: float = 0.0) -> dict:
    """The comparison metrics of one sampled-data run (the module docstring defines each).

    Parameters
    ----------
    t : array_like, shape (N,)
        Communication times t_k = k h, s.
    e : array_like, shape (N,)
        Pose error ‖I − g_e(t_k)‖_F.
    tau_cmd : array_like, shape (N, m)
        Commanded torque at t_k, N m.
    tau_applied : array_like, shape (N, m)
        Applied torque (after the actuator limits), N m.
    rdot : array_like, shape (N, m)
        Shape (wheel) speeds, rad/s.
    h : float
        The communication step, s.
    tau_max : float, optional
        The torque limit, N m (0 = none).

    Returns
    -------
    dict
        ``settling_time_0.001_s``, ``settling_time_1e-06_s``, ``rms_error_after_settling``, ``chattering_Nm_per_s``,
        ``peak_tau_Nm``, ``integral_tau2_N2m2s``, ``peak_wheel_speed_rad_s``, ``time_in_saturation_s``,
        ``final_pose_error``.
    """
    t, e = np.asarray(t, float), np.asarray(e, float)
    tau_cmd, tau = np.asarray(tau_cmd, float), np.asarray(tau_applied, float)
    rdot = np.asarray(rdot, float)
    t_end = float(t[-1] + h)
    out = {f"settling_time_{d:g}_s": settling_time(t, e, d) for d in THRESHOLDS}
    ts = out["settling_time_0.001_s"]
    if math.isnan(ts):
        out["rms_error_after_settling"] = math.nan
        out["chattering_Nm_per_s"] = math.nan
    else:
        k = int(np.searchsorted(t, ts - 1e-12 * max(1.0, ts)))
        out["rms_error_after_settling"] = float(np.sqrt(np.mean(e[k:] ** 2)))
        tv = float(np.sum(np.abs(np.diff(tau[k:], axis=0)))) if t.size - k > 1 else 0.0
        out["chattering_Nm_per_s"] = tv / max(t_end - ts, h)
    tn = np.linalg.norm(tau, axis=1)
    out["peak_tau_Nm"] = float(np.max(tn))
    out["integral_tau2_N2m2s"] = float(np.sum(tn ** 2) * h)
    out["peak_wheel_speed_rad_s"] = float(np.max(np.abs(rdot)))
    sat = np.any(np.abs(tau - tau_cmd) > 0, axis=1)
    if tau_max > 0:
        sat |= np.any(np.abs(tau_cmd) >= tau_max * (1 - 1e-12), axis=1)
    out["time_in_saturation_s"] = float(np.count_nonzero(sat) * h)
    out["final_pose_error"] = float(e[-1])
    return out
