"""Def. 3.1 properties measured by the checker, against analytic facts about each controller."""
import math

import numpy as np
import pytest

from geosmc.kinematic import SE2LogController, SO3LogController, check_properties
from geosmc.kinematic.se2_log import beta_of
from geosmc.lie import SE2, SO3


def test_so3_controller_satisfies_all_properties():
    rep = check_properties(SO3LogController(), n=800, seed=3)
    for k in ("i", "ii", "iii", "iv", "dV"):
        assert rep.properties[k]["holds"], rep.summary()
    # inf y over the samples approaches the analytic π/2 at ϑ → π from above
    assert math.pi / 2 - 1e-6 <= rep.properties["iv"]["worst"] < math.pi / 2 + 1e-3


def test_so3_V_and_y_closed_forms():
    kin = SO3LogController()
    rng = np.random.default_rng(0)
    for t in np.concatenate([[1e-7, 1e-4], np.linspace(0.01, math.pi - 1e-6, 50)]):
        n = rng.normal(size=3)
        R = SO3.exp(t * n / np.linalg.norm(n))
        assert abs(kin.V(R) - (2 - 2 * math.cos(t / 2))) < 1e-15 + 1e-12 * kin.V(R)
        # the trace form loses digits where 1 + tr R → 0: its rounding error is ≈ ε·3/(2√(1+tr R))
        cond = 1e-15 / math.sqrt(max(1 + np.trace(R), 1e-300))
        assert abs(kin.V(R) - kin.V_trace_form(R)) < 1e-12 + 4 * cond
        assert abs(kin.y(R) - t * math.sin(t / 2) / (4 * math.sin(t / 4) ** 2)) < 1e-6
    # dV equals ψ(R)(R − Rᵀ)^∨ away from the cut locus
    R = SO3.exp(np.array([0.3, -1.0, 0.5]))
    psi = 1 / (2 * math.sqrt(1 + np.trace(R)))
    assert np.allclose(kin.dV(R), psi * SO3.vee(R - R.T), rtol=1e-13)


def test_so3_dV_finite_on_singular_set():
    kin = SO3LogController()
    R = SO3.exp(np.array([0, math.pi, 0]))
    assert kin.in_singular_set(R)
    assert np.allclose(kin.dV(R), kin.xi_u(R) / math.pi)
    assert np.all(np.isfinite(kin.dV(R)))


def test_se2_property_ii_violated_by_exactly_2_kb_beta():
    """v_z(g⁻¹) = −v_z(g) ⇒ β(g⁻¹) = β(g) (β even): ξ_u(g⁻¹) + ξ_u(g) = (0, 0, 2 k_b β(g)) (the paper's notes, shared/paper/NOTES.md)."""
    kin = SE2LogController(k_b=10.0)
    rep = check_properties(kin, n=800, seed=5)
    assert not rep.properties["ii"]["holds"]
    rng = np.random.default_rng(2)
    for _ in range(200):
        g = SE2.from_pose(*rng.uniform(-2, 2, 2), rng.uniform(-3, 3))
        z = SE2.log(g)
        s = kin.xi_u(SE2.inverse(g)) + kin.xi_u(g)
        assert np.allclose(s, [0, 0, 2 * kin.k_b * beta_of(z[:2])], atol=1e-12)


def test_se2_xi_u_has_no_limit_at_identity():
    """Along z = ε(1, 1, 0)/√2, ξ_u → (0, 0, −k_b π/4) as ε → 0 (the paper's notes), while ξ_u(e) = 0 by convention."""
    kin = SE2LogController(k_b=10.0)
    for eps in (1e-3, 1e-6, 1e-9):
        g = SE2.exp(eps * np.array([1, 1, 0]) / math.sqrt(2))
        assert np.allclose(kin.xi_u(g), [eps / math.sqrt(2), 0, -10 * math.pi / 4], atol=1e-9)
    assert np.all(kin.xi_u(SE2.identity()) == 0)
    rep = check_properties(kin, n=100)
    assert "no limit at e" in rep.properties["i"]["detail"]


def test_se2_descent_and_dV_measured():
    rep = check_properties(SE2LogController(), n=800, seed=7)
    assert rep.properties["dV"]["holds"], rep.summary()
    assert rep.properties["iii"]["holds"], rep.summary()


@pytest.mark.parametrize("kin", [SO3LogController(), SE2LogController()])
def test_xi_u_rate_matches_finite_difference(kin):
    G = kin.group
    rng = np.random.default_rng(4)
    for _ in range(50):
        g = G.exp(rng.uniform(-1.5, 1.5, 3))
        xi = rng.normal(size=3)
        h = 1e-6
        fd = (kin.xi_u(g @ G.exp(h * xi)) - kin.xi_u(g @ G.exp(-h * xi))) / (2 * h)
        assert np.allclose(kin.xi_u_rate(g, xi), fd, atol=1e-6, rtol=1e-6)
