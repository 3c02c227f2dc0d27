"""The baseline controllers as ``controller.kind`` of a scenario spec (geosmc.baselines; ``geosmc compare`` runs
the same laws). Each system kit declares its own (``SystemKit.baseline_kinds``: name -> :class:`BaselineKind`, the
controller FMU and the gain keys, the law's own symbols = the FMU's parameter names, SI units); this module is their
union, and names no system. Every kind also has ``lambda`` and ``k_s`` (1/s, > 0): the geometric law's gains the
baseline is matched to (and, where the kit has one, the controller's model of the plant, e.g. a model inertia
``J``).

A gain key left out is **derived** by compare's gain-matching rule (geosmc.baselines.gains, rule "rate") exactly as
``geosmc compare`` derives it for the geometric law with this spec's ``lambda``, ``k_s`` (and the kit's rule inputs,
e.g. ``plant.tau_max``, a reference's RMS speed); a key given explicitly overrides the rule key by key (the other
keys keep the rule's values, computed as if no key were given: e.g. an explicit ``K`` leaves mrp_pid's rule
``K_I``, tuned for the rule's K). ``controller_law(spec)`` gives the law, its gains and which key came from where
(``gain_source``: "spec" | "rule"); ``geosmc simulate`` writes them into summary.json (``controller``), so the run
is reproducible from it.
"""
from __future__ import annotations



import dataclasses

__all__ = ["BaselineKind", "fmu_of", "gain_keys", "is_baseline", "kinds", "schemas"]


@dataclasses.dataclass(frozen=True)
class BaselineKind:
    """A baseline ``controller.kind`` as a system kit declares it (``SystemKit.baseline_kinds``).

    Attributes
    ----------
    fmu : str
        Its controller FMU's model name.
    gain_keys : dict
        Its gain keys: key -> (check, default), a spec schema's entries (default None: derived by compare's rule).
    renamed_gains : dict
        Spec key -> the law's gains attribute where the two names differ (e.g. an inner-loop rate the spec calls
        ``k_s`` and the gains ``k_s_inner``), recorded beside the gain keys.
    """

    fmu: str
    gain_keys: dict
    renamed_gains: dict = dataclasses.field(default_factory=dict)


def kinds() -> dict:
    """controller.kind -> :class:`BaselineKind`, of every registered kit (its ``baseline_kinds``).

    Raises
    ------
    geosmc.systems.kit.KitError
        Two kits declare one baseline kind differently, or one kit's baseline kind is another kit's own
        controller kind (a spec of that kit would be run as the other's baseline).
    """
    from ..systems import kit as _kit

    registered = _kit.kits()
    out, owner = {}, {}
    for k in registered:
        for name, b in k.baseline_kinds.items():
            if name in out and out[name] != b:
                raise _kit.KitError(f"baseline controller.kind {name!r}: declared differently by the kits "
                                    f"{owner[name]!r} and {k.name!r}")
            out[name], owner[name] = b, owner.get(name, k.name)
    for k in registered:
        for name in k.controllers:
            if name in out and name not in k.baseline_kinds:
                raise _kit.KitError(f"controller.kind {name!r}: a controller kind of kit {k.name!r} and a baseline "
                                    f"kind of kit {owner[name]!r}; rename one")
    return out


def schemas(baseline_kinds: dict, rate_keys: dict) -> dict:
    """controller.kind -> schema of a system's baselines ``baseline_kinds`` (name -> BaselineKind); ``rate_keys``:
    the geometric law's lambda, k_s (and e.g. a model inertia J) entries, shared by every kind."""
    return {k: {**rate_keys, **b.gain_keys} for k, b in baseline_kinds.items()}


def is_baseline(kind: str) -> bool:
    """Whether ``kind`` is a baseline controller.kind of a registered kit."""
    return kind in kinds()


def fmu_of(kind: str) -> str:
    """The controller FMU of the baseline ``kind``."""
    return kinds()[kind].fmu


def gain_keys(kind: str) -> dict:
    """The gain keys of the baseline ``kind`` (key -> (check, default))."""
    return kinds()[kind].gain_keys


# the laws of the baseline kinds (compare's rule, the FMU parameters, summary.json's record) live above this package,
# in the route from a spec to a run (geosmc.route.baselines); their names are kept here for existing callers
_MOVED = {n: "geosmc.route.baselines" for n in ("rule_law", "controller_law", "controller_info", "gains_of",
                                                  "fmu_parameters", "OWN_FMU")}


def __getattr__(name):
    if name == "FMU":  # controller.kind -> its controller FMU, of every kit's baselines (kept for existing callers)
        return {n: b.fmu for n, b in kinds().items()}
    if name == "GAIN_KEYS":  # controller.kind -> its gain keys (kept for existing callers)
        return {n: b.gain_keys for n, b in kinds().items()}
    if name in _MOVED:
        import importlib

        return getattr(importlib.import_module(_MOVED[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
