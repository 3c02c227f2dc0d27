"""Reference trajectories with analytic derivatives: (g_d, ξ_d, ξ̇_d) at any t."""
from .lemniscate import Lemniscate
from .attitude import RestToRestSlew, MultiAxisTracking, ConstantAttitude
from .planar import StraightLine, Circle

__all__ = ["Lemniscate", "RestToRestSlew", "MultiAxisTracking", "ConstantAttitude", "StraightLine", "Circle"]
