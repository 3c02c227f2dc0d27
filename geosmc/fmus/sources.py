"""Where the FMU sources are (installed: the package data ``geosmc/fmu_src``; checkout: ``fmu_src/``, which
setuptools maps to ``geosmc.fmu_src``), their content hash, and the user cache the FMUs are built into."""
from __future__ import annotations

import hashlib
import importlib.util
from pathlib import Path

_SKIP_DIRS = {"fuzz", "__pycache__"}


def source_dir() -> Path:
    """The folder holding build.py, tools/generate.py, common/ and one folder per model."""
    spec = importlib.util.find_spec("geosmc.fmu_src")
    for loc in (list(spec.submodule_search_locations or []) if spec else []):
        if (Path(loc) / "build.py").is_file():
            return Path(loc)
    checkout = Path(__file__).resolve().parents[2] / "fmu_src"
    if (checkout / "build.py").is_file():
        return checkout
    raise FileNotFoundError("the FMU sources (geosmc/fmu_src) are missing from this installation of geosmc")


def _models() -> tuple:
    """Every model folder of the sources (a folder with a variables.json), sorted."""
    try:
        root = source_dir()
    except FileNotFoundError:
        return ()
    return tuple(sorted(p.name for p in root.iterdir() if (p / "variables.json").is_file()))


# every FMU the package builds and exports, read from the model folders (fmu_src/*/variables.json; fmu_src/build.py
# reads the same folders): adding a model touches only its own folder
MODELS = _models()


def source_files(root: Path | None = None) -> list:
    """Every file the FMUs are built from (sorted relative paths; not the fuzz harnesses)."""
    root = source_dir() if root is None else Path(root)
    out = []
    for p in root.rglob("*"):
        rel = p.relative_to(root)
        if p.is_file() and not (set(rel.parts[:-1]) & _SKIP_DIRS) and p.suffix in (".c", ".h", ".json", ".py"):
            out.append(rel.as_posix())
    return sorted(out)


def source_hash(extra: str = "") -> str:
    """sha256 over the source files' names and contents and ``extra`` (the compiler, fmpy's version): the cache key."""
    root = source_dir()
    h = hashlib.sha256()
    for rel in source_files(root):
        h.update(rel.encode() + b"\0" + (root / rel).read_bytes() + b"\0")
    h.update(extra.encode())
    return h.hexdigest()[:16]


def cache_root() -> Path:
    """$GEOSMC_CACHE_DIR, else $XDG_CACHE_HOME/geosmc, else ~/.cache/geosmc (as the co-simulation loop's cache)."""
    from ..cosim.native import cache_dir

    return cache_dir()
