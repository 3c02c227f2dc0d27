"""Robustness inputs of the spacecraft plant (constant and harmonic body disturbance, gravity gradient of a circular
orbit, wheel Coulomb + viscous friction), FMU (FMI 2.0) against the Python plant, in the style of
test_back_to_back.py / test_closed_loop.py, plus two laws of physics the records must obey.

Expected values of the derivatives are written here from the equations (not from SpacecraftEnvironment):
ṗ = p × Ω + τ_ext, τ_ext = τ_c + aᵢ sin(wᵢ t) + 3n² c × (I c), c = Rᵀ(cos nt, sin nt, 0), I = J + J_φ;
𝕄φ̈ = τ − τ_f − J_φ I⁻¹ ṗ, τ_f = c_f sign(φ̇) + b φ̇.
"""
import numpy as np
import pytest
from test_back_to_back import ME, quat_mul, random_quat, random_spd, relerr

from geosmc.cosim.scenarios import spacecraft_fmu
from geosmc.scenarios.twins import spacecraft_python
from geosmc.lie import SO3
from geosmc.systems import Spacecraft
from geosmc.systems.spacecraft import SpacecraftEnvironment

RTOL = 1e-9


def random_environment(rng):
    return {"tau_dist": rng.uniform(-0.01, 0.01, 3), "tau_dist_amp": rng.uniform(-0.01, 0.01, 3),
            "tau_dist_freq": rng.uniform(-0.2, 0.2, 3), "orbit_rate": float(rng.uniform(1e-4, 2e-3)),
            "friction_coulomb": rng.uniform(0.0, 0.005, 3), "friction_viscous": rng.uniform(0.0, 1e-4, 3)}


def expected(J, Js, env, t, q, p, phi_dot, tau):
    I = J + np.diag(Js)
    R = SO3.from_quaternion(q)
    Omega = np.linalg.solve(I, p - Js * phi_dot)
    n = env["orbit_rate"]
    c = R.T @ np.array([np.cos(n * t), np.sin(n * t), 0.0])
    text = env["tau_dist"] + env["tau_dist_amp"] * np.sin(env["tau_dist_freq"] * t) + 3 * n * n * np.cross(c, I @ c)
    pdot = np.cross(p, Omega) + text
    Jphi = np.diag(Js)
    Mm = Jphi - Jphi @ np.linalg.solve(I, Jphi)
    tf = env["friction_coulomb"] * np.sign(phi_dot) + env["friction_viscous"] * phi_dot
    phi_ddot = np.linalg.solve(Mm, tau - tf - Jphi @ np.linalg.solve(I, pdot))
    return Omega, pdot, phi_ddot, text, tf


@pytest.mark.parametrize("random_inertia", [False, True])
def test_spacecraft_derivatives_with_robustness_inputs(fmu_dir, random_inertia):
    rng = np.random.default_rng(11 + random_inertia)
    J, Js = (random_spd(rng), rng.uniform(0.01, 0.5, 3)) if random_inertia else \
        (np.diag([900.0, 800.0, 600.0]), np.full(3, 0.0796))
    env = random_environment(rng)
    me = ME(fmu_dir / "Spacecraft3RW.fmu", {"J": J.reshape(9), "Js": Js, "tau_max": 0.0, "phi_dot_max": 0.0,
                                            **env})
    py = SpacecraftEnvironment(Spacecraft(J, Js), **env)
    sc = py.system
    worst = {}
    try:
        for k in range(300):
            t = float(rng.uniform(0.0, 5000.0))
            me.inst.fmu.setTime(t)
            q = random_quat(rng)
            phi_dot = rng.uniform(-600.0, 600.0, 3)
            phi_dot[k % 3] = 0.0 if k % 7 == 0 else phi_dot[k % 3]  # sign(0) = 0: no Coulomb torque at rest
            p = sc.momentum(rng.normal(scale=0.1, size=3), phi_dot)
            tau = rng.uniform(-1.0, 1.0, 3)
            d = me.derivatives({"q_raw": q, "p": p, "phi": rng.uniform(-10, 10, 3), "phi_dot": phi_dot},
                               {"tau": tau})
            Omega, pdot, phi_ddot, text, tf = expected(J, Js, env, t, q, p, phi_dot, tau)
            scale = np.linalg.norm(p) * np.linalg.norm(Omega) + np.linalg.norm(text)
            errs = {"q_dot": relerr([d[f"q_raw[{i}]"] for i in range(1, 5)], 0.5 * quat_mul(q, np.r_[0.0, Omega])),
                    "p_dot": relerr([d[f"p[{i}]"] for i in range(1, 4)], pdot, scale),
                    "phi_ddot": relerr([d[f"phi_dot[{i}]"] for i in range(1, 4)], phi_ddot),
                    "tau_ext": relerr(me.inst.get("tau_ext"), text),
                    "tau_friction": relerr(me.inst.get("tau_friction"), tf, 1e-12)}
            # the Python plant: the same torques from SpacecraftEnvironment through the law's reduced system
            tau_shape, pdot_ext = py(t, SO3.from_quaternion(q), None, phi_dot, Omega, p, tau)
            errs["py_p_dot"] = relerr(sc.momentum_rate(None, phi_dot, Omega, p) + pdot_ext, pdot, scale)
            errs["py_phi_ddot"] = relerr(sc.shape_acceleration(None, phi_dot, Omega, p, tau_shape), phi_ddot)
            for kk, v in errs.items():
                worst[kk] = max(worst.get(kk, 0.0), v)
    finally:
        me.close()
    print("spacecraft ME with robustness inputs, max rel errors:", worst)
    assert max(worst.values()) < RTOL, worst


ENV = {"tau_dist": [0.001, -0.002, 0.0005], "tau_dist_amp": [0.002, 0.001, -0.001],
       "tau_dist_freq": [0.05, 0.1, 0.02], "orbit_rate": 0.0011, "friction_coulomb": [0.001, 0.002, 0.0015],
       "friction_viscous": [1e-5, 2e-5, 3e-5]}
KW = dict(mode="slew", t_end=60.0, h=0.1, lambda_=0.01, k_s=0.02, q0=(0.9, 0.1, -0.3, 0.2),
          Omega0=(0.001, -0.002, 0.003), phi_dot0=(100.0, -50.0, 20.0), tau_max=0.2, phi_dot_max=628.0,
          axis=(0.0, 0.0, 1.0), angle=1.0, t0=0.0, T=300.0)


def test_closed_loop_with_robustness_inputs_matches_python(fmu_dir):
    n = int(round(KW["t_end"] / KW["h"]))
    f = spacecraft_fmu(fmu_dir=fmu_dir, n_out=None, h_int=0.1, environment=ENV, **KW)
    p = spacecraft_python(n_out=n + 1, substep=0.1, environment=ENV, **KW)
    off = spacecraft_fmu(fmu_dir=fmu_dir, n_out=None, h_int=0.1, **KW)
    errs, effect = {}, {}
    for k in ("R", "Omega", "phi_dot", "p", "h_inertial", "tau", "pose_error_fro", "varsigma_norm"):
        b = np.asarray(p[k])
        errs[k] = float(np.max(np.abs(np.asarray(f[k]) - b)) / max(np.max(np.abs(b)), 1e-12))
        effect[k] = float(np.max(np.abs(np.asarray(off[k]) - b)) / max(np.max(np.abs(b)), 1e-12))
    print("FMU vs Python (rel):", errs, "\nrobustness inputs off vs on (rel):", effect)
    assert max(errs.values()) < 1e-9, errs
    assert min(effect[k] for k in ("phi_dot", "p", "h_inertial")) > 1e-4  # the inputs do act


def test_internal_friction_conserves_and_external_torque_changes_inertial_momentum(fmu_dir):
    """Bearing friction is internal: the inertial momentum R p stays constant (as without it). A constant body
    torque τ_c changes it at the rate R τ_c: Δ(R p) = ∫ R τ_c dt (trapezoid on the 0.1 s records)."""
    fr = spacecraft_fmu(fmu_dir=fmu_dir, n_out=None, h_int=0.01, environment={
        "friction_coulomb": [0.002, 0.001, 0.003], "friction_viscous": [1e-4, 2e-4, 5e-5]}, **KW)
    h = fr["h_inertial"]
    assert np.max(np.abs(h - h[0])) < 1e-12 * np.max(np.abs(h))
    assert np.max(np.abs(fr["phi_dot"] - spacecraft_fmu(fmu_dir=fmu_dir, n_out=None, h_int=0.01, **KW)["phi_dot"])) > 0.1
    tc = np.array([0.003, -0.002, 0.001])
    f = spacecraft_fmu(fmu_dir=fmu_dir, n_out=None, h_int=0.01, environment={"tau_dist": tc}, **KW)
    R = f["R"].reshape(-1, 3, 3)
    rate = R @ tc
    integral = np.sum(0.5 * (rate[1:] + rate[:-1]) * np.diff(f.t)[:, None], axis=0)
    dh = f["h_inertial"][-1] - f["h_inertial"][0]
    assert np.linalg.norm(dh - integral) < 1e-4 * np.linalg.norm(dh), (dh, integral)


def test_inertia_mismatch_matches_python(fmu_dir):
    """The controller's model J_model ≠ the plant's J (a campaign's J_dispersion): FMU loop = Python loop."""
    J = np.array([[990.0, 5.0, 0.0], [5.0, 720.0, -3.0], [0.0, -3.0, 630.0]])
    J_model = np.diag([900.0, 800.0, 600.0])
    kw = dict(KW, J=J)
    n = int(round(kw["t_end"] / kw["h"]))
    f = spacecraft_fmu(fmu_dir=fmu_dir, n_out=None, h_int=0.1, J_model=J_model, **kw)
    p = spacecraft_python(n_out=n + 1, substep=0.1, J_model=J_model, **kw)
    matched = spacecraft_fmu(fmu_dir=fmu_dir, n_out=None, h_int=0.1, **kw)
    for k in ("R", "Omega", "phi_dot", "tau", "varsigma_norm"):
        b = np.asarray(p[k])
        scale = max(np.max(np.abs(b)), 1e-12)
        assert np.max(np.abs(np.asarray(f[k]) - b)) / scale < 1e-9, k
    assert np.max(np.abs(matched["tau"] - f["tau"])) / np.max(np.abs(f["tau"])) > 1e-3  # the mismatch acts


# ----------------------------------------------------------------------------------------- sensor noise
SENSOR = {"seed": 1234, "sigma_R": 1e-3, "sigma_Omega": 1e-5}


def test_closed_loop_with_sensor_noise_matches_python(fmu_dir):
    """Plant → AttitudeSensor FMU → controller against the Python loop measuring through AttitudeSensorNoise (the
    same counter-based generator); zero noise through the sensor is the loop without it, bitwise."""
    n = int(round(KW["t_end"] / KW["h"]))
    f = spacecraft_fmu(fmu_dir=fmu_dir, n_out=None, h_int=0.1, sensor=SENSOR, **KW)
    p = spacecraft_python(n_out=n + 1, substep=0.1, sensor=SENSOR, **KW)
    off = spacecraft_fmu(fmu_dir=fmu_dir, n_out=None, h_int=0.1, **KW)
    zero = spacecraft_fmu(fmu_dir=fmu_dir, n_out=None, h_int=0.1, sensor={"seed": 5}, **KW)
    for k in ("R", "Omega", "phi_dot", "tau", "varsigma_norm"):
        b = np.asarray(p[k])
        scale = max(np.max(np.abs(b)), 1e-12)
        assert np.max(np.abs(np.asarray(f[k]) - b)) / scale < 1e-9, k
        assert np.array_equal(zero[k], off[k]), k
    assert np.max(np.abs(off["tau"] - f["tau"])) / np.max(np.abs(f["tau"])) > 1e-3  # the noise acts


def test_sensor_noise_records_the_true_errors_on_both_backends(fmu_dir):
    """Under sensor noise both backends record the TRUE attitude's errors: pose_error_fro = ‖I − R_dᵀR‖_F and
    ξ_e = Ω − R_eᵀΩ_d of the plant's R, Ω (Python's plant outputs) against the reference FMU's R_d, Ω_d; the
    measured ones (under their own names) differ by about the noise, and agree between the backends too."""
    n = int(round(KW["t_end"] / KW["h"]))
    f = spacecraft_fmu(fmu_dir=fmu_dir, n_out=None, h_int=0.1, sensor=SENSOR, **KW)
    p = spacecraft_python(n_out=n + 1, substep=0.1, sensor=SENSOR, **KW)
    R, Om = np.asarray(p["R"]).reshape(-1, 3, 3), np.asarray(p["Omega"])
    Rd, Omd = np.asarray(f["R_d"]).reshape(-1, 3, 3), np.asarray(f["Omega_d"])
    e = np.array([np.linalg.norm(np.eye(3) - a.T @ b) for a, b in zip(Rd, R)])
    xi = np.array([np.linalg.norm(w - (a.T @ b).T @ wd) for a, b, w, wd in zip(Rd, R, Om, Omd)])
    for res in (p, f):
        assert np.max(np.abs(res["pose_error_fro"] - e)) < 1e-9 * np.max(e)
        assert np.max(np.abs(res["xi_e_norm"] - xi)) < 1e-9 * np.max(xi)
        # σ_R = 1e-3 rad per axis: the measured error is off by ~ 2 σ_R ‖n‖, far above rounding
        assert np.median(np.abs(res["pose_error_fro_measured"] - e)) > 1e-4
        assert np.median(np.abs(res["xi_e_norm_measured"] - xi)) > 1e-6
    for k in ("pose_error_fro_measured", "xi_e_norm_measured"):
        assert np.max(np.abs(f[k] - p[k])) < 1e-9 * np.max(np.abs(p[k])), k


def test_sensor_noise_is_standard_normal_reproducible_and_seeded(fmu_dir):
    """The AttitudeSensor alone with R = I, Ω = 0 (its start values) outputs pure noise: log(R_meas)/σ_R and
    Ω_meas/σ_Ω over 4000 steps have mean 0, variance 1, no correlation between axes or successive steps (4σ
    bounds of the estimators); the same seed repeats it exactly, another seed does not; the Python generator
    gives the same numbers."""
    from geosmc.cosim.master import CoSimulation
    from geosmc.systems.spacecraft import AttitudeSensorNoise

    h, n = 0.1, 4000
    par = {"S.seed": 77, "S.sigma_R": 2e-3, "S.sigma_Omega": 3e-4, "S.h": h}
    sim = CoSimulation({"S": str(fmu_dir / "AttitudeSensor.fmu")}, [], parameters=par)
    with sim:
        a = sim.run(n * h, h)
        b = sim.run(n * h, h)  # after fmi2Reset
        c = sim.run(n * h, h, parameters={"S.seed": 78})
    R = np.column_stack([a.series[f"S.R_meas[{i},{j}]"] for i in (1, 2, 3) for j in (1, 2, 3)]).reshape(-1, 3, 3)
    W = np.column_stack([a.series[f"S.Omega_meas[{i}]"] for i in (1, 2, 3)])
    z = np.column_stack([np.array([SO3.log(r) for r in R]) / 2e-3, W / 3e-4])[:-1]  # the last point repeats k = n
    m = len(z)
    assert np.max(np.abs(z.mean(axis=0))) < 4 / np.sqrt(m)
    assert np.max(np.abs(z.var(axis=0) - 1)) < 4 * np.sqrt(2 / m)
    C = np.corrcoef(np.column_stack([z[1:], z[:-1]]).T)
    assert np.max(np.abs(C - np.eye(12))) < 4 / np.sqrt(m)
    assert all(np.array_equal(a.series[k], b.series[k]) for k in a.series)
    assert not np.array_equal(a.series["S.Omega_meas[1]"], c.series["S.Omega_meas[1]"])
    py = AttitudeSensorNoise(77, 2e-3, 3e-4, h)
    for k in (0, 1, 17, 2500):
        Rm, Om = py.measure(a.t[k], np.eye(3), np.zeros(3))
        assert np.max(np.abs(Rm - R[k])) < 1e-15 and np.max(np.abs(Om - W[k])) < 1e-18
