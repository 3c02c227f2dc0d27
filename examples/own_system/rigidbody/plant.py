"""A rigid body on SO(3) driven directly by body torques (thruster pairs, a torque actuator; no wheels).

geosmc's law acts on the shape equation of a reduced system on Q = G × M (``geosmc.bundle.ReducedSystem``), and a
body actuated directly on G has no shape. It is written with a *virtual* shape M = R³, r = ∫Ω dt:

- connection A = −I, so the body velocity ξ = −A ṙ + I⁻¹p is ξ = Ω = ṙ;
- no momentum (momentum_dim = 0: ξ is fixed by ṙ);
- metric 𝕄 = J (kg m²), constant (no Christoffel symbols), A† = A⁻¹ = −I;
- h(ṙ, ṙ) = 2 (JΩ) × Ω, so that the shape equation 𝕄 r̈ = ½ h + τ (geosmc's convention: the covector h enters
  with ½, as in the paper's eq. ShapeDyn) is Euler's equation J Ω̇ = (JΩ) × Ω + τ.

The law's sliding variable is then ς = Ω + λ log(g_e) − Ad_{g_e⁻¹} ξ_d, and at the identity its closed loop is
ẋ = −λx + ς, ς̇ = −k_s ς − ½ J⁻¹ x (Hess V_G(e) = ½ I for the SO(3) log controller): per principal inertia J_i the
poles are the roots of (s + λ)(s + k_s) + 1/(2 J_i).
"""
from __future__ import annotations

import numpy as np

from geosmc.bundle import ConstantReducedSystem
from geosmc.lie import SO3


class RigidBody(ConstantReducedSystem):
    """Q = SO(3) × R³ (virtual shape), A = −I, 𝕄 = J, no momentum.

    Parameters
    ----------
    J : array_like, shape (3, 3)
        Inertia about the body axes, kg m², symmetric positive definite.
    """

    group = SO3
    shape_dim = 3
    momentum_dim = 0
    constrained = False

    def __init__(self, J=((2.0, 0.0, 0.0), (0.0, 3.0, 0.0), (0.0, 0.0, 4.0))):
        J = np.asarray(J, float)
        if J.shape != (3, 3) or not np.all(np.isfinite(J)) or not np.allclose(J, J.T):
            raise ValueError(f"J: expected a finite symmetric 3x3 inertia, got {J.tolist()}")
        if np.min(np.linalg.eigvalsh(J)) <= 0:
            raise ValueError(f"J: must be positive definite (eigenvalues {np.linalg.eigvalsh(J).tolist()})")
        self.J = J
        self._A = -np.eye(3)
        self._A_dagger = -np.eye(3)
        self._M = J.copy()

    def h(self, r, rdot, xi, p):
        """2 (JΩ) × Ω (N m), Ω = ṙ: with the shape equation's ½, Euler's gyroscopic torque."""
        Om = np.asarray(rdot, float)
        return 2.0 * np.cross(self.J @ Om, Om)

    def outputs(self, g, r, rdot, p) -> dict:
        """The series recorded on every row of a run (result.csv's columns ``R[1..9]``, ``Omega[1..3]``)."""
        return {"R": np.asarray(g, float).reshape(9).copy(), "Omega": np.asarray(rdot, float).copy()}

    def params(self) -> dict:
        """The plant's parameters, as recorded in the run's meta."""
        return {"J": self.J.tolist()}
