"""`geosmc report my.toml` writes the full page for a user's spec (issue 20): a summary first (verdict, measured,
certified and bound rates per case), then the figures, then the details — poles as a ± bi, damping, bounds — with
numbers to 4 significant digits (no 16-digit floats)."""
import json
import re

from geosmc import cli
from geosmc.analysis.numfmt import num, poles
from geosmc.spec import load_spec


def _text(html: str) -> str:
    return re.sub(r"data:image/png;base64,[A-Za-z0-9+/=]+", "IMG", html)


def _significant(token: str) -> int:
    mant = token.lower().split("e")[0].replace("-", "").replace(".", "").lstrip("0")
    return len(mant)


def test_report_page_of_a_user_spec(tmp_path, capsys):
    # a user's spec: the built-in slew with other gains and inertia, as a file of its own
    spec = load_spec("spacecraft_slew", ["controller.lambda=0.05", "controller.k_s=0.03",
                                         "plant.J=[[700.0, 0.0, 0.0], [0.0, 650.0, 0.0], [0.0, 0.0, 480.0]]"])
    path = tmp_path / "my_craft.toml"
    path.write_text(spec.to_toml())
    out = tmp_path / "rep"
    assert cli.main(["report", str(path), "--out", str(out)]) == 0
    html = (out / "index.html").read_text()
    case = json.loads((out / "report.json").read_text())["systems"]["spacecraft"][0]
    text = _text(html)
    # summary, then figures, then details
    first_img, details = text.find("<img"), text.find("<h2>Details</h2>")
    assert 0 < text.find("<table>") < first_img < details, (text.find("<table>"), first_img, details)
    summary = text[:first_img]
    assert case["verdict"] == "holds" and "holds" in summary
    for k in ("measured_rate", "certified_rate", "bound_state_rate"):
        assert f"<td>{num(case[k])}</td>" in summary, k
    body = text[details:]
    assert f"identity (1/s): {poles(case['poles'])}" in body
    assert f"bound, state {num(case['bound_state_rate'])}" in body
    assert "damping: ω_n" in body and "lambda = 0.05" in body and "k_s = 0.03" in body
    assert "J = [700, 0, 0, 0, 650, 0, 0, 0, 480]" in body
    # figures: the poles against the bound, the time-domain decay
    assert re.search(r"<h2>poles</h2><img src=\"data:image/png;base64,", html)
    assert "<h2>decay</h2>" in html
    # no long floats anywhere on the page (the formatter's 4 digits; nothing near 16)
    tokens = re.findall(r"-?\d+\.\d+(?:[eE][-+]?\d+)?", text)
    assert tokens and max(_significant(t) for t in tokens) <= 4, [t for t in tokens if _significant(t) > 4]
