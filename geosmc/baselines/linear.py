"""Linearization at the identity of any law's closed loop with its plant (python-control), in coordinates shared by
every controller of a system so that the poles are comparable: the chart of the law's system is its kit's
(``SystemKit.linear_field``, e.g. ``geosmc/systems/<name>/linear.py``), else the generic chart of
geosmc.analysis.generic_linear (z = log g_e, ṙ at rest; ``generic_field``).

The law is evaluated as coded (no hand-derived model), without actuator limits. ``jacobian`` also returns the spread of
the Jacobian over finite-difference steps: a smooth loop gives a step-independent matrix; a loop without a limit of its
Jacobian at e (docs/errata.md, "Where the paper is wrong" 6) does not, and is reported as having no Jacobian.
"""
from __future__ import annotations

import numpy as np
import control


def __getattr__(name):  # the kits' charts, under the names this module exported before they moved
    from ..systems.kit import moved

    return moved(__name__, name)


def generic_field(law):
    """The closed loop at rest in the chart of geosmc.analysis.generic_linear (z = log g_e, ṙ; shape and momentum
    held at 0; a law's controller state appended, analysis.integral_linear); the torque-disturbance input is not
    modelled there (zero columns of B)."""
    from ..analysis.generic_linear import _closed_loop_rhs

    S = law.system
    init = getattr(law, "initial_controller_state", None)
    if init is not None and init() is not None:  # e.g. the integral SMC's z
        from ..analysis.integral_linear import field

        f, N = field(law)
        return (lambda t, x, u, params=None: f(t, x)), N, S.shape_dim
    rhs, n, m = _closed_loop_rhs(law, np.zeros(S.shape_dim), np.zeros(S.momentum_dim))
    return (lambda t, x, u, params=None: rhs(x)[0]), n + m, m


def kit_field(law, nu: float, kit=None):
    """(f, number of states, number of inputs) of ``law``'s closed loop in the chart of ``kit`` (a SystemKit or its
    name: the law's system's kit, ``SystemKit.linear_field``), or None when that kit has no chart of its own.
    Without ``kit``: the kit whose package holds the class of the law's plant (``law.system``), else None."""
    from ..systems import kit as registry

    if kit is None:
        kit = _owner(type(law.system).__module__, registry.kits())
        if kit is None:
            return None
    k = registry.get(kit) if isinstance(kit, str) else kit
    return k.linear_field(law, nu)


def _owner(module: str, kits):
    """The kit whose package (its class's module's package) holds ``module``, or None."""
    for k in kits:
        package = type(k).__module__.rpartition(".")[0]
        if package and (module == package or module.startswith(package + ".")):
            return k
    return None


def closed_loop(law, *, nu: float = 0.1, kit=None) -> control.NonlinearIOSystem:
    """The law's closed loop as a NonlinearIOSystem (inputs: a torque disturbance on the shape, outputs: the state);
    ``kit``: the law's system's kit (its chart, else the generic one; :func:`kit_field`)."""
    field = kit_field(law, nu, kit)
    # no kit's chart: the generic one (z = log g, ṙ) at rest (geosmc.analysis.generic_linear)
    f, n, m = field if field is not None else generic_field(law)
    return control.nlsys(lambda t, x, u, params: f(t, x, u), lambda t, x, u, params: x, states=n, inputs=m,
                         outputs=n, name=getattr(law, "name", type(law).__name__))


def jacobian(law, *, nu: float = 0.1, eps_list=(1e-4, 1e-6, 1e-8), kit=None) -> dict:
    """control.linearize at the identity for several steps. Returns {"A", "poles" (sorted by real part, descending),
    "rate" (−max Re λ), "relative_spread", "smooth"}; poles and rate are NaN when the Jacobian depends on the step
    (relative spread > 1e-3). ``kit``: the law's system's kit, whose chart is used (:func:`kit_field`)."""
    sys = closed_loop(law, nu=nu, kit=kit)
    mats = [np.asarray(control.linearize(sys, np.zeros(sys.nstates), np.zeros(sys.ninputs), eps=e).A)
            for e in eps_list]
    ref = mats[1]
    scale = max(float(np.max(np.abs(m))) for m in mats)
    spread = max(float(np.max(np.abs(m - ref))) for m in mats) / max(scale, 1e-300)
    smooth = bool(spread < 1e-3)
    if smooth:
        poles = np.linalg.eigvals(ref)
        poles = poles[np.argsort(-poles.real)]
        rate = float(-np.max(poles.real))
    else:
        poles, rate = np.full(sys.nstates, np.nan + 0j), float("nan")
    return {"A": ref, "poles": poles, "rate": rate, "relative_spread": spread, "smooth": smooth}
