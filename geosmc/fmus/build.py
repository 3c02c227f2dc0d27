"""Build the FMUs from the sources shipped in the package into the user cache, once per source hash.

``ensure_built()`` returns ``<cache>/fmus/<key>/fmus``: ``<Model>.fmu`` (FMI 2.0), ``fmi3/<Model>.fmu`` (FMI 3.0),
each archive with ``documentation/<Model>_ref.csv`` (its default run, ``reference``) and the same CSV beside it.
``key`` hashes the sources, the compiler command and binary, and fmpy's version (whose FMI headers are compiled
in). The registered kits' own FMUs (``SystemKit.fmu_source_dirs``, ``geosmc.fmus.sources.kit_models``) are built
with geosmc's (``fmu_src/build.py --model-dir``) and their sources hashed into ``key``. A build goes to a temporary folder renamed into place, so concurrent or interrupted builds never leave a
half-built cache entry. The only requirement is a C compiler (``$CC``, else ``cc``): without one,
``ToolchainError`` (an ``OSError``: the CLI prints it as one line, exit status 2).
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

from .sources import cache_root, kit_source_roots, models, source_dir, source_hash

DONE = "complete"  # marker file written last into a finished cache entry


class ToolchainError(OSError):
    """The FMUs cannot be built here (no C compiler, a failed compilation, an unwritable cache)."""


def _compiler() -> list:
    from ..cosim.native import compiler

    cc = compiler()
    if not cc or shutil.which(cc[0]) is None:
        raise ToolchainError(f"no C compiler found (tried {'$CC=' + repr(os.environ['CC']) if os.environ.get('CC') else 'cc'}): "
                             "the FMUs are built from the C sources shipped with geosmc on first use; install one "
                             "(e.g. `apt-get install gcc`) or set CC")
    return cc


def _key(cc: list) -> str:
    import fmpy

    exe = shutil.which(cc[0])
    st = os.stat(exe)
    return source_hash("\0".join(cc) + f"|{os.path.realpath(exe)}:{st.st_size}:{st.st_mtime_ns}|fmpy {fmpy.__version__}"
                       f"|models {','.join(models())}")


def is_complete(folder: Path) -> bool:
    return (folder / DONE).is_file() and all((folder / "fmus" / f"{m}.fmu").is_file() and
                                             (folder / "fmus" / "fmi3" / f"{m}.fmu").is_file() and
                                             (folder / "fmus" / f"{m}_ref.csv").is_file() for m in models())


def add_reference(fmu_dir: Path, name: str) -> None:
    """Write ``<Model>_ref.csv`` beside both FMUs and into both archives (``documentation/``)."""
    from .reference import write_reference

    csv = write_reference(fmu_dir / f"{name}.fmu", name, fmu_dir / f"{name}_ref.csv")
    shutil.copyfile(csv, fmu_dir / "fmi3" / csv.name)
    for fmu in (fmu_dir / f"{name}.fmu", fmu_dir / "fmi3" / f"{name}.fmu"):
        with zipfile.ZipFile(fmu, "a", zipfile.ZIP_DEFLATED) as z:
            if f"documentation/{csv.name}" not in z.namelist():
                z.write(csv, f"documentation/{csv.name}")


def ensure_built(quiet: bool = True) -> Path:
    """The folder with the FMUs built from the installed sources and the registered kits' own (built now if not
    cached).

    The cache is ``$GEOSMC_CACHE_DIR``, else ``~/.cache/geosmc``, keyed by a hash of the sources (geosmc's and the
    kits'), the compiler and fmpy.

    Parameters
    ----------
    quiet : bool, optional
        No compiler output unless a build fails.

    Returns
    -------
    Path

    Raises
    ------
    ToolchainError
        No C compiler, a failed compilation or an unwritable cache (one line saying which).
    KitError
        A kit's FMU model named as another (``geosmc.fmus.sources.kit_models``).
    """
    cc = _compiler()
    root = cache_root() / "fmus"
    entry = root / _key(cc)
    if is_complete(entry):
        return entry / "fmus"
    try:
        root.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ToolchainError(f"{root}: cannot create the FMU cache folder ({exc.strerror or exc}); set "
                             "GEOSMC_CACHE_DIR to a writable folder") from None
    tmp = root / f".{entry.name}.{os.getpid()}.tmp"
    shutil.rmtree(tmp, ignore_errors=True)
    src = source_dir()
    if not quiet:
        print(f"geosmc: building the FMUs from {src} into {entry} (once) ...", file=sys.stderr, flush=True)
    extra = [a for d in kit_source_roots() for a in ("--model-dir", str(d))]
    r = subprocess.run([sys.executable, str(src / "build.py"), "--out", str(tmp / "fmus"), "--gen", str(tmp / "gen"),
                        "-q", *extra], capture_output=True, text=True, env=dict(os.environ, CC=" ".join(cc)))
    if r.returncode != 0:
        shutil.rmtree(tmp, ignore_errors=True)
        msg = " ".join((r.stderr or r.stdout or "unknown error").split())
        raise ToolchainError(f"building the FMUs failed: {msg[:400]}")
    for m in models():
        add_reference(tmp / "fmus", m)
    (tmp / DONE).write_text(entry.name + "\n")
    if entry.exists() and not is_complete(entry):  # left by an older, interrupted layout
        shutil.rmtree(entry, ignore_errors=True)
    try:
        os.rename(tmp, entry)
    except OSError:  # another process finished the same entry first
        shutil.rmtree(tmp, ignore_errors=True)
        if not is_complete(entry):
            raise
    return entry / "fmus"
