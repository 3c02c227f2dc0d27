"""The scripts in examples/ run, on a short horizon, and say what the math says they should."""
import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _load(name):
    spec = importlib.util.spec_from_file_location(f"example_{name}", EXAMPLES / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_every_example_is_tested():
    tested = {"own_spacecraft", "control_actuator_lag", "fmu_in_libcosim"}
    assert {p.stem for p in EXAMPLES.glob("*.py")} == tested
    assert len(tested) >= 3
    # the example packages (folders): examples/own_system is tested by test_own_system.py
    assert {p.name for p in EXAMPLES.iterdir() if p.is_dir() and not p.name.startswith(("_", "."))} == {"own_system"}


def test_own_spacecraft_both_backends_agree(tmp_path):
    """20 s of the user's spacecraft on the Python simulator and on the FMUs: the same run (back-to-back)."""
    mod = _load("own_spacecraft")
    py = mod.main(["--t-end", "20", "--out", str(tmp_path / "py")])
    fmu = mod.main(["--t-end", "20", "--out", str(tmp_path / "fmu"), "--backend", "fmu"])
    assert (tmp_path / "py" / "my_spacecraft.png").stat().st_size > 1000
    s = json.loads((tmp_path / "py" / "summary.json").read_text())
    assert s["final_pose_error_fro"] == py[0] and s["peak_tau_norm_Nm"] == py[1]
    assert np.all(np.isfinite(py)) and py[1] > 0
    assert py[0] == pytest.approx(fmu[0], rel=1e-6, abs=1e-12) and py[1] == pytest.approx(fmu[1], rel=1e-6)


def test_control_actuator_lag_poles_are_the_closed_form():
    """Per axis the lagged loop's poles are the roots of T_a s³ + s² + (λ + k_s)s + λk_s + a²/(2m)."""
    mod = _load("control_actuator_lag")
    from geosmc.systems import Spacecraft

    loop, poles, t, W = mod.main(["--t-end", "5"])
    sc = Spacecraft(np.diag([10.0, 20.0, 30.0]))
    A, M = sc.A(), sc.M()
    for params, (T, lam, ks) in (({}, (0.05, 0.5, 1.0)), ({"T_a": 0.5}, (0.5, 0.5, 1.0)),
                                 ({"T_a": 0.5, "lambda": 0.2}, (0.5, 0.2, 1.0))):
        want = np.sort_complex(np.concatenate([np.roots([T, 1.0, lam + ks, lam * ks + A[i, i] ** 2 / (2 * M[i, i])])
                                               for i in range(3)]))
        assert np.allclose(poles[str(params)], want, rtol=1e-6, atol=1e-9)
    assert W[-1] < 1e-2 * W[0]  # every pole in the open left half-plane: W decays


def test_fmu_loop_in_libcosim_matches_the_master_to_the_delay():
    """libcosim (Jacobi: the torque one step late) and geosmc's master on the same exported loop, 2 s at 1 ms: the
    same time, and positions within the first-order effect of a one-step delay (tests/export/test_importers.py
    measures it: 2.44e-3 of the outputs' peak over 2 s)."""
    from importers import require

    require("libcosimpy")
    mod = _load("fmu_in_libcosim")
    (t, x, y), (tm, xm, ym) = mod.main(["--t-end", "2"])
    assert t == pytest.approx(2.0, abs=1e-9) and tm == pytest.approx(2.0, abs=1e-9)
    assert 0 < np.hypot(x - xm, y - ym) < 5e-3 * max(abs(xm), abs(ym), 1.0)
