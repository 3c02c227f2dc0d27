"""TG = G × 𝔤 with σ₁ * σ₂ = (g₁g₂, ξ₁ + ξ₂ + λξ_u(g₁) + λξ_u(g₂) − λξ_u(g₁g₂)) (Lemma 3.1 (i)).

The map φ(g, ξ) = (g, ξ + λξ_u(g)) turns this operation into the direct product G × (𝔤, +):
φ(σ₁ * σ₂) = φ(σ₁)·φ(σ₂). Consequences (measured in tests/test_tangent_group.py):
- associativity and the identity (e, 0) need only ξ_u(e) = 0 (property (i));
- the inverse is σ⁻¹ = (g⁻¹, −ξ − λ(ξ_u(g) + ξ_u(g⁻¹))); it reduces to (g⁻¹, −ξ) exactly when property (ii) holds;
- G_SL = {ξ = −λξ_u(g)} = φ⁻¹(G × {0}) is closed under * and inverse for ANY ξ_u with ξ_u(e) = 0 — algebraically
  property (ii) is not needed. What SE(2)'s controller breaks is smoothness: ξ_u is discontinuous at v_z = 0 and
  where z_x changes sign, so TG is not a Lie group (the operation is not continuous) and G_SL is not an embedded
  submanifold there, and the naive inverse (g⁻¹, −ξ) leaves G_SL.
"""
from __future__ import annotations

import numpy as np


class TangentGroup:
    """The Lie group TG = G × 𝔤 of Lemma 3.1 and its sliding subgroup G_SL = {ξ = −λ ξ_u(g)}.

    Parameters
    ----------
    kin : KinematicController
        The kinematic controller ξ_u on G.
    lambda_ : float
        λ of the product σ₁ * σ₂ = (g₁g₂, ξ₁ + ξ₂ + λ(ξ_u(g₁) + ξ_u(g₂) − ξ_u(g₁g₂))), 1/s (> 0).

    Raises
    ------
    ValueError
        ``lambda_`` not a positive finite number.
    """
    def __init__(self, kin, lambda_: float):
        from ..validation import positive

        self.kin = kin
        self.G = kin.group
        self.lam = positive("lambda", lambda_)

    def identity(self):
        return (self.G.identity(), np.zeros(self.G.dim))

    def multiply(self, s1, s2):
        (g1, x1), (g2, x2) = s1, s2
        g12 = self.G.multiply(g1, g2)
        u = self.kin.xi_u
        return g12, x1 + x2 + self.lam * (u(g1) + u(g2) - u(g12))

    def inverse(self, s):
        g, x = s
        gi = self.G.inverse(g)
        return gi, -x - self.lam * (self.kin.xi_u(g) + self.kin.xi_u(gi))

    def naive_inverse(self, s):
        """(g⁻¹, −ξ): the inverse only if ξ_u is odd (property (ii))."""
        g, x = s
        return self.G.inverse(g), -np.asarray(x, dtype=float)

    def sliding_element(self, g):
        """The element of G_SL over g: (g, −λξ_u(g))."""
        return g, -self.lam * self.kin.xi_u(g)

    def distance_to_sliding(self, s) -> float:
        """‖ξ + λξ_u(g)‖ (zero iff s ∈ G_SL)."""
        g, x = s
        return float(np.linalg.norm(np.asarray(x) + self.lam * self.kin.xi_u(g)))

    def to_direct_product(self, s):
        """φ(g, ξ) = (g, ξ + λξ_u(g))."""
        g, x = s
        return g, np.asarray(x) + self.lam * self.kin.xi_u(g)
