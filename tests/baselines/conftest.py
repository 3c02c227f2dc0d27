"""The baseline tests' FMU folder: build/fmus, with the models a test module lists in ``NEEDED`` built (FMI 2.0 and
3.0) when missing."""
import os
import shutil
import subprocess
import sys

import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
FMU_DIR = os.path.join(ROOT, "build", "fmus")


@pytest.fixture(scope="module")
def fmu_dir(request):
    needed = request.module.NEEDED
    missing = sorted({m for m in needed for sub in ("", "fmi3")
                      if not os.path.exists(os.path.join(FMU_DIR, sub, m + ".fmu"))})
    if missing:
        if shutil.which(os.environ.get("CC", "cc").split()[0]) is None:
            pytest.skip("no C compiler to build the FMUs")
        subprocess.run([sys.executable, os.path.join(ROOT, "fmu_src", "build.py"), "--out", FMU_DIR, "-q",
                        "--model", *missing], check=True)
    return FMU_DIR
