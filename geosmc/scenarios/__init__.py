"""Runnable scenarios: the paper's unicycle (Table 1) and the project's spacecraft slew and tracking runs."""
from .unicycle import paper_unicycle, UNICYCLE_GAINS
from .spacecraft import spacecraft_scenario, SPACECRAFT_GAINS

__all__ = ["paper_unicycle", "UNICYCLE_GAINS", "spacecraft_scenario", "SPACECRAFT_GAINS"]
