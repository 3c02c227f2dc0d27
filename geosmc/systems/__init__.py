"""The paper's two examples and a shape-dependent-metric testbed, as instances of ReducedSystem."""
from .spacecraft import Spacecraft
from .unicycle import Unicycle
from .arm_testbed import ArmTestbed

__all__ = ["Spacecraft", "Unicycle", "ArmTestbed"]
