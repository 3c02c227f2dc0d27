"""Sample a group and measure, for each property (i)–(iv) of Def. 3.1, the worst case found.

The checker reports what it measures; it does not decide the paper is right. For SE(2) it finds property (ii)
violated (β is even, not odd) and property (i) holding only at the single point e (ξ_u has no limit there).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np



def sample_group(group, n: int, rng: np.random.Generator, scale: float = 1.0) -> list:
    """n elements of ``group`` from its checker mixture (``MatrixLieGroup.sample``): uniform, near the identity
    (|ξ| ~ 1e-7 … 1e-2) and near the cut locus; translations in a box of half width ``scale`` m."""
    return group.sample(rng, n, scale)


@dataclass
class PropertyReport:
    """The measured worst cases of properties (i)–(iv) of Def. 3.1 (what :func:`check_properties` returns).

    Parameters
    ----------
    controller : str
        The controller's class name.
    n_samples : int
        Number of group elements sampled.
    properties : dict
        Property name -> ``{"worst": float, "holds": bool, "detail": str}``.
    """

    controller: str
    n_samples: int
    properties: dict = field(default_factory=dict)

    def summary(self) -> str:
        lines = [f"{self.controller}: {self.n_samples} samples"]
        for k, v in self.properties.items():
            lines.append(f"  ({k}) {'holds' if v['holds'] else 'VIOLATED'}: worst = {v['worst']:.3g}  {v['detail']}")
        return "\n".join(lines)


def check_properties(kin, n: int = 2000, seed: int = 0, tol: float = 1e-9, in_U=None) -> PropertyReport:
    """Measure properties (i)–(iv) of Def. 3.1 and the correctness of dV (against central differences of V).

    Parameters
    ----------
    kin : KinematicController
        The controller to check.
    n : int, optional
        Number of sampled group elements (several regimes: near e, generic, near the singular set).
    seed : int, optional
        Seed of the sampler (``numpy.random.default_rng``).
    tol : float, optional
        Tolerance of the equalities (i), (ii) and of dV against finite differences.
    in_U : callable, optional
        Predicate g -> bool selecting the neighbourhood U of (iv) (default: every sample off O with V > 0).

    Returns
    -------
    PropertyReport

    Examples
    --------
    >>> from geosmc import SO3LogController, check_properties
    >>> rep = check_properties(SO3LogController(), n=200)
    >>> all(p["holds"] for p in rep.properties.values())
    True
    """
    G = kin.group
    rng = np.random.default_rng(seed)
    gs = sample_group(G, n, rng)
    e = G.identity()
    rep = PropertyReport(type(kin).__name__, n)

    # (i) at e, and along rays into e (continuity of ξ_u at e, needed for ξ_u to be a smooth feedback)
    at_e = float(np.linalg.norm(kin.xi_u(e)))
    ray = 0.0
    for _ in range(64):
        v = rng.normal(size=G.dim)
        v /= np.linalg.norm(v)
        ray = max(ray, float(np.linalg.norm(kin.xi_u(G.exp(1e-9 * v)))))
    rep.properties["i"] = {"worst": at_e, "holds": at_e <= tol,
                           "detail": f"|ξ_u(e)| = {at_e:.3g}; sup |ξ_u(exp(1e-9 η))| over 64 unit η = {ray:.3g}"
                                     + (" (no limit at e)" if ray > 1e-6 else " (continuous at e)")}

    # (ii) oddness
    odd = [float(np.linalg.norm(kin.xi_u(G.inverse(g)) + kin.xi_u(g))) for g in gs]
    k = int(np.argmax(odd))
    rep.properties["ii"] = {"worst": odd[k], "holds": odd[k] <= 1e-9 * max(1.0, float(np.linalg.norm(kin.xi_u(gs[k])))),
                            "detail": f"max |ξ_u(g⁻¹) + ξ_u(g)|; at log(g) = {np.round(G.log(gs[k]), 4).tolist()}"}

    # (iii) descent off O ∪ {e}
    regular = [g for g in gs if not kin.in_singular_set(g, 1e-6) and kin.V(g) > 0]
    desc = np.array([kin.descent_rate(g) for g in regular])
    k = int(np.argmax(desc))
    rep.properties["iii"] = {"worst": float(desc[k]), "holds": bool(desc[k] < 0),
                             "detail": f"max ⟨dV, −gξ_u⟩ over {len(regular)} regular samples; "
                                       f"{int(np.sum(desc >= 0))} non-negative"}

    # (iv) y(g) > 0 on U
    U = [g for g in regular if (in_U is None or in_U(g))]
    ys = np.array([kin.y(g) for g in U])
    k = int(np.argmin(ys))
    rep.properties["iv"] = {"worst": float(ys[k]), "holds": bool(ys[k] > 0),
                            "detail": f"inf y(g) over {len(U)} samples of U; sup y = {np.max(ys):.4g}"}

    # dV is the differential of V (central differences along body directions)
    errs: list[float] = []
    smooth = [g for g in regular if not kin.in_singular_set(g, 1e-3)]  # FD must not straddle a jump of V
    for g in smooth[:200]:
        hstep = 1e-6 * min(1.0, float(np.linalg.norm(G.log(g))))  # small against the distance to e
        fd = np.array([(kin.V(G.multiply(g, G.exp(hstep * ei))) - kin.V(G.multiply(g, G.exp(-hstep * ei)))) / (2 * hstep)
                       for ei in np.eye(G.dim)])
        errs.append(float(np.linalg.norm(fd - kin.dV(g)) / max(1e-12, np.linalg.norm(fd))))
    rep.properties["dV"] = {"worst": max(errs), "holds": max(errs) < 1e-5,
                            "detail": "max relative error of dV against central differences of V"}
    return rep
