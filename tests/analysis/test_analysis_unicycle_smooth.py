"""The unicycle with the smooth kinematic controller (kind "smooth_smc"): a Jacobian, a verified Lyapunov
certificate, a measured rate above it, no excursion, torque O(ε), no chattering floor at h = 1 ms."""
import numpy as np
import pytest

from geosmc.analysis.cases import analyze_unicycle
from geosmc.analysis.empirical import unicycle_local_runs
from geosmc.analysis.models import UnicycleErrorModel
from geosmc.analysis.unicycle_smooth import SMOOTH_GAINS, reference_box, smooth_kin
from geosmc.systems import Unicycle


@pytest.fixture(scope="module")
def case():
    return analyze_unicycle(kind="smooth_smc", quick=True, progress=False)


def test_verdict_and_rates(case):
    assert case["verdict"] == "holds"
    assert case["jacobians"]["agree"]
    assert np.allclose(case["poles"], case["poles_hand"], rtol=1e-6, atol=1e-8)
    assert 0 < case["bound_state_rate"] <= case["frozen_rate_min"] * (1 + 1e-9)
    assert case["measured_rate"] >= case["bound_state_rate"]


def test_certificate_holds_on_the_whole_box_and_along_the_lemniscate(case):
    """Independent check of the claim: AᵀP + PA + 2αP ≤ 0 for ξ_d(t) along the lemniscate and random points of the
    box, not only at the vertices used to compute P."""
    P, a = np.array(case["bound_P"]), case["bound_state_rate"]
    m = UnicycleErrorModel(Unicycle(), SMOOTH_GAINS["lambda"], SMOOTH_GAINS["k_s"], kin=smooth_kin(SMOOTH_GAINS))
    box = reference_box()
    rng = np.random.default_rng(0)
    pts = list(box["xi_d"][::50]) + [(rng.uniform(box["nu_min"], box["nu_max"]), 0.0,
                                      rng.uniform(-1, 1) * box["omega_absmax"]) for _ in range(50)]
    for xd in pts:
        A = m.analytic_jacobian(xd)[0]
        S = A.T @ P + P @ A + 2 * a * P
        assert np.max(np.linalg.eigvalsh(0.5 * (S + S.T))) <= 1e-9 * np.linalg.norm(P)


def test_no_excursion_and_torque_order_eps(case):
    er = case["empirical_rates"]
    # linear behaviour: the transient gain does not depend on the size of the initial error ...
    assert er["lemniscate_r0_1e-4"]["excursion_max"] == pytest.approx(er["lemniscate"]["excursion_max"], rel=0.05)
    # ... and is bounded (the paper's controller swings out to ‖I − g_e‖_F ≈ 2.8 from 1e-2)
    assert er["lemniscate"]["peak_pose_error"] < 0.1
    t, tp = case["torque_near_identity"], case["torque_near_identity_paper"]
    assert t["tau_max"][2] / t["tau_max"][1] == pytest.approx(t["eps"][2] / t["eps"][1], rel=0.05)  # ∝ ε
    assert tp["tau_max"][2] / tp["tau_max"][1] == pytest.approx(tp["eps"][1] / tp["eps"][2], rel=0.05)  # ∝ 1/ε
    # no chattering floor at h = 1 ms: still decaying at least at the certified rate over the last 10 s of 25 s
    assert case["tail_rate_min"] >= case["bound_state_rate"]
    assert er["lemniscate"]["final_max"] < 1e-2 * 10 * np.exp(-0.5 * 25)


def test_no_chattering_floor_at_1ms():
    """Fixed-step RK4 at h = 1 ms (the FMU scheme), straight line, from 1e-4: the smooth loop follows the DOP853
    solution (rtol 1e-11) to 1e-6 relative while it decays below 1e-4·e^{−3} in 8 s; the paper's loop stops at a floor
    of 1e-5…1e-4 at this step (docs/errata.md, "Where the paper is wrong" 8)."""
    uni = Unicycle()
    kw = dict(xi_d=(0.1, 0.0, 0.0), n_dirs=1, r0=1e-4, h=1e-3, t_end=8.0, every=100, kin=smooth_kin(SMOOTH_GAINS))
    rk4 = unicycle_local_runs(uni, SMOOTH_GAINS, **kw)["pose_error_fro"][:, 0]
    ref = unicycle_local_runs(uni, SMOOTH_GAINS, method="DOP853", **kw)["pose_error_fro"][:, 0]
    assert rk4[-1] < 1e-4 * np.exp(-3.0)
    assert np.max(np.abs(rk4 - ref) / ref) < 1e-6
