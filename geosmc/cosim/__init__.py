"""FMU co-simulation of geosmc's closed loops (fmpy-based FMI 2.0 / 3.0 Co-Simulation master, compiled step loop),
for any system: each kit wires its own loop (``geosmc/systems/<kit>/fmu.py``); the paper systems' runners once
exported here (``unicycle_fmu``, ``spacecraft_fmu``, …) resolve through the registry (``SystemKit.moved``)."""
from .master import CoSimulation, FMUError, FMUInstance, group_series

__all__ = ["CoSimulation", "FMUError", "FMUInstance", "group_series"]


def __getattr__(name):
    from ..systems.kit import moved

    return moved(__name__, name)
