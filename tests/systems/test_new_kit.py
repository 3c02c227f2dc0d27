"""What a new user meets adding a system of their own (a kit outside geosmc, registered at run time): a rigid body on
SO(3) with direct body torques (A = −I, 𝕄 = J, no momentum, no FMUs, no wheels), whose plant keeps
``ReducedSystem.outputs``' default. Its Python runs need no FMU folder and no C compiler; its results record the
shape speed compare reads; a hook it lacks, or a spec file it declares and did not package, is one line saying what
to provide; its figures and `spec show` say what applies to it."""
import json
import textwrap

import numpy as np
import pytest

from clitools import one_line_error, run
from geosmc.bundle.reduced_system import ConstantReducedSystem
from geosmc.systems import kit
from geosmc.systems.kit import Built
from geosmc.systems.kit_schema import TableSchemaKit

NAME, SPEC = "toy_body", "toy_body_slew"
TOML = textwrap.dedent("""\
    # A toy rigid body on SO(3) with direct torques (tests/systems/test_new_kit.py).
    [system]
    kind = "toy_body"

    [plant]
    J = [[2.0, 0.1, 0.0], [0.1, 3.0, 0.0], [0.0, 0.0, 4.0]]
    tau_max = 0.0

    [controller]
    kind = "geometric_smc"
    lambda = 0.5
    k_s = 1.0

    [reference]
    kind = "hold"
    rotvec = [0.0, 0.0, 0.0]

    [initial]
    rotvec0 = [0.0, 0.0, 0.35]
    Omega0 = [0.05, -0.02, 0.1]

    [run]
    t_end = 1.0
    h = 0.01
    h_int = 0.005
    backend = "python"
    n_out = 101
    """)


class Body(ConstantReducedSystem):
    """J Ω̇ = (JΩ) × Ω + τ with the virtual shape r = ∫Ω (ṙ = Ω = ξ); no ``outputs`` of its own."""

    shape_dim, momentum_dim = 3, 0

    def __init__(self, J):
        from geosmc.lie import SO3

        self.group, self.J = SO3, np.asarray(J, float)
        self._A, self._A_dagger, self._M = -np.eye(3), -np.eye(3), self.J.copy()

    def h(self, r, rdot, xi, p):
        Om = np.asarray(rdot, float)
        return 2.0 * np.cross(self.J @ Om, Om)


class ToyKit(TableSchemaKit):
    name, title = NAME, "a toy rigid body on SO(3), direct torques (tests)"
    builtin_specs, default_spec = (SPEC,), SPEC
    fmu_roles: dict = {}
    moved: dict = {}

    def schema_tables(self):
        from geosmc.spec.fields import array, nonnegative, positive, real, spd3

        d = self.spec_defaults()
        vec3 = array((3,), real())
        return {"plant": {"J": (spd3(), d["plant"]["J"]), "tau_max": (nonnegative(), 0.0)},
                "controller": {"geometric_smc": {"lambda": (positive(), d["controller"]["lambda"]),
                                                 "k_s": (positive(), d["controller"]["k_s"])}},
                "reference": {"hold": {"rotvec": (vec3, [0.0, 0.0, 0.0])}},
                "initial": {"rotvec0": (vec3, d["initial"]["rotvec0"]), "Omega0": (vec3, d["initial"]["Omega0"])}}

    def _law(self, model, gains, tau_max):
        from geosmc.control import SlidingModeGains, SlidingModeTracking
        from geosmc.kinematic import SO3LogController

        return SlidingModeTracking(model, SO3LogController(), SlidingModeGains(gains["lambda"], gains["k_s"], tau_max))

    def build(self, spec):
        from geosmc.lie import SO3
        from geosmc.references.attitude import ConstantAttitude
        from geosmc.simulate.simulator import InitialState

        p, ini = spec["plant"], spec["initial"]
        plant = Body(p["J"])
        x0 = InitialState(SO3.exp(np.asarray(ini["rotvec0"], float)), np.zeros(3),
                          np.asarray(ini["Omega0"], float), np.zeros(0))
        return Built(plant=plant, law=self._law(plant, spec["controller"], p["tau_max"]),
                     reference=ConstantAttitude(SO3.exp(np.asarray(spec["reference"]["rotvec"], float))),
                     initial=x0, actuator=self.actuator_of(p["tau_max"]))


class ToyKitWithLaw(ToyKit):
    def build_law(self, model, gains, tau_max=0.0):
        return self._law(model, gains, tau_max)


@pytest.fixture
def toy(tmp_path):
    """The kit registered with its spec folder (``ToyKitWithLaw``; tests swap the class in ``register``)."""
    folder = tmp_path / "specs"
    folder.mkdir()
    (folder / f"{SPEC}.toml").write_text(TOML)
    made = []

    def register(cls=ToyKitWithLaw, **attrs):
        k = cls()
        k.spec_dir = folder
        for a, v in attrs.items():
            setattr(k, a, v)
        kit.register(k, replace=True)
        made.append(k)
        return k

    yield register
    kit.unregister(NAME)


@pytest.fixture
def no_fmu_folder(monkeypatch):
    """Resolving the FMU folder (which may build every FMU with a C compiler) fails the test."""
    import geosmc.fmus.location
    import geosmc.route.run

    def refuse(*a, **kw):
        raise AssertionError("the FMU folder was resolved (a C compiler and every FMU built) for a Python run")

    monkeypatch.setattr(geosmc.fmus.location, "default_fmu_dir", refuse)
    monkeypatch.setattr(geosmc.route.run, "default_fmu_dir", refuse)


# -- 1. a Python run needs no FMUs ------------------------------------------------------------------------------------
def test_python_runs_resolve_no_fmu_folder(no_fmu_folder, toy, tmp_path, capsys):
    toy()
    rc, out, err = run(capsys, "simulate", "arm_testbed", "--backend", "python", "--t-end", "0.5", "--no-figures",
                       "--no-progress", "--out", tmp_path / "arm")
    assert rc == 0, err
    rc, out, err = run(capsys, "simulate", SPEC, "--no-figures", "--no-progress", "--out", tmp_path / "toy")
    assert rc == 0, err
    rc, out, err = run(capsys, "compare", SPEC, "--backend", "python", "--no-progress", "--out", tmp_path / "cmp")
    assert rc == 0, err
    rc, out, err = run(capsys, "spec", "show", SPEC)
    assert rc == 0, err
    rc, out, err = run(capsys, "report", SPEC, "--out", tmp_path / "rep")
    assert rc == 0, err


# -- 2, 5. the plant's outputs and the shape speed compare reads -----------------------------------------------------------
def test_a_plant_without_outputs_records_its_shape_and_shape_velocity(toy):
    from geosmc.route import simulate_spec

    toy()
    res = simulate_spec(SPEC)
    # the default outputs: r and ṙ of the state; r(0) = 0 and ṙ(0) = Ω(0) (A = −I: ξ = ṙ) as the kit's InitialState
    assert np.array_equal(res["r"][0], np.zeros(3))
    assert np.array_equal(res["rdot"][0], np.array([0.05, -0.02, 0.1]))
    assert res["rdot"].shape == (len(res.t), 3) and "p" not in res.series  # no momentum
    assert kit.get(NAME).shape_rate_series == "rdot"  # the default names the series the default outputs record


def test_the_default_outputs_carry_the_momentum_when_there_is_one():
    from geosmc.systems.arm_testbed.plant import ArmTestbed

    class NoOutputs(ArmTestbed):
        outputs = ConstantReducedSystem.outputs

    S = NoOutputs()
    out = NoOutputs.outputs(S, S.group.identity(), [0.1, 0.2], [0.3, 0.4], [0.5, 0.6])
    assert set(out) == {"r", "rdot", "p"} and np.array_equal(out["p"], [0.5, 0.6])


def test_compare_of_a_kit_without_wheels(toy, tmp_path, capsys):
    toy()
    rc, out, err = run(capsys, "compare", SPEC, "--no-progress", "--out", tmp_path / "cmp")
    assert rc == 0, err
    header = next(line for line in out.splitlines() if line.startswith("| controller"))
    assert "| peak shape rad/s |" in header and "wheel" not in header  # the label of the kit's shape speed
    header = (tmp_path / "cmp" / "compare.csv").read_text().splitlines()[0].split(",")
    assert "peak_wheel_speed_rad_s" in header  # the public column keeps its name
    row = json.loads((tmp_path / "cmp" / "compare.json").read_text())["rows"][0]
    assert row["peak_wheel_speed_rad_s"] >= 0.1  # max |ṙᵢ| ≥ |Ω₃(0)| = 0.1 rad/s


def test_compare_figure_says_a_series_is_not_recorded(toy):
    """A kit naming a shape-rate series its runs do not record: the panel says so, no KeyError."""
    from geosmc.compare.html import figure
    from geosmc.simulate.result import SimulationResult

    toy(shape_rate_series="Omega")
    t = np.linspace(0.0, 1.0, 11)
    res = SimulationResult(t=t, series={k: np.exp(-t) for k in ("pose_error_fro", "xi_e_norm", "tau_norm")})
    fig = figure({"geometric_smc": {"result": res}}, NAME)
    panel = fig.axes[3]
    assert any("'Omega'" in x.get_text() and "not recorded" in x.get_text() for x in panel.texts)
    assert panel.get_title() == "max |shape speed|"


def test_fmu_metrics_name_a_missing_shape_rate_series(toy):
    from geosmc.simulate.result import SimulationResult

    k = toy(shape_rate_series="Omega")
    with pytest.raises(kit.KitError, match=r"no series 'Omega' .*shape_rate_series.* one of pose_error_fro"):
        k.shape_rates(SimulationResult(t=np.zeros(2), series={"pose_error_fro": np.zeros(2)}))


# -- 3. a hook the kit lacks: one line saying what to implement ------------------------------------------------------
def test_compare_of_a_kit_without_build_law_says_what_to_implement(toy, tmp_path, capsys):
    toy(ToyKit)
    rc, _, err = run(capsys, "compare", SPEC, "--no-progress", "--out", tmp_path / "cmp")
    one_line_error(rc, err, "does not implement build_law(model, gains: dict, tau_max=0.0)", "return the geometric law",
                   "SlidingModeTracking")


@pytest.mark.parametrize("call, names", [
    (lambda k: k.validate({}), "validate(doc)"),
    (lambda k: k.build(None), "build(spec) -> Built"),
    (lambda k: k.build_law(None, {}), "build_law(model, gains: dict, tau_max=0.0)"),
    (lambda k: k.simulate_fmu(None, "."), "simulate_fmu(spec, fmu_dir, **kw)"),
    (lambda k: k.fmu_connections(), "fmu_connections(controller=None, sensor=False)"),
    (lambda k: k.fmu_parameters(None), "fmu_parameters(spec, complete=False)"),
    (lambda k: k.cosim("."), "cosim(fmu_dir, controller=None"),
    (lambda k: k.robustness_kwargs(None, None, 0.1, noise=1), "robustness_kwargs(plant, model, h, **inputs)"),
    (lambda k: k.controller_fmu_of(object()), "controller_fmu_of(law)"),
    (lambda k: k.campaign_sample({}, {}, 0, 0, None), "campaign_sample(data, camp, seed, index, s)"),
    (lambda k: k.campaign_result(None, "M"), "campaign_result(raw, model)"),
    (lambda k: k.iosys_loop(None), "iosys_loop(spec)"),
    (lambda k: k.fmu_chart(None), "fmu_chart(spec)"),
    (lambda k: k.simulate_continuous(None), "simulate_continuous(spec)"),
])
def test_every_default_hook_says_what_to_provide(call, names):
    class Bare(kit.SystemKit):
        name = "bare"

    with pytest.raises(kit.KitError) as e:
        call(Bare())
    msg = str(e.value)
    assert "\n" not in msg and "'bare'" in msg and names in msg, msg


# -- 4. a declared spec file that was not packaged ----------------------------------------------------------------------
def test_a_declared_spec_whose_file_is_missing(toy, tmp_path, capsys):
    k = toy(builtin_specs=(SPEC, "toy_body_track"))
    rc, _, err = run(capsys, "simulate", "toy_body_track", "--out", tmp_path / "x")
    one_line_error(rc, err, f"system kit {NAME!r} declares built-in spec 'toy_body_track'",
                   str(k.spec_dir / "toy_body_track.toml"), "file is missing", "package-data")
    rc, out, err = run(capsys, "spec", "list")
    assert rc == 0 and SPEC in out.split()
    warn = [ln for ln in err.splitlines() if "toy_body_track" in ln]
    assert len(warn) == 1 and warn[0].startswith("geosmc: warning: ") and "missing" in warn[0], err
    (k.spec_dir / f"{SPEC}.toml").unlink()  # the default spec itself: loading a spec of the kind says so too
    spec = tmp_path / "mine.toml"
    spec.write_text(TOML)
    rc, _, err = run(capsys, "simulate", spec, "--out", tmp_path / "y")
    one_line_error(rc, err, f"default spec {SPEC!r}", "is missing", "package-data")


# -- 6. the default Python runner integrates the plant as the FMUs do ------------------------------------------------
def test_the_default_python_runner_is_rk4_at_h_int(toy):
    from geosmc.route import simulate_spec

    toy()
    solver = simulate_spec(SPEC).meta["solver"]
    assert solver["plant_method"] == "rk4" and solver["substep"] == 0.005  # run.h_int


# -- 7. what the figures and `spec show` say ----------------------------------------------------------------------------
@pytest.mark.parametrize("spec, units", [(SPEC, "(rad/s)"), ("arm_testbed", "(m/s)"), ("rotor_slew", "(rad/s)"),
                                         ("spacecraft_slew", "(rad/s)"),
                                         ("unicycle", "(m/s and rad/s: ξₑ = (v_x, v_y, ω))")])
def test_panel_b_is_labelled_with_the_body_velocity_units(toy, tmp_path, monkeypatch, spec, units):
    from geosmc.route import simulate_spec
    from geosmc.scenarios import output, plots

    toy()
    titles = []
    monkeypatch.setattr(plots, "save", lambda fig, path: titles.append(fig.axes[1].get_title())
                        if str(path).endswith("tracking.png") else None)
    res = simulate_spec(spec, "python", overrides=["run.t_end=0.5", "run.h=0.01", "run.h_int=0.01", "run.n_out=11"])
    (tmp_path / "o").mkdir()
    output.write_scenario(res, tmp_path / "o", spec, figures=None)
    assert titles[0] == f"(b) ‖ξₑ‖ {units}"


def test_spec_show_says_what_applies_to_a_python_only_kit(toy, capsys):
    toy()
    rc, out, _ = run(capsys, "spec", "show", SPEC)
    assert rc == 0
    assert "(FMU none)" not in out and "(rule)" not in out
    assert "#   geometric_smc (Python only): lambda = 0.5, k_s = 1.0" in out
    rc, out, _ = run(capsys, "spec", "show", "spacecraft_slew")  # a kit with FMUs and baselines: as before
    assert "# (rule): derived by compare's gain-matching rule" in out and "mrp_pd (FMU SpacecraftMRPFeedback)" in out


def test_compare_on_a_python_run_is_an_error(toy, tmp_path, capsys):
    toy()
    rc, _, err = run(capsys, "simulate", SPEC, "--compare", "--out", tmp_path / "x")
    one_line_error(rc, err, "--compare", "Python backend", "has no FMUs")
    rc, _, err = run(capsys, "simulate", "spacecraft_slew", "--backend", "python", "--compare", "--out", tmp_path / "x")
    one_line_error(rc, err, "--compare", "add --backend fmu")
    assert not (tmp_path / "x").exists()
