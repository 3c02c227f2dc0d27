"""The integral geometric SMC (issue 18, docs/integral_smc.md): closed-form poles against python-control's
linearization, Routh–Hurwitz, the exact Lyapunov identity dW_I/dt = −λ⟨dV, ξ_u⟩ − k_s𝕄(ς, ς) against finite
differences along the closed loop, the anti-windup, bad input, and the constant-disturbance final error."""
import math

import numpy as np
import pytest

from geosmc.control import (IntegralSlidingModeGains, IntegralSlidingModeTracking, Reference, SlidingModeGains,
                            SlidingModeTracking)
from geosmc.control.integral_sliding_mode import default_k_i
from geosmc.kinematic import SO3LogController
from geosmc.lie import SO3
from geosmc.systems.spacecraft import Spacecraft
from geosmc.systems.spacecraft.integral_analysis import closed_form_poles, lyapunov_certificate, routh_hurwitz

GAINS = [(0.01, 0.02, 0.005), (0.5, 1.0, 0.3), (1.0, 0.3, 2.0), (0.2, 0.2, 0.05)]


def _law(J=None, lam=0.01, ks=0.02, ki=0.005, lim=0.0, tmax=0.0, Js=None):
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


def test_without_wheel_coupling_the_cubic_factors_into_kinematic_and_PI_reaching():
    """a → 0: the cubic is (s + λ)(s² + k_s s + k_s k_i); k_i = k_s/4 gives the double root −k_s/2 (λ ≠ k_s/2
    here: spacecraft_slew's λ = k_s/2 makes it a triple root, which np.roots resolves only to ~eps^(1/3))."""
    lam, ks = 0.004, 0.02
    cf = np.sort(closed_form_poles([0.0], [1.0], lam, ks, default_k_i(ks)).real)
    np.testing.assert_allclose(cf, np.sort([-lam, -ks / 2, -ks / 2]),
                               rtol=1e-6)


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
        Rd0, w = SO3.exp(rng.normal(size=3)), rng.normal(size=3) * 0.1

        def ref(t):  # a reference turning at the constant body rate w: R_d(t) = R_d0 exp(t w), ξ_d = w, ξ̇_d = 0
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
        assert d["dW_dt_theory"] == pytest.approx(expected, rel=1e-10, abs=1e-13)
        # σ = ξ_e + λξ_u is the sliding residual pulled to 𝔤: −Aς
        np.testing.assert_allclose(d["sigma"], -S.A() @ d["varsigma"], rtol=1e-10, atol=1e-13)


def test_zero_integral_is_the_paper_law_bit_for_bit():
    """z = 0: the torque and the diagnostics V_G, ς of the integral law are the paper's law's floats; with z ≠ 0 the
    torque moves by exactly k_s k_i 𝕄A†z (before the clip)."""
    rng = np.random.default_rng(5)
    sc = Spacecraft()
    smc = SlidingModeTracking(sc, SO3LogController(), SlidingModeGains(0.01, 0.02, 0.2))
    law = IntegralSlidingModeTracking(sc, SO3LogController(), IntegralSlidingModeGains(0.01, 0.02, 0.005, 0.1, 0.2))
    smc0 = SlidingModeTracking(sc, SO3LogController(), SlidingModeGains(0.01, 0.02, 0.0))
    law0 = IntegralSlidingModeTracking(sc, SO3LogController(), IntegralSlidingModeGains(0.01, 0.02, 0.005))
    for _ in range(10):
        R, Rd = SO3.exp(rng.normal(size=3)), SO3.exp(rng.normal(size=3))
        args = (R, np.zeros(3), rng.normal(size=3) * 50, rng.normal(size=3),
                Reference(Rd, rng.normal(size=3) * 1e-3, rng.normal(size=3) * 1e-5))
        t0, d0 = smc.evaluate(*args)
        t1, d1 = law.evaluate(*args, controller_state=np.zeros(3))
        assert np.array_equal(t0, t1) and d0["V_G"] == d1["V_G"] and np.array_equal(d0["varsigma"], d1["varsigma"])
        z = rng.normal(size=3) * 0.01
        u0, _ = smc0.evaluate(*args)
        u1, _ = law0.evaluate(*args, controller_state=z)
        np.testing.assert_allclose(u1 - u0, 0.02 * 0.005 * sc.M() @ sc.A_dagger() @ z, rtol=1e-9, atol=1e-15)


def test_anti_windup_ball_projection_and_saturation_freeze():
    """Equal inertias make N isotropic (‖z‖_N = |z|): the outward radial part of ż is removed on the boundary, the
    update rescales onto the ball, and a sample at the torque limit freezes z."""
    law = _law(np.diag([900.0, 900.0, 900.0]), lim=0.05, tmax=0.2)
    h = 0.1
    z = np.array([0.05, 0.0, 0.0])  # on the boundary
    assert law.integral_norm(z) == pytest.approx(0.05, rel=1e-14)
    rate = law.integral_rate(z * (1 + 1e-15), np.array([0.3, 0.2, 0.0]))
    assert rate[0] == pytest.approx(0.0, abs=1e-16) and rate[1] == 0.2
    np.testing.assert_array_equal(law.integral_rate(z, np.array([-0.3, 0.0, 0.0])), [-0.3, 0.0, 0.0])  # inward
    z2 = law.update_controller_state(np.array([0.049, 0.01, 0.0]),
                                     {"integral_frozen": False, "integral_rate": np.array([1.0, 1.0, 0.0])}, h)
    assert law.integral_norm(z2) == pytest.approx(0.05, rel=1e-14)
    np.testing.assert_allclose(z2 / np.linalg.norm(z2), np.array([0.149, 0.11, 0.0]) / np.hypot(0.149, 0.11))
    z3 = law.update_controller_state(z, {"integral_frozen": True, "integral_rate": np.ones(3)}, h)
    assert np.array_equal(z3, z)
    # a command at the limit freezes: a large attitude error
    tau, d = law.evaluate(SO3.exp([2.0, 0.0, 0.0]), np.zeros(3), np.zeros(3), np.zeros(3),
                          Reference(np.eye(3), np.zeros(3), np.zeros(3)), controller_state=np.zeros(3))
    assert np.max(np.abs(tau)) == 0.2 and d["integral_frozen"] is True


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
    (λ = 0.1, k_s = 0.2 1/s, k_i = k_s/4: poles −λ and −k_s/2 twice ⇒ envelope ~ t² e^{−0.1 t}): the integral
    law's final error is ≤ 1e-6 where the geometric SMC keeps the static error J⁻¹d/(λk_s) (√2 × 1.785e-6 =
    2.52e-6)."""
    from geosmc.scenarios.twins import spacecraft_python

    kw = dict(mode="slew", t_end=300.0, h=0.1, substep=0.1, angle=0.0, t0=-1.0, T=1.0, tau_max=0.2,
              environment={"tau_dist": [2e-5, -1e-5, 1.5e-5]}, n_out=31)
    law = IntegralSlidingModeTracking(Spacecraft(), SO3LogController(),
                                      IntegralSlidingModeGains(0.1, 0.2, default_k_i(0.2), 0.1, 0.2))
    res = spacecraft_python(law=law, **kw)
    e_i = res["pose_error_fro"][-1]
    # the integral holds the disturbance: z* = d/(J k_s k_i) per axis (docs §4)
    d = np.array([2e-5, -1e-5, 1.5e-5])
    np.testing.assert_allclose(res["controller_state"][-1], d / np.array([900.0, 800.0, 600.0]) / (0.2 * 0.05),
                               rtol=1e-4)
    e_g = spacecraft_python(lambda_=0.1, k_s=0.2, **kw)["pose_error_fro"][-1]
    assert e_i <= 1e-6
    static = math.sqrt(2) * np.linalg.norm(np.array([2e-5, -1e-5, 1.5e-5]) / np.array([900, 800, 600]) / 0.02)
    assert e_g == pytest.approx(static, rel=2e-2)
    assert e_i < 1e-3 * e_g


def test_report_case_and_check_for_an_integral_spec():
    """`geosmc report SPEC --check --min-rate R` for a spec with integral_smc: the case has the poles with the
    integral state (9 for the spacecraft), the closed form, the certificate and verdict holds; --min-rate between the
    integral law's rate and the geometric law's fails it (the integral costs local rate, docs §3)."""
    from analysis.spec_cases import case_from_spec, check_cases
    from geosmc.spec import load_spec

    spec = load_spec("spacecraft_slew", ["controller.kind=integral_smc"])
    case = case_from_spec(spec)
    assert len(case["poles"]) == 9 and case["verdict"] == "holds"
    assert case["closed_form_max_relative_difference"] < 1e-8 and case["certificate"]["positive_definite"]
    assert check_cases([case], min_rate=0.008) == []
    fails = check_cases([case], min_rate=0.0095)
    assert len(fails) == 1 and "< --min-rate 0.0095" in fails[0]


def test_continuous_run_of_integral_smc_is_refused_naming_the_reason():
    from geosmc.spec import load_spec
    from geosmc.systems import kit
    from geosmc.systems.kit import KitError

    spec = load_spec("spacecraft_slew", ["controller.kind=integral_smc", "run.backend=python"])
    with pytest.raises(KitError, match="sampled-data state"):
        kit.get("spacecraft").simulate_continuous(spec)
