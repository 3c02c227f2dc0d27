"""Every item of docs/errata.md ("Where the paper is wrong") names a test that exists."""
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _items():
    text = (ROOT / "docs" / "errata.md").read_text()
    return re.split(r"\n(?=\d+\. )", text)[1:]


def test_every_item_names_an_existing_test():
    items = _items()
    assert len(items) >= 10
    for item in items:
        n = item.split(".", 1)[0]
        flat = " ".join(item.split())
        refs = re.findall(r"(tests/[\w/]+\.py)(?:::(\w+))?", flat)
        bare = [f for f in re.findall(r"`(test_\w+)`", flat)]
        assert refs or bare, f"errata item {n} names no test"
        for func in bare:
            assert any(re.search(rf"^def {func}\b", p.read_text(), re.M) for p in (ROOT / "tests").rglob("test_*.py")), \
                f"item {n}: no test named {func}"
        for path, func in refs:
            assert (ROOT / path).is_file(), f"item {n}: {path} does not exist"
            if func:
                assert re.search(rf"^def {func}\b", (ROOT / path).read_text(), re.M), f"item {n}: {path}::{func}"
