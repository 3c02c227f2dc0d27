"""Baseline controllers with the geometric law's interface (evaluate(g, r, rdot, p, ref) -> (tau, diag)):
spacecraft — MRP PD feedback with feed-forward (Schaub & Junkins; ``mrp_pid``: with the integral term, a sampled-data
controller state) and quaternion sliding mode with a boundary layer
(Crassidis & Markley); unicycle — Kanayama et al. (1990) and Samson's time-varying tracker, each with a torque-level
backstepping inner loop. Gains: geosmc.baselines.gains (one rule, documented there). A system's own baseline
derives from ``BaselineLaw`` (model, gains, call) and its gains from ``MatchedRates`` (record names, range checks)."""
from ._common import BaselineLaw, MatchedRates
from .kanayama import KanayamaGains, KanayamaTracking
from .mrp_feedback import MRPFeedback, MRPFeedbackGains, mrp_from_quaternion, mrp_shadow_switch, mrp_to_rotation
from .quaternion_smc import QuaternionSMCGains, QuaternionSlidingMode
from .samson import SamsonGains, SamsonTracking




class _Controllers(dict):
    """system kind -> {name: maker} of the controllers ``geosmc compare`` runs (each kit's ``baselines``, the same
    dict object: one line in it registers a controller; geosmc.systems.kit)."""

    def __missing__(self, kind):
        from ..systems import kit

        return kit.get(kind).baselines

    def __iter__(self):
        from ..systems import kit

        return iter(kit.names())

    def items(self):
        return [(k, self[k]) for k in self]


CONTROLLERS = _Controllers()


def __getattr__(name):  # the paper kits' controller names, kept for existing callers
    if name in ("SPACECRAFT_CONTROLLERS", "UNICYCLE_CONTROLLERS"):
        return tuple(CONTROLLERS[name.split("_")[0].lower()])
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = ["MRPFeedback", "MRPFeedbackGains", "QuaternionSlidingMode", "QuaternionSMCGains", "KanayamaTracking",
           "KanayamaGains", "SamsonTracking", "SamsonGains", "mrp_from_quaternion", "mrp_shadow_switch",
           "mrp_to_rotation", "CONTROLLERS", "SPACECRAFT_CONTROLLERS", "UNICYCLE_CONTROLLERS", "BaselineLaw",
           "MatchedRates"]
