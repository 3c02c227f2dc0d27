"""Where the FMU backend looks for the FMUs (``default_fmu_dir``)."""
from __future__ import annotations

import os
from pathlib import Path


def default_fmu_dir() -> Path:
    """Where the FMU backend looks for FMUs: $GEOSMC_FMU_DIR, else build/fmus of the checkout this package lives
    in (``make fmus``) when it holds the registered kits' own FMUs too (``geosmc.fmus.sources.kit_models``: ``make
    fmus`` builds geosmc's only), else the user cache, built there on first use from the C sources shipped in the
    package and the kits' (``geosmc.fmus.ensure_built``; needs a C compiler, else ``ToolchainError``). Never the
    current folder."""
    env = os.environ.get("GEOSMC_FMU_DIR")
    if env:
        return Path(env)
    checkout = Path(__file__).resolve().parents[2] / "build" / "fmus"  # geosmc/fmus/location.py -> the checkout
    if checkout.is_dir() and (checkout.parent.parent / "fmu_src" / "build.py").is_file():
        from .sources import kit_models

        if all((checkout / f"{m}.fmu").is_file() for m in kit_models()):
            return checkout
    from .build import ensure_built

    return ensure_built(quiet=False)
