"""Shared fixtures: the FMUs in build/fmus (built on demand with fmu_src/build.py, which is incremental)."""
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FMU_DIR = ROOT / "build" / "fmus"
from geosmc.fmus.sources import MODELS  # noqa: E402  every model folder of fmu_src (read from the folders)


@pytest.fixture(scope="session")
def fmu_dir() -> Path:
    build = ROOT / "fmu_src" / "build.py"
    missing = [m for m in MODELS if not (FMU_DIR / f"{m}.fmu").is_file()]
    if missing and build.is_file() and shutil.which("cc"):
        subprocess.run([sys.executable, str(build), "--out", str(FMU_DIR)], cwd=ROOT, check=False,
                       capture_output=True)
        missing = [m for m in MODELS if not (FMU_DIR / f"{m}.fmu").is_file()]
    if missing:
        pytest.fail(f"FMUs not built: {missing} (run `python fmu_src/build.py --out build/fmus`)")
    _build_kits_fmus(build)
    return FMU_DIR


def _build_kits_fmus(build: Path) -> None:
    """The FMUs of the installed kits that ship their own sources (SystemKit.fmu_source_dirs; e.g. a user's kit the
    suite runs over) into the same folder, so that geosmc's default FMU folder (the checkout's build/fmus) holds
    them too."""
    from geosmc.fmus.sources import kit_models

    own = kit_models()
    if not own:
        return
    dirs = sorted({str(folder) for _, folder in own.values()})
    r = subprocess.run([sys.executable, str(build), "--out", str(FMU_DIR), *[a for d in dirs for a in ("--model-dir", d)],
                        "--model", *sorted(own), "-q"], cwd=ROOT, capture_output=True, text=True)
    if r.returncode != 0:
        pytest.fail(f"the kits' FMUs {sorted(own)} did not build:\n{r.stdout}{r.stderr}")
