"""Controller FMUs: analytic special cases, singular-set conventions, an
independent SE(2) check (matrix logarithm, finite differences of the error
pose) and the closed-loop Lyapunov identity of the spacecraft law."""
import numpy as np
import pytest
from scipy.linalg import logm

from fmutools import expm_so3, run_cs

J = np.diag([900.0, 800.0, 600.0])
JS = 0.0796
I = J + JS * np.eye(3)
JPHI = JS * np.eye(3)
A = np.linalg.solve(I, JPHI)
MM = JPHI - JPHI @ np.linalg.solve(I, JPHI)
LAM, KS = 0.1, 0.5  # gains of these tests (set explicitly, no torque clip)
SC_PARAMS = {"lambda": LAM, "k_s": KS, "tau_max": 0.0}


def sc_static(make, **inputs):
    inst = make("SpacecraftSMC", "ME")
    assert inst.init(**SC_PARAMS) == 0
    assert inst.set(**inputs) == 0
    return inst


def tau_at_rest(x):
    """R_e = exp(x), Omega = Omega_d = Omega_d_dot = 0, phi_dot = 0:
    p = 0, Omega_e = 0 => varsigma = -lambda A^{-1} x, w_dot = 0,
    dV = sin(theta/2)/theta x, tau = -M k_s varsigma + A^T dV."""
    th = np.linalg.norm(x)
    vs = -LAM * np.linalg.solve(A, x)
    dV = np.sin(th / 2) / th * x
    return -MM @ (KS * vs) + A.T @ dV, vs


def test_spacecraft_identity_gives_zero(make):
    inst = sc_static(make)
    np.testing.assert_array_equal(inst.get("tau"), 0.0)
    for n in ("V_G", "W", "attitude_error", "varsigma_norm"):
        assert inst.get(n) == 0.0


@pytest.mark.parametrize("theta", [1e-7, 1e-3, 0.4, 2.0, 3.0, np.pi - 1e-4])
def test_spacecraft_potential_and_error_angle(make, theta):
    a = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    Rd = expm_so3([0.2, 0.1, -0.3])
    R = Rd @ expm_so3(theta * a)
    inst = sc_static(make, R=R.ravel(), R_d=Rd.ravel())
    Re = Rd.T @ R
    assert inst.get("attitude_error") == pytest.approx(theta, rel=1e-8, abs=1e-12)
    vg = inst.get("V_G")
    assert vg == pytest.approx(4 * np.sin(theta / 4) ** 2, rel=1e-8, abs=1e-20)
    assert vg == pytest.approx(2 - np.sqrt(1 + np.trace(Re)), rel=1e-6, abs=1e-15)
    tau, vs = tau_at_rest(theta * a)
    np.testing.assert_allclose(inst.get("tau"), tau, rtol=1e-7, atol=1e-12 * np.linalg.norm(tau))
    assert inst.get("varsigma_norm") == pytest.approx(np.linalg.norm(vs), rel=1e-7)
    assert inst.get("W") == pytest.approx(vg + 0.5 * vs @ MM @ vs, rel=1e-7)


def test_spacecraft_on_sliding_surface(make):
    """Omega = R_e^T Omega_d - lambda x makes varsigma = 0, hence W = V_G."""
    x = np.array([0.4, -0.3, 0.9])
    Rd = expm_so3([0.5, 0.2, 0.1])
    Re = expm_so3(x)
    Od = np.array([0.01, -0.02, 0.015])
    Om = Re.T @ Od - LAM * x
    inst = sc_static(make, R=(Rd @ Re).ravel(), R_d=Rd.ravel(), Omega=Om, Omega_d=Od)
    assert inst.get("varsigma_norm") < 1e-12
    assert inst.get("W") == pytest.approx(inst.get("V_G"), rel=1e-12)


@pytest.mark.parametrize("axis,expected_axis", [
    ([0, 0, 1], [0, 0, 1]),
    ([0, 0, -1], [0, 0, 1]),                    # same matrix: convention picks +
    ([2, -6, 3], [-2, 6, -3]),                  # largest-magnitude component made positive
])
def test_spacecraft_at_theta_pi(make, axis, expected_axis):
    a = np.array(axis, float) / np.linalg.norm(axis)
    R = 2 * np.outer(a, a) - np.eye(3)          # rotation by pi, exactly symmetric
    assert np.allclose(R, expm_so3(np.pi * a))
    inst = sc_static(make, R=R.ravel())
    out = {n: inst.get(n) for n in ("tau", "V_G", "W", "attitude_error", "varsigma_norm")}
    assert all(np.all(np.isfinite(v)) for v in out.values())
    assert out["attitude_error"] == pytest.approx(np.pi, rel=1e-15)
    assert out["V_G"] == pytest.approx(2.0, rel=1e-15)
    e = np.array(expected_axis, float) / np.linalg.norm(expected_axis)
    tau, _ = tau_at_rest(np.pi * e)
    np.testing.assert_allclose(out["tau"], tau, rtol=1e-9)


def test_spacecraft_continuous_approaching_pi(make):
    """Just below pi (vee(R - R^T) != 0 picks the sign) the torque is close to
    the value at pi with the same axis, for an axis whose convention sign is +."""
    a = np.array([2.0, 6.0, -3.0]) / 7
    t_pi = sc_static(make, R=(2 * np.outer(a, a) - np.eye(3)).ravel()).get("tau")
    for eps in (1e-4, 1e-6):
        t_near = sc_static(make, R=expm_so3((np.pi - eps) * a).ravel()).get("tau")
        assert np.linalg.norm(t_near - t_pi) <= 10 * eps * np.linalg.norm(t_pi)
    tau, _ = tau_at_rest((np.pi - 1e-6) * a)
    np.testing.assert_allclose(sc_static(make, R=expm_so3((np.pi - 1e-6) * a).ravel()).get("tau"), tau, rtol=1e-6)


def test_spacecraft_closed_loop_lyapunov_identity(make):
    """Plant + controller with equal parameters: the closed loop gives
    dW/dt = -k_s varsigma' M varsigma - lambda theta sin(theta/2)
          = -2 k_s (W - V_G) - lambda theta sin(theta/2).
    Checked over short ZOH steps by the trapezoidal rule, and W must decrease."""
    plant = make("Spacecraft3RW")
    ref = make("AttitudeReference")
    ctl = make("SpacecraftSMC")
    q0 = np.array([np.cos(1.2), np.sin(1.2) * 0.6, np.sin(1.2) * 0.0, np.sin(1.2) * 0.8])  # 2.4 rad
    assert plant.init(q0=q0, Omega0=[0.01, -0.02, 0.005], phi_dot0=[20.0, -10.0, 5.0], h_int=2e-3,
                      tau_max=0.0, phi_dot_max=0.0) == 0
    assert ref.init(mode=2, amp=[0.3, 0.2, 0.4], freq=[0.1, 0.07, 0.05]) == 0
    assert ctl.init(**SC_PARAMS) == 0
    h, n = 0.01, 2000
    t = 0.0
    Ws, VGs, ths = [], [], []
    for k in range(n + 1):
        ctl.set(R=plant.get("R"), Omega=plant.get("Omega"), phi_dot=plant.get("phi_dot"),
                R_d=ref.get("R_d"), Omega_d=ref.get("Omega_d"), Omega_d_dot=ref.get("Omega_d_dot"))
        Ws.append(ctl.get("W")); VGs.append(ctl.get("V_G")); ths.append(ctl.get("attitude_error"))
        if k == n:
            break
        plant.set(tau=ctl.get("tau"))
        assert plant.step(t, h) == 0 and ref.step(t, h) == 0 and ctl.step(t, h) == 0
        t += h
    W, VG, th = map(np.array, (Ws, VGs, ths))
    rate = -2 * KS * (W - VG) - LAM * th * np.sin(th / 2)
    dW = np.diff(W)
    pred = h * 0.5 * (rate[1:] + rate[:-1])
    err = np.max(np.abs(dW - pred)) / np.max(np.abs(pred))
    assert err < 2e-2, err
    assert np.all(dW < 0)
    assert th[-1] < 0.5 * th[0]
    print(f"\nSMC Lyapunov identity: max |dW - predicted| / max|predicted| = {err:.2e}; "
          f"theta {th[0]:.3f} -> {th[-1]:.3f} rad in {n * h:.0f} s")


# ---------------------------------------------------------------- UnicycleSMC
MU, JR, JSIG, RHO, D = 3.0, 0.025, 6e-5, 0.05, 0.165
UL, UKS, KB, K1, K2 = 1.5, 2.2, 10.0, 0.01, 0.1
AM = np.array([[-RHO / 2, -RHO / 2], [0, 0], [-RHO / (2 * D), RHO / (2 * D)]])
ADAG = np.array([[-1 / RHO, 0, -D / RHO], [-1 / RHO, 0, D / RHO]])
MBAR = JSIG * np.eye(2) + AM.T @ np.diag([MU, MU, JR]) @ AM


def G(x, y, th):
    c, s = np.cos(th), np.sin(th)
    return np.array([[c, -s, x], [s, c, y], [0, 0, 1.0]])


def uni_static(make, **inputs):
    inst = make("UnicycleSMC", "ME")
    assert inst.init() == 0
    assert inst.set(**inputs) == 0
    return inst


def test_unicycle_at_vz_zero(make):
    """g = g_d: z = 0, beta = 0 (convention), Ad = identity, H = I:
    xi_e = xi - xi_d, xi_u = 0, xi_u_dot = (xi_e_x, 0, xi_e_w), dV = 0."""
    sd = np.array([3.0, 1.0])
    nud, omd, nudd, omdd = 0.2, 0.3, 0.01, -0.02
    inst = uni_static(make, x=0.4, y=-0.2, theta=0.7, x_d=0.4, y_d=-0.2, theta_d=0.7, sigma_dot=sd,
                      nu_d=nud, omega_d=omd, nu_d_dot=nudd, omega_d_dot=omdd)
    xi = -AM @ sd
    xid = np.array([nud, 0, omd])
    xie = xi - xid
    wbar = -ADAG @ (-xid)
    vs = sd + wbar
    wdot = -ADAG @ (UL * np.array([xie[0], 0, xie[2]]) - np.array([nudd, 0, omdd]))
    tau = -MBAR @ (wdot + UKS * vs)
    out = {n: inst.get(n) for n in ("tau", "V_G", "W", "varsigma_norm", "xi_e_norm", "pose_error_fro")}
    assert all(np.all(np.isfinite(v)) for v in out.values())
    np.testing.assert_allclose(out["tau"], tau, rtol=1e-12)
    assert out["V_G"] == 0.0 and out["pose_error_fro"] == 0.0
    assert out["xi_e_norm"] == pytest.approx(np.linalg.norm(xie), rel=1e-14)
    assert out["varsigma_norm"] == pytest.approx(np.linalg.norm(vs), rel=1e-14)
    assert out["W"] == pytest.approx(0.5 * vs @ MBAR @ vs, rel=1e-14)


@pytest.mark.parametrize("zy", [0.3, -0.3])
def test_unicycle_at_zx_zero(make, zy):
    """theta = theta_d, p - p_d = R(theta_d) (0, z_y): z = (0, z_y, 0), beta = -pi/2 sign(z_y)."""
    thd = 0.4
    dp = G(0, 0, thd)[:2, :2] @ np.array([0.0, zy])
    inst = uni_static(make, x=1 + dp[0], y=2 + dp[1], theta=thd, x_d=1, y_d=2, theta_d=thd)
    beta = -np.pi / 2 * np.sign(zy)
    assert inst.get("V_G") == pytest.approx(K1 / 2 * zy ** 2 + K2 / 2 * beta ** 2, rel=1e-12)
    assert np.all(np.isfinite(inst.get("tau")))
    assert inst.get("pose_error_fro") == pytest.approx(abs(zy), rel=1e-12)


def test_unicycle_potential_from_matrix_log(make):
    """V_G and pose_error_fro against the matrix logarithm of G_e = G_d^{-1} G
    (scipy.linalg.logm), including heading errors beyond pi (wrapping)."""
    rng = np.random.default_rng(3)
    for _ in range(12):
        x, y, xd, yd = rng.uniform(-1, 1, 4)
        th, thd = rng.uniform(-6, 6, 2)
        inst = uni_static(make, x=x, y=y, theta=th, x_d=xd, y_d=yd, theta_d=thd)
        Ge = np.linalg.solve(G(xd, yd, thd), G(x, y, th))
        Z = np.real(logm(Ge))
        z = np.array([Z[0, 2], Z[1, 2], Z[1, 0]])
        beta = -np.arctan(z[1] / z[0])
        assert inst.get("V_G") == pytest.approx(K1 / 2 * z @ z + K2 / 2 * beta ** 2, rel=1e-9)
        assert inst.get("pose_error_fro") == pytest.approx(np.linalg.norm(np.eye(3) - Ge), rel=1e-12)


def test_unicycle_error_twist_is_true_error_velocity(make):
    """Along an open-loop plant trajectory and the lemniscate, xi_e_norm equals
    |(G_e^{-1} dG_e/dt)^vee| with dG_e/dt from central finite differences."""
    plant = make("Unicycle")
    ref = make("Lemniscate")
    assert plant.init() == 0 and ref.init() == 0
    h = 1e-3
    prof = lambda t: {"tau": [0.002 + 0.001 * np.sin(t), 0.0015 * np.cos(0.7 * t)]}
    ts, P = run_cs(plant, h, 6000, prof, ["x", "y", "theta", "sigma_dot"])
    _, Rf = run_cs(ref, h, 6000, None, ["x_d", "y_d", "theta_d", "nu_d", "omega_d", "nu_d_dot", "omega_d_dot"])
    ctl = make("UnicycleSMC", "ME")
    assert ctl.init() == 0
    Ges = [np.linalg.solve(G(Rf["x_d"][k], Rf["y_d"][k], Rf["theta_d"][k]), G(P["x"][k], P["y"][k], P["theta"][k]))
           for k in range(len(ts))]
    for k in range(500, 6000, 500):
        ctl.set(x=P["x"][k], y=P["y"][k], theta=P["theta"][k], sigma_dot=P["sigma_dot"][k],
                **{n: Rf[n][k] for n in Rf})
        dG = (Ges[k + 1] - Ges[k - 1]) / (2 * h)
        X = np.linalg.solve(Ges[k], dG)
        xie = np.array([X[0, 2], X[1, 2], X[1, 0]])
        assert ctl.get("xi_e_norm") == pytest.approx(np.linalg.norm(xie), rel=1e-5, abs=1e-9)


def test_unicycle_closed_loop_tracks_lemniscate(make):
    plant = make("Unicycle")
    ref = make("Lemniscate")
    ctl = make("UnicycleSMC")
    assert plant.init() == 0 and ref.init() == 0 and ctl.init() == 0
    h, n = 0.01, 3000
    t = 0.0
    errs = []
    for k in range(n + 1):
        ctl.set(x=plant.get("x"), y=plant.get("y"), theta=plant.get("theta"), sigma_dot=plant.get("sigma_dot"),
                **{v: ref.get(v) for v in ("x_d", "y_d", "theta_d", "nu_d", "omega_d", "nu_d_dot", "omega_d_dot")})
        errs.append(ctl.get("pose_error_fro"))
        if k == n:
            break
        plant.set(tau=ctl.get("tau"))
        assert plant.step(t, h) == 0 and ref.step(t, h) == 0 and ctl.step(t, h) == 0
        t += h
    errs = np.array(errs)
    print(f"\nunicycle closed loop: pose_error_fro {errs[0]:.3f} -> {errs[-1]:.2e} in {n * h:.0f} s")
    assert np.all(np.isfinite(errs))
    assert errs[-1] < 0.05 * errs[0]


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_spacecraft_torque_saturation_both_sides(make, sign):
    """tau_max clips each component of the command to [-tau_max, tau_max] (issue 20: the negative side was untested):
    at rest with the attitude error ±x, the unclipped torque (tau_at_rest) has components of both signs beyond the
    limit and one inside it; the FMU's output is the componentwise clip."""
    x = sign * np.array([0.9, -0.6, 0.05])
    tau0, _ = tau_at_rest(x)
    tmax = 0.5 * np.sort(np.abs(tau0))[1]  # below the two larger |components|, above the smallest
    assert np.sum(np.abs(tau0) > tmax) == 2 and np.any(tau0 < -tmax) and np.any(tau0 > tmax)
    inst = make("SpacecraftSMC", "ME")
    assert inst.init(**dict(SC_PARAMS, tau_max=tmax)) == 0
    assert inst.set(R=expm_so3(x).ravel()) == 0
    tau = inst.get("tau")
    expected = np.clip(tau0, -tmax, tmax)
    big = np.abs(tau0) > tmax
    np.testing.assert_array_equal(tau[big], expected[big])  # exactly ±tau_max
    np.testing.assert_allclose(tau[~big], tau0[~big], rtol=1e-7)
