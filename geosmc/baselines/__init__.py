"""Baseline controllers with the geometric law's interface (evaluate(g, r, rdot, p, ref) -> (tau, diag)):
spacecraft — MRP PD feedback with feed-forward (Schaub & Junkins; ``mrp_pid``: with the integral term, a sampled-data
controller state) and quaternion sliding mode with a boundary layer
(Crassidis & Markley); unicycle — Kanayama et al. (1990) and Samson's time-varying tracker, each with a torque-level
backstepping inner loop. Gains: geosmc.baselines.gains (one rule, documented there)."""
from .kanayama import KanayamaGains, KanayamaTracking
from .mrp_feedback import MRPFeedback, MRPFeedbackGains, mrp_from_quaternion, mrp_shadow_switch, mrp_to_rotation
from .quaternion_smc import QuaternionSMCGains, QuaternionSlidingMode
from .samson import SamsonGains, SamsonTracking

SPACECRAFT_CONTROLLERS = ("geometric_smc", "mrp_pd", "mrp_pid", "quaternion_smc")
UNICYCLE_CONTROLLERS = ("geometric_smc", "kanayama", "samson")

__all__ = ["MRPFeedback", "MRPFeedbackGains", "QuaternionSlidingMode", "QuaternionSMCGains", "KanayamaTracking",
           "KanayamaGains", "SamsonTracking", "SamsonGains", "mrp_from_quaternion", "mrp_shadow_switch",
           "mrp_to_rotation", "SPACECRAFT_CONTROLLERS", "UNICYCLE_CONTROLLERS"]
