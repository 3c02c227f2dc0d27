"""The baseline controllers as ``controller.kind`` of a scenario spec (geosmc.baselines; ``geosmc compare`` runs
the same laws): spacecraft ``mrp_pd``, ``mrp_pid``, ``quaternion_smc``; unicycle ``kanayama``, ``samson``.

Keys (the law's own symbols = the controller FMU's parameter names, SI units):

- ``mrp_pd`` (SpacecraftMRPFeedback): ``K`` (N m, > 0), ``P`` (3×3 N m s, SPD)
- ``mrp_pid`` (SpacecraftMRPFeedback with the integral state): ``K``, ``P``, ``K_I`` (3×3 1/s, symmetric positive
  semidefinite), ``integral_limit`` (N m s, ≥ 0, 0 = no limit)
- ``quaternion_smc`` (SpacecraftQuaternionSMC): ``k`` (1/s), ``G`` (rad/s²), ``epsilon`` (rad/s), all > 0
- ``kanayama`` (UnicycleKanayama): ``K_x`` (1/s), ``K_y`` (1/m²), ``K_theta`` (1/m), all > 0, ``c_V`` (N/m, ≥ 0)
- ``samson`` (UnicycleSamson): ``zeta`` (> 0), ``b`` (1/m², > 0), ``c_V`` (N/m, ≥ 0)

and, for every kind, ``lambda`` and ``k_s`` (1/s, > 0): the geometric law's gains the baseline is matched to, and
the spacecraft's optional ``J`` (the controller's model of the hub inertia, as for ``geometric_smc``). The unicycle
baselines' inner-loop rate is ``k_s`` itself (the FMUs' parameter ``k_s``).

A gain key left out is **derived** by compare's gain-matching rule (geosmc.baselines.gains, rule "rate") exactly as
``geosmc compare`` derives it for the geometric law with this spec's ``lambda``, ``k_s`` (and ``J``,
``plant.tau_max``; the unicycle: the reference's RMS speed over ``run.t_end`` and c_V = the geometric law's default
k₁); a key given explicitly overrides the rule key by key (the other keys keep the rule's values, computed as if
no key were given: e.g. an explicit ``K`` leaves mrp_pid's rule ``K_I``, tuned for the rule's K).
``controller_law(spec)`` gives the law, its gains and which key came from where (``gain_source``: "spec" | "rule");
``geosmc simulate`` writes them into summary.json (``controller``), so the run is reproducible from it.
"""
from __future__ import annotations



from .fields import nonnegative, positive, psd3, spd3

SPACECRAFT = ("mrp_pd", "mrp_pid", "quaternion_smc")
UNICYCLE = ("kanayama", "samson")
# controller.kind -> its controller FMU (the geometric kinds: SpacecraftSMC / UnicycleSMC)
FMU = {"mrp_pd": "SpacecraftMRPFeedback", "mrp_pid": "SpacecraftMRPFeedback",
       "quaternion_smc": "SpacecraftQuaternionSMC", "kanayama": "UnicycleKanayama", "samson": "UnicycleSamson"}


# the gain keys of each kind (default None = derived by the rule when absent); the laws: Schaub & Junkins ch. 8 MRP
# feedback (Eq. 8.104 integral measure), Crassidis & Markley 1996 (s = δω + k δq, ṡ = −G sat(s/ε)), Kanayama et al.
# 1990 (v = v_r cos θ_e + K_x x_e, ω = ω_r + v_r(K_y y_e + K_θ sin θ_e)), De Luca, Oriolo & Samson 1998 §4 (ζ, b)
GAIN_KEYS = {
    "mrp_pd": {"K": (positive(), None), "P": (spd3(), None)},
    "mrp_pid": {"K": (positive(), None), "P": (spd3(), None), "K_I": (psd3(), None),
                "integral_limit": (nonnegative(), None)},
    "quaternion_smc": {"k": (positive(), None), "G": (positive(), None), "epsilon": (positive(), None)},
    "kanayama": {"K_x": (positive(), None), "K_y": (positive(), None), "K_theta": (positive(), None),
                 "c_V": (nonnegative(), None)},
    "samson": {"zeta": (positive(), None), "b": (positive(), None), "c_V": (nonnegative(), None)},
}


def schemas(kinds, rate_keys: dict) -> dict:
    """controller.kind -> schema of the baselines ``kinds`` (a system's baseline names); ``rate_keys``: the geometric
    law's lambda, k_s (and e.g. a model inertia J) entries, shared by every kind."""
    return {k: {**rate_keys, **GAIN_KEYS[k]} for k in kinds}


def is_baseline(kind: str) -> bool:
    return kind in FMU


# the laws of the baseline kinds (compare's rule, the FMU parameters, summary.json's record) live above this package,
# in the route from a spec to a run (geosmc.route.baselines); their names are kept here for existing callers
_MOVED = {n: "geosmc.route.baselines" for n in ("rule_law", "controller_law", "controller_info", "gains_of",
                                                  "fmu_parameters", "OWN_FMU")}


def __getattr__(name):
    if name in _MOVED:
        import importlib

        return getattr(importlib.import_module(_MOVED[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
