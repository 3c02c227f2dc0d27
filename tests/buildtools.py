"""fmu_src/build.py loaded as a module for the tests that read its model lists or hook its build (imported as
`buildtools`: tests/ is on sys.path through tests/conftest.py)."""
import importlib.util
import sys

from geosmc.fmus.sources import source_dir


def load_build_module(name: str = "_fmu_build"):
    """A fresh module object of the FMU sources' build.py (its tools/ folder importable while it loads)."""
    root = source_dir()
    sys.path.insert(0, str(root / "tools"))
    try:
        spec = importlib.util.spec_from_file_location(name, root / "build.py")
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
    finally:
        sys.path.remove(str(root / "tools"))
    return mod
