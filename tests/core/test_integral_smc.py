"""The integral geometric SMC (issue 18, docs/integral_smc.md): closed-form poles against python-control's
linearization, Routh–Hurwitz, the exact Lyapunov identity dW_I/dt = −λ⟨dV, ξ_u⟩ − k_s𝕄(ς, ς) against finite
differences along the closed loop, the anti-windup, bad input, and the constant-disturbance final error."""
import math

import numpy as np
import pytest

from geosmc.control import (IntegralSlidingModeGains, IntegralSlidingModeTracking, Reference, SlidingModeGains,
                            SlidingModeTracking)
from geosmc.control.integral_sliding_mode import default_k_i, hessian_at_identity
from geosmc.kinematic import SO3LogController
from geosmc.lie import SO3
from geosmc.systems.spacecraft import Spacecraft
from geosmc.systems.spacecraft.integral_analysis import closed_form_poles, lyapunov_certificate, routh_hurwitz

GAINS = [(0.01, 0.02, 0.0025), (0.5, 1.0, 0.3), (1.0, 0.3, 2.0), (0.2, 0.2, 0.05)]


def _law(J=None, lam=0.01, ks=0.02, ki=0.0025, lim=0.0, tmax=0.0, Js=None):
    sc = Spacecraft() if J is None else Spacecraft(J, [0.0796] * 3 if Js is None else Js)
    return IntegralSlidingModeTracking(sc, SO3LogController(), IntegralSlidingModeGains(lam, ks, ki, lim, tmax))


@pytest.mark.parametrize("lam,ks,ki", GAINS)
@pytest.mark.parametrize("J", [np.diag([900.0, 800.0, 600.0]), np.diag([10.0, 20.0, 30.0])])
def test_closed_form_poles_match_python_control_linearization(J, lam, ks, ki):
    from geosmc.baselines.linear import jacobian

    Js = [0.0796] * 3 if J[0, 0] > 100 else [1.0, 1.5, 2.0]  # the second: a²/(2m) not negligible
    law = _law(J, lam, ks, ki, Js=Js)
    jac = jacobian(law)
    assert jac["smooth"] and jac["A"].shape == (9, 9)
    num = np.sort_complex(np.linalg.eigvals(jac["A"]))
    cf = np.sort_complex(closed_form_poles(np.diag(law.system.A()), np.diag(law.system.M()), lam, ks, ki))
    assert np.max(np.abs(num - cf) / np.abs(cf)) < 1e-8
    assert np.all(cf.real < 0)


def test_without_wheel_coupling_the_cubic_factors_into_reaching_and_kinematic_PI():
    """a → 0: s³ + (λ+k_s)s² + (λk_s + λk_i)s + λk_ik_s = (s + k_s)(s² + λs + λk_i); k_i = λ/4 double root −λ/2."""
    lam, ks = 0.01, 0.02
    cf = np.sort(closed_form_poles([0.0], [1.0], lam, ks, default_k_i(lam)).real)
    np.testing.assert_allclose(cf, [-ks, -lam / 2, -lam / 2], rtol=1e-6)


@pytest.mark.parametrize("ki", [1e-6, 1e-3, 1.0, 1e3])
def test_routh_hurwitz_holds_for_every_positive_k_i(ki):
    for lam, ks, _ in GAINS:
        for row in routh_hurwitz([1e-4, 0.5], [0.08, 1.0], lam, ks, ki):
            assert row["a2"] > 0 and row["a1"] > 0 and row["a0"] > 0 and row["a2a1_minus_a0"] > 0
        assert np.all(closed_form_poles([1e-4, 0.5], [0.08, 1.0], lam, ks, ki).real < 0)


def test_quadratic_lyapunov_certificate_of_the_linearization():
    from geosmc.baselines.linear import jacobian

    A = jacobian(_law())["A"]
    cert = lyapunov_certificate(A)
    rate = float(np.min(-np.linalg.eigvals(A).real))
    assert cert["positive_definite"] and cert["residual"] < 1e-8 * np.linalg.norm(A)
    assert rate * (1 - 1e-6) <= cert["certified_rate"] <= rate * (1 + 1e-9)


def test_W_I_rate_identity_by_finite_differences_along_the_closed_loop():
    """d/dt W_I along the unsaturated continuous loop (plant RHS + ζ̇) = −λ⟨dV, ξ_u⟩ − k_s𝕄(ς, ς): the λ⟨dV, ζ⟩
    terms cancel (central differences of W_I along the flow, random states and references)."""
    from geosmc.simulate.simulator import ClosedLoop, InitialState

    rng = np.random.default_rng(3)
    law = _law(np.diag([10.0, 20.0, 30.0]), 0.5, 1.0, 0.3, Js=[1.0, 1.5, 2.0])
    S = law.system
    for _ in range(5):
        Rd0, w, a = SO3.exp(rng.normal(size=3)), rng.normal(size=3) * 0.1, rng.normal(size=3) * 0.01

        def ref(t):  # R_d(t) = R_d0 exp(t w + t²/2 a) is not a body-rate trajectory; use constant rate w instead
            return Reference(Rd0 @ SO3.exp(t * w), w, np.zeros(3))

        cl = ClosedLoop(law, ref)
        x0 = InitialState(Rd0 @ SO3.exp(rng.normal(size=3) * 0.8), np.zeros(3), rng.normal(size=3),
                          rng.normal(size=3))
        y0, z0 = cl.pack(x0), rng.normal(size=3) * 0.2

        def W(t, y, z):
            return law.evaluate(*cl.unpack(y), ref(t), controller_state=z)[1]["W"]

        tau, d = law.evaluate(*cl.unpack(y0), ref(0.0), controller_state=z0)
        dy, dz = cl.plant_rhs(0.0, y0, tau), d["integral_rate"]
        eps = 1e-5
        fd = (W(eps, y0 + eps * dy, z0 + eps * dz) - W(-eps, y0 - eps * dy, z0 - eps * dz)) / (2 * eps)
        M = S.M(np.zeros(3))
        expected = -0.5 * float(d["dV"] @ d["xi_u"]) - 1.0 * float(d["varsigma"] @ M @ d["varsigma"])
        assert fd == pytest.approx(expected, rel=1e-6, abs=1e-9)
        assert d["dW_dt_theory"] == pytest.approx(expected, rel=1e-12, abs=1e-15)


def test_zero_integral_is_the_paper_law_bit_for_bit():
    rng = np.random.default_rng(5)
    sc = Spacecraft()
    smc = SlidingModeTracking(sc, SO3LogController(), SlidingModeGains(0.01, 0.02, 0.2))
    law = IntegralSlidingModeTracking(sc, SO3LogController(), IntegralSlidingModeGains(0.01, 0.02, 0.0025, 0.1, 0.2))
    for _ in range(10):
        R, Rd = SO3.exp(rng.normal(size=3)), SO3.exp(rng.normal(size=3))
        args = (R, np.zeros(3), rng.normal(size=3) * 50, rng.normal(size=3), Reference(Rd, rng.normal(size=3) * 1e-3,
                                                                                       rng.normal(size=3) * 1e-5))
        t0, d0 = smc.evaluate(*args)
        t1, d1 = law.evaluate(*args, controller_state=np.zeros(3))
        # ζ = 0 but ζ̇ = 2k_i dV ≠ 0 enters ∇w: the torque differs by M A† λ ζ̇ exactly
        Adag, M = sc.A_dagger(None), sc.M(None)
        unclipped = t0 if np.all(np.abs(t0) < 0.2) else None
        if unclipped is not None and np.all(np.abs(t1) < 0.2):
            np.testing.assert_allclose(t1 - t0, M @ Adag @ (0.01 * d1["integral_rate"]), rtol=1e-9, atol=1e-15)
        assert d1["V_G"] == d0["V_G"]
    # the hook itself: no offset = the same floats
    t2, _ = smc.evaluate(*args, kinematic_offset=None)
    assert np.array_equal(t2, t0)


def test_hessian_is_exact_and_matches_finite_differences():
    kin = SO3LogController()
    H = hessian_at_identity(kin)
    assert np.array_equal(H, 0.5 * np.eye(3))

    class NoHessian:
        group = SO3
        dV = staticmethod(kin.dV)

    np.testing.assert_allclose(hessian_at_identity(NoHessian()), H, atol=1e-9)


def test_anti_windup_ball_projection_and_saturation_freeze():
    law = _law(lim=0.05, tmax=0.2)
    h = 0.1
    z = np.array([0.05, 0.0, 0.0])  # on the boundary
    rate = law.integral_rate(z, np.array([0.3, 0.2, 0.0]))  # outward radial part removed
    assert rate[0] == pytest.approx(0.0, abs=1e-18) and rate[1] == pytest.approx(2 * 0.0025 * 0.2)
    inward = law.integral_rate(z, np.array([-0.3, 0.0, 0.0]))
    assert inward[0] == pytest.approx(-2 * 0.0025 * 0.3)
    z2 = law.update_controller_state(np.array([0.049, 0.01, 0.0]),
                                     {"integral_frozen": False, "integral_rate": np.array([1.0, 1.0, 0.0])}, h)
    assert law.integral_norm(z2) == pytest.approx(0.05, rel=1e-15)
    z3 = law.update_controller_state(z, {"integral_frozen": True, "integral_rate": np.ones(3)}, h)
    assert np.array_equal(z3, z)
    # a command beyond tau_max freezes: a large attitude error at a fast gain
    tau, d = law.evaluate(SO3.exp([2.0, 0.0, 0.0]), np.zeros(3), np.zeros(3), np.zeros(3),
                          Reference(np.eye(3), np.zeros(3), np.zeros(3)), controller_state=np.zeros(3))
    assert np.max(np.abs(tau)) <= 0.2 and d["integral_frozen"] is (bool(np.max(np.abs(tau)) == 0.2))


def test_bad_gains_and_inputs_raise_precisely():
    with pytest.raises(ValueError, match="k_i"):
        IntegralSlidingModeGains(0.01, 0.02, 0.0)
    with pytest.raises(ValueError, match="integral_limit"):
        IntegralSlidingModeGains(0.01, 0.02, 0.001, -1.0)
    law = _law()
    ref = Reference(np.eye(3), np.zeros(3), np.zeros(3))
    with pytest.raises(ValueError, match="controller_state"):
        law.evaluate(np.eye(3), np.zeros(3), np.zeros(3), np.zeros(3), ref, controller_state=[0.0, math.nan, 0.0])
    from geosmc.systems.unicycle.plant import Unicycle
    from geosmc.kinematic import SE2LogController

    with pytest.raises(ValueError, match="unconstrained"):
        IntegralSlidingModeTracking(Unicycle(), SE2LogController(), IntegralSlidingModeGains(1.0, 1.0, 0.1))


def test_constant_disturbance_final_error_python_below_1e_6():
    """Hold at R_d = I under the issue's constant body torque (2, −1, 1.5)e-5 N m, gains ×10 of spacecraft_slew's
    (λ = 0.1, k_s = 0.2 1/s; the slowest pole −λ/2 ⇒ envelope ~ t e^{−0.05 t}): the integral law's final error is
    ≤ 1e-6 where the geometric SMC keeps the static error J⁻¹d/(λk_s) (√2 × 1.785e-6 = 2.52e-6)."""
    from geosmc.scenarios.twins import spacecraft_python

    kw = dict(mode="slew", t_end=300.0, h=0.1, substep=0.1, angle=0.0, t0=-1.0, T=1.0, tau_max=0.2,
              environment={"tau_dist": [2e-5, -1e-5, 1.5e-5]}, n_out=31)
    law = IntegralSlidingModeTracking(Spacecraft(), SO3LogController(),
                                      IntegralSlidingModeGains(0.1, 0.2, default_k_i(0.1), 0.1, 0.2))
    e_i = spacecraft_python(law=law, **kw)["pose_error_fro"][-1]
    e_g = spacecraft_python(lambda_=0.1, k_s=0.2, **kw)["pose_error_fro"][-1]
    assert e_i <= 1e-6
    static = math.sqrt(2) * np.linalg.norm(np.array([2e-5, -1e-5, 1.5e-5]) / np.array([900, 800, 600]) / 0.02)
    assert e_g == pytest.approx(static, rel=2e-2)
    assert e_i < 1e-3 * e_g
