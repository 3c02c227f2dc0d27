"""Where a kit's runner defaults used to live: now in its folder (``SystemKit.moved``); the old names resolve
through the registry."""


def __getattr__(name):
    from ..systems.kit import moved

    return moved(__name__, name)
