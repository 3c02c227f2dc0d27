"""The MRP feedback's integral term in closed loop (Schaub & Junkins' integral measure z = K∫σ dt + [I]δω, the
integral I = K∫σ dt advanced once per controller sample by forward Euler, anti-windup clip to ±integral_limit),
Python law + simulator and the SpacecraftMRPFeedback FMU (FMI 2.0 and 3.0).

Expected values come from the update's closed form on hand-computed points and from the closed-loop equilibrium with
a constant body torque d (derived below), not from the program:
  plant J Ω̇ = −Ω × p − τ + d; at rest (Ω = 0, R_d = I, ω_r = 0) the law gives τ = Kσ + [P][K_I]z with z = I, so
  * PD (K_I = 0): τ = d  ⇒  σ = d/K exactly (the wheels absorb d: ṗ = d, Ω stays 0);
  * PID: İ = Kσ = 0 at an equilibrium  ⇒  σ = 0 and I = ([P][K_I])⁻¹d;
  * PID with the clip binding on axis i (|(([P][K_I])⁻¹d)ᵢ| > ℓ, diagonal gains): Iᵢ = ℓ sign(dᵢ) and
    σᵢ = (dᵢ − ([P][K_I])ᵢᵢ Iᵢ)/K, the other axes as without clip.
"""
import math
import os

import numpy as np
import pytest

from geosmc.baselines.linear import jacobian
from geosmc.compare.run import StepLog
from geosmc.control import Reference
from geosmc.lie import SO3
from geosmc.references import ConstantAttitude
from geosmc.simulate.simulator import InitialState, simulate
from geosmc.systems import Spacecraft
from geosmc.systems.spacecraft import SpacecraftEnvironment
from geosmc.systems.spacecraft import gain_rule as rule
from geosmc.systems.spacecraft.mrp_feedback import MRPFeedback, MRPFeedbackGains, integral_update, mrp_from_quaternion
from plantflow import flow_held

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
FMU_DIR = os.path.join(ROOT, "build", "fmus")
NEEDED = MODELS = ["SpacecraftMRPFeedback", "Spacecraft3RW", "AttitudeReference"]
REST = Reference(np.eye(3), np.zeros(3), np.zeros(3))

# a small, fast test spacecraft (rates α = 0.2, β = 0.4 1/s; integral pole α/4 = 0.05 1/s)
J_TEST = np.diag([10.0, 12.0, 8.0])
D_TEST = np.array([2e-3, -1e-3, 5e-4])  # N m, constant body torque
ROT0 = np.array([0.02, -0.01, 0.015])    # rad
H = 0.1


def rz(a):
    return SO3.exp(np.array([0.0, 0.0, a]))


def mrp_of(R):
    return mrp_from_quaternion(SO3.to_quaternion(np.asarray(R, float).reshape(3, 3)))


# ------------------------------------------------------------------------------------------ the update, by hand
def test_integral_update_closed_form_hand_points():
    """I_{k+1} = clip(I_k + (K h) σ_k, ±ℓ): K = 2 N m, h = 0.5 s ⇒ K h σ = σ (N m s)."""
    I0, s = np.array([0.1, -0.2, 0.0]), np.array([0.01, 0.02, -0.03])
    np.testing.assert_allclose(integral_update(I0, s, 2.0, 0.5), [0.11, -0.18, -0.03], rtol=0, atol=1e-16)
    np.testing.assert_allclose(integral_update(I0, s, 2.0, 0.5, 0.15), [0.11, -0.15, -0.03], rtol=0, atol=1e-16)
    np.testing.assert_array_equal(integral_update([0.3, -0.3, 0.0], [1.0, -1.0, 0.0], 1.0, 1.0, 0.25),
                                  [0.25, -0.25, 0.0])          # the clip keeps the sign
    np.testing.assert_array_equal(integral_update(I0, s, 2.0, 0.5, 0.0), integral_update(I0, s, 2.0, 0.5))  # 0 = off


def test_law_with_controller_state_hand_point():
    """R = R_d = I, Ω = (0.01, 0, 0), wheels locked, P = 10 I, K_I = 0.1 I, I = (1, 2, 3) N m s, J = diag(900, 800,
    600): z = I + JΩ = (10, 2, 3), [P][K_I]z = (10, 2, 3), PΩ = (0.1, 0, 0), Ω × p = 0 (p ∥ Ω), σ = 0:
    τ = −L_r = (10.1, 2, 3) N m; W = ½ΩᵀJΩ + ½zᵀK_I z = 0.045 + 5.65; dW/dt = −(δω + K_I z)ᵀP(δω + K_I z)
    = −10 (1.01² + 0.2² + 0.3²)."""
    sc = Spacecraft()
    law = MRPFeedback(sc, MRPFeedbackGains(K=2.0, P=10.0, K_I=0.1))
    Om = np.array([0.01, 0.0, 0.0])
    tau, d = law.evaluate(np.eye(3), np.zeros(3), np.zeros(3), sc.momentum(Om, np.zeros(3)), REST,
                          controller_state=[1.0, 2.0, 3.0])
    np.testing.assert_allclose(tau, [10.1, 2.0, 3.0], rtol=1e-13)
    np.testing.assert_allclose(d["z"], [10.0, 2.0, 3.0], rtol=1e-14)
    assert d["W"] == pytest.approx(0.045 + 5.65, rel=1e-13)
    assert d["dW_dt_theory"] == pytest.approx(-10.0 * (1.01 ** 2 + 0.04 + 0.09), rel=1e-13)
    # the PD law (K_I = 0) has no controller state and is called as before
    assert MRPFeedback(sc, MRPFeedbackGains(K=2.0, P=10.0)).initial_controller_state() is None
    np.testing.assert_array_equal(law.initial_controller_state(), np.zeros(3))


# --------------------------------------------------------------------------------------------------- FMU helpers
def _inst(fmu_dir, version, params, kind="cs", model="SpacecraftMRPFeedback"):
    from geosmc.cosim.fmu import FMUInstance

    path = os.path.join(fmu_dir, "fmi3" if version == 3 else "", model + ".fmu")
    inst = FMUInstance(model, path, kind=kind)
    return inst


def _step(inst, t, h):
    inst._check_call("doStep", lambda: inst.fmu.doStep(t, h))


CTL = {"K": 2.0, "P": [10.0, 0, 0, 0, 10.0, 0, 0, 0, 10.0], "K_I": [0.1, 0, 0, 0, 0.1, 0, 0, 0, 0.1],
       "tau_max": 0.0, "J": [900.0, 0, 0, 0, 800.0, 0, 0, 0, 600.0]}


@pytest.mark.parametrize("version", [2, 3])
def test_fmu_integral_sequence_clip_rollback_and_reset(fmu_dir, version):
    """Constant inputs (R = rz(0.3), R_d = I, at rest, wheels locked): σ = (0, 0, tan(0.075)); K h σ_z with K = 2,
    h = 0.5 is σ_z = 0.0750 per step, so I_z(n) = n σ_z until the clip ℓ = 0.2 binds at n = 3; the torque at step n
    is τ_z = Kσ_z + [P][K_I] I_z = 2σ_z + I_z (z = I at rest). A failing step (R not a rotation) leaves the integral
    where it was (read in the error state); fmi2Reset / fmi3Reset and a new initialization start again from 0 and
    repeat the sequence."""
    from geosmc.cosim.master import FMUError

    sz, h, lim = math.tan(0.075), 0.5, 0.2
    inst = _inst(fmu_dir, version, None)
    try:
        for attempt in range(2):
            inst.initialize(dict(CTL, integral_limit=lim))
            np.testing.assert_array_equal(inst.get("int_sigma"), np.zeros(3))
            inst.set("R", rz(0.3).ravel())
            t = 0.0
            for n in range(6):
                I_z = min(n * sz, lim)
                np.testing.assert_allclose(inst.get("int_sigma"), [0.0, 0.0, I_z], rtol=1e-14, atol=0)
                np.testing.assert_allclose(inst.get("tau"), [0.0, 0.0, 2.0 * sz + I_z], rtol=1e-13, atol=1e-16)
                np.testing.assert_allclose(inst.get("sigma"), [0.0, 0.0, sz], rtol=1e-14)
                _step(inst, t, h)
                t += h
            assert inst.get("int_sigma")[2] == lim  # exactly the limit
            if attempt == 0:  # roll-back: an invalid input makes the step fail and changes nothing
                before = inst.get("int_sigma")
                inst.set("R", [1.0, 0, 0, 0, 1.0, 0, 0, 0, 2.0])
                with pytest.raises(FMUError, match="not a rotation matrix"):
                    _step(inst, t, h)
                np.testing.assert_array_equal(inst.get("int_sigma"), before)
            inst.reset()
    finally:
        inst.close()


@pytest.mark.parametrize("params, msg", [
    ({"K_I": [-0.1, 0, 0, 0, 0.1, 0, 0, 0, 0.1]}, "parameter K_I must be positive semidefinite"),
    ({"K_I": [0.1, 0.2, 0, 0.2, 0.1, 0, 0, 0, 0.1]}, "parameter K_I must be positive semidefinite"),
    ({"K_I": [0.1, 0.01, 0, 0, 0.1, 0, 0, 0, 0.1]}, "parameter K_I must be symmetric"),
    ({"K_I": [float("nan")] + [0.0] * 8}, "K_I"),
    ({"integral_limit": -1.0}, "integral_limit"),
    ({"integral_limit": float("nan")}, "integral_limit"),
])
@pytest.mark.parametrize("version", [2, 3])
def test_fmu_bad_integral_parameters(fmu_dir, version, params, msg):
    from geosmc.cosim.master import FMUError

    inst = _inst(fmu_dir, version, None)
    try:
        with pytest.raises(FMUError, match=msg):
            inst.initialize(params)
            inst.get("tau")
    finally:
        inst.close()


@pytest.mark.parametrize("version", [2])  # geosmc.cosim.fmu loads FMI 3.0 as CS only; model.c's check is shared
def test_fmu_model_exchange_refuses_integral(fmu_dir, version):
    """Model Exchange has no communication step to sample at: K_I ≠ 0 is an error there (K_I = 0 still runs)."""
    from geosmc.cosim.master import FMUError

    inst = _inst(fmu_dir, version, None, kind="me")
    try:
        with pytest.raises(FMUError, match="Model Exchange"):
            inst.initialize({"K_I": CTL["K_I"]})
            inst.get("tau")
    finally:
        inst.close()
    inst = _inst(fmu_dir, version, None, kind="me")
    try:
        inst.initialize({})
        assert np.all(np.isfinite(inst.get("tau")))
    finally:
        inst.close()


def test_python_bad_integral_parameters():
    for kw, key in (({"K_I": float("nan")}, "K_I"), ({"K_I": [[0.1, 0.01, 0], [0, 0.1, 0], [0, 0, 0.1]]}, "K_I"),
                    ({"K_I": [[0.1, 0.2, 0], [0.2, 0.1, 0], [0, 0, 0.1]]}, "K_I"),
                    ({"K_I": 0.1, "integral_limit": -1.0}, "integral_limit"),
                    ({"K_I": 0.1, "integral_limit": float("nan")}, "integral_limit")):
        with pytest.raises(ValueError, match=f"^{key}"):
            MRPFeedbackGains(K=1.0, P=1.0, **kw)
    law = MRPFeedback(Spacecraft(), MRPFeedbackGains(K=1.0, P=1.0, K_I=0.1))
    with pytest.raises(ValueError, match="^sample_time"):  # the integral is a sampled-data state
        simulate(law, ConstantAttitude(np.eye(3)), InitialState(np.eye(3), np.zeros(3), np.zeros(3), np.zeros(3)),
                 1.0)
    with pytest.raises(ValueError, match="^controller_state"):
        law.evaluate(np.eye(3), np.zeros(3), np.zeros(3), np.zeros(3), REST, controller_state=[np.nan, 0, 0])
    with pytest.raises(ValueError, match="^gamma"):
        rule.mrp_pid_gains(J_TEST, 0.2, 0.4, gamma=1.0)


# ------------------------------------------------------------------------------------ closed loop with disturbance
def _laws(integral_limit=0.0):
    sc = Spacecraft(J_TEST)
    return sc, {"mrp_pd": MRPFeedback(sc, rule.mrp_gains(J_TEST, 0.2, 0.4)),
                "mrp_pid": MRPFeedback(sc, rule.mrp_pid_gains(J_TEST, 0.2, 0.4, integral_limit=integral_limit))}


def _python_run(sc, law, t_end, d=D_TEST):
    log = StepLog(law)
    x0 = InitialState(SO3.exp(ROT0), np.zeros(3), np.zeros(3), np.zeros(3))
    res = simulate(log, ConstantAttitude(np.eye(3)), x0, t_end, n_out=2, sample_time=H, plant_integrator="rk4",
                   substep=H, disturbance=SpacecraftEnvironment(sc, tau_dist=d))
    return log, res


def _fmu_run(fmu_dir, version, law, t_end, d=D_TEST, sim=None):
    from geosmc.cosim.master import CoSimulation, group_series

    sub = "fmi3" if version == 3 else ""
    fmus = {m: os.path.join(fmu_dir, sub, m + ".fmu") for m in MODELS}
    conns = [(f"AttitudeReference.{v}", f"SpacecraftMRPFeedback.{v}") for v in ("R_d", "Omega_d", "Omega_d_dot")]
    conns += [(f"Spacecraft3RW.{v}", f"SpacecraftMRPFeedback.{v}") for v in ("R", "Omega", "phi_dot")]
    conns += [("SpacecraftMRPFeedback.tau", "Spacecraft3RW.tau")]
    S, g = law.system, law.gains
    P = {"AttitudeReference.mode": 1, "AttitudeReference.angle": 0.0, "AttitudeReference.t0": -1.0,
         "AttitudeReference.T": 1.0,
         "Spacecraft3RW.J": S.J.reshape(9), "Spacecraft3RW.Js": list(S.Js), "Spacecraft3RW.tau_max": 0.0,
         "Spacecraft3RW.phi_dot_max": 0.0, "Spacecraft3RW.h_int": H, "Spacecraft3RW.tau_dist": list(d),
         "Spacecraft3RW.q0": list(SO3.to_quaternion(SO3.exp(ROT0))),
         "SpacecraftMRPFeedback.J": S.J.reshape(9), "SpacecraftMRPFeedback.Js": list(S.Js),
         "SpacecraftMRPFeedback.tau_max": 0.0, "SpacecraftMRPFeedback.K": g.K,
         "SpacecraftMRPFeedback.P": g.P.reshape(9), "SpacecraftMRPFeedback.K_I": g.K_I.reshape(9),
         "SpacecraftMRPFeedback.integral_limit": g.integral_limit}
    raw = (sim or CoSimulation(fmus, conns)).run(t_end, H, stride=1, parameters=P)
    ctl = group_series({k.split(".", 1)[1]: v for k, v in raw.series.items() if k.startswith("SpacecraftMRPFeedback.")})
    plant = group_series({k.split(".", 1)[1]: v for k, v in raw.series.items() if k.startswith("Spacecraft3RW.")})
    return raw, {k: np.asarray(v, float) for k, v in ctl.items()}, {k: np.asarray(v, float) for k, v in plant.items()}


def test_python_static_error_pd_vs_pid():
    """PD: σ → d/K; PID: σ → 0 and I → ([P][K_I])⁻¹d (module docstring), after 300 s = 15 time constants of the integral pole α/4 = 0.05 1/s (the PID
    error is then below 1e-5 of the PD one)."""
    sc, laws = _laws()
    _, pd = _python_run(sc, laws["mrp_pd"], 300.0)
    np.testing.assert_allclose(mrp_of(pd["R"][-1]), D_TEST / laws["mrp_pd"].gains.K, rtol=1e-6)
    g = laws["mrp_pid"].gains
    _, pid = _python_run(sc, laws["mrp_pid"], 300.0)
    assert np.max(np.abs(mrp_of(pid["R"][-1]))) < 1e-5 * np.max(np.abs(D_TEST / g.K))
    np.testing.assert_allclose(pid["controller_state"][-1], np.linalg.solve(g.P @ g.K_I, D_TEST), rtol=1e-5)


def test_python_anti_windup_binds():
    """The integral needs ([P][K_I])⁻¹d ≈ (0.061, −0.031, 0.015) N m s; with ℓ = 0.03 the clip binds on axis 1 only
    (and on axis 2 not: 0.0314 > 0.03 — so ℓ = 0.032): I₁ = ℓ, σ₁ = (d₁ − ([P][K_I])₁₁ℓ)/K, σ₂ = σ₃ = 0."""
    sc, laws = _laws(integral_limit=0.032)
    g = laws["mrp_pid"].gains
    need = np.linalg.solve(g.P @ g.K_I, D_TEST)
    assert abs(need[0]) > 0.032 > max(abs(need[1]), abs(need[2]))
    _, res = _python_run(sc, laws["mrp_pid"], 300.0)
    I_end = res["controller_state"][-1]
    assert I_end[0] == 0.032
    assert np.max(np.abs(res["controller_state"])) <= 0.032
    PK = g.P @ g.K_I
    np.testing.assert_allclose(I_end[1:], need[1:], rtol=1e-5)
    s = mrp_of(res["R"][-1])
    assert s[0] == pytest.approx((D_TEST[0] - PK[0, 0] * 0.032) / g.K, rel=1e-5)
    assert np.max(np.abs(s[1:])) < 1e-5 * np.max(np.abs(D_TEST / g.K))


@pytest.mark.parametrize("version", [2, 3])
def test_fmu_vs_python_with_integral_and_disturbance(fmu_dir, version):
    """Back-to-back with K_I > 0 and a constant disturbance: per-step torques, the integral and the attitude of the
    FMU co-simulation (FMI 2.0 / 3.0) against the Python sampled-data run (same ZOH, same RK4 plant step); then the
    FMU's own steady state against the derivation (PD: σ = d/K; PID: σ = 0, I = ([P][K_I])⁻¹d; clip binding)."""
    sc, laws = _laws()
    law = laws["mrp_pid"]
    T = 60.0
    raw, ctl, plant = _fmu_run(fmu_dir, version, law, T)
    log, res = _python_run(sc, law, T)
    n = int(round(T / H))
    tau_py = np.array(log.tau[:n])
    assert np.max(np.abs(ctl["tau"][:n] - tau_py)) <= 1e-11 * np.max(np.abs(tau_py))
    np.testing.assert_allclose(ctl["int_sigma"][n], res["controller_state"][-1], rtol=1e-10)
    np.testing.assert_allclose(plant["R"][n], res["R"][-1], rtol=0, atol=1e-12)
    # the steady states, measured on the FMUs
    _, ctl, plant = _fmu_run(fmu_dir, version, laws["mrp_pd"], 300.0)
    np.testing.assert_allclose(ctl["sigma"][-1], D_TEST / laws["mrp_pd"].gains.K, rtol=1e-6)
    np.testing.assert_array_equal(ctl["int_sigma"][-1], np.zeros(3))  # K_I = 0: no memory
    g = law.gains
    _, ctl, _ = _fmu_run(fmu_dir, version, law, 300.0)
    assert np.max(np.abs(ctl["sigma"][-1])) < 1e-5 * np.max(np.abs(D_TEST / g.K))
    np.testing.assert_allclose(ctl["int_sigma"][-1], np.linalg.solve(g.P @ g.K_I, D_TEST), rtol=1e-5)
    _, laws_w = _laws(integral_limit=0.032)
    _, ctl, _ = _fmu_run(fmu_dir, version, laws_w["mrp_pid"], 300.0)
    assert ctl["int_sigma"][-1][0] == 0.032
    assert ctl["sigma"][-1][0] == pytest.approx((D_TEST[0] - (g.P @ g.K_I)[0, 0] * 0.032) / g.K, rel=1e-5)


def test_fmu_reuse_after_reset_is_a_fresh_run(fmu_dir):
    """A co-simulation reused across runs (fmi2Reset, new parameters) reproduces a fresh run bitwise, integral
    state included: the run with another K_I and a binding clip in between leaves nothing behind."""
    from geosmc.cosim.master import CoSimulation

    _, laws = _laws()
    _, laws_w = _laws(integral_limit=0.01)
    T = 20.0
    fresh, _, _ = _fmu_run(fmu_dir, 2, laws["mrp_pid"], T)
    conns = [(f"AttitudeReference.{v}", f"SpacecraftMRPFeedback.{v}") for v in ("R_d", "Omega_d", "Omega_d_dot")]
    conns += [(f"Spacecraft3RW.{v}", f"SpacecraftMRPFeedback.{v}") for v in ("R", "Omega", "phi_dot")]
    conns += [("SpacecraftMRPFeedback.tau", "Spacecraft3RW.tau")]
    with CoSimulation({m: os.path.join(fmu_dir, m + ".fmu") for m in MODELS}, conns) as sim:
        _fmu_run(fmu_dir, 2, laws_w["mrp_pid"], T, sim=sim)
        again, _, _ = _fmu_run(fmu_dir, 2, laws["mrp_pid"], T, sim=sim)
    for k, v in fresh.series.items():
        np.testing.assert_array_equal(again.series[k], v, err_msg=k)
    assert np.any(fresh.series["SpacecraftMRPFeedback.int_sigma[1]"] != 0)


# ----------------------------------------------------------------------------------------------- the gain rule
@pytest.mark.parametrize("J", [np.diag([900.0, 800.0, 600.0]), "random"])
def test_mrp_pid_rule_places_the_integral_pole(J):
    """The closed loop linearized by python-control from the coded law (integral state included) has a pole at
    −α/4 on each principal axis and every other pole faster; the PD part is the PD rule's (same K, P)."""
    if isinstance(J, str):
        rng = np.random.default_rng(3)
        Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        J = Q @ np.diag([900.0, 700.0, 500.0]) @ Q.T
    alpha, beta = 0.01, 0.02
    sc = Spacecraft(J)
    g = rule.mrp_pid_gains(J, alpha, beta)
    pd = rule.mrp_gains(J, alpha, beta)
    assert g.K == pd.K and np.array_equal(g.P, pd.P)
    rates = np.sort(-jacobian(MRPFeedback(sc, g))["poles"].real)
    assert len(rates) == 9
    np.testing.assert_allclose(rates[:3], alpha / 4, rtol=1e-5)
    assert rates[3] > 0.5 * alpha


@pytest.mark.parametrize("version", [2, 3])
def test_fmu_non_finite_integral_is_refused_and_rolled_back(fmu_dir, version):
    """A step whose update overflows (K h = 2 · 1e308 = Inf, so K h σ is Inf or NaN) is refused with a message
    naming the discrete state, and the integral keeps its value."""
    from geosmc.cosim.master import FMUError

    sz = math.tan(0.075)
    inst = _inst(fmu_dir, version, None)
    try:
        inst.initialize(dict(CTL))
        inst.set("R", rz(0.3).ravel())
        _step(inst, 0.0, 0.5)
        before = inst.get("int_sigma")
        np.testing.assert_allclose(before, [0.0, 0.0, sz], rtol=1e-14, atol=0)
        with pytest.raises(FMUError, match=r"discrete state int_sigma\[\d\] became non-finite"):
            _step(inst, 0.5, 1e308)
        np.testing.assert_array_equal(inst.get("int_sigma"), before)
    finally:
        inst.close()


def test_lyapunov_rate_with_integral_measured():
    """dW/dt = −(δω + [K_I]z)ᵀ[P](δω + [K_I]z) of W = ½δωᵀJδω + 2K ln(1 + σᵀσ) + ½zᵀ[K_I]z (module docstring),
    against the central difference of W along the plant flow with τ held and the continuous integral İ = Kσ
    (tracking reference, random state, a full SPD K_I)."""
    from geosmc.references import MultiAxisTracking
    from geosmc.simulate.simulator import ClosedLoop

    rng = np.random.default_rng(21)
    sc = Spacecraft()
    A = rng.normal(size=(3, 3))
    KI = 0.02 * (A @ A.T + np.eye(3))
    law = MRPFeedback(sc, MRPFeedbackGains(K=0.7, P=20.0, K_I=KI))
    ref = MultiAxisTracking(amp=(0.3, 0.2, 0.4), freq=(0.05, 0.07, 0.03))
    t, dt = 11.0, 1e-2
    R = ref(t).g_d @ SO3.exp(rng.normal(size=3) * 0.3)
    phi_dot = rng.normal(size=3) * 50.0
    x0 = InitialState(R, np.zeros(3), phi_dot, sc.momentum(rng.normal(size=3) * 0.01, phi_dot))
    I0 = rng.normal(size=3) * 0.5
    cl = ClosedLoop(law, ref)
    y = cl.pack(x0)
    tau, d = cl.control(t, y, I0)
    Idot = law.controller_state_rate(I0, d)

    def W_after(h):
        yy = flow_held(cl, t, y, tau, h, orthonormalize=True)
        return cl.control(t + h, yy, I0 + h * Idot)[1]["W"]

    measured = (W_after(dt) - W_after(-dt)) / (2 * dt)
    assert d["dW_dt_theory"] < 0
    assert measured == pytest.approx(d["dW_dt_theory"], rel=1e-4)
