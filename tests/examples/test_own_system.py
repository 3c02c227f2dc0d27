"""examples/own_system: a system kit in a package of its own (a rigid body on SO(3) driven directly by body torques,
kind ``rigid_body``), registered in this process instead of pip-installed, run through the command line on the
Python backend, and checked against the math and an independent integration of Euler's equations.

The closed form (docs/extending.md, "A body actuated directly on G"): with the virtual shape r = ∫Ω (A = −I,
𝕄 = J, no momentum, h = 2(JΩ)×Ω) the law's loop at the identity is ẋ = −λx + ς, ς̇ = −k_s ς − ½J⁻¹x
(Hess V_G(e) = ½I for the SO(3) log controller), so per principal inertia J_i the poles are the roots of
(s + λ)(s + k_s) + 1/(2J_i).
"""
import csv
import json
import sys
from pathlib import Path

import numpy as np
import pytest

from clitools import run
from poletools import pole_distance

PACKAGE = Path(__file__).resolve().parents[2] / "examples" / "own_system"
SPEC = "rigid_body_slew"


@pytest.fixture
def rigid_body():
    """The example's kit registered as its entry point would register it (and gone afterwards)."""
    from geosmc.systems import kit

    sys.path.insert(0, str(PACKAGE))
    try:
        from rigidbody.kit import KIT

        kit.register(KIT)
        yield KIT
    finally:
        kit.unregister("rigid_body")
        sys.path.remove(str(PACKAGE))
        for m in [m for m in sys.modules if m == "rigidbody" or m.startswith("rigidbody.")]:
            del sys.modules[m]


def closed_form_poles(spec):
    lam, ks = spec["controller"]["lambda"], spec["controller"]["k_s"]
    return np.concatenate([np.roots([1.0, lam + ks, lam * ks + 0.5 / Ji])
                           for Ji in np.linalg.eigvalsh(np.asarray(spec["plant"]["J"], float))])


def test_the_package_declares_its_kit_and_ships_its_spec():
    """pyproject.toml: the entry point names the kit's module and object, and the spec TOML is package data."""
    try:
        import tomllib
    except ModuleNotFoundError:  # Python 3.10
        import tomli as tomllib
    meta = tomllib.loads((PACKAGE / "pyproject.toml").read_text())
    assert meta["project"]["entry-points"]["geosmc.systems"] == {"rigid_body": "rigidbody.kit:KIT"}
    assert meta["tool"]["setuptools"]["package-data"] == {"rigidbody": ["*.toml"]}
    assert (PACKAGE / "rigidbody" / f"{SPEC}.toml").is_file()


def test_spec_show(rigid_body, capsys):
    rc, out, err = run(capsys, "spec", "show", SPEC)
    assert rc == 0, err
    assert 'kind = "rigid_body"' in out and "geometric_smc" in out


def test_report_check_poles_are_the_closed_form(rigid_body, capsys, tmp_path):
    import geosmc

    rc, out, err = run(capsys, "report", SPEC, "--check", "--min-rate", "0.7", "--out", tmp_path / "report")
    assert rc == 0, out + err
    case, = json.loads((tmp_path / "report" / "report.json").read_text())["systems"]["rigid_body"]
    assert case["verdict"] == "stable"
    got = [complex(re, im) for re, im in case["poles"]]
    want = closed_form_poles(geosmc.load_spec(SPEC))
    assert pole_distance(got, want) < 1e-8
    # λ = 0.5, k_s = 1: (λ + k_s)²/4 < λk_s + 1/(2J_i) for every J_i ≤ 4, so all six poles sit at −(λ + k_s)/2
    assert np.allclose(want.real, -0.75) and case["measured_rate"] == pytest.approx(0.75, abs=1e-9)


def test_simulate_equals_an_independent_integration_of_eulers_equations(rigid_body, capsys, tmp_path):
    """3 s of `geosmc simulate` (law held over h = 0.01 s, plant RK4 at h_int = 0.01 s) against scipy's DOP853 on
    R' = R Ω^, J Ω' = JΩ × Ω + τ, the law evaluated at each sample of that integration's own state."""
    from scipy.integrate import solve_ivp

    import geosmc
    from geosmc.lie import SO3

    rc, out, err = run(capsys, "simulate", SPEC, "--set", "run.t_end=3.0", "--set", "run.n_out=301",
                       "--no-progress", "--out", tmp_path / "sim")
    assert rc == 0, out + err
    with (tmp_path / "sim" / "result.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    Omega = np.array([[float(r[f"Omega[{i}]"]) for i in (1, 2, 3)] for r in rows])
    R_end = np.array([float(rows[-1][f"R[{i}]"]) for i in range(1, 10)]).reshape(3, 3)

    spec = geosmc.load_spec(SPEC)
    b = rigid_body.build(spec)
    J = np.asarray(spec["plant"]["J"], float)
    h = spec["run"]["h"]

    def euler(t, y, tau):
        R, Om = y[:9].reshape(3, 3), y[9:12]
        return np.concatenate([(R @ SO3.hat(Om)).ravel(), np.linalg.solve(J, np.cross(J @ Om, Om) + tau)])

    y = np.concatenate([np.asarray(b.initial.g0, float).ravel(), b.initial.rdot0])
    ref = [y[9:12].copy()]
    for k in range(len(rows) - 1):
        R = y[:9].reshape(3, 3)
        tau = b.law(R, np.zeros(3), y[9:12], np.zeros(0), b.reference(k * h))  # the law ignores the virtual r
        y = solve_ivp(euler, (k * h, (k + 1) * h), y, args=(tau,), method="DOP853", rtol=1e-12, atol=1e-14).y[:, -1]
        ref.append(y[9:12].copy())
    ref = np.array(ref)
    assert Omega.shape == ref.shape == (301, 3)
    assert np.max(np.abs(Omega)) > 0.05  # the body moves
    # measured 2.8e-14 rad/s (RK4's truncation at h_int = 0.01 s on a loop of rates ≤ 1 1/s); h (the gyroscopic
    # term) times ½, 0 or −1 moves Ω by 0.9e-3 to 3.6e-3 rad/s over these 3 s (measured)
    assert np.max(np.abs(Omega - ref)) < 1e-10
    assert np.max(np.abs(R_end - y[:9].reshape(3, 3))) < 1e-10


def test_compare_matches_the_baseline_to_the_linearized_rates(rigid_body):
    """compare's default budget (SystemKit.compare_law → None: geosmc.compare.scenario.linear_budget): α, β are the
    loop's local rates (0.75, 0.75), not λ, k_s = (0.5, 1.0)."""
    import geosmc
    from geosmc.compare.scenario import linear_budget

    spec = geosmc.load_spec(SPEC)
    plant = rigid_body.build(spec).plant
    geo, alpha, beta, ctx = rigid_body.compare_law(plant, spec["controller"], 0.0, None)
    assert (alpha, beta) == (None, None)
    alpha, beta = linear_budget(geo, rigid_body)
    assert alpha == pytest.approx(0.75, abs=1e-6) and beta == pytest.approx(0.75, abs=1e-6)
    pd = rigid_body.baselines["pd"](plant, alpha, beta, 0.0, ctx)
    assert pd.gains.rates == pytest.approx((0.75, 0.75), abs=1e-6)
