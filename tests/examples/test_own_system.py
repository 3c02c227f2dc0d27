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
    assert meta["tool"]["setuptools"]["package-data"] == {"rigidbody": ["*.toml", "fmu_src/*/*.c", "fmu_src/*/*.json"]}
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


# -- the kit's own FMUs (rigidbody/fmu_src: RigidBody, RigidBodySMC; the loop reuses geosmc's AttitudeReference) ------

FMU_SRC = PACKAGE / "rigidbody" / "fmu_src"


@pytest.fixture(scope="module")
def kit_fmus(tmp_path_factory, fmu_dir):
    """The kit's two FMUs built as a user builds them (fmu_src/build.py --model-dir, standalone), beside geosmc's
    AttitudeReference (the session's build), in one folder: the fmu_dir of the FMU backend."""
    import shutil
    import subprocess

    if shutil.which("cc") is None:
        pytest.skip("no C compiler (install gcc)")
    out = tmp_path_factory.mktemp("rigid_body_fmus") / "fmus"
    root = Path(__file__).resolve().parents[2]
    r = subprocess.run([sys.executable, str(root / "fmu_src" / "build.py"), "--model-dir", str(FMU_SRC), "--model",
                        "RigidBody", "RigidBodySMC", "--out", str(out), "-q"], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    shutil.copyfile(fmu_dir / "AttitudeReference.fmu", out / "AttitudeReference.fmu")
    return out


class _Fmu:
    """One FMI 2.0 co-simulation instance of a kit FMU with name-based access; every call returns its status (0 OK,
    3 error) instead of raising, and the logged messages are kept."""

    def __init__(self, path):
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                               fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, calloc, free)

        md = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.log: list = []
        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(lambda env, inst, st, cat, msg: self.log.append((st, msg.decode())))
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self._cb = cb
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path)), modelIdentifier=md.modelName,
                             instanceName="test")
        self.fmu.instantiate(callbacks=cb, loggingOn=True)

    def names(self, base):
        return [base] if base in self.vr else [n for n in self.vr if n.startswith(base + "[")]

    def call(self, fname, *args):
        from fmpy.fmi1 import FMICallException

        try:
            getattr(self.fmu, fname)(*args)
            return 0
        except FMICallException as e:
            return e.status

    def set(self, **kw):
        st = 0
        for base, v in kw.items():
            st = max(st, self.call("setReal", [self.vr[n] for n in self.names(base)],
                                   [float(x) for x in np.ravel(v)]))
        return st

    def get(self, base):
        return np.array(self.fmu.getReal([self.vr[n] for n in self.names(base)]))

    def init(self, **params):
        self.fmu.setupExperiment(startTime=0.0)
        assert self.set(**params) == 0, self.messages()
        self.fmu.enterInitializationMode()
        return self.call("exitInitializationMode")

    def messages(self):
        return " | ".join(m for _, m in self.log)

    def free(self):
        self.fmu.freeInstance()


def _results(spec, fmu_dir):
    import geosmc

    return {b: geosmc.simulate_spec(spec, backend=b, fmu_dir=fmu_dir) for b in ("python", "fmu")}


@pytest.mark.parametrize("overrides", [(), ("reference.kind=hold", "reference.rotvec=[0.3,-0.2,0.5]"),
                                       ("plant.tau_max=0.05",)], ids=["slew", "hold", "saturated"])
def test_the_fmu_backend_equals_the_python_backend(rigid_body, kit_fmus, overrides):
    """AttitudeReference → RigidBodySMC ⇄ RigidBody against the Python runner, 3 s, every series of result.csv.

    The schemes are the same (τ held over each h = 0.01 s, the plant's nine entries of R and Ω integrated by RK4 at
    h_int = 0.01 s, R not re-orthonormalized by either), so the runs differ only by rounding (the order of the
    operations: J⁻¹ precomputed against numpy's solve, the C and numpy exp/log), which the stable loop does not
    amplify. Measured over these 3 s: R ≤ 5.6e-17, Ω ≤ 2.8e-17 rad/s, τ ≤ 6.7e-16 N m, R_d ≤ 1.1e-16 (the two
    exp's); over the whole 30 s of rigid_body_slew: R, Ω ≤ 2.3e-16, τ ≤ 1.2e-14 N m. The bound 1e-12 leaves room for
    another compiler's or numpy's rounding, nine orders below a physical effect the test must not miss (the
    gyroscopic term moves Ω by ~1e-3 rad/s over 3 s, test_simulate_equals_…)."""
    import geosmc

    spec = geosmc.load_spec(SPEC, ["run.t_end=3.0", "run.n_out=301", *overrides])
    res = _results(spec, kit_fmus)
    py, fmu = res["python"], res["fmu"]
    assert np.array_equal(py.t, fmu.t) and len(py.t) == 301
    for name in rigid_body.result_series:
        a = np.asarray(py[name], float).reshape(len(py.t), -1)
        b = np.asarray(fmu[name], float).reshape(len(fmu.t), -1)
        assert a.shape == b.shape, name
        assert np.max(np.abs(a - b)) <= 1e-12, (name, np.max(np.abs(a - b)))
    assert np.max(np.abs(py["Omega"])) > 0.05  # the body moves
    if "plant.tau_max=0.05" in overrides:
        assert np.max(np.abs(fmu["tau"])) == pytest.approx(0.05)  # the limit is reached


def test_geosmc_simulate_backend_fmu_writes_the_python_columns(rigid_body, kit_fmus, capsys, tmp_path, monkeypatch):
    """`geosmc simulate rigid_body_slew --backend fmu` (FMUs found through $GEOSMC_FMU_DIR) writes result.csv with the
    Python backend's columns in the same order (tests/systems/test_result_schema.py's rule, for this kit)."""
    monkeypatch.setenv("GEOSMC_FMU_DIR", str(kit_fmus))
    heads = {}
    for b in ("fmu", "python"):
        rc, out, err = run(capsys, "simulate", SPEC, "--backend", b, "--set", "run.t_end=0.5", "--set",
                           "run.n_out=51", "--no-progress", "--out", tmp_path / b)
        assert rc == 0, out + err
        with (tmp_path / b / "result.csv").open() as fh:
            heads[b] = next(csv.reader(fh))
    assert heads["fmu"] == heads["python"]
    assert [c.split("[")[0] for c in heads["fmu"][1:]] == [
        s for s in rigid_body.result_series for _ in range({"tau": 3, "xi_e": 3, "varsigma": 3, "xi_aux": 3, "R": 9,
                                                            "Omega": 3, "R_d": 9, "Omega_d": 3,
                                                            "Omega_d_dot": 3}.get(s, 1))]


def test_the_controller_fmu_is_the_python_law(rigid_body, kit_fmus):
    """RigidBodySMC's τ and diagnostics at random points (Haar-random R_d; R_e Haar-random, near the identity and
    near the cut locus θ = π, geosmc.lie.SO3's sampling regimes; random Ω, Ω_d, Ω̇_d, J, gains) against the kit's
    Python law (SlidingModeTracking with SO3LogController on RigidBody). Measured (τ, max-norm relative): 2.6e-14
    Haar, 6.1e-16 near e, 4.4e-14 near θ = π, 5.9e-14 uniform angle; the diagnostics within 1e-12 relative."""
    from geosmc.control import Reference
    from geosmc.lie import SO3

    from rigidbody.plant import RigidBody

    rng = np.random.default_rng(20261217)
    worst = 0.0
    for trial in range(4):
        Q = SO3.random(rng)
        J = Q @ np.diag(rng.uniform(0.5, 5.0, 3)) @ Q.T
        J = 0.5 * (J + J.T)
        lam, ks = rng.uniform(0.1, 2.0, 2)
        tau_max = 0.0 if trial < 3 else 0.5
        law = rigid_body.build_law(RigidBody(J), {"lambda": lam, "k_s": ks}, tau_max)
        f = _Fmu(kit_fmus / "RigidBodySMC.fmu")
        assert f.init(J=J, **{"lambda": lam, "k_s": ks, "tau_max": tau_max}) == 0, f.messages()
        for k in range(60):
            Rd = SO3.random(rng)
            R = Rd @ SO3._sample(k % 4, rng, 1.0)
            Om, Od, Odd = rng.normal(size=(3, 3))
            assert f.set(R=R, R_d=Rd, Omega=Om, Omega_d=Od, Omega_d_dot=Odd) == 0, f.messages()
            tau, d = law.evaluate(R, np.zeros(3), Om, np.zeros(0), Reference(Rd, Od, Odd))
            got = f.get("tau")
            worst = max(worst, float(np.max(np.abs(got - tau)) / np.max(np.abs(tau))))
            for name in ("pose_error_fro", "xi_e_norm", "varsigma_norm", "tau_norm", "V_G", "W", "dW_dt_theory",
                         "xi_e", "varsigma", "xi_aux"):
                np.testing.assert_allclose(f.get(name), np.atleast_1d(d[name]), rtol=1e-12, atol=1e-12,
                                           err_msg=name)
        f.free()
    assert worst <= 1e-12, worst


@pytest.mark.parametrize("model,params,expect", [
    ("RigidBody", {"J": [[2, 0, 0], [0, -3, 0], [0, 0, 4]]}, "J must be positive definite"),
    ("RigidBody", {"J": [[2, 0.5, 0], [0, 3, 0], [0, 0, 4]]}, "J must be symmetric"),
    ("RigidBody", {"R0": [[1, 0, 0], [0, 1, 0], [0, 0, -1]]}, "R0 must be a rotation matrix"),
    ("RigidBodySMC", {"J": [[1, 2, 0], [2, 1, 0], [0, 0, 1]]}, "J must be positive definite"),
    ("RigidBodySMC", {"lambda": 0.0}, "lambda must be > 0"),
], ids=["plant-J-indefinite", "plant-J-asymmetric", "plant-R0-reflection", "controller-J-indefinite",
        "controller-lambda"])
def test_a_bad_parameter_is_an_error_with_a_message(kit_fmus, model, params, expect):
    f = _Fmu(kit_fmus / f"{model}.fmu")
    assert f.init(**params) == 3  # fmi2Error from fmi2ExitInitializationMode, no crash
    assert expect in f.messages()
    f.free()


@pytest.mark.parametrize("model,name", [("RigidBody", "tau"), ("RigidBodySMC", "Omega"), ("RigidBodySMC", "R_d")])
@pytest.mark.parametrize("bad", [float("nan"), float("inf")], ids=["nan", "inf"])
def test_a_nonfinite_input_is_an_error_with_a_message(kit_fmus, model, name, bad):
    f = _Fmu(kit_fmus / f"{model}.fmu")
    assert f.init() == 0, f.messages()
    first = f.names(name)[1]
    assert f.call("setReal", [f.vr[first]], [bad]) == 3
    assert first in f.messages() and "non-finite" in f.messages()
    assert f.call("doStep", 0.0, 0.01) == 3  # the instance is in the error state
    f.free()


def test_a_controller_input_that_is_no_rotation_is_an_error_with_a_message(kit_fmus):
    f = _Fmu(kit_fmus / "RigidBodySMC.fmu")
    assert f.init() == 0, f.messages()
    assert f.set(R=np.diag([1.0, 1.0, -1.0])) == 0  # finite: accepted where set, refused when evaluated
    from fmpy.fmi1 import FMICallException

    with pytest.raises(FMICallException):
        f.get("tau")
    assert "input R is not a rotation matrix" in f.messages()
    f.free()
