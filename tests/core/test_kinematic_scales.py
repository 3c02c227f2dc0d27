"""Def. 3.1 over the whole group (geosmc/kinematic/scales.py): per-scale checks and the singular set, each finding
confirmed by an independent computation (finite differences of V along the kinematic flow, closed forms)."""
import math

import numpy as np
import pytest

from geosmc.kinematic import SE2LogController, SE2SmoothController, SO3LogController
from geosmc.kinematic.scales import check_by_scale, singular_set
from geosmc.lie import SE2, SO3


def _flow_rate_of_V(kin, g, h=1e-7):
    """d/dt V(g(t)) along ġ = −g ξ_u(g), by a central difference (independent of dV)."""
    u = kin.xi_u(g)
    return (kin.V(g @ SE2.exp(-h * u)) - kin.V(g @ SE2.exp(h * u))) / (2 * h)


def test_paper_se2_property_iii_fails_far_from_the_identity():
    """(iii) holds in the 0.1 m box but fails on a growing fraction of SE(2) at 3, 10, 100 m: V increases along
    the kinematic flow there (docs/errata.md "Where the paper is wrong")."""
    kin = SE2LogController()
    rows = {r["domain"].split("≤ ")[1].split(" m")[0]: r for r in check_by_scale(kin, n=150, refine=False)}
    assert rows["0.1"]["iii"]["fail_fraction"] == 0.0
    assert rows["10"]["iii"]["fail_fraction"] > 0.05 and rows["100"]["iii"]["fail_fraction"] > 0.1
    g = SE2.exp(np.array(rows["10"]["iii"]["at_log_g"]))
    assert _flow_rate_of_V(kin, g) > 1.0
    # one explicit point: pose (−8.85 m, 3.81 m, 2.904 rad)
    assert _flow_rate_of_V(kin, SE2.from_pose(-8.8485, 3.8085, 2.9036)) > 1.0


def test_paper_se2_singular_set():
    """ξ_u and V are non-smooth exactly on {z_x = 0} ∪ {θ = ±π}; ξ_u never vanishes off e but comes arbitrarily
    close to 0 near pure heading errors (v_z → 0); on the paper's O_SE(2) = {θ = ±π, p = (p_x, 0)} it is not 0:
    ξ_u = (0, 0, π ± k_bπ/2), the sign set by the round-off sign of z_x (≈ 1e-17): ξ_u jumps there."""
    kin = SE2LogController(k_b=10.0)
    s = singular_set(kin, n_paths=20)
    assert s["xi_u_jumps"] and set(s["xi_u_jumps"]) <= {"z_x = 0", "θ = ±π", "z_x = 0, θ = ±π"}
    assert "elsewhere" not in s["V_kinks"] and s["V_kinks"]
    assert s["min_xi_u_ratio_off_e"] < 1e-9 and "v_z = 0" in s["min_xi_u_where"]
    for px in (0.7, -0.7):
        u = kin.xi_u(SE2.from_pose(px, 0.0, math.pi))
        assert abs(u[0]) < 1e-15 and u[1] == 0.0
        assert min(abs(u[2] - (math.pi + 5 * math.pi)), abs(u[2] - (math.pi - 5 * math.pi))) < 1e-12


def test_smooth_se2_weak_descent_everywhere_and_inf_y_zero():
    kin = SE2SmoothController()
    for r in check_by_scale(kin, n=100):
        assert r["iii"]["fail_fraction"] == 0.0 and r["dV"]["fail_fraction"] == 0.0
        assert r["iv"]["refined_inf"] < 1e-12  # y → 0 on the curve where ξ_u = 0
    s = singular_set(kin, n_paths=20)
    assert s["xi_u_jumps"] == {} and s["V_kinks"] == {}
    assert s["xi_u_vanishes_off_e"]
    d = kin.dV(SE2.exp(np.array(s["min_xi_u_at_log_g"])))
    assert max(abs(d[0]), abs(d[2])) < 1e-5 * abs(d[1])  # on {dV_x = dV_θ = 0}, but dV ≠ 0: not critical for V


def test_so3_every_band_and_the_cut_locus():
    kin = SO3LogController()
    for r in check_by_scale(kin, n=100):
        for k in ("ii", "iii", "iv"):
            assert r[k]["fail_fraction"] == 0.0, (r["domain"], k)
        assert r["iv"]["refined_inf"] >= math.pi / 2 - 1e-6
    s = singular_set(kin, n_paths=15)
    assert set(s["xi_u_jumps"]) == {"ϑ = π"} and set(s["V_kinks"]) == {"ϑ = π"}
    assert s["min_xi_u_ratio_off_e"] == pytest.approx(1.0, abs=1e-9)  # |ξ_u| = |log R|: no zeros off e


@pytest.mark.parametrize("pose,label", [
    # θ = π: log's V⁻¹ = (π/2)[[0, 1], [−1, 0]], so z_x = (π/2) p_y = 0 for p = (0.7, 0): on the paper's O_SE(2)
    ((0.7, 0.0, math.pi), "θ = ±π, z_x = 0, in O_SE(2)"),
    ((0.0, 0.0, 1.0), "z_x = 0, v_z = 0"),          # a pure heading error: z = (0, 0, 1)
    ((1.0, 0.0, 0.3), "elsewhere"),
    ((5e-6, 1.0, 0.0), "z_x = 0"),                   # θ = 0: z = p; |z_x| = 5e-6 < 1e-5
    ((2e-5, 1.0, 0.0), "elsewhere"),                 # |z_x| = 2e-5 > 1e-5
    ((0.3, 0.2, math.pi - 5e-6), "θ = ±π"),          # π − |θ| < 1e-5, z_x = O(1), p_y ≠ 0
    ((0.3, 0.2, math.pi - 2e-5), "elsewhere"),
])
def test_singular_set_labels_se2(pose, label):
    """The labels of the singular-set scan (geosmc.kinematic.scales._classify) at points placed by hand, with the
    threshold 1e-5 on each defining equation."""
    from geosmc.kinematic.scales import _classify

    assert _classify(SE2LogController(k_b=10.0), SE2.from_pose(*pose)) == label


@pytest.mark.parametrize("angle,label", [(math.pi - 5e-6, "ϑ = π"), (math.pi - 2e-5, "elsewhere"), (1.0, "elsewhere")])
def test_singular_set_labels_so3(angle, label):
    from geosmc.kinematic.scales import _classify

    assert _classify(SO3LogController(), SO3.exp(angle * np.array([0.6, 0.0, 0.8]))) == label


class _ZeroOffE:
    """A kinematic controller on SO(3) with ξ_u = log R (c + (|log R| − 1)²): inf |ξ_u| / min(1, |log R|) over
    |log R| ≥ 0.05 is c exactly (at |log R| = 1), a zero of ξ_u off e when c = 0."""

    group = SO3

    def __init__(self, c):
        self.c = c

    def xi_u(self, g):
        z = SO3.log(g)
        return z * (self.c + (np.linalg.norm(z) - 1.0) ** 2)

    def V(self, g):
        z = SO3.log(g)
        return 0.5 * float(z @ z)


@pytest.mark.parametrize("c,vanishes", [(0.0, True), (1e-7, True), (1e-5, False), (1e-3, False)])
def test_singular_set_zero_threshold(c, vanishes):
    """ξ_u "vanishes off e" when the minimised |ξ_u| / min(1, |log g|) is below 1e-6."""
    s = singular_set(_ZeroOffE(c), n_paths=2, n_points=50, n_zero_starts=40, n_refine=3)
    assert s["min_xi_u_ratio_off_e"] == pytest.approx(c, abs=1e-8)
    assert s["xi_u_vanishes_off_e"] is vanishes
