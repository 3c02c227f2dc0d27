"""compare's rate rule for the quaternion SMC (geosmc.systems.spacecraft.gain_rule): k = 2α, so that on the sliding surface
s = δω + k sign(δq₀) δq₁:₃ = 0 the attitude error decays at the design rate α; G/ε = β inside the boundary layer;
G = τ_max / (2 λ_max(J)) with a torque limit, ε = 0.01 rad/s without one (issue 20: k = 2α was untested)."""
import numpy as np
import pytest

from geosmc.systems.spacecraft.gain_rule import quaternion_smc_gains

J = np.diag([900.0, 800.0, 600.0])


def _decay_rate_on_the_surface(k: float) -> float:
    """The measured rate of |δq₁:₃| under the quaternion kinematics δq̇ = ½ δq ⊗ (0, δω) with δω = −k sign(δq₀) δq₁:₃
    (the sliding surface), from a small error: fixed-step RK4, fit of log |δq₁:₃| over t ∈ [1, 5] s."""
    def f(q):
        w = -k * np.sign(q[0]) * q[1:]
        return np.concatenate([[-0.5 * q[1:] @ w], 0.5 * (q[0] * w + np.cross(q[1:], w))])

    v = 1e-4 * np.array([1.0, 2.0, -2.0]) / 3.0
    q = np.concatenate([[np.sqrt(1 - v @ v)], v])
    h, ts, logs = 1e-3, [], []
    for i in range(5001):
        if i % 100 == 0 and i >= 1000:
            ts.append(i * h)
            logs.append(np.log(np.linalg.norm(q[1:])))
        a = f(q)
        b = f(q + 0.5 * h * a)
        c = f(q + 0.5 * h * b)
        d = f(q + h * c)
        q = q + h / 6 * (a + 2 * b + 2 * c + d)
    return -np.polyfit(ts, logs, 1)[0]


@pytest.mark.parametrize("alpha", [0.05, 0.3, 1.0])
def test_k_is_twice_the_design_rate(alpha):
    g = quaternion_smc_gains(J, alpha, beta=0.5)
    assert g.k == pytest.approx(2 * alpha, rel=1e-15)
    assert _decay_rate_on_the_surface(g.k) == pytest.approx(alpha, rel=1e-6)


@pytest.mark.parametrize("tau_max", [0.0, 0.2])
def test_boundary_layer_rate_and_switching_gain(tau_max):
    beta = 0.7
    g = quaternion_smc_gains(J, 0.1, beta, tau_max)
    assert g.G / g.epsilon == pytest.approx(beta, rel=1e-12)  # ṡ = −(G/ε) s inside the layer
    if tau_max:
        assert g.G == pytest.approx(tau_max / (2 * 900.0), rel=1e-12)
    else:
        assert g.epsilon == 0.01
