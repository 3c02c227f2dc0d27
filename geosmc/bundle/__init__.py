"""Mechanical systems on a trivial principal bundle Q = G × M in reduced form (eqs. ShapeDyn–xi, CnShapeDyn–Cxi)."""
from .reduced_system import ConstantReducedSystem, ReducedSystem
from .christoffel import christoffel, covariant_derivative

__all__ = ["ReducedSystem", "ConstantReducedSystem", "christoffel", "covariant_derivative"]
