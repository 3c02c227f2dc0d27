"""Baseline controllers with the geometric law's interface (evaluate(g, r, rdot, p, ref) -> (tau, diag)):
spacecraft — MRP PD feedback with feed-forward (Schaub & Junkins; ``mrp_pid``: with the integral term, a sampled-data
controller state) and quaternion sliding mode with a boundary layer
(Crassidis & Markley); unicycle — Kanayama et al. (1990) and Samson's time-varying tracker, each with a torque-level
backstepping inner loop. Gains: geosmc.baselines.gains (one rule, documented there)."""
from .kanayama import KanayamaGains, KanayamaTracking
from .mrp_feedback import MRPFeedback, MRPFeedbackGains, mrp_from_quaternion, mrp_shadow_switch, mrp_to_rotation
from .quaternion_smc import QuaternionSMCGains, QuaternionSlidingMode
from .samson import SamsonGains, SamsonTracking

from . import gains as _rule

# The controllers geosmc compare runs, per system, in table order: name -> the law on the controllers' model ``S``
# tuned by the gain-matching rule (geosmc.baselines.gains) at the kinematic rate ``a`` and the reaching rate ``b``
# (1/s), with the torque limit ``tau_max`` (N m) and ``ctx`` = {"nu_bar" (m/s), "k_1"} for the unicycle; None is the
# geometric law with the spec's own gains. One line here registers a controller.
CONTROLLERS = {
    "spacecraft": {
        "geometric_smc": None,
        "mrp_pd": lambda S, a, b, tau_max, ctx: MRPFeedback(S, _rule.mrp_gains(S.J, a, b, tau_max)),
        "mrp_pid": lambda S, a, b, tau_max, ctx: MRPFeedback(S, _rule.mrp_pid_gains(S.J, a, b, tau_max)),
        "quaternion_smc": lambda S, a, b, tau_max, ctx: QuaternionSlidingMode(
            S, _rule.quaternion_smc_gains(S.J, a, b, tau_max)),
    },
    "unicycle": {
        "geometric_smc": None,
        "kanayama": lambda S, a, b, tau_max, ctx: KanayamaTracking(
            S, _rule.kanayama_gains(a, b, ctx["nu_bar"], ctx["k_1"], tau_max)),
        "samson": lambda S, a, b, tau_max, ctx: SamsonTracking(
            S, _rule.samson_gains(a, b, ctx["nu_bar"], ctx["k_1"], tau_max)),
    },
}
SPACECRAFT_CONTROLLERS = tuple(CONTROLLERS["spacecraft"])
UNICYCLE_CONTROLLERS = tuple(CONTROLLERS["unicycle"])

__all__ = ["MRPFeedback", "MRPFeedbackGains", "QuaternionSlidingMode", "QuaternionSMCGains", "KanayamaTracking",
           "KanayamaGains", "SamsonTracking", "SamsonGains", "mrp_from_quaternion", "mrp_shadow_switch",
           "mrp_to_rotation", "CONTROLLERS", "SPACECRAFT_CONTROLLERS", "UNICYCLE_CONTROLLERS"]
