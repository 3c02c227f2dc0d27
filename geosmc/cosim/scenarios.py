"""Where the paper systems' FMU loops used to live: each is now in its kit's folder
(``geosmc/systems/<kit>/fmu.py``, ``SystemKit.moved``); the old names resolve through the registry."""


def __getattr__(name):
    from ..systems.kit import moved

    return moved(__name__, name)
