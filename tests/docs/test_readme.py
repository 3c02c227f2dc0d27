"""The README is a landing page: at most 200 lines, and every page it links to exists."""
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_readme_is_short_and_its_links_resolve():
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 200
    links = re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", text)
    assert len(links) >= 10
    for link in links:
        if "://" not in link:
            assert (ROOT / link).exists(), link
    for section in ("## Two commands", "## Quick start", "## Documentation", "## Running the tests", "## Citing",
                    "## License"):
        assert section in text, section
    assert "make test" in text
