"""`geosmc report` of a kit that gives no report case: for a constrained system without a directional test the
default case is a one-line ``not_linearizable`` verdict with its reason (SystemKit.analysis_case → None), never an
exception; ``--check`` then fails only if a rate is required."""
import pytest

from geosmc import cli
from geosmc.spec import load_spec
from geosmc.systems import kit
from geosmc.systems.arm_testbed.kit import ArmTestbedKit


class _Constrained(ArmTestbedKit):
    name = "toy_constrained"
    title = "the arm testbed declared constrained, with no directional test"
    constrained = True
    builtin_specs = ()
    moved = {}


@pytest.fixture
def toy_spec(tmp_path):
    kit.register(_Constrained())
    try:
        tables = {t: v for t, v in load_spec("arm_testbed").data.items() if t not in ("system", "campaign")}
        spec = load_spec({"system": {"kind": "toy_constrained"}, **tables})
        p = tmp_path / "toy.toml"
        p.write_text(spec.to_toml())
        yield p
    finally:
        kit.unregister("toy_constrained")


def test_report_says_not_linearizable_in_one_line(toy_spec, tmp_path, capsys):
    rc = cli.main(["report", str(toy_spec), "--check", "--out", str(tmp_path / "r")])
    out = capsys.readouterr().out
    assert rc == 0, out
    lines = [ln for ln in out.splitlines() if "not_linearizable" in ln]
    assert len(lines) == 1, out
    assert (tmp_path / "r" / "index.html").is_file()
    from geosmc.analysis.spec_cases import case_from_spec

    case = case_from_spec(load_spec(toy_spec))
    assert case["verdict"] == "not_linearizable" and "no directional test" in case["reason"]


def test_a_required_rate_fails_the_check_with_a_reason(toy_spec, tmp_path, capsys):
    rc = cli.main(["report", str(toy_spec), "--check", "--min-rate", "0.1", "--out", str(tmp_path / "r")])
    out = capsys.readouterr()
    assert rc != 0
    assert "no measured local rate to hold to --min-rate 0.1 1/s (verdict not_linearizable: system " in out.out
    assert "Traceback" not in out.err + out.out
