"""Plants in the paper's reduced form, checked against conservation laws and the no-slip constraints."""
import numpy as np
from scipy.integrate import solve_ivp

from geosmc.lie import SE2, SO3
from geosmc.simulate import group_state
from geosmc.systems import Spacecraft, Unicycle


def _spacecraft_rhs(sc, tau_fn):
    def rhs(t, y):
        R, phi, phid, p = y[:9].reshape(3, 3), y[9:12], y[12:15], y[15:18]
        Om = sc.body_velocity(phi, phid, p)
        return np.concatenate([(R @ SO3.hat(Om)).ravel(), phid, sc.shape_acceleration(phi, phid, Om, p, tau_fn(t)),
                               sc.momentum_rate(phi, phid, Om, p)])
    return rhs


def test_spacecraft_free_motion_conserves_inertial_momentum_and_energy():
    sc = Spacecraft(J=[[900, 12, -5], [12, 800, 7], [-5, 7, 600]])
    Om0, phid0 = np.array([0.02, -0.03, 0.05]), np.array([40.0, -25.0, 60.0])
    p0 = sc.momentum(Om0, phid0)
    y0 = np.concatenate([SO3.exp([0.3, 0.2, -0.1]).ravel(), np.zeros(3), phid0, p0])
    sol = solve_ivp(_spacecraft_rhs(sc, lambda t: np.zeros(3)), (0, 300), y0, method="DOP853", rtol=1e-13,
                    atol=1e-14, t_eval=np.linspace(0, 300, 31))
    h0 = SO3.exp([0.3, 0.2, -0.1]) @ p0
    E0 = sc.energy(Om0, phid0)
    for y in sol.y.T:
        R, phid, p = y[:9].reshape(3, 3), y[12:15], y[15:18]
        assert np.linalg.norm(R @ p - h0) / np.linalg.norm(h0) < 1e-10
        Om = sc.body_velocity(None, phid, p)
        assert abs(sc.energy(Om, phid) - E0) / E0 < 1e-10


def test_spacecraft_power_balance():
    """dE/dt = τ·φ̇ (the motors do work on the wheels only), checked pointwise against the vector field."""
    sc = Spacecraft()
    rng = np.random.default_rng(0)
    for _ in range(50):
        Om, phid, tau = rng.normal(size=3) * 0.05, rng.normal(size=3) * 100, rng.normal(size=3) * 0.2
        p = sc.momentum(Om, phid)
        phidd = sc.shape_acceleration(None, phid, Om, p, tau)
        pdot = sc.momentum_rate(None, phid, Om, p)
        Omdot = sc.I_inv @ (pdot - sc.Jphi @ phidd)
        dE = Om @ sc.J @ Omdot + (Om + phid) @ sc.Jphi @ (Omdot + phidd)
        assert abs(dE - tau @ phid) < 1e-10 * max(1.0, abs(tau @ phid))


def test_spacecraft_wheel_equation_is_newton():
    """J_φ(Ω̇ + φ̈) = τ for each wheel (independent of the reduced-form derivation)."""
    sc = Spacecraft()
    Om, phid, tau = np.array([0.01, 0.02, -0.03]), np.array([10.0, -20.0, 30.0]), np.array([0.1, -0.05, 0.2])
    p = sc.momentum(Om, phid)
    phidd = sc.shape_acceleration(None, phid, Om, p, tau)
    Omdot = sc.I_inv @ (sc.momentum_rate(None, phid, Om, p) - sc.Jphi @ phidd)
    assert np.allclose(sc.Jphi @ (Omdot + phidd), tau, rtol=1e-12, atol=1e-15)


def test_unicycle_no_slip_constraints_hold_along_trajectories():
    uni = Unicycle()

    def rhs(t, y):
        g = group_state.from_state(SE2, y[:3])
        sd = y[5:7]
        xi = uni.body_velocity(None, sd, np.zeros(0))
        tau = np.array([0.02 * np.sin(t), 0.015 * np.cos(0.7 * t)])
        return np.concatenate([group_state.state_rate(SE2, g, xi), sd, uni.shape_acceleration(None, sd, xi, None, tau)])

    y0 = np.array([-1, -1, -np.pi / 4, 0, 0, 1.0, -0.5])
    sol = solve_ivp(rhs, (0, 20), y0, method="DOP853", rtol=1e-10, atol=1e-12, t_eval=np.linspace(0, 20, 201))
    worst = 0.0
    for t, y in zip(sol.t, sol.y.T):
        d = rhs(t, y)
        worst = max(worst, np.max(np.abs(uni.constraint_residuals(d[0], d[1], d[2], y[2], y[5:7]))))
    assert worst < 1e-12
    # and the energy balance dE/dt = τ·σ̇ of σ̈ = 𝕄̄⁻¹τ against the full (unreduced) kinetic energy
    sd, tau = np.array([2.0, -1.0]), np.array([0.01, 0.03])
    sdd = uni.shape_acceleration(None, sd, None, None, tau)
    nu_dot, om_dot = uni.rho / 2 * (sdd[0] + sdd[1]), uni.rho / (2 * uni.d) * (sdd[0] - sdd[1])
    nu, om = uni.rho / 2 * (sd[0] + sd[1]), uni.rho / (2 * uni.d) * (sd[0] - sd[1])
    dE = uni.mu * nu * nu_dot + uni.J_R * om * om_dot + uni.J_sigma * sd @ sdd
    assert abs(dE - tau @ sd) < 1e-14
