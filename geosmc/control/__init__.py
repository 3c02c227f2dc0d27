"""The sliding-mode tracking law (Thm 3.3, eq. TckCtrl) and its nonholonomic version (Thm 4.2, eq. nhTckCtrl); the
integral law of issue 18 (integral_sliding_mode)."""
from .sliding_mode import SlidingModeGains, SlidingModeTracking, Reference
from .integral_sliding_mode import IntegralSlidingModeGains, IntegralSlidingModeTracking

__all__ = ["SlidingModeGains", "SlidingModeTracking", "Reference", "IntegralSlidingModeGains",
           "IntegralSlidingModeTracking"]
