"""Pieces shared by every baseline law: their base class (``BaselineLaw``: the model, the gains, the call), the
gains' record names and range checks (``MatchedRates``), the input check, the diagnostics dict the simulator records
and the torque clip. A system's own baselines, and what they share, live in its kit's folder
(``geosmc/systems/<name>/``).

Every baseline law has the interface of geosmc.control.SlidingModeTracking: attributes ``system`` and ``gains``
(with ``lambda_``, ``k_s``, ``tau_max`` so that geosmc.simulate.record can store them; for a baseline ``lambda_`` and
``k_s`` are the rates the gain-matching rule assigned, see geosmc.baselines.gains), ``__call__`` and
``evaluate(g, r, rdot, p, ref, check=True) -> (tau, diag)``.

Diagnostics of a baseline (same keys as the geometric law):
  pose_error_fro  ‖I − g_e‖_F, g_e = g_d⁻¹g (the same error for every controller)
  xi_e            ξ − Ad_{g_e⁻¹}ξ_d (body frame)
  xi_aux          ξ − ξ_d
  varsigma        the law's own sliding / velocity-error variable, NaN where the law has none
  V_G, W, dW_dt_theory  the law's own kinematic Lyapunov function, its full Lyapunov function and the exact dW/dt of
                  the unsaturated closed loop (units differ between laws; not comparable across controllers)
"""
from __future__ import annotations

import numpy as np

from ..validation import finite_array


class MatchedRates:
    """The simulator's record names of a baseline's gains: ``lambda_`` and ``k_s`` are the local decay rates
    ``rates = (alpha, beta)`` (1/s) the gain-matching rule placed (geosmc.baselines.gains); a baseline with an
    inner loop of its own reports that loop's gain ``k_s_inner`` as ``k_s``."""

    @property
    def lambda_(self):
        return self.rates[0]

    @property
    def k_s(self):
        return getattr(self, "k_s_inner", self.rates[1])

    def _check(self, check, *names) -> None:
        """Each field of ``names`` through ``check(name, value)`` (geosmc.validation: positive, nonnegative, …),
        which names the gain in its ValueError; the checked value is stored (a frozen dataclass's field)."""
        for n in names:
            object.__setattr__(self, n, check(n, getattr(self, n)))


class BaselineLaw:
    """What every baseline law's object holds: ``system`` (the law's model of the plant) and ``gains``, and
    ``law(g, r, ṙ, p, ref)`` = ``evaluate(...)[0]``. A subclass implements ``evaluate`` and says which plant it needs:
    ``accepts(system)`` and the phrase ``needs`` of the ValueError for any other (default: any plant).

    Parameters
    ----------
    system : ReducedSystem
        The law's model of the plant.
    gains : object
        The law's gains (a frozen dataclass with ``lambda_``, ``k_s``, ``tau_max``: ``MatchedRates``).

    Raises
    ------
    ValueError
        ``system`` is not a plant the law accepts.
    """

    name = "baseline"
    needs = "its plant"

    def __init__(self, system, gains):
        if not self.accepts(system):
            raise ValueError(f"system: {type(self).__name__} needs {self.needs}")
        self.system = system
        self.gains = gains

    @staticmethod
    def accepts(system) -> bool:
        return True

    def __call__(self, g, r, rdot, p, ref):
        return self.evaluate(g, r, rdot, p, ref)[0]

    def evaluate(self, g, r, rdot, p, ref, *, check: bool = True):
        raise NotImplementedError


def check_inputs(g, r, rdot, p, ref):
    for name, v in (("g", g), ("r", r), ("rdot", rdot), ("p", p), ("g_d", ref.g_d), ("xi_d", ref.xi_d),
                    ("xi_d_dot", ref.xi_d_dot)):
        finite_array(name, v)


def make_diag(G, g_e, xi, xi_e, xi_d, tau, varsigma, V_G, W, dW_dt, **extra) -> dict:
    varsigma = np.asarray(varsigma, dtype=float)
    d = {
        "g_e": g_e,
        "xi": xi,
        "xi_e": xi_e,
        "xi_aux": xi - np.asarray(xi_d, dtype=float),
        "varsigma": varsigma,
        "tau": tau,
        "V_G": float(V_G),
        "W": float(W),
        "dW_dt_theory": float(dW_dt),
        "pose_error_fro": float(np.linalg.norm(np.eye(G.matrix(g_e).shape[0]) - G.matrix(g_e))),
        "xi_e_norm": float(np.linalg.norm(xi_e)),
        "varsigma_norm": float(np.linalg.norm(varsigma)),
        "tau_norm": float(np.linalg.norm(tau)),
    }
    d.update(extra)
    return d


def clip(tau, tau_max: float):
    return np.clip(tau, -tau_max, tau_max) if tau_max > 0 else tau
