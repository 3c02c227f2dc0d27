"""Each baseline's closed loop converges on the nominal scenarios (short horizons), the metrics on hand-made series,
compare() / `geosmc compare` outputs, and spec errors."""
import copy
import csv
import math

import numpy as np
import pytest

from geosmc.compare import build_scenario, compare, load_spec, make_controllers, run_one, settling_time
from geosmc.compare.metrics import metrics


@pytest.mark.parametrize("name", ["mrp_pd", "quaternion_smc", "geometric_smc"])
def test_spacecraft_track_converges(name):
    """10° initial error, 300 s at h = 0.1 s: the error must drop by 4×. Local poles −0.01, −0.02 from rest give
    2e^{−0.01t} − e^{−0.02t} ≈ 0.097 of the initial error at 300 s, plus the lag behind the moving reference."""
    sc = build_scenario("spacecraft_track")
    law = make_controllers(sc, [name])[name]
    sc.t_end = 300.0
    r = run_one(sc, law)
    e = r["result"]["pose_error_fro"]
    assert e[-1] < 0.25 * e[0]
    assert r["metrics"]["peak_tau_Nm"] <= math.sqrt(3) * 0.2 + 1e-12


@pytest.mark.parametrize("name", ["kanayama", "samson", "geometric_smc"])
def test_unicycle_converges(name):
    """From (−1, −1, −π/4) onto the lemniscate: after 4 s the pose error is below 10 % of its initial value."""
    sc = build_scenario("unicycle")
    law = make_controllers(sc, [name])[name]
    sc.t_end = 4.0
    r = run_one(sc, law)
    e = r["result"]["pose_error_fro"]
    assert e[-1] < 0.1 * e[0]


def test_peak_rule_leaves_the_own_gain_controllers_alone():
    """--gain-rule peak tunes the matched baselines only: integral_smc keeps the spec's λ, k_s and k_i = k_s/4 (its
    α-free maker made the bisection bracket a constant peak and compare exit with "not bracketed"), and mrp_pd's
    peak over the window equals the geometric law's to the rule's tolerance (rtol 1e-3 on α)."""
    from geosmc.compare.run import peak_torque
    from geosmc.spec import load_spec as load

    sc = build_scenario(load("spacecraft_slew", ["run.t_end=20.0", "initial.rotvec0=[1.0, -1.0, 0.5]"]).data)
    own = make_controllers(sc, ["integral_smc"], "peak")["integral_smc"]
    g = own.gains
    assert (g.lambda_, g.k_s, g.k_i) == (sc.geometric["lambda"], sc.geometric["k_s"], sc.geometric["k_s"] / 4)
    laws = make_controllers(sc, ["geometric_smc", "integral_smc", "mrp_pd"], "peak")
    assert laws["integral_smc"].gains == g
    from geosmc.compare.scenario import gains_dict

    rec = gains_dict(own)  # compare.csv's gains column: the integral gains too (k_i was missing)
    assert (rec["k_i"], rec["integral_limit"]) == (g.k_i, g.integral_limit) and rec["k_i"] == rec["k_s"] / 4
    window = laws["mrp_pd"].peak_window_s
    assert not hasattr(laws["integral_smc"], "peak_window_s")
    target = peak_torque(sc, laws["geometric_smc"], window)
    assert peak_torque(sc, laws["mrp_pd"], window) == pytest.approx(target, rel=5e-3)


def test_settling_time_and_metrics_on_hand_series():
    t = np.arange(10) * 0.5
    e = np.array([1.0, 0.5, 2e-3, 5e-4, 2e-3, 5e-4, 4e-4, 3e-4, 2e-4, 1e-4])
    assert settling_time(t, e, 1e-3) == 2.5  # the last sample above 1e-3 is at t = 2.0
    assert settling_time(t, e, 10.0) == 0.0
    assert math.isnan(settling_time(t, e, 1e-5))
    tau = np.zeros((10, 2))
    tau[5:, 0] = [0.1, -0.1, 0.1, -0.1, 0.1]  # after t_s = 2.5: TV from k_s = 5 on: 4 jumps of 0.2 = 0.8 over 5.0 − 2.5 s
    m = metrics(t, e, tau, tau, np.ones((10, 2)) * 3.0, 0.5, tau_max=0.1)
    assert m["chattering_Nm_per_s"] == pytest.approx(0.8 / 2.5)
    assert m["rms_error_after_settling"] == pytest.approx(math.sqrt(np.mean(e[5:] ** 2)))
    assert m["integral_tau2_N2m2s"] == pytest.approx(5 * 0.01 * 0.5)
    assert m["time_in_saturation_s"] == pytest.approx(2.5)
    assert m["peak_wheel_speed_rad_s"] == 3.0


def test_compare_writes_csv_and_self_contained_html(tmp_path):
    out = compare("unicycle", ["geometric_smc", "kanayama"], tmp_path, t_end=0.3)
    rows = list(csv.DictReader((tmp_path / "compare.csv").open()))
    assert [r["controller"] for r in rows] == ["geometric_smc", "kanayama"]
    assert rows[0]["linear_poles"] == "no Jacobian" and rows[1]["linear_poles"] != "no Jacobian"
    html = (tmp_path / "compare.html").read_text()
    assert "data:image/png;base64," in html and "src=\"http" not in html and "Gain-matching rule" in html
    assert len(out["rows"]) == 2


def test_cli_compare(tmp_path, capsys):
    from geosmc.cli import main

    assert main(["compare", "spacecraft_slew", "--out", str(tmp_path), "--t-end", "5",
                 "--controllers", "mrp_pd"]) == 0
    assert (tmp_path / "compare.csv").exists()
    assert main(["compare", "spacecraft_slew", "--out", str(tmp_path), "--controllers", "kanayama"]) == 2
    assert "not available for spacecraft" in capsys.readouterr().err


# a table or key left out takes the built-in spec's value, as in geosmc simulate (geosmc.spec: compare reads the spec
# through it; tests/baselines/test_compare_robust.py holds the messages to simulate's)
@pytest.mark.parametrize("edit, msg", [
    (lambda s: s["system"].update(kind="boat"), "system.kind"),
    (lambda s: s["initial"].update(q0=[1.0, 0, 0, 0]), "initial.rotvec0: give either initial.q0 or initial.rotvec0"),
    (lambda s: s["reference"].update(kind="spiral"), "reference.kind"),
    (lambda s: s["run"].update(h=-0.1), "run.h"),
    (lambda s: s["controller"].update(k_s=0.0), "controller.k_s"),
    (lambda s: s["controller"].update(kind="smooth_smc"), "controller.kind"),
])
def test_spec_errors(edit, msg):
    spec = copy.deepcopy(load_spec("spacecraft_track"))
    edit(spec)
    with pytest.raises(ValueError, match=msg):
        build_scenario(spec)

