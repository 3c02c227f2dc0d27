"""The gain-matching rule: every controller gets the same local decay-rate budget (α, β) taken from the geometric
law it is compared with.

How a system's baselines turn (α, β) into their gains is that system's part of the rule, in its kit's folder
(``geosmc/systems/<name>/gain_rule.py``, ``SystemKit.matching_rule``: compare.html prints it after ``RULE``); the gain
functions once exported here resolve through the registry (``SystemKit.moved``). Generic here: ``RULE``, the peak
rule (``PEAK_RULE``, ``match_peak``).
"""
from __future__ import annotations

import math

import numpy as np

from ..validation import positive

RULE = __doc__.split("\n\n", 1)[0] + "\n\n"


_GENERIC = ["RULE", "PEAK_RULE", "match_peak"]


def __getattr__(name):
    from ..systems.kit import moved, moved_names

    if name == "__all__":  # the generic names, then the kits' moved ones (``from geosmc.baselines.gains import *``)
        return _GENERIC + [n for n in moved_names(__name__) if n not in _GENERIC]
    return moved(__name__, name)


def __dir__():
    return sorted(set(globals()) | set(__getattr__("__all__")))


PEAK_RULE = """Alternative rule "peak" (--gain-rule peak): the same family of gains as above with the kinematic rate α
of each baseline (β, c_V and the rest unchanged) chosen by bisection on log α so that its peak applied ‖τ‖ on the
scenario, over the window [0, T_w] (the kit's ``peak_window(t_end)``, t_end by default), equals the geometric law's
peak over the same window (relative tolerance 1e-3 on α). The full-run peak is reported; the table says when it differs.
Controllers that keep the spec's own gains (a kit marks their makers ``SystemKit.own_gains``) are tuned by neither rule."""


def match_peak(make_law, alpha0: float, target: float, peak_of, *, factor: float = 10.0, rtol: float = 1e-3):
    """α in [α₀/factor, α₀·factor] with peak_of(make_law(α)) = target, by bisection on log α (peak increasing in
    α; a non-finite peak — the loop diverged — counts as too large). Raises ValueError when the target is not
    bracketed (e.g. a peak set by feed-forward, not by α)."""
    alpha0, target = positive("alpha0", alpha0), positive("target", target)

    def excess(a):
        with np.errstate(all="ignore"):
            v = float(peak_of(make_law(a)))
        return v - target if math.isfinite(v) else math.inf

    lo, hi = alpha0 / factor, alpha0 * factor
    f_lo, f_hi = excess(lo), excess(hi)
    if not (f_lo < 0 < f_hi) and abs(f_hi - f_lo) <= rtol * target:
        raise ValueError(f"peak rule: the peak ‖τ‖ does not depend on α ∈ [{lo:.3g}, {hi:.3g}] ({f_lo + target:.4g}, "
                         f"{f_hi + target:.4g} N m; the geometric law's {target:.4g} N m): the feed-forward or the "
                         f"initial rate error sets it, so no α matches it; use --gain-rule rate")
    if not (f_lo < 0 < f_hi):
        raise ValueError(f"peak rule: target peak {target:.4g} N m not bracketed by α ∈ [{lo:.3g}, {hi:.3g}] "
                         f"(peaks {f_lo + target:.4g}, {f_hi + target:.4g} N m)")
    while hi / lo > 1.0 + rtol:
        mid = math.sqrt(lo * hi)
        if excess(mid) < 0:
            lo = mid
        else:
            hi = mid
    return math.sqrt(lo * hi)
