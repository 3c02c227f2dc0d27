"""Mechanical systems on a trivial principal bundle Q = G × M in reduced form (eqs. ShapeDyn–xi, CnShapeDyn–Cxi)."""
from .reduced_system import ReducedSystem
from .christoffel import christoffel, covariant_derivative

__all__ = ["ReducedSystem", "christoffel", "covariant_derivative"]
