"""The Lie group TG = G × 𝔤 of Lemma 3.1 and its sliding subgroup G_SL."""
from .tangent_group import TangentGroup

__all__ = ["TangentGroup"]
