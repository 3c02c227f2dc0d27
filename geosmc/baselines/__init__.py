"""Baseline controllers, the generic part: what every system's baseline laws share, with the geometric law's
interface (``evaluate(g, r, rdot, p, ref) -> (tau, diag)``).

- ``BaselineLaw`` (the model, the gains, the call, the plant check) and ``MatchedRates`` (the gains' record names and
  range checks): the bases a system's own baseline and its gains derive from (geosmc.baselines._common);
- ``gains``: the gain-matching rule of ``geosmc compare`` (one decay-rate budget for every controller; the peak rule);
- ``linear``: the linearization at the identity compare reads its "lin. rate" from, in the chart of the law's kit;
- ``CONTROLLERS``: system kind -> the controllers ``geosmc compare`` runs (each kit's ``baselines``).

A system's baseline laws, what they share and its part of the gain rule live in its kit's folder
(``geosmc/systems/<name>/``), deriving from these bases. The names the kits' laws once
exported here resolve through the registry (``SystemKit.moved``), and so do ``<KIND>_CONTROLLERS`` (the controller
names of a kind); an old submodule path of a moved law is its kit's module (``geosmc.systems.kit.alias_moved``)."""
from ..systems import kit as _kit
from ._common import BaselineLaw as BaselineLaw, MatchedRates as MatchedRates  # the generic bases (re-exported)

_GENERIC = ["CONTROLLERS", "BaselineLaw", "MatchedRates"]
_kit.alias_moved(__name__)


class _Controllers(dict):
    """system kind -> {name: maker} of the controllers ``geosmc compare`` runs (each kit's ``baselines``, the same
    dict object: one line in it registers a controller; geosmc.systems.kit)."""

    def __missing__(self, kind):
        return _kit.get(kind).baselines

    def __iter__(self):
        return iter(_kit.names())

    def items(self):
        return [(k, self[k]) for k in self]


CONTROLLERS = _Controllers()


def _controller_names() -> list:
    return [f"{k.upper()}_CONTROLLERS" for k in _kit.names()]


def __getattr__(name):
    if name == "__all__":  # the generic names, then every kit's moved ones (``from geosmc.baselines import *``)
        return _GENERIC + [n for n in _kit.moved_names(__name__) if n not in _GENERIC] + _controller_names()
    if name.endswith("_CONTROLLERS") and name in _controller_names():  # a kind's controller names
        return tuple(CONTROLLERS[name[:-len("_CONTROLLERS")].lower()])
    return _kit.moved(__name__, name)


def __dir__():
    return sorted(set(globals()) | set(__getattr__("__all__")))
