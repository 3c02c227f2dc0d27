"""Writing a run's output folder (``output``, ``outdir``) and its figures (``plots``), for any system.

The kits' scenario functions once exported here (``paper_unicycle``, ``spacecraft_scenario``) live in their folders
(``SystemKit.moved``) and resolve through the registry on first use."""


def __getattr__(name):
    from ..systems.kit import moved

    return moved(__name__, name)
