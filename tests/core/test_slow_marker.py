"""The ``slow`` marker is declared, used on the long tests, and ``make test`` still runs them (only ``make
test-fast`` deselects them)."""
import re
from pathlib import Path

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[2]


def _recipe(target):
    text = (ROOT / "Makefile").read_text()
    return re.search(rf"^{re.escape(target)}:.*\n((?:\t.*\n)+)", text, re.M).group(1)


def test_slow_is_declared_and_used():
    markers = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["pytest"]["ini_options"]["markers"]
    assert any(m.startswith("slow:") for m in markers)
    used = [p for p in (ROOT / "tests").rglob("test_*.py") if "mark.slow" in p.read_text()]
    assert len(used) >= 2


def test_make_test_runs_everything():
    assert "not slow" not in _recipe("test") and _recipe("test").split()[-1] == "tests"
    assert '-m "not slow"' in _recipe("test-fast")
    assert "make test" in (ROOT / ".ci" / "run").read_text().splitlines()
