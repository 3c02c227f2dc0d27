"""Where a kit's spec schema used to be reached: now in its folder (``geosmc/systems/<kit>/schema.py``,
``SystemKit.moved``); the old names resolve through the registry."""


def __getattr__(name):
    from ..systems.kit import moved

    return moved(__name__, name)
