"""write_report(quick=True) writes the three files with the agreed JSON shape."""
import json

import pytest

from geosmc.analysis.report import write_report

KEYS = ("params", "gains", "measured_rate", "certified_rate", "bound_state_rate", "bound_w_rate", "margin", "verdict")


@pytest.mark.slow  # 68 s of call time measured (the whole quick report); make test runs it, make test-fast not
def test_write_report_quick(tmp_path):
    write_report(tmp_path, quick=True, progress=False)
    for f in ("index.html", "report.md", "report.json"):
        assert (tmp_path / f).is_file()
    html = (tmp_path / "index.html").read_text()
    assert "data:image/png;base64," in html and "<img src=\"http" not in html
    r = json.loads((tmp_path / "report.json").read_text())
    sc, uc = r["systems"]["spacecraft"], r["systems"]["unicycle"]
    assert len(sc) >= 4 and len(uc) >= 1
    for c in sc + uc:
        for k in KEYS:
            assert k in c
    for c in sc:
        assert "J" in c["params"] and "Js" in c["params"]
        assert c["verdict"] in ("holds", "violated")
        assert c["measured_rate"] > 0 and c["certified_rate"] > 0 and c["bound_state_rate"] > 0
        assert all(len(p) == 2 for p in c["poles"])
    u = uc[0]
    assert u["kind"] == "paper" and u["verdict"] == "not_linearizable" and "poles" not in u
    assert u["measured_rate"] > 0
    s = uc[1]
    assert s["kind"] == "smooth_smc" and s["verdict"] == "holds" and len(s["poles"]) == 5
    assert s["measured_rate"] >= s["bound_state_rate"] > 0
    assert set(s["scenario_cost"]) == {"paper (SE2LogController)", "smooth_smc (SE2SmoothController)"}
    assert r["broken_controller_check"]["verdict"] == "violated"
    ck = r["kinematic_checker"]
    assert len(ck["SO3LogController"]["by_scale"]) == 6 and len(ck["SE2LogController"]["by_scale"]) == 5
    assert ck["SE2SmoothController"]["singular_set"]["xi_u_jumps"] == {}
    md = (tmp_path / "report.md").read_text()
    assert "Singular set" in md and "smooth_smc" in md
