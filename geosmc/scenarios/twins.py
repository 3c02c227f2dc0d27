"""Where the paper systems' Python twins used to live: each is now in its kit's folder
(``geosmc/systems/<kit>/twin.py``, ``SystemKit.moved``); the old names resolve through the registry."""


def __getattr__(name):
    from ..systems import kit

    if name == "ROBUSTNESS":  # kept for existing callers: system kind -> each kit's robustness_kwargs
        return {k.name: k.robustness_kwargs for k in kit.kits()}
    return kit.moved(__name__, name)
