"""The sliding-mode tracking law (Thm 3.3, eq. TckCtrl) and its nonholonomic version (Thm 4.2, eq. nhTckCtrl)."""
from .sliding_mode import SlidingModeGains, SlidingModeTracking, Reference

__all__ = ["SlidingModeGains", "SlidingModeTracking", "Reference"]
