"""SpacecraftISMC (the integral geometric SMC's controller FMU, issue 18) against geosmc.control's
IntegralSlidingModeTracking: outputs at random points (z = 0), the discrete integral's sequence by hand, Model
Exchange's refusal of k_i > 0, bad parameters, and the closed loop (AttitudeReference → SpacecraftISMC ⇄
Spacecraft3RW, FMI 2.0 and 3.0) step by step against the Python sampled-data run with a constant disturbance, the
torque clip (conditional integration) and the anti-windup ball binding."""
import os

import numpy as np
import pytest

from geosmc.compare.run import StepLog
from geosmc.control import IntegralSlidingModeGains, IntegralSlidingModeTracking, Reference
from geosmc.kinematic import SO3LogController
from geosmc.lie import SO3
from geosmc.systems import Spacecraft

MODELS = ["SpacecraftISMC", "Spacecraft3RW", "AttitudeReference"]
RTOL = 1e-9


def _inst(fmu_dir, version=2, kind="cs"):
    from geosmc.cosim.fmu import FMUInstance

    return FMUInstance("SpacecraftISMC", os.path.join(fmu_dir, "fmi3" if version == 3 else "", "SpacecraftISMC.fmu"),
                       kind=kind)


def _params(law):
    from geosmc.systems.spacecraft.schema import integral_fmu_parameters

    return integral_fmu_parameters(law)[1]


def _law(lam=0.1, ks=0.5, ki=0.125, lim=0.0, tmax=0.0, J=None):
    sc = Spacecraft() if J is None else Spacecraft(J, [0.0796] * 3)
    return IntegralSlidingModeTracking(sc, SO3LogController(), IntegralSlidingModeGains(lam, ks, ki, lim, tmax))


def test_outputs_at_random_points_match_python(fmu_dir):
    rng = np.random.default_rng(18)
    law = _law(J=np.array([[900.0, 20.0, -5.0], [20.0, 800.0, 10.0], [-5.0, 10.0, 600.0]]))
    inst = _inst(fmu_dir)
    inst.initialize(_params(law))
    S, worst = law.system, {}
    try:
        for _ in range(300):
            R_d = SO3.exp(rng.normal(size=3))
            R = R_d @ SO3.exp(rng.normal(size=3) * rng.uniform(0.01, 1.0))
            Om, pd = rng.normal(size=3) * 0.05, rng.uniform(-600, 600, 3)
            Od, Odd = rng.normal(size=3) * 0.05, rng.normal(size=3) * 0.01
            tau, d = law.evaluate(R, np.zeros(3), pd, S.momentum(Om, pd), Reference(R_d, Od, Odd),
                                  controller_state=np.zeros(3))
            for k, v in (("R", R), ("R_d", R_d), ("Omega", Om), ("phi_dot", pd), ("Omega_d", Od),
                         ("Omega_d_dot", Odd)):
                inst.set(k, np.ravel(v))
            for k, a, b in (("tau", inst.get("tau"), tau), ("sigma", inst.get("sigma"), d["sigma"]),
                            ("W", inst.get("W"), [d["W"]]), ("V_G", inst.get("V_G"), [d["V_G"]]),
                            ("varsigma_norm", inst.get("varsigma_norm"), [d["varsigma_norm"]])):
                den = max(float(np.max(np.abs(b))), 1e-300)
                worst[k] = max(worst.get(k, 0.0), float(np.max(np.abs(np.asarray(a) - np.asarray(b)))) / den)
    finally:
        inst.close()
    assert max(worst.values()) < RTOL, worst


@pytest.mark.parametrize("version", [2, 3])
def test_integral_sequence_by_hand_ball_and_reset(fmu_dir, version):
    """Constant inputs R = rz(0.3), R_d = I, at rest: σ = Ω_e + λx = (0, 0, 0.3λ); with λ = 0.1, h = 0.2 each step
    adds c = 0.006 rad to z_z until the ball binds (N is diagonal: ‖z‖_N = √(N₃₃/N̄) |z_z| ≥ ℓ = 0.012 at step 3),
    where z is rescaled onto ‖z‖_N = ℓ exactly and stays (the outward rate is projected away)."""
    c, h, lim = 0.2 * 0.1 * 0.3, 0.2, 0.012
    law = _law(lam=0.1, ks=0.5, ki=0.5, lim=lim)
    N = law.N
    scale = np.sqrt(N[2, 2] / (np.trace(N) / 3))
    zmax = lim / scale
    assert 2 * c * scale < lim < 3 * c * scale
    inst = _inst(fmu_dir, version)
    try:
        for _attempt in range(2):
            inst.initialize(_params(law))
            inst.set("R", SO3.exp([0.0, 0.0, 0.3]).ravel())
            t = 0.0
            for n in range(5):
                z = min(n * c, zmax)
                np.testing.assert_allclose(inst.get("z"), [0.0, 0.0, z], rtol=1e-13, atol=0)
                np.testing.assert_allclose(inst.get("sigma"), [0.0, 0.0, 0.03], rtol=1e-14, atol=1e-18)
                inst._check_call("doStep", lambda: inst.fmu.doStep(t, h))
                t += h
            assert law.integral_norm(inst.get("z")) == pytest.approx(lim, rel=1e-15)
            inst.reset()
    finally:
        inst.close()


def test_model_exchange_refuses_the_integral_and_bad_parameters_fail(fmu_dir):
    from geosmc.cosim.master import FMUError

    inst = _inst(fmu_dir, kind="me")
    try:
        with pytest.raises(FMUError, match="k_i must be 0 in Model Exchange"):
            inst.initialize({"k_i": 0.01})
    finally:
        inst.close()
    me = _inst(fmu_dir, kind="me")
    try:
        me.initialize({"k_i": 0.0})  # no integral: SpacecraftSMC's law, allowed in ME
    finally:
        me.close()
    for bad, msg in (({"k_i": -1.0}, "k_i must be >= 0"), ({"integral_limit": -0.1}, "integral_limit must be >= 0")):
        cs = _inst(fmu_dir)
        try:
            with pytest.raises(FMUError, match=msg):
                cs.initialize(bad)
        finally:
            cs.close()


def _fmu_run(fmu_dir, version, law, t_end, d, rot0, h):
    from geosmc.cosim.master import CoSimulation, group_series

    sub = "fmi3" if version == 3 else ""
    conns = [(f"AttitudeReference.{v}", f"SpacecraftISMC.{v}") for v in ("R_d", "Omega_d", "Omega_d_dot")]
    conns += [(f"Spacecraft3RW.{v}", f"SpacecraftISMC.{v}") for v in ("R", "Omega", "phi_dot")]
    conns += [("SpacecraftISMC.tau", "Spacecraft3RW.tau")]
    S, g = law.system, law.gains
    P = {"AttitudeReference.mode": 1, "AttitudeReference.angle": 0.0, "AttitudeReference.t0": -1.0,
         "AttitudeReference.T": 1.0, "Spacecraft3RW.J": S.J.reshape(9), "Spacecraft3RW.Js": list(S.Js),
         "Spacecraft3RW.tau_max": g.tau_max, "Spacecraft3RW.phi_dot_max": 0.0, "Spacecraft3RW.h_int": h,
         "Spacecraft3RW.tau_dist": list(d), "Spacecraft3RW.q0": list(SO3.to_quaternion(SO3.exp(rot0)))}
    P.update({f"SpacecraftISMC.{k}": v for k, v in _params(law).items()})
    with CoSimulation({m: os.path.join(fmu_dir, sub, m + ".fmu") for m in MODELS}, conns) as sim:
        raw = sim.run(t_end, h, stride=1, parameters=P)
    grp = {}
    for inst in ("SpacecraftISMC", "Spacecraft3RW"):
        grp[inst] = {k: np.asarray(v, float) for k, v in group_series(
            {k.split(".", 1)[1]: v for k, v in raw.series.items() if k.startswith(inst + ".")}).items()}
    return grp["SpacecraftISMC"], grp["Spacecraft3RW"]


def _python_run(law, t_end, d, rot0, h):
    from geosmc.references import ConstantAttitude
    from geosmc.simulate.simulator import InitialState, simulate
    from geosmc.systems.spacecraft import SpacecraftEnvironment, wheel_actuator

    S = law.system
    log = StepLog(law)
    x0 = InitialState(SO3.exp(rot0), np.zeros(3), np.zeros(3), np.zeros(3))
    act = wheel_actuator(law.gains.tau_max, 0.0) if law.gains.tau_max > 0 else None
    res = simulate(log, ConstantAttitude(np.eye(3)), x0, t_end, sample_time=h, plant_integrator="rk4", substep=h,
                   n_out=int(round(t_end / h)) + 1, actuator=act,
                   disturbance=SpacecraftEnvironment(S, tau_dist=list(d)))
    return log, res


@pytest.mark.parametrize("version", [2, 3])
def test_closed_loop_fmu_matches_python_step_by_step(fmu_dir, version):
    """A fast test spacecraft (J = diag(10, 12, 8), λ = 0.2, k_s = 0.4, k_i = k_s/4), a 1.2 rad initial error that
    saturates the 0.05 N m wheels (the integral is frozen there), a ball ℓ = 0.002 rad that binds, a constant body
    torque: per-step torques, ζ and the attitude of the co-simulation equal the Python run's. The samples clipped
    at τ_max (where the integral is frozen) are the same in both; elsewhere the torques agree to 1e-8 of the peak:
    measured 4.2e-9, at the first unsaturated sample after the saturated slew, where a round-off difference of the
    two algebraic forms of ς (FMU −A⁻¹(Ω_e + λ(x + ζ)), Python ṙ − A†(…), ‖A†‖ = (J + J_s)/J_s ≈ 127 here) is
    carried through the clipped segment."""
    J = np.diag([10.0, 12.0, 8.0])
    law = IntegralSlidingModeTracking(Spacecraft(J, [0.0796] * 3), SO3LogController(),
                                      IntegralSlidingModeGains(0.2, 0.4, 0.1, 0.002, 0.05))
    d, rot0, h, T = np.array([2e-3, -1e-3, 5e-4]), np.array([1.0, -0.5, 0.4]), 0.1, 80.0
    ctl, plant = _fmu_run(fmu_dir, version, law, T, d, rot0, h)
    log, res = _python_run(law, T, d, rot0, h)
    n = int(round(T / h))
    tau_py = np.array(log.tau[:n])
    assert max(law.integral_norm(z) for z in ctl["z"]) == pytest.approx(0.002, rel=1e-12)  # the ball binds
    clipped_fmu = np.max(np.abs(ctl["tau"][:n]), axis=1) >= 0.05
    assert np.any(clipped_fmu) and not np.all(clipped_fmu)
    np.testing.assert_array_equal(clipped_fmu, np.max(np.abs(tau_py), axis=1) >= 0.05)
    # ζ does not move across a sample at the limit (conditional integration)
    frozen = np.nonzero(clipped_fmu)[0]
    np.testing.assert_array_equal(ctl["z"][frozen + 1], ctl["z"][frozen])
    assert np.max(np.abs(ctl["tau"][:n] - tau_py)) <= 1e-8 * np.max(np.abs(tau_py))
    np.testing.assert_allclose(ctl["z"][n], res["controller_state"][-1], rtol=1e-8, atol=1e-14)
    np.testing.assert_allclose(plant["R"][n], res["R"][-1], rtol=0, atol=1e-10)
