"""Where the FMU sources are (installed: the package data ``geosmc/fmu_src``; checkout: ``fmu_src/``, which
setuptools maps to ``geosmc.fmu_src``), their content hash, and the user cache the FMUs are built into.

A system kit of another package may ship FMU sources of its own (``SystemKit.fmu_source_dirs``: folders of model
folders ``<Model>/variables.json`` + ``<Model>/model.c``, built against geosmc's ``fmu_src/common``): ``MODELS`` is
geosmc's own models, ``models()`` those and every registered kit's (``kit_models()``), which the user-cache build
(``geosmc.fmus.build.ensure_built``), its key (``source_hash``) and the export (``geosmc fmus``) cover.
"""
from __future__ import annotations

import hashlib
import importlib.util
import os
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


# geosmc's own FMUs, read from the model folders (fmu_src/*/variables.json; fmu_src/build.py reads the same folders):
# adding a model touches only its own folder. With the registered kits' own: models()
MODELS = _models()


def _folder(kit, d) -> Path:
    """An entry of ``kit.fmu_source_dirs`` as a folder on the file system (KitError if it is none)."""
    from ..systems.kit import KitError

    if not isinstance(d, (str, os.PathLike)):  # e.g. a zipfile.Path: the C compiler needs real files
        raise KitError(f"system {kit.name!r}: fmu_source_dirs entry {d!r} is not a folder on the file system (give a "
                       "pathlib.Path, or importlib.resources.files(package) / 'folder' of a package installed unzipped)")
    p = Path(d).resolve()
    if not p.is_dir():
        raise KitError(f"system {kit.name!r}: fmu_source_dirs entry {p} is not a folder")
    return p


def kit_models() -> dict:
    """Model -> (kit, the ``fmu_source_dirs`` folder holding its model folder) of every registered kit's own FMUs.

    Raises
    ------
    KitError
        A kit's model named as one of geosmc's own or of another kit's (the message names both folders), or an
        ``fmu_source_dirs`` entry that is not a folder.
    """
    from ..systems import kit as registry

    out: dict = {}
    for k in registry.kits():
        for d in getattr(k, "fmu_source_dirs", ()) or ():
            root = _folder(k, d)
            for m in sorted(p.name for p in root.iterdir() if (p / "variables.json").is_file()):
                if m in MODELS:
                    raise registry.KitError(f"FMU model {m!r} of system {k.name!r} ({root / m}) clashes with geosmc's "
                                            f"own model {m!r} ({source_dir() / m}): rename the kit's model")
                if m in out:
                    other, where = out[m]
                    raise registry.KitError(f"FMU model {m!r} of system {k.name!r} ({root / m}) clashes with the model "
                                            f"{m!r} of system {other.name!r} ({where / m}): rename one of them")
                out[m] = (k, root)
    return out


def models() -> tuple:
    """Every FMU the package builds into the cache and exports: geosmc's own (``MODELS``) and the registered kits'
    (``kit_models``), sorted."""
    return tuple(sorted(MODELS + tuple(kit_models())))


def kit_source_roots() -> list:
    """The distinct ``fmu_source_dirs`` folders holding the registered kits' models (``build.py --model-dir``)."""
    return list(dict.fromkeys(root for _, root in kit_models().values()))


def model_dir(name: str) -> Path:
    """The folder of model ``name`` (``<Model>/variables.json`` + ``model.c``): geosmc's own or a kit's.

    Parameters
    ----------
    name : str
        The model (``models()``).

    Returns
    -------
    Path

    Raises
    ------
    KeyError
        No such model (the message lists geosmc's and the kits').
    """
    if name in MODELS:
        return source_dir() / name
    km = kit_models()
    if name in km:
        return km[name][1] / name
    raise KeyError(f"no FMU model {name!r} (geosmc's: {', '.join(MODELS)}; the kits': {', '.join(km) or 'none'})")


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
    """sha256 over the source files' names and contents, those of the registered kits' model folders
    (``kit_models``; none: the hash of geosmc's own sources alone) and ``extra`` (the compiler, fmpy's version): the
    cache key."""
    root = source_dir()
    h = hashlib.sha256()
    for rel in source_files(root):
        h.update(rel.encode() + b"\0" + (root / rel).read_bytes() + b"\0")
    for m, (_, kit_root) in sorted(kit_models().items()):
        for rel in source_files(kit_root / m):
            h.update(f"kit:{m}/{rel}".encode() + b"\0" + (kit_root / m / rel).read_bytes() + b"\0")
    h.update(extra.encode())
    return h.hexdigest()[:16]


def cache_root() -> Path:
    """$GEOSMC_CACHE_DIR, else $XDG_CACHE_HOME/geosmc, else ~/.cache/geosmc (as the co-simulation loop's cache)."""
    from ..cosim.native import cache_dir

    return cache_dir()
