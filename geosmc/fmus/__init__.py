"""The geosmc FMUs outside the checkout: the C sources shipped in the package (``geosmc.fmu_src``, the checkout's
``fmu_src/`` mapped into the wheel), built on first use into a user cache keyed by a hash of the sources and the
compiler; each FMU's reference result (``<Model>_ref.csv``); SSP 1.0 files of the closed loops; the export of all of
them (``geosmc fmus --out DIR``).

- ``sources``: where the shipped sources are, their hash, the cache folder.
- ``location``: ``default_fmu_dir()``, where the FMU backend looks for them.
- ``build``: ``ensure_built()`` → the folder with ``<Model>.fmu`` (FMI 2.0) and ``fmi3/<Model>.fmu`` (FMI 3.0).
- ``reference``: the default run of one FMU as ``<Model>_ref.csv``.
- ``ssp``: ``SystemStructure.ssd`` + SSV parameter set + FMUs of a scenario spec's closed loop.
- ``export``: everything into one folder.
- ``tables``: the FMU variable tables (docs/fmus), generated from ``variables.json``.
"""
from .build import ToolchainError, ensure_built
from .location import default_fmu_dir

__all__ = ["ToolchainError", "default_fmu_dir", "ensure_built"]
