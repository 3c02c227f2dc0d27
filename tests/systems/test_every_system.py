"""One suite over every registered system kit (jaxlie's ``general_group_test`` pattern): each test runs for each kit
the registry knows, so a new kit is tested by being registered.

Expected values come from the math: W = V_G + ½𝕄(ς, ς) decreases along the closed loop (Thm 3.3 / 4.2); the generic
linearization's poles equal those of the linear closed loop derived by hand,
    ẋ = −λx − Aς,   ς̇ = −k_s ς + 𝕄⁻¹Aᵀ Hess V(e) x      (x = log g_e, ς = ṙ + w),
(eqs. w, s2, TckCtrl at first order); an entry point of a package installed on a temporary ``sys.path`` is found
by the real ``importlib.metadata`` discovery.

Your own kit: install its package (its ``geosmc.systems`` entry point registers it) and run this file from a geosmc
checkout, ``python -m pytest tests/systems/test_every_system.py -k <kind>`` (docs/extending.md, "Testing your kit");
a kit without FMUs skips the FMU test without building any.
"""
import json
import sys
import textwrap

import numpy as np
import pytest

from geosmc.spec import load_spec
from geosmc.systems import kit
from poletools import pole_distance

KITS = kit.names()


def short(spec):
    """The kit's first built-in spec shortened to at most 400 steps on the Python backend."""
    run = spec["run"]
    steps = min(400, int(round(run["t_end"] / run["h"])))
    return spec.replace("run.backend=python", f"run.t_end={steps * run['h']!r}", f"run.n_out={steps + 1}")


@pytest.fixture(params=KITS)
def system(request):
    return kit.get(request.param)


def test_every_kit_declares_the_protocol(system):
    assert system.name and system.title and system.builtin_specs
    assert isinstance(system, kit.SystemKit)
    assert system.controllers and system.references
    assert kit.get(system.name) is system


def test_builtin_specs_load_and_round_trip(system, tmp_path):
    for name in system.builtin_specs:
        spec = load_spec(name)
        assert spec.kind == system.name
        again = load_spec(spec.to_dict())  # a dict of tables (with name/source/overrides) loads back the same
        assert again.data == spec.data
        p = tmp_path / f"{name}.toml"
        p.write_text(spec.to_toml())
        assert load_spec(p).data == spec.data
        s = tmp_path / "summary.json"
        s.write_text(json.dumps({"spec": spec.to_dict()}))
        assert load_spec(s).data == spec.data


def test_build_is_consistent_with_the_spec(system):
    spec = load_spec(system.builtin_specs[0])
    b = system.build(spec)
    assert b.law.system.group == b.plant.group
    assert b.plant.constrained == system.constrained
    ref = b.reference(0.0)
    assert np.asarray(ref.g_d).shape == np.asarray(b.plant.group.identity()).shape


def test_python_run_decreases_W(system):
    """Over the kit's nominal built-in specs (no robustness input on: a disturbance the law does not know may raise
    W) that start away from the origin (W(0) > 0; a slew from rest at the reference starts at W = 0), W at the end
    of a short run is below W(0)."""
    checked = 0
    for name in system.builtin_specs:
        spec = load_spec(name)
        if system.robustness(spec):
            continue
        res = system.simulate_python(short(spec))
        W = np.asarray(res["W"], float)
        assert np.all(np.isfinite(W)), name
        for k in ("pose_error_fro", "xi_e_norm", "varsigma_norm", "tau_norm", "V_G", "W", "tau"):
            assert k in res.series, (name, k)
        if W[0] > 0:
            assert W[-1] < W[0], name  # the Lyapunov function of Thm 3.3 / 4.2 decreases over the run
            checked += 1
    assert checked, f"{system.name}: no built-in spec starts with W > 0"


def test_fmu_run_equals_python_where_the_kit_has_fmus(system, request):
    if not system.fmu_models:
        pytest.skip(f"{system.name}: no FMUs (Python only)")
    fmu_dir = request.getfixturevalue("fmu_dir")  # after the skip: a Python-only kit needs no FMUs built
    spec = short(load_spec(system.builtin_specs[0]))
    py = system.simulate_python(spec)
    fm = system.simulate_fmu(spec.replace("run.backend=fmu"), str(fmu_dir))
    for k in ("pose_error_fro", "V_G", "W"):
        a, b = np.asarray(fm[k], float), np.asarray(py[k], float)
        n = min(len(a), len(b))
        assert np.max(np.abs(a[:n] - b[:n])) <= 1e-6 * max(1.0, float(np.max(np.abs(b)))), k


def test_fmu_models_exist_as_folders(system):
    from geosmc.fmus.sources import models  # geosmc's fmu_src/<Model>/ and the kits' own (fmu_source_dirs)

    for m in system.fmu_models + ((system.sensor_fmu,) if system.sensor_fmu else ()):
        assert m in models(), m


def test_generic_linearization_matches_the_hand_derived_loop(system):
    """For an unconstrained kit: the poles of python-control's linearization at the identity are the eigenvalues of
    [[−λI, −A], [𝕄⁻¹AᵀH, −k_s I]] with H = Hess V(e) measured by central differences of dV along exp."""
    if system.constrained:
        pytest.skip(f"{system.name}: constrained (no Jacobian at the identity; its kit's directional test)")
    from geosmc.analysis.generic_linear import linearize_at_identity

    spec = load_spec(system.builtin_specs[0])
    b = system.build(spec)
    law = b.law
    S, G = law.system, law.system.group
    r0 = np.asarray(b.initial.r0, float)
    lin = linearize_at_identity(law, r0)
    n = G.dim
    H = np.zeros((n, n))
    for i in range(n):
        d = np.zeros(n)
        d[i] = 1e-6
        H[:, i] = (law.kin.dV(G.exp(d)) - law.kin.dV(G.exp(-d))) / 2e-6
    A, M = S.A(r0), S.M(r0)
    lam, ks = law.gains.lambda_, law.gains.k_s
    m = S.shape_dim
    hand = np.block([[-lam * np.eye(n), -A], [np.linalg.solve(M, A.T @ H), -ks * np.eye(m)]])
    expected = np.linalg.eigvals(hand)
    got = np.asarray(lin["poles"], complex)
    assert pole_distance(got, expected) <= 1e-5 * max(1.0, float(np.max(np.abs(expected))))
    assert np.all(got.real < 0)
    assert lin["momentum_leak"] <= 1e-9


def test_poles_are_compared_as_sets_not_as_sorted_arrays():
    """Poles sharing a real part up to round-off (the rigid body of examples/own_system: all six at −0.75) sort by
    the round-off: the sorted arrays pair different poles (a false difference, 0.1125 here, 0.57 in the case that
    found it); the pairing does not. A genuinely different set still fails."""
    got = np.array([-0.75 + 0.4344j, -0.75 - 0.4344j, -0.7500000000000002 + 0.3219j, -0.7500000000000002 - 0.3219j,
                    -0.75 + 0.25j, -0.75 - 0.25j])
    same = np.array([-0.7500000000000002 + 0.4344j, -0.7500000000000002 - 0.4344j, -0.75 + 0.3219j,
                     -0.75 - 0.3219j, -0.75 + 0.25j, -0.75 - 0.25j])
    old = np.max(np.abs(np.sort_complex(got) - np.sort_complex(same)))
    assert old == pytest.approx(0.1125)  # the old comparison's false difference (its tolerance: 1e-5)
    assert pole_distance(got, same) < 1e-15
    assert pole_distance(got[::-1], same) < 1e-15  # any order
    other = same.copy()
    other[2:4] = -0.75 + 0.3319j, -0.75 - 0.3319j
    assert pole_distance(got, other) == pytest.approx(0.01, abs=1e-12)
    assert pole_distance(got, same[:4]) == float("inf")  # a pole missing
    assert pole_distance([-1.0, -1.0, -2.0], [-1.0, -2.0, -2.0]) == pytest.approx(1.0)  # multiplicities count


def test_report_case_never_raises(system):
    from geosmc.analysis.spec_cases import case_from_spec

    case = case_from_spec(load_spec(system.builtin_specs[0]))
    assert case["verdict"] in ("holds", "violated", "stable", "unstable", "not_linearizable")


def test_entry_point_package_is_discovered(tmp_path):
    """A throw-away package with a ``geosmc.systems`` entry point in a real .dist-info on sys.path."""
    pkg = tmp_path / "toy_geosmc_kit"
    pkg.mkdir()
    (pkg / "__init__.py").write_text(textwrap.dedent('''
        from geosmc.systems.arm_testbed.kit import ArmTestbedKit

        class ToyKit(ArmTestbedKit):
            name = "toy_arm"
            title = "the arm testbed under another name (an outside package)"

        KIT = ToyKit()
    '''))
    dist = tmp_path / "toy_geosmc_kit-0.1.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: toy-geosmc-kit\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text("[geosmc.systems]\ntoy_arm = toy_geosmc_kit:KIT\n")
    sys.path.insert(0, str(tmp_path))
    try:
        kit.discover(refresh=True)
        toy = kit.get("toy_arm")
        assert type(toy).__module__ == "toy_geosmc_kit"
        spec = load_spec({"system": {"kind": "toy_arm"}, **{t: v for t, v in load_spec("arm_testbed").data.items()
                                                             if t not in ("system", "campaign")}})
        assert spec.kind == "toy_arm"
    finally:
        sys.path.remove(str(tmp_path))
        kit.unregister("toy_arm")
        sys.modules.pop("toy_geosmc_kit", None)
        kit.discover(refresh=True)  # the package is gone from sys.path: so is its system
    assert "toy_arm" not in kit.names()


def test_unknown_system_kind_names_the_known_ones():
    from geosmc.spec import SpecError

    with pytest.raises(SpecError, match=r"system\.kind: must be one of .*'spacecraft'.*got 'nope'"):
        load_spec({"system": {"kind": "nope"}})
