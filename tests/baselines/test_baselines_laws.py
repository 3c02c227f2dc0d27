"""Each baseline law against its paper's closed form on hand-computed points, and closed-loop identities measured
on the plant (the law's τ pushed through the plant equations, derivatives by finite differences)."""
import math

import numpy as np
import pytest

from geosmc.control import Reference
from geosmc.lie import SE2, SO3
from geosmc.systems.spacecraft.mrp_feedback import (MRPFeedback, MRPFeedbackGains, mrp_from_quaternion,
                                                    mrp_shadow_switch, mrp_to_rotation)
from geosmc.systems.spacecraft.quaternion_smc import QuaternionSlidingMode, QuaternionSMCGains
from geosmc.systems.unicycle.kanayama import KanayamaGains, KanayamaTracking, kanayama_command
from geosmc.systems.unicycle.samson import SamsonGains, SamsonTracking, samson_command
from geosmc.references import Lemniscate
from geosmc.systems import Spacecraft, Unicycle
from plantflow import flow_held

SQ2 = math.sqrt(2.0)
REST = Reference(np.eye(3), np.zeros(3), np.zeros(3))


def rz(a):
    return SO3.exp(np.array([0.0, 0.0, a]))


# ---------------------------------------------------------------------------------------------------------------- MRP
def test_mrp_of_90deg_about_z_is_tan_pi_over_8():
    q = np.array([math.cos(math.pi / 4), 0.0, 0.0, math.sin(math.pi / 4)])
    assert np.allclose(mrp_from_quaternion(q), [0.0, 0.0, SQ2 - 1.0], atol=1e-15)


def test_mrp_shadow_set_switch():
    # the same 90° rotation from the other hemisphere: raw σ = −(√2/2)/(1 − √2/2) = −(√2 + 1), shadow = √2 − 1
    q = -np.array([math.cos(math.pi / 4), 0.0, 0.0, math.sin(math.pi / 4)])
    assert np.allclose(mrp_from_quaternion(q), [0.0, 0.0, SQ2 - 1.0], atol=1e-14)
    # 270° about z: raw σ = √2 + 1 → shadow −(√2 − 1), the MRP of −90°
    q = np.array([math.cos(3 * math.pi / 4), 0.0, 0.0, math.sin(3 * math.pi / 4)])
    assert np.allclose(mrp_from_quaternion(q), [0.0, 0.0, 1.0 - SQ2], atol=1e-14)
    assert np.allclose(mrp_shadow_switch([2.0, 0.0, 0.0]), [-0.5, 0.0, 0.0])
    assert np.allclose(mrp_shadow_switch([0.3, 0.4, 0.0]), [0.3, 0.4, 0.0])  # |σ| ≤ 1 untouched
    s = np.array([0.9, -1.2, 0.5])  # shadow and original are the same attitude
    assert np.allclose(mrp_to_rotation(s), mrp_to_rotation(mrp_shadow_switch(s)), atol=1e-12)
    assert np.allclose(mrp_to_rotation([0.0, 0.0, SQ2 - 1.0]), rz(math.pi / 2), atol=1e-14)


def test_mrp_attitude_term_hand_point():
    """At rest, error 90° about z, K = 2: τ = Kσ = (0, 0, 2(√2 − 1))."""
    sc = Spacecraft()
    law = MRPFeedback(sc, MRPFeedbackGains(K=2.0, P=10.0))
    tau, d = law.evaluate(rz(math.pi / 2), np.zeros(3), np.zeros(3), np.zeros(3), REST)
    assert np.allclose(tau, [0.0, 0.0, 2.0 * (SQ2 - 1.0)], atol=1e-14)
    assert math.isnan(d["varsigma_norm"])


def test_mrp_rate_and_gyroscopic_terms_hand_point():
    """R = I, Ω = (0.01, 0.02, 0), wheels locked (φ̇ = 0), P = 10 I: L_r = −PΩ + Ω × p with
    (Ω × p)_z = Ω₁Ω₂(I₂₂ − I₁₁) = 0.0002·(−100) = −0.02, so τ = −L_r = (0.1, 0.2, 0.02)."""
    sc = Spacecraft()
    Om = np.array([0.01, 0.02, 0.0])
    p = sc.momentum(Om, np.zeros(3))
    law = MRPFeedback(sc, MRPFeedbackGains(K=2.0, P=10.0))
    tau, _ = law.evaluate(np.eye(3), np.zeros(3), np.zeros(3), p, REST)
    assert np.allclose(tau, [0.1, 0.2, 0.02], atol=1e-13)


def test_mrp_feed_forward_hand_point():
    """R = R_d = I at rest, ω_d = (0, 0, 0.01), ω̇_d = (0, 0, 0.001), P = 10 I:
    L_r = −Pδω + J ω̇_r = (0, 0, 0.1 + 600·0.001) → τ = (0, 0, −0.7)."""
    sc = Spacecraft()
    law = MRPFeedback(sc, MRPFeedbackGains(K=2.0, P=10.0))
    ref = Reference(np.eye(3), np.array([0.0, 0.0, 0.01]), np.array([0.0, 0.0, 0.001]))
    tau, _ = law.evaluate(np.eye(3), np.zeros(3), np.zeros(3), np.zeros(3), ref)
    assert np.allclose(tau, [0.0, 0.0, -0.7], atol=1e-13)


def test_mrp_integral_term_hand_point():
    """L_r gains −[P][K_I]z: P = 10 I, K_I = 0.1 I, z = (1, 2, 3) ⇒ τ = −L_r moves by +(1, 2, 3) N m."""
    law = MRPFeedback(Spacecraft(), MRPFeedbackGains(K=2.0, P=10.0, K_I=0.1))
    args = (rz(0.3), np.zeros(3), np.zeros(3), np.zeros(3), REST)
    t0, _ = law.evaluate(*args)
    t1, _ = law.evaluate(*args, integral_state=[1.0, 2.0, 3.0])
    assert np.allclose(t1 - t0, [1.0, 2.0, 3.0], atol=1e-13)


def _spacecraft_rates(sc, law, R, phi_dot, p, ref_of_t, t):
    """δω̇ along the plant with the law's τ, by the plant's own equations (Ω̇ = −Aφ̈ + I⁻¹ṗ) and
    δω̇ = Ω̇ + Ω × ω_r − ω̇_r."""
    ref = ref_of_t(t)
    tau, d = law.evaluate(R, np.zeros(3), phi_dot, p, ref)
    Om = sc.body_velocity(None, phi_dot, p)
    pdot = sc.momentum_rate(None, phi_dot, Om, p)
    phi_dd = sc.shape_acceleration(None, phi_dot, Om, p, tau)
    Om_dot = -sc.A() @ phi_dd + sc.I_inv @ pdot
    R_e = ref.g_d.T @ R
    w_r, w_r_dot = R_e.T @ ref.xi_d, R_e.T @ ref.xi_d_dot
    return tau, d, Om_dot + np.cross(Om, w_r) - w_r_dot


def _random_state(rng, sc):
    R = SO3.exp(rng.normal(size=3) * 0.8)
    phi_dot = rng.normal(size=3) * 50.0
    Om = rng.normal(size=3) * 0.01
    return R, phi_dot, sc.momentum(Om, phi_dot)


def test_mrp_closed_loop_is_J_ddw_eq_minus_K_sigma_minus_P_dw():
    """Through the plant: J δω̇ = −Kσ − [P]δω exactly (the gyroscopic, wheel and feed-forward terms cancel)."""
    rng = np.random.default_rng(1)
    sc = Spacecraft()
    P = np.array([[20.0, 1.0, 0.0], [1.0, 15.0, 2.0], [0.0, 2.0, 12.0]])
    law = MRPFeedback(sc, MRPFeedbackGains(K=0.7, P=P))
    from geosmc.references import MultiAxisTracking

    tr = MultiAxisTracking(amp=(0.3, 0.2, 0.4), freq=(0.05, 0.07, 0.03))
    for _ in range(5):
        R, phi_dot, p = _random_state(rng, sc)
        tau, d, dw_dot = _spacecraft_rates(sc, law, R, phi_dot, p, tr, 7.0)
        assert np.allclose(sc.J @ dw_dot, -0.7 * d["sigma"] - P @ d["xi_e"], rtol=1e-9, atol=1e-12)


# ------------------------------------------------------------------------------------------------- quaternion SMC
def test_quaternion_smc_hand_points():
    """90° about z at rest: δq = (√2/2, 0, 0, √2/2), s = k δq₁:₃, k = 0.02 → s_z = 0.01√2.
    ε = 0.01 (s outside the layer): τ = J₃₃ G = 600·1e-4 = 0.06;  ε = 0.1: τ = 600·1e-4·0.1√2."""
    sc = Spacecraft()
    for eps, tz in ((0.01, 0.06), (0.1, 600 * 1e-4 * 0.1 * SQ2)):
        law = QuaternionSlidingMode(sc, QuaternionSMCGains(k=0.02, G=1e-4, epsilon=eps))
        tau, d = law.evaluate(rz(math.pi / 2), np.zeros(3), np.zeros(3), np.zeros(3), REST)
        assert np.allclose(tau, [0.0, 0.0, tz], atol=1e-15)
        assert np.allclose(d["varsigma"], [0.0, 0.0, 0.01 * SQ2], atol=1e-16)


def test_quaternion_smc_reaching_law_measured_along_the_flow():
    """ṡ = −G sat(s/ε), with s(t) = δω + k δq₁:₃ differentiated by central differences along the exact kinematics
    R_e(t ± dt) = R_e exp(±δω dt) and δω(t ± dt) = δω ± δω̇ dt from the plant."""
    rng = np.random.default_rng(2)
    sc = Spacecraft()
    k, G, eps = 0.05, 2e-4, 4e-3
    law = QuaternionSlidingMode(sc, QuaternionSMCGains(k=k, G=G, epsilon=eps))
    ref = Reference(np.eye(3), np.zeros(3), np.zeros(3))
    dt = 1e-3
    for _ in range(5):
        R, phi_dot, p = _random_state(rng, sc)
        tau, d, dw_dot = _spacecraft_rates(sc, law, R, phi_dot, p, lambda t: ref, 0.0)
        dw = d["xi_e"]

        def s_of(sign):
            q = SO3.to_quaternion(R @ SO3.exp(sign * dt * dw))
            return dw + sign * dt * dw_dot + k * np.sign(q[0]) * q[1:]

        s_dot = (s_of(1.0) - s_of(-1.0)) / (2 * dt)
        expected = -G * np.clip(d["varsigma"] / eps, -1, 1)
        assert np.allclose(s_dot, expected, rtol=1e-5, atol=1e-10)


# ------------------------------------------------------------------------------------------------------ unicycle
def test_kanayama_command_hand_points():
    g = KanayamaGains(K_x=1.0, K_y=4.0, K_theta=2.0, k_s_inner=3.0)
    xi_d = np.array([0.1, 0.0, 0.05])
    # robot at the origin heading 0, reference at (0.2, 0.1, 0): v = 0.1 + 0.2, ω = 0.05 + 0.1·4·0.1
    assert np.allclose(kanayama_command((0.2, 0.1, 0.0), xi_d, g), [0.3, 0.0, 0.09])
    # robot at the origin heading π/2, reference at (0, 1) heading π/2 + 0.5: e = (1, 0, 0.5)
    law = KanayamaTracking(Unicycle(), g)
    e = law.evaluate(SE2.from_pose(0, 0, math.pi / 2), np.zeros(2), np.zeros(2), np.zeros(0),
                     Reference(SE2.from_pose(0, 1, math.pi / 2 + 0.5), xi_d, np.zeros(3)))[1]["error_posture"]
    assert np.allclose(e, [1.0, 0.0, 0.5], atol=1e-15)
    assert np.allclose(kanayama_command(e, xi_d, g),
                       [0.1 * 0.8775825618903728 + 1.0, 0.0, 0.05 + 0.1 * 2.0 * 0.479425538604203], atol=1e-14)


def test_samson_command_hand_point():
    """e = (0.2, 0.1, 0), v_d = 0.1, ω_d = 0, ζ = 1, b = 4: a = 0.2, k₁ = k₃ = 0.4, k₂ = 4;
    v = 0.1 + 0.4·0.2 = 0.18, ω = 4·0.1·0.1 = 0.04."""
    g = SamsonGains(zeta=1.0, b=4.0, k_s_inner=3.0)
    assert np.allclose(samson_command((0.2, 0.1, 0.0), np.array([0.1, 0.0, 0.0]), g), [0.18, 0.0, 0.04])


def _uni_laws(c_V):
    uni = Unicycle()
    return uni, [KanayamaTracking(uni, KanayamaGains(K_x=1.2, K_y=30.0, K_theta=8.0, k_s_inner=2.5, c_V=c_V)),
                 SamsonTracking(uni, SamsonGains(zeta=0.8, b=40.0, k_s_inner=2.5, c_V=c_V))]


@pytest.mark.parametrize("idx", [0, 1])
def test_unicycle_inner_loop_tracks_the_command_rate(idx):
    """c_V = 0: the plant's σ̈ under τ equals d/dt σ̇_c − k_s(σ̇ − σ̇_c), with d/dt σ̇_c measured by central
    differences of the kinematic command along the exact flow (g(t ± dt) = g exp(±ξ dt), the reference at t ± dt)."""
    uni, laws = _uni_laws(0.0)
    law = laws[idx]
    lem = Lemniscate()
    rng = np.random.default_rng(3 + idx)
    dt = 1e-5
    for _ in range(4):
        t = float(rng.uniform(0, 60))
        g = lem(t).g_d @ SE2.exp(rng.normal(size=3) * 0.3)
        sd = rng.normal(size=2) * 2.0
        tau, d = law.evaluate(g, np.zeros(2), sd, np.zeros(0), lem(t))
        xi = uni.body_velocity(None, sd, None)
        sdd = np.linalg.solve(uni.M(), tau)

        def sd_c(sign):
            gg = g @ SE2.exp(sign * dt * xi)
            return -uni.A_dagger() @ law.evaluate(gg, np.zeros(2), sd, np.zeros(0), lem(t + sign * dt))[1]["xi_c"]

        sdd_c = (sd_c(1.0) - sd_c(-1.0)) / (2 * dt)
        e = sd - sd_c(0.0)
        assert np.allclose(sdd, sdd_c - law.gains.k_s * e, rtol=1e-6, atol=1e-6 * np.max(np.abs(sdd_c)))


@pytest.mark.parametrize("which", ["mrp", "qsmc", "kanayama", "samson"])
def test_dW_dt_theory_measured(which):
    """The law's dW_dt_theory equals the measured rate of its W along the plant flow with τ held (RK4, ±dt)."""
    from geosmc.simulate.simulator import ClosedLoop, InitialState

    rng = np.random.default_rng(7)
    if which in ("mrp", "qsmc"):
        from geosmc.references import MultiAxisTracking

        sc = Spacecraft()
        law = (MRPFeedback(sc, MRPFeedbackGains(K=0.7, P=20.0)) if which == "mrp" else
               QuaternionSlidingMode(sc, QuaternionSMCGains(k=0.05, G=2e-4, epsilon=4e-3)))
        ref = MultiAxisTracking(amp=(0.3, 0.2, 0.4), freq=(0.05, 0.07, 0.03))
        R, phi_dot, p = _random_state(rng, sc)
        x0 = InitialState(R, np.zeros(3), phi_dot, p)
        t, dt = 11.0, 1e-2
    else:
        uni, laws = _uni_laws(0.01)
        law = laws[0 if which == "kanayama" else 1]
        ref = Lemniscate()
        t, dt = 13.0, 1e-5
        x0 = InitialState(ref(t).g_d @ SE2.exp(rng.normal(size=3) * 0.3), np.zeros(2), rng.normal(size=2),
                          np.zeros(0))
    cl = ClosedLoop(law, ref)
    y = cl.pack(x0)
    tau, d = cl.control(t, y)

    def W_after(h):
        yy = flow_held(cl, t, y, tau, h, orthonormalize=which in ("mrp", "qsmc"))
        return cl.control(t + h, yy)[1]["W"]

    measured = (W_after(dt) - W_after(-dt)) / (2 * dt)
    assert d["dW_dt_theory"] < 0 or which == "qsmc"
    assert measured == pytest.approx(d["dW_dt_theory"], rel=1e-4, abs=1e-12)


# ---------------------------------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("make", [
    lambda: MRPFeedbackGains(K=-1.0, P=1.0),
    lambda: MRPFeedbackGains(K=1.0, P=[[1.0, 2.0, 0.0], [2.0, 1.0, 0.0], [0.0, 0.0, 1.0]]),
    lambda: MRPFeedbackGains(K=1.0, P=1.0, K_I=-1.0),
    lambda: QuaternionSMCGains(k=0.1, G=0.0, epsilon=0.1),
    lambda: QuaternionSMCGains(k=0.1, G=1.0, epsilon=float("nan")),
    lambda: KanayamaGains(K_x=1.0, K_y=0.0, K_theta=1.0, k_s_inner=1.0),
    lambda: SamsonGains(zeta=1.0, b=1.0, k_s_inner=1.0, c_V=-1.0),
    lambda: MRPFeedback(Unicycle(), MRPFeedbackGains(K=1.0, P=1.0)),
    lambda: KanayamaTracking(Spacecraft(), KanayamaGains(1.0, 1.0, 1.0, 1.0)),
])
def test_bad_gains_and_systems_raise(make):
    with pytest.raises(ValueError):
        make()


def test_nan_state_raises():
    law = MRPFeedback(Spacecraft(), MRPFeedbackGains(K=1.0, P=1.0))
    with pytest.raises(ValueError, match="rdot"):
        law.evaluate(np.eye(3), np.zeros(3), [np.nan, 0, 0], np.zeros(3), REST)
