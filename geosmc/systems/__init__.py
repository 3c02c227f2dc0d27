"""The system kits (geosmc.systems.kit: the protocol, the registry, entry-point discovery), one folder per system.
The plant classes the kits export here (``SystemKit.moved["geosmc.systems"]``: the paper's ``Spacecraft`` and
``Unicycle``, the testbed's ``ArmTestbed``) are imported on first use (``geosmc.systems`` itself imports no kit)."""


def __getattr__(name):
    import importlib.util

    if importlib.util.find_spec(f"{__name__}.{name}") is not None:  # a submodule (``from geosmc.systems import kit``)
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    from .kit import moved

    return moved(__name__, name)
