"""Sampling the inputs of one campaign run from (seed, sample index), whatever the number of workers.

Each sampled quantity of sample ``i`` draws from its own stream ``SeedSequence(seed, spawn_key=(i, k))`` (``k``
fixed per quantity, :data:`STREAMS`): sample ``i`` is the same on any worker, in any batch, and the attitudes of a
seed stay the same when another quantity (a gain range, a dispersion) is switched on — two campaigns with the same
seed are paired.

A sample is a :class:`Sample`: its flat inputs (the Parquet columns), the ``--set`` overrides that reproduce it with
``geosmc simulate`` (exact: floats are written with ``repr``), and the resolved spec tables of the run.
"""
from __future__ import annotations

import copy
from dataclasses import dataclass, field

import numpy as np

STREAMS = {"attitude": 0, "Omega0": 1, "J": 2, "gains": 3, "position": 4, "theta0": 5, "plant": 6, "noise": 7}
STREAMS.update({"tau_dist": 8, "tau_dist_amp": 9, "friction_coulomb": 10})  # the spacecraft's disturbance magnitudes


def rng(seed: int, index: int, stream: str) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=(int(index), STREAMS[stream])))


@dataclass
class Sample:
    """The inputs of one campaign run (what :func:`sample` returns).

    Parameters
    ----------
    index : int
        The run's index in the campaign.
    inputs : dict, optional
        Column -> float (flat): the sampled inputs, as the result rows carry them.
    overrides : list of str, optional
        ``"table.key=VALUE"`` strings reproducing the run with ``geosmc simulate``.
    data : dict, optional
        The run's spec tables.
    """
    index: int
    inputs: dict = field(default_factory=dict)      # column -> float (flat)
    overrides: list = field(default_factory=list)   # "table.key=VALUE" reproducing the run with geosmc simulate
    data: dict = field(default_factory=dict)        # the run's spec tables


def _r(v) -> str:
    """A TOML value that parses back to exactly the same floats."""
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_r(x) for x in v) + "]"
    if isinstance(v, (int, np.integer)) and not isinstance(v, bool):
        return str(int(v))
    return repr(float(v))


def sample(spec_data: dict, seed: int, index: int) -> Sample:
    """The inputs of run ``index`` of a campaign: a pure function of (spec, seed, index).

    Parameters
    ----------
    spec_data : dict
        A resolved spec's tables (with its ``[campaign]`` table).
    seed : int
        The campaign's seed.
    index : int
        The run's index.

    Returns
    -------
    Sample
    """
    kind = spec_data["system"]["kind"]
    data = copy.deepcopy(spec_data)
    s = Sample(index=int(index), data=data)
    s.inputs["seed"] = int(seed)
    from ..systems import kit

    kit.get(kind).campaign_sample(data, data["campaign"], seed, index, s)  # the kit's sampler
    return s


def set_input(s: Sample, table: str, key: str, value, column=None) -> None:
    s.data[table][key] = value
    s.overrides.append(f"{table}.{key}={_r(value)}")
    if column is not None:
        if isinstance(value, (list, tuple)):
            flat = np.asarray(value, float).reshape(-1)
            for j, x in enumerate(flat):
                s.inputs[f"{column}_{j}"] = float(x)
        elif isinstance(value, (int, np.integer)):
            s.inputs[column] = int(value)
        else:
            s.inputs[column] = float(value)


def sample_gains(s: Sample, camp: dict, names, seed, index) -> None:
    g = rng(seed, index, "gains")
    u = g.uniform(0.0, 1.0, len(names))  # always drawn: one gain range does not shift another's stream
    for k, uk in zip(names, u):
        if camp.get(k):
            lo, hi = camp[k]
            set_input(s, "controller", k, float(lo + (hi - lo) * uk), column=k)
        elif k in s.data["controller"]:  # a gain of this controller kind (smooth_smc has no k_b, k_1, k_2)
            s.inputs[k] = float(s.data["controller"][k])


class View:
    """The spec interface (``spec[table]``) over plain tables, for the spec → run translations."""

    def __init__(self, data):
        self.data = data

    def __getitem__(self, table):
        return self.data[table]

    @property
    def kind(self):
        return self.data["system"]["kind"]


_View = View  # the name the campaign modules use
