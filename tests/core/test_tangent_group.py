"""Lemma 3.1: TG's axioms, G_SL's closure and forward invariance, for SO(3) and SE(2) — as measured."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from geosmc.kinematic import SE2LogController, SO3LogController
from geosmc.lie import SE2, SO3
from geosmc.sliding import TangentGroup

CASES = [("SO3", SO3LogController(), SO3), ("SE2", SE2LogController(), SE2)]


def _random(G, rng):
    return G.exp(rng.uniform(-2, 2, 3)), rng.normal(size=3)


def _close(a, b, tol=1e-10):
    return np.max(np.abs(a[0] - b[0])) < tol and np.max(np.abs(a[1] - b[1])) < tol


@pytest.mark.parametrize("name,kin,G", CASES)
def test_group_axioms(name, kin, G):
    T = TangentGroup(kin, 0.7)
    rng = np.random.default_rng(0)
    for _ in range(200):
        a, b, c = (_random(G, rng) for _ in range(3))
        assert _close(T.multiply(T.multiply(a, b), c), T.multiply(a, T.multiply(b, c)), 1e-9)
        assert _close(T.multiply(T.identity(), a), a) and _close(T.multiply(a, T.identity()), a)


def test_inverse_axiom_so3():
    T = TangentGroup(SO3LogController(), 0.7)
    rng = np.random.default_rng(0)
    for _ in range(200):
        a = _random(SO3, rng)
        assert _close(T.multiply(a, T.inverse(a)), T.identity(), 1e-9)
        assert _close(T.multiply(T.inverse(a), a), T.identity(), 1e-9)


def test_inverse_axiom_se2_broken_by_discontinuity_at_e():
    """In floating point g g⁻¹ is e only to ~1e-16, and ξ_u jumps there: the residual of σ σ⁻¹ = (e, 0) is exactly
    λ k_b |β(v_z(g g⁻¹))| (up to O(1) of k_b π/2 λ), not round-off. With an exact identity it vanishes."""
    kin = SE2LogController()
    T = TangentGroup(kin, 0.7)
    rng = np.random.default_rng(0)
    worst = 0.0
    for _ in range(200):
        a = _random(SE2, rng)
        prod = T.multiply(a, T.inverse(a))
        expected = 0.7 * kin.k_b * abs(kin.beta(prod[0]))
        assert np.max(np.abs(prod[0] - np.eye(3))) < 1e-12
        assert abs(np.linalg.norm(prod[1]) - expected) < 1e-9
        worst = max(worst, np.linalg.norm(prod[1]))
        # same algebra with the exact identity: g₁g₂ replaced by e
        gi = SE2.inverse(a[0])
        x = a[1] + T.inverse(a)[1] + 0.7 * (kin.xi_u(a[0]) + kin.xi_u(gi) - kin.xi_u(np.eye(3)))
        assert np.max(np.abs(x)) < 1e-9
    assert worst > 1.0  # the discontinuity is hit in practice


@pytest.mark.parametrize("name,kin,G", CASES)
def test_sliding_subgroup_closure(name, kin, G):
    """Closure of G_SL under * and the true inverse holds for both groups (it needs only ξ_u(e) = 0)."""
    T = TangentGroup(kin, 0.7)
    rng = np.random.default_rng(1)
    worst = 0.0
    for _ in range(300):
        a = T.sliding_element(G.exp(rng.uniform(-2, 2, 3)))
        b = T.sliding_element(G.exp(rng.uniform(-2, 2, 3)))
        worst = max(worst, T.distance_to_sliding(T.multiply(a, b)), T.distance_to_sliding(T.inverse(a)))
    assert worst < 1e-9


def test_naive_inverse_needs_property_ii():
    """(g⁻¹, −ξ) is the inverse for SO(3) (ξ_u odd) but leaves G_SL for SE(2) by λ·2k_bβ."""
    rng = np.random.default_rng(2)
    Tso = TangentGroup(SO3LogController(), 0.7)
    kin = SE2LogController()
    Tse = TangentGroup(kin, 0.7)
    for _ in range(100):
        a = Tso.sliding_element(SO3.exp(rng.uniform(-1.5, 1.5, 3)))
        assert Tso.distance_to_sliding(Tso.naive_inverse(a)) < 1e-12
    worst = 0.0
    for _ in range(100):
        g = SE2.exp(rng.uniform(-2, 2, 3))
        d = Tse.distance_to_sliding(Tse.naive_inverse(Tse.sliding_element(g)))
        assert abs(d - 0.7 * 2 * kin.k_b * abs(kin.beta(g))) < 1e-9
        worst = max(worst, d)
    assert worst > 1.0


@pytest.mark.parametrize("name,kin,G", CASES)
def test_forward_invariance_under_kinematic_flow(name, kin, G):
    """The flow ġ = gξ, ξ̇ = −λ Dξ_u(g)·ξ is tangent to G_SL: started on G_SL it stays there (to solver tolerance),
    and g → e along it (Lemma 3.1 (iii)-(iv))."""
    lam = 0.8
    T = TangentGroup(kin, lam)
    g0 = G.exp(np.array([0.4, -0.3, 1.0]))
    x0 = -lam * kin.xi_u(g0)

    def rhs(t, y):
        g = y[:9].reshape(3, 3)
        xi = y[9:]
        return np.concatenate([(g @ G.hat(xi)).ravel(), -lam * kin.xi_u_rate(g, xi)])

    sol = solve_ivp(rhs, (0, 6), np.concatenate([g0.ravel(), x0]), method="DOP853", rtol=1e-11, atol=1e-13,
                    t_eval=np.linspace(0, 6, 61))
    dist = [T.distance_to_sliding((y[:9].reshape(3, 3), y[9:])) for y in sol.y.T]
    assert max(dist) < 1e-6
    V = [kin.V(y[:9].reshape(3, 3)) for y in sol.y.T]
    assert V[-1] < 1e-2 * V[0]
