"""Group axioms and maps of SO(3) and SE(2): near the identity (1e-7), uniformly, near the cut locus θ = π."""
import math

import numpy as np
from hypothesis import given, settings, strategies as st

from geosmc.lie import SE2, SO3
from geosmc.lie.se2 import wrap_angle

unit3 = st.tuples(*[st.floats(-1, 1)] * 3).map(np.array).filter(lambda v: np.linalg.norm(v) > 1e-3).map(
    lambda v: v / np.linalg.norm(v))
angle_near_id = st.floats(1e-9, 1e-7)
angle_uniform = st.floats(0.0, math.pi - 1e-3)
angle_near_pi = st.floats(math.pi - 1e-6, math.pi - 1e-12)
so3_angle = st.one_of(angle_near_id, angle_uniform, angle_near_pi)
SETTINGS = settings(max_examples=150, deadline=None)


def rel(a, b):
    return np.linalg.norm(np.asarray(a) - np.asarray(b)) / max(np.linalg.norm(b), 1e-300)


@SETTINGS
@given(unit3, so3_angle)
def test_so3_log_exp(n, t):
    w = t * n
    R = SO3.exp(w)
    assert np.max(np.abs(R.T @ R - np.eye(3))) < 1e-15 * 10
    assert rel(SO3.log(R), w) < (1e-9 if math.pi - t < 1e-5 else 1e-12)


@SETTINGS
@given(unit3, so3_angle)
def test_so3_exp_log(n, t):
    R = SO3.exp(t * n)
    assert np.max(np.abs(SO3.exp(SO3.log(R)) - R)) < 1e-14


@SETTINGS
@given(unit3, so3_angle, unit3, st.floats(0, 3))
def test_so3_adjoint(n, t, m, s):
    g, xi = SO3.exp(t * n), s * m
    assert np.max(np.abs(g @ SO3.exp(xi) @ g.T - SO3.exp(SO3.adjoint(g) @ xi))) < 1e-13


def _fd_right(log, exp, mul, g, h=1e-6):
    return np.column_stack([(log(mul(g, exp(h * e))) - log(mul(g, exp(-h * e)))) / (2 * h) for e in np.eye(3)])


@SETTINGS
@given(unit3, st.one_of(st.floats(1e-7, 1e-5), st.floats(1e-5, math.pi - 0.1)))
def test_so3_jacobians_fd(n, t):
    w = t * n
    h = 1e-6
    Jr_fd = np.column_stack([SO3.log(SO3.exp(w).T @ SO3.exp(w + h * e)) / h for e in np.eye(3)])
    Jl_fd = np.column_stack([SO3.log(SO3.exp(w + h * e) @ SO3.exp(w).T) / h for e in np.eye(3)])
    assert np.max(np.abs(SO3.right_jacobian(w) - Jr_fd)) < 1e-5
    assert np.max(np.abs(SO3.left_jacobian(w) - Jl_fd)) < 1e-5
    Jri = _fd_right(SO3.log, SO3.exp, np.matmul, SO3.exp(w))
    assert np.max(np.abs(SO3.right_jacobian_inv(w) - Jri)) < 1e-6
    assert np.max(np.abs(SO3.right_jacobian_inv(w) @ SO3.right_jacobian(w) - np.eye(3))) < 1e-12
    assert np.max(np.abs(SO3.left_jacobian_inv(w) @ SO3.left_jacobian(w) - np.eye(3))) < 1e-12


def test_so3_log_on_cut_locus_convention():
    for n in np.eye(3):
        x = SO3.log(SO3.exp(math.pi * n))
        assert abs(np.linalg.norm(x) - math.pi) < 1e-12 and np.max(x) > 0
        assert np.max(np.abs(SO3.exp(x) - SO3.exp(math.pi * n))) < 1e-12


def test_quaternion_roundtrip():
    rng = np.random.default_rng(1)
    for _ in range(100):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        q *= np.sign(q[0])
        assert np.max(np.abs(SO3.to_quaternion(SO3.from_quaternion(q)) - q)) < 1e-14


se2_theta = st.one_of(st.floats(-1e-7, 1e-7), st.floats(-math.pi + 1e-3, math.pi - 1e-3),
                      st.floats(math.pi - 1e-6, math.pi - 1e-12))
se2_alg = st.tuples(st.floats(-3, 3), st.floats(-3, 3), se2_theta).map(np.array)


@SETTINGS
@given(se2_alg)
def test_se2_log_exp(z):
    assert rel(SE2.log(SE2.exp(z)), z) < 1e-11


@SETTINGS
@given(st.floats(-5, 5), st.floats(-5, 5), st.floats(-math.pi + 1e-9, math.pi))
def test_se2_exp_log(x, y, th):
    g = SE2.from_pose(x, y, th)
    assert np.max(np.abs(SE2.exp(SE2.log(g)) - g)) < 1e-12


@SETTINGS
@given(se2_alg, se2_alg)
def test_se2_adjoint(z, xi):
    g = SE2.exp(z)
    assert np.max(np.abs(g @ SE2.exp(xi) @ SE2.inverse(g) - SE2.exp(SE2.adjoint(g) @ xi))) < 1e-12


@SETTINGS
@given(se2_alg, se2_alg)
def test_se2_ad_is_bracket(a, b):
    A, B = SE2.hat(a), SE2.hat(b)
    assert np.max(np.abs(SE2.hat(SE2.ad(a) @ b) - (A @ B - B @ A))) < 1e-12


def test_se2_E_inverse_and_identity_of_paper():
    """E⁻¹ inverts E; E⁻¹(−θ)Rᵀ(θ) = E⁻¹(θ)ᵀ... the paper's identity E⁻¹(−θ)Rᵀ(θ) = E⁻¹(θ) (Appendix B)."""
    from geosmc.lie.se2 import rot2

    for th in np.linspace(-math.pi + 1e-3, math.pi - 1e-3, 41):
        assert np.max(np.abs(SE2.E_inv(th) @ SE2.E(th) - np.eye(2))) < 1e-13
        assert np.max(np.abs(SE2.E_inv(-th) @ rot2(th).T - SE2.E_inv(th))) < 1e-13


@SETTINGS
@given(st.tuples(st.floats(-2, 2), st.floats(-2, 2), st.one_of(st.floats(-1e-7, 1e-7),
                                                                st.floats(-math.pi + 0.05, math.pi - 0.05))).map(np.array))
def test_se2_H_is_derivative_of_log(z):
    """ż = H(z) ξ for ġ = g ξ: central finite differences of log along right translations."""
    g = SE2.exp(z)
    Hfd = _fd_right(SE2.log, SE2.exp, np.matmul, g)
    assert np.max(np.abs(SE2.H(z) - Hfd)) < 1e-6


def test_wrap_angle():
    assert wrap_angle(math.pi) == math.pi and wrap_angle(-math.pi) == math.pi
    assert abs(wrap_angle(3 * math.pi / 2) + math.pi / 2) < 1e-15
