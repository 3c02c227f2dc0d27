"""A system is one folder: the baseline laws live in their kits' folders (geosmc/systems/<name>/), and
geosmc.baselines — the generic bases, the gain-matching rule, the linearization — names no system; the old import
paths of the moved laws keep working through the registry (SystemKit.moved, geosmc.systems.kit.alias_moved)."""
import ast
import importlib
import subprocess
import sys
import types
from pathlib import Path

import geosmc
import pytest
import geosmc.baselines
from geosmc.systems import kit

GENERIC = Path(geosmc.__file__).parent / "baselines"


def _kit_folder(k) -> Path:
    return Path(sys.modules[type(k).__module__].__file__).parent


def _baseline_classes(folder: Path) -> set:
    """The names of the classes in ``folder`` deriving (by name, transitively) from BaselineLaw or MatchedRates."""
    classes = [node for f in sorted(folder.glob("*.py")) for node in ast.walk(ast.parse(f.read_text()))
               if isinstance(node, ast.ClassDef)]
    found, grew = {"BaselineLaw", "MatchedRates"}, True
    while grew:
        grew = False
        for c in classes:
            bases = {b.id if isinstance(b, ast.Name) else getattr(b, "attr", "") for b in c.bases}
            if c.name not in found and bases & found:
                found.add(c.name)
                grew = True
    return found - {"BaselineLaw", "MatchedRates"}


def test_the_generic_package_names_no_system():
    sources = {f.name: f.read_text() for f in sorted(GENERIC.glob("*.py"))}
    assert set(sources) == {"__init__.py", "_common.py", "gains.py", "linear.py"}
    moved = set(kit.moved_names("geosmc.baselines")) | set(kit.moved_names("geosmc.baselines.gains"))
    for k in kit.kits():
        specific = _baseline_classes(_kit_folder(k)) | {b.fmu for b in k.baseline_kinds.values()}
        for name, src in sources.items():
            assert k.name not in src.lower(), (name, k.name)
            for n in specific | moved:
                assert n not in src, (name, k.name, n)


def test_every_kits_baseline_laws_live_in_its_folder():
    assert not _baseline_classes(GENERIC)  # no law of a system derives from the bases in the generic package
    for k in kit.kits():
        folder = _kit_folder(k)
        for old, targets in k.moved.items():
            if old == "geosmc.baselines" or old.startswith("geosmc.baselines."):
                for target in (targets,) if isinstance(targets, str) else targets:
                    path = Path(importlib.import_module(target).__file__)
                    assert path.parent == folder, (k.name, old, target)
        assert _baseline_classes(folder) or not k.baseline_kinds, k.name


def test_the_old_import_paths_are_the_kits_objects():
    from geosmc.baselines import gains
    from geosmc.systems.spacecraft import gain_rule as sc_rule, mrp_feedback, quaternion_smc
    from geosmc.systems.unicycle import gain_rule as uni_rule, kanayama, samson

    old_all = {"MRPFeedback", "MRPFeedbackGains", "QuaternionSlidingMode", "QuaternionSMCGains", "KanayamaTracking",
               "KanayamaGains", "SamsonTracking", "SamsonGains", "mrp_from_quaternion", "mrp_shadow_switch",
               "mrp_to_rotation", "CONTROLLERS", "SPACECRAFT_CONTROLLERS", "UNICYCLE_CONTROLLERS", "BaselineLaw",
               "MatchedRates"}
    assert old_all <= set(geosmc.baselines.__all__) and old_all <= set(dir(geosmc.baselines))
    ns: dict = {}
    exec("from geosmc.baselines import *", ns)
    assert old_all <= set(ns)
    for mod in (mrp_feedback, quaternion_smc, kanayama, samson):
        for n in mod.__all__:
            assert getattr(geosmc.baselines, n) is getattr(mod, n)
        old = importlib.import_module("geosmc.baselines." + mod.__name__.rsplit(".", 1)[1])
        assert old is mod and mod.__spec__.name == mod.__name__  # the same module, its own name and spec
    from geosmc.baselines.kanayama import kanayama_command  # a name outside __all__: the module itself
    from geosmc.baselines.mrp_feedback import integral_update

    assert kanayama_command is kanayama.kanayama_command and integral_update is mrp_feedback.integral_update
    for mod in (sc_rule, uni_rule):
        for n in mod.__all__:
            assert getattr(gains, n) is getattr(mod, n)
    # the public names geosmc.baselines.gains and .linear had before the move (at 11e07a6), star import included
    old_gains = {"RULE", "PEAK_RULE", "match_peak", "spacecraft_budget", "mrp_gains", "INTEGRAL_POLE_FRACTION",
                 "mrp_pid_gains", "quaternion_smc_gains", "reference_rms_speed", "kanayama_gains", "samson_gains"}
    ns = {}
    exec("from geosmc.baselines.gains import *", ns)
    assert old_gains <= set(ns) and old_gains <= set(dir(gains))
    from geosmc.baselines.linear import closed_loop, generic_field, jacobian, spacecraft_field, unicycle_field
    from geosmc.systems.spacecraft import linear as sc_linear
    from geosmc.systems.unicycle import linear as uni_linear

    assert spacecraft_field is sc_linear.field and unicycle_field is uni_linear.field
    assert all(callable(f) for f in (closed_loop, generic_field, jacobian))
    assert geosmc.baselines.SPACECRAFT_CONTROLLERS == tuple(kit.get("spacecraft").baselines)
    assert geosmc.baselines.UNICYCLE_CONTROLLERS == ("geometric_smc", "kanayama", "samson")
    assert geosmc.baselines.CONTROLLERS["unicycle"] is kit.get("unicycle").baselines


def test_unknown_names_are_still_errors():
    import pytest

    with pytest.raises(AttributeError):
        geosmc.baselines.NoSuchLaw  # noqa: B018
    with pytest.raises(AttributeError):
        geosmc.baselines.NOSUCHKIND_CONTROLLERS  # noqa: B018
    with pytest.raises(AttributeError):
        geosmc.baselines.gains.no_such_rule  # noqa: B018
    with pytest.raises(ImportError):
        importlib.import_module("geosmc.baselines.no_such_module")


def test_the_generic_package_imports_no_kits_law():
    code = ("import sys, geosmc.baselines, geosmc.baselines.gains, geosmc.baselines.linear; "
            "print(sorted(m for m in sys.modules if m.startswith('geosmc.systems.')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert eval(out) == ["geosmc.systems.kit"], out


def test_the_linearization_chart_is_the_laws_own_kits(monkeypatch):
    """compare linearizes a law in its scenario's kit's chart, never in another kit's that merely takes the same
    group: a user's kit on SO(3) without wheels must not get the spacecraft's chart (which solves with the wheel
    matrix A). With the kit named, only that kit's ``linear_field`` is asked; a kit without a chart gets the
    generic one."""
    from geosmc.baselines import linear
    from geosmc.compare import build_scenario, make_controllers
    from geosmc.spec import load_spec

    asked = []
    for k in kit.kits():
        own = type(k).linear_field
        monkeypatch.setattr(type(k), "linear_field",
                            lambda self, law, nu, own=own: asked.append(self.name) or own(self, law, nu))
    sc = build_scenario(load_spec("spacecraft_slew").data)
    law = make_controllers(sc, ["mrp_pd"])["mrp_pd"]
    asked.clear()
    assert linear.kit_field(law, 0.0, kit="rotor") is None and asked == ["rotor"]  # no chart: the generic one
    asked.clear()
    f, n, m = linear.kit_field(law, 0.0, kit=kit.get("spacecraft"))
    assert asked == ["spacecraft"] and (n, m) == (6, 3)
    asked.clear()
    assert linear.kit_field(law, 0.0) is not None and asked == ["spacecraft"]  # no kit named: the plant's own

    class Elsewhere:  # a plant class outside every kit's package (a user's SO(3) body): the generic chart
        group = law.system.group

    asked.clear()
    assert linear.kit_field(types.SimpleNamespace(system=Elsewhere()), 0.0) is None and asked == []
    asked.clear()
    from geosmc.compare.run import linear_rates

    r = linear_rates(law, 0.0, kit.get("spacecraft"))
    assert set(asked) == {"spacecraft"} and r["smooth"]
    # the MRP PD factorization (docs/comparisons: (s + α)(Js + βλ_max(J))): −α three times, α = the rule's rate
    alpha = law.gains.rates[0]
    assert sorted(-p.real for p in r["poles"])[:3] == pytest.approx([alpha] * 3, rel=1e-6)


def test_compare_html_takes_the_robustness_words_from_the_kit():
    """compare.html labels the robust case's inputs with the scenario's kit's units and note; the generic module
    names no system's sensor or input."""
    from types import SimpleNamespace

    from geosmc.compare import html as page

    toy = SimpleNamespace(robustness_units={"sigma_x": "m", "gust": "N"}, robustness_note="sensor: the toy's noise")
    text = page.robustness_html({"sensor": {"sigma_x": 0.5}, "gust": 2.0}, toy)
    assert "<code>sensor.sigma_x</code> = 0.5 m" in text and "<code>gust</code> = 2.0 N" in text
    assert "sensor: the toy&#x27;s noise" in text
    src = Path(page.__file__).read_text()
    assert not any(w in src for w in ("AttitudeSensor", "PoseSensor", "sigma_R", "tau_dist", "unicycle", "hub inertia"))
    for name in ("spacecraft", "unicycle"):
        k = kit.get(name)
        assert k.robustness_note and k.robustness_units  # the paper kits say what their inputs are
