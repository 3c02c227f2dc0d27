"""One result schema per system (issue 20): result.csv has the same columns, names and order on both backends —
the series of ``SystemKit.result_series`` first — and a column only one backend can produce is one its kit declares
in ``result_series_only`` for that backend, placed after the common ones. Every built-in spec of every registered
kit with FMUs, both backends, short runs."""
import csv

import pytest

from geosmc import builtin_names, load_spec, simulate_spec
from geosmc.scenarios.output import result_order
from geosmc.systems import kit as _kit

CASES = [(k.name, n) for k in _kit.kits() if k.fmu_models for n in builtin_names() if load_spec(n).kind == k.name]


def _header(res, path):
    res.to_csv(path, order=result_order(res))  # what write_scenario writes
    with open(path, newline="") as fh:
        return next(csv.reader(fh))


def _base(col):
    return col.split("[", 1)[0]


def test_every_kit_with_fmus_has_cases():
    assert {k for k, _ in CASES} == {k.name for k in _kit.kits() if k.fmu_models}


@pytest.mark.parametrize("kind,name", CASES)
def test_result_columns_agree_between_backends(kind, name, tmp_path, fmu_dir):
    k = _kit.get(kind)
    spec = load_spec(name)
    spec = spec.replace(f"run.t_end={10 * spec['run']['h']!r}")
    heads = {b: _header(simulate_spec(spec, backend=b, fmu_dir=fmu_dir), tmp_path / f"{b}.csv")
             for b in ("fmu", "python")}
    common = {b: [c for c in h if c == "t" or _base(c) in k.result_series] for b, h in heads.items()}
    assert common["fmu"] == common["python"], name
    for b, h in heads.items():
        n = len(common[b])
        assert h[:n] == common[b], f"{b}: the common columns come first"
        own = [_base(c) for c in h[n:]]
        declared = k.result_series_only.get(b, ())
        assert own or not declared, f"{b}: expected the backend's declared own columns after the common ones"
        assert all(c in declared for c in own), f"{b}: undeclared columns {set(own) - set(declared)}"
        assert own == sorted(own, key=declared.index), f"{b}: own columns in their declared order"
        assert not set(own) & set(k.result_series)


def test_docs_describe_every_schema():
    """The result.csv table of docs/outputs.md names every declared series of every kit with FMUs."""
    from pathlib import Path

    text = (Path(__file__).resolve().parents[2] / "docs" / "outputs.md").read_text()
    section = text.split("## result.csv", 1)[1].split("\n# ", 1)[0]
    for k in _kit.kits():
        if not k.fmu_models:
            continue
        row = next(line for line in section.splitlines() if line.startswith(f"| {k.name} |"))
        for s in k.result_series + tuple(x for v in k.result_series_only.values() for x in v):
            assert f"{s}[" in row or f"`{s}" in row or f" {s}," in row or f" {s}`" in row or f"{s}`" in row, s


def test_csv_rows_are_what_csv_writer_writes(tmp_path):
    """to_csv's joined rows are byte for byte what csv.writer writes for the rows of repr(float) strings (the writer
    it replaced), for signs, zeros, subnormals, huge and tiny magnitudes, integers, NaN and ±inf."""
    import numpy as np

    from geosmc.simulate.result import SimulationResult

    rng = np.random.default_rng(3)
    special = np.array([0.0, -0.0, 1.0, -1.0, 1e-5, 1e16, 123456789012345678.0, 5e-324, -2.5e-310, 1.7976931348623157e308,
                        np.nan, np.inf, -np.inf, 0.1, 1 / 3, 2.0 ** 52])
    n = len(special)
    cols = {"pose_error_fro": special, "xi_e_norm": rng.standard_normal(n) * 10.0 ** rng.integers(-20, 20, n),
            "varsigma_norm": np.arange(n, dtype=float), "tau_norm": -special[::-1],
            "tau": rng.standard_normal((n, 2))}
    res = SimulationResult(t=np.linspace(0.0, 1.5, n), series=cols)
    res.to_csv(tmp_path / "a.csv")
    names = ["t", "pose_error_fro", "xi_e_norm", "varsigma_norm", "tau_norm", "tau[1]", "tau[2]"]
    data = np.column_stack([res.t, cols["pose_error_fro"], cols["xi_e_norm"], cols["varsigma_norm"],
                            cols["tau_norm"], cols["tau"]])
    with open(tmp_path / "b.csv", "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(names)
        for row in data:
            wr.writerow([repr(float(x)) for x in row])
    assert (tmp_path / "a.csv").read_bytes() == (tmp_path / "b.csv").read_bytes()
