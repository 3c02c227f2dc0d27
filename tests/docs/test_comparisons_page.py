"""docs/comparisons.md is generated: docs/comparisons.md.in's placeholders are replaced by the values of the JSON that
docs/record_results.py committed under docs/results (docs/generate.py ``render``). The page's numbers are the
records', a missing record or field fails the build, and a record edited in a temporary copy changes the page."""
import importlib.util
import json
import re
import shutil
from pathlib import Path

import pytest

DOCS = Path(__file__).resolve().parents[2] / "docs"


def _gen():
    spec = importlib.util.spec_from_file_location("geosmc_docs_generate_cmp", DOCS / "generate.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


gen = _gen()


@pytest.fixture(scope="module")
def page():
    return gen.comparisons_page()


def _rows(name):
    return json.loads((DOCS / "results" / name / "compare.json").read_text())["rows"]


def _row(name, controller, case="nominal"):
    (r,) = [r for r in _rows(name) if r["controller"] == controller and r["case"] == case]
    return r


def _measure(name):
    return json.loads((DOCS / "results" / name / "measure.json").read_text())["values"]


def test_every_placeholder_is_replaced(page):
    assert "{{" not in page and "}}" not in page and "{%" not in page and "\x00" not in page


def test_the_page_reads_every_record_it_names():
    """Every folder the template refers to is a committed, stamped record of docs/record_results.py."""
    import sys

    sys.path.insert(0, str(DOCS))
    try:
        import record_results
    finally:
        sys.path.remove(str(DOCS))
    used = set(re.findall(r"'((?:compare|measure)_[a-z0-9_]+)'", (DOCS / "comparisons.md.in").read_text()))
    used -= {"compare_hold_", "compare_slew_only_"}  # prefixes the template completes
    used |= {f"compare_hold_{d}" for d in (30, 90, 150, 179)}
    assert used, "the template names no record"
    for name in used:
        assert name in record_results.RECORDS, name
        assert (DOCS / "results" / name / "stamp.json").is_file(), name


def test_the_large_angle_table_is_the_records(page):
    for deg in (30, 90, 150, 179):
        line = next(ln for ln in page.splitlines() if ln.strip().startswith(f"| {deg}° |"))
        cells = [c.strip() for c in line.strip().strip("|").split("|")][1:]
        for cell, ctl in zip(cells, ("geometric_smc", "mrp_pd", "quaternion_smc")):
            r = _row(f"compare_hold_{deg}", ctl)
            want = " / ".join([f"{r['settling_time_0.001_s']:.1f}", f"{r['peak_tau_Nm']:.3g}",
                               f"{r['integral_tau2_N2m2s']:.3g}", f"{r['time_in_saturation_s']:.4g}"])
            assert cell == want, (deg, ctl)


def test_the_tables_and_figures_are_the_records(page):
    from geosmc.compare import table_markdown

    for name in ("compare_slew_robust", "compare_unicycle_robust"):
        assert table_markdown(_rows(name)) in page, name
    pid = _measure("measure_mrp_pid")["slew_dist"]
    assert f"measured {gen.fmt(pid['mrp_pd']['theta_at']['900'], 's4')} rad at 900 s" in page
    ut = _measure("measure_unicycle_transient")["controllers"]
    assert f"Samson drives at {ut['samson']['speed_m_s']:.3g} m/s" in page
    peak = _row("compare_unicycle_peak", "geometric_smc")
    assert f"same {peak['peak_tau_Nm']:.3g} N m peak" in page
    assert f"{_row('compare_unicycle_peak', 'kanayama')['settling_time_0.001_s']:.1f} s for Kanayama" in page


def test_each_block_is_stamped_with_its_records_commit(page):
    for name in ("compare_hold_150", "compare_slew_robust", "measure_mrp_pid", "measure_unicycle_noise"):
        stamp = json.loads((DOCS / "results" / name / "stamp.json").read_text())
        assert f"`{stamp['command']}` at commit `{stamp['commit']}` ({stamp['date']})" in page, name


def test_a_missing_field_or_record_fails():
    with pytest.raises(gen.TemplateError, match="no field 'no_such_metric'"):
        gen.render("x {{ row('compare_spacecraft_slew', 'geometric_smc')['no_such_metric'] }}")
    with pytest.raises(gen.TemplateError, match="no recorded folder"):
        gen.render("{{ row('compare_no_such_record', 'geometric_smc').final }}")
    with pytest.raises(gen.TemplateError, match="0 rows"):
        gen.render("{{ row('compare_spacecraft_slew', 'no_such_controller').final }}")
    with pytest.raises(gen.TemplateError, match=r"t\.md:3:"):  # the template's line, let lines counted
        gen.render("{% let S = 'compare_spacecraft_slew' %}\nok\n{{ m(S)['x'] }}\n", where="t.md")
    with pytest.raises(gen.TemplateError, match="None"):  # a number that is None (never) needs '?' to show as —
        gen.render("{{ row('compare_spacecraft_robust', 'geometric_smc', 'robust').ts3 | .1f }}")
    assert gen.render("{{ row('compare_spacecraft_robust', 'geometric_smc', 'robust').ts3 | .1f? }}") == "—"


def test_an_edited_record_changes_the_page(tmp_path):
    results = tmp_path / "results"
    shutil.copytree(DOCS / "results", results)
    before = gen.comparisons_page(results)
    p = results / "measure_unicycle_transient" / "measure.json"
    doc = json.loads(p.read_text())
    doc["values"]["controllers"]["samson"]["speed_m_s"] = 9.87
    p.write_text(json.dumps(doc))
    p = results / "compare_hold_150" / "compare.json"
    doc = json.loads(p.read_text())
    next(r for r in doc["rows"] if r["controller"] == "quaternion_smc")["integral_tau2_N2m2s"] = 1.234
    p.write_text(json.dumps(doc))
    s = json.loads((results / "compare_hold_150" / "stamp.json").read_text())
    s["commit"] = "feedbee"
    (results / "compare_hold_150" / "stamp.json").write_text(json.dumps(s))
    after = gen.comparisons_page(results)
    assert after != before
    assert "Samson drives at 9.87 m/s" in after and "Samson drives at 9.87 m/s" not in before
    assert " / 1.23 / " in next(ln for ln in after.splitlines() if ln.strip().startswith("| 150° |"))
    assert "at commit `feedbee`" in after


def test_a_record_that_contradicts_the_prose_fails(tmp_path):
    """The prose's claims are checked against the records: Kanayama settling before the geometric law on the peak
    rule would make "the geometric law still settles first" false, and the build says so."""
    results = tmp_path / "results"
    shutil.copytree(DOCS / "results", results)
    p = results / "compare_unicycle_peak" / "compare.json"
    doc = json.loads(p.read_text())
    next(r for r in doc["rows"] if r["controller"] == "kanayama")["settling_time_0.001_s"] = 1.0
    p.write_text(json.dumps(doc))
    with pytest.raises(gen.TemplateError, match="contradict the prose: peak rule"):
        gen.comparisons_page(results)


def test_write_all_writes_the_page(tmp_path):
    written = gen.write_all(tmp_path)
    assert tmp_path / "generated" / "comparisons.md" in written
    assert (tmp_path / "generated" / "comparisons.md").read_text() == gen.comparisons_page()
