"""The one sliding-mode law: d/dt w, the covariant derivative, the Lyapunov identity and convergence."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from geosmc.bundle import christoffel
from geosmc.control import Reference, SlidingModeGains, SlidingModeTracking
from geosmc.kinematic import RnLinearController, SE2LogController, SO3LogController
from geosmc.lie import SE2, SO3
from geosmc.references import ConstantAttitude, Lemniscate, MultiAxisTracking
from geosmc.simulate.simulator import ClosedLoop, InitialState, simulate
from geosmc.systems import ArmTestbed, Spacecraft, Unicycle


def spacecraft_loop(lam=0.3, k_s=0.5, ref=None):
    sc = Spacecraft(J=np.diag([9.0, 8.0, 6.0]), Js=[0.5, 0.6, 0.7])
    return ClosedLoop(SlidingModeTracking(sc, SO3LogController(), SlidingModeGains(lam, k_s)),
                      ref or MultiAxisTracking(amp=(0.4, 0.3, 0.5), freq=(0.3, 0.2, 0.4)))


def unicycle_loop():
    return ClosedLoop(SlidingModeTracking(Unicycle(), SE2LogController(10, 0.01, 0.1), SlidingModeGains(1.5, 2.2)),
                      Lemniscate())


def _w_dot_vs_fd(cl, y0, ts, t_end):
    sol = solve_ivp(cl.rhs, (0, t_end), y0, method="DOP853", rtol=1e-12, atol=1e-12, dense_output=True)
    worst = 0.0
    for t in ts:
        h = 1e-5
        w = lambda s: cl.control(s, sol.sol(s))[1]["w"]
        fd = (w(t + h) - w(t - h)) / (2 * h)
        an = cl.control(t, sol.sol(t))[1]["w_dot"]
        worst = max(worst, np.linalg.norm(an - fd) / max(np.linalg.norm(fd), 1e-9))
    return worst


def test_w_dot_spacecraft_matches_finite_difference():
    cl = spacecraft_loop()
    sc = cl.system
    y0 = cl.pack(InitialState(SO3.exp([1.0, -0.5, 0.8]), np.zeros(3), np.array([3.0, -2.0, 1.0]),
                              sc.momentum([0.1, 0.0, -0.2], [3.0, -2.0, 1.0])))
    assert _w_dot_vs_fd(cl, y0, np.linspace(0.5, 9.5, 10), 10.0) < 1e-6


def test_w_dot_unicycle_matches_finite_difference():
    cl = unicycle_loop()
    y0 = cl.pack(InitialState(SE2.from_pose(-1, -1, -np.pi / 4), np.zeros(2), np.zeros(2), np.zeros(0)))
    # early, smooth part of the paper's run (z_x does not cross 0 there: checked by the FD itself)
    assert _w_dot_vs_fd(cl, y0, np.linspace(0.2, 3.0, 8), 3.2) < 1e-5


def test_christoffel_of_arm_metric():
    arm = ArmTestbed()
    rng = np.random.default_rng(0)
    for _ in range(20):
        r = rng.uniform(-3, 3, 2)
        assert np.allclose(arm.dM(r), arm.dM_analytic(r), atol=1e-8)
        Gam = arm.christoffel(r)
        Gan = christoffel(np.linalg.inv(arm.M(r)), arm.dM_analytic(r))
        assert np.allclose(Gam, Gan, atol=1e-7)
        assert np.allclose(Gam, np.transpose(Gam, (0, 2, 1)), atol=1e-12)  # torsion free
        # metric compatibility: ∂_c M_ab = M_ak Γ^k_cb + M_bk Γ^k_ca
        M, dM = arm.M(r), arm.dM_analytic(r)
        comp = np.einsum("ak,kcb->abc", M, Gan) + np.einsum("bk,kca->abc", M, Gan)
        assert np.allclose(comp, dM, atol=1e-12)
    # the textbook two-link arm: with h = −b sin r₂, the lowered symbols Γ_{1,22} = Γ_{1,12} = h, Γ_{2,11} = −h
    r = np.array([0.3, 0.9])
    hcor = -arm.b * np.sin(r[1])
    MG = np.einsum("ak,kij->aij", arm.M(r), christoffel(np.linalg.inv(arm.M(r)), arm.dM_analytic(r)))
    assert abs(MG[0, 1, 1] - hcor) < 1e-12 and abs(MG[0, 0, 1] - hcor) < 1e-12 and abs(MG[1, 0, 0] + hcor) < 1e-12


def test_arm_testbed_lyapunov_identity_and_convergence():
    """On the non-constant metric, dW/dt = −λ⟨dV, ξ_u⟩ − k_s 𝕄(ς, ς) holds exactly only if ∇_ṙ w uses the right
    Christoffel symbols; dropping them breaks it."""
    arm = ArmTestbed()
    law = SlidingModeTracking(arm, RnLinearController(2), SlidingModeGains(0.8, 1.5))

    class Ref:
        def __call__(self, t):
            return Reference(arm.group.from_vector([0.3 * np.sin(0.5 * t), 0.2 * t]),
                             np.array([0.15 * np.cos(0.5 * t), 0.2]), np.array([-0.075 * np.sin(0.5 * t), 0.0]))

    cl = ClosedLoop(law, Ref())
    y0 = cl.pack(InitialState(arm.group.from_vector([1.0, -0.5]), np.array([0.2, 1.0]), np.array([1.5, -2.0]),
                              np.array([0.3, -0.4])))
    sol = solve_ivp(cl.rhs, (0, 12), y0, method="DOP853", rtol=1e-11, atol=1e-12, dense_output=True)
    worst = 0.0
    for t in np.linspace(0.3, 11.5, 15):
        W = lambda s: cl.control(s, sol.sol(s))[1]["W"]
        fd = (W(t + 1e-5) - W(t - 1e-5)) / 2e-5
        th = cl.control(t, sol.sol(t))[1]["dW_dt_theory"]
        worst = max(worst, abs(fd - th) / max(abs(th), 1e-9))
        assert th < 0
    assert worst < 1e-5
    assert cl.control(12, sol.y[:, -1])[1]["W"] < 1e-3 * cl.control(0, y0)[1]["W"]

    # the same loop without the Christoffel term violates the identity: the check can fail
    arm.christoffel = lambda r: np.zeros((2, 2, 2))
    sol2 = solve_ivp(cl.rhs, (0, 3), y0, method="DOP853", rtol=1e-11, atol=1e-12, dense_output=True)
    errs = []
    for t in np.linspace(0.3, 2.5, 8):
        W = lambda s: cl.control(s, sol2.sol(s))[1]["W"]
        fd = (W(t + 1e-5) - W(t - 1e-5)) / 2e-5
        errs.append(abs(fd - cl.control(t, sol2.sol(t))[1]["dW_dt_theory"]))
    assert max(errs) > 1e-3


def test_spacecraft_converges_from_170_degrees_and_W_is_monotone():
    sc = Spacecraft()
    law = SlidingModeTracking(sc, SO3LogController(), SlidingModeGains(0.05, 0.1))
    R0 = SO3.exp(np.deg2rad(170) * np.array([1.0, 2.0, -1.0]) / math.sqrt(6))
    res = simulate(law, ConstantAttitude(), InitialState(R0, np.zeros(3), np.zeros(3), np.zeros(3)), 400.0,
                   n_out=801)
    W = res["W"]
    assert res["pose_error_fro"][0] > 2.8 and res["pose_error_fro"][-1] < 1e-5
    assert np.all(np.diff(W) <= 1e-9 * W[:-1])  # non-increasing (Thm 3.3) up to solver tolerance
    assert np.all(res["dW_dt_theory"] <= 0)
    # rate near the end agrees with the theory's state-rate min(λ y, k_s) ≥ λ (y → 2 gives λ·2/2)
    k = slice(600, 800)
    rate = -np.polyfit(res.t[k], np.log(res["pose_error_fro"][k]), 1)[0]
    assert rate >= 0.05 * (1 - 1e-2)


def test_unicycle_converges_from_paper_initial_condition():
    law = SlidingModeTracking(Unicycle(), SE2LogController(10, 0.01, 0.1), SlidingModeGains(1.5, 2.2))
    x0 = InitialState(SE2.from_pose(-1, -1, -np.pi / 4), np.zeros(2), np.zeros(2), np.zeros(0))
    res = simulate(law, Lemniscate(), x0, 10.0, sample_time=1e-3, plant_integrator="rk4", n_out=101)
    e = res["pose_error_fro"]
    assert e[0] > 3.0 and e[-1] < 2e-3
    assert np.all(np.isfinite(res["tau"]))


@pytest.mark.parametrize("which", ["spacecraft", "unicycle"])
def test_closed_loop_sliding_dynamics_and_non_invariance_of_G_SL(which):
    """Proofs of Thm 3.3/4.2: the closed loop gives ∇_ṙ ς = −k_s ς + 𝕄♯(Aᵀ dV(g_e)) exactly (plant acceleration from
    the plant model, ẇ from the law). Consequence: at ς = 0 with g_e ≠ e, ς̇ = 𝕄⁻¹AᵀdV ≠ 0 — G_SL is not forward
    invariant under the closed loop (the gradient term pushes off it), unlike the kinematic flow."""
    if which == "spacecraft":
        cl = spacecraft_loop()
        S = cl.system
        g, r, p = SO3.exp([0.4, -0.2, 0.3]), np.zeros(3), None
    else:
        cl = unicycle_loop()
        S = cl.system
        g, r = SE2.from_pose(0.3, -0.2, 0.4), np.zeros(2)
    ref = cl.reference(1.7)
    # put the state on G_SL: ṙ = −w (ς = 0)
    rdot0 = np.zeros(S.shape_dim)
    p = S.momentum([0.01, 0.02, -0.01], rdot0) if which == "spacecraft" else np.zeros(0)
    w = cl.law.evaluate(g, r, rdot0, p, ref)[1]["w"]
    rdot = -w  # w depends on (g_e, p, reference) only, so ς = ṙ + w = 0 at this ṙ
    tau, d = cl.law.evaluate(g, r, rdot, p, ref)
    assert np.linalg.norm(d["varsigma"]) < 1e-9 * max(1, np.linalg.norm(rdot))
    xi = S.body_velocity(r, rdot, p)
    rddot = S.shape_acceleration(r, rdot, xi, p, tau)
    vs_dot = rddot + d["w_dot"]
    expected = np.linalg.solve(S.M(r), S.A(r).T @ d["dV"])
    assert np.allclose(vs_dot, expected, rtol=1e-9, atol=1e-12 * np.linalg.norm(expected))
    assert np.linalg.norm(expected) > 1e-6
