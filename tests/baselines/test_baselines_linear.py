"""Linearization at the identity (python-control, the law as coded) vs the closed-form poles of each closed loop."""
import numpy as np
import pytest

from geosmc.baselines.linear import jacobian
from geosmc.control import SlidingModeGains, SlidingModeTracking
from geosmc.kinematic import SE2LogController, SO3LogController
from geosmc.systems import Spacecraft, Unicycle
from geosmc.systems.spacecraft import gain_rule as sc_rule
from geosmc.systems.spacecraft.mrp_feedback import MRPFeedback
from geosmc.systems.spacecraft.quaternion_smc import QuaternionSlidingMode, QuaternionSMCGains
from geosmc.systems.unicycle import gain_rule as uni_rule
from geosmc.systems.unicycle.kanayama import KanayamaGains, KanayamaTracking
from geosmc.systems.unicycle.samson import SamsonGains, SamsonTracking


def _same(poles, expected, tol):
    a = np.sort_complex(np.asarray(poles, complex))
    b = np.sort_complex(np.asarray(expected, complex))
    assert np.max(np.abs(a - b)) < tol, (a, b)


def test_mrp_poles_from_the_rule():
    """K = 4αβJ_max, P = αJ + βJ_max I ⇒ (s + α)(J s + βJ_max): for J = diag(900, 800, 600), α = 0.01, β = 0.02
    the poles are −0.01 (×3), −0.02, −0.0225, −0.03."""
    sc = Spacecraft()
    law = MRPFeedback(sc, sc_rule.mrp_gains(sc.J, 0.01, 0.02))
    _same(jacobian(law)["poles"], [-0.01] * 3 + [-0.02, -0.0225, -0.03], 1e-9)


def test_quaternion_smc_poles():
    """Inside the boundary layer: ẋ = s − (k/2)x, ṡ = −(G/ε)s ⇒ −k/2 (×3), −G/ε (×3)."""
    law = QuaternionSlidingMode(Spacecraft(), QuaternionSMCGains(k=0.03, G=1e-4, epsilon=5e-3))
    _same(jacobian(law)["poles"], [-0.015] * 3 + [-0.02] * 3, 1e-9)


def test_geometric_spacecraft_poles_match_the_analysis_model():
    """The shared linearizer on the geometric law vs the analysis package's hand-derived Jacobian (other coordinates:
    (x, ς) there, (x, δω) here — the poles must agree)."""
    from geosmc.analysis.models import SpacecraftErrorModel

    sc = Spacecraft()
    law = SlidingModeTracking(sc, SO3LogController(), SlidingModeGains(0.01, 0.02))
    Acl, _ = SpacecraftErrorModel(sc, 0.01, 0.02).analytic_jacobian()
    _same(jacobian(law)["poles"], np.linalg.eigvals(Acl), 1e-9)


@pytest.mark.parametrize("nu", [0.1, 0.5])
def test_kanayama_poles_without_coupling(nu):
    """c_V = 0, straight line at speed ν: x_e: −K_x; (y_e, θ_e): s² + νK_θ s + ν²K_y; inner loop −k_s (×2).
    K_x = 1, K_y = 4, K_θ = 2, ν = 0.5: s² + s + 1 → −½ ± j√3/2."""
    law = KanayamaTracking(Unicycle(), KanayamaGains(K_x=1.0, K_y=4.0, K_theta=2.0, k_s_inner=3.0, c_V=0.0))
    quad = np.roots([1.0, nu * 2.0, nu * nu * 4.0])
    _same(jacobian(law, nu=nu)["poles"], [-1.0, *quad, -3.0, -3.0], 1e-6)
    if nu == 0.5:
        _same(quad, [-0.5 + 0.5j * np.sqrt(3), -0.5 - 0.5j * np.sqrt(3)], 1e-12)


def test_samson_poles_without_coupling():
    """c_V = 0, ζ = 1, b = 225, ν = 0.1 (ω_d = 0): a = √b ν = 1.5 ⇒ −2ζa = −3, −a (×2), inner −k_s (×2)."""
    law = SamsonTracking(Unicycle(), SamsonGains(zeta=1.0, b=225.0, k_s_inner=2.2, c_V=0.0))
    _same(jacobian(law, nu=0.1)["poles"], [-3.0, -1.5, -1.5, -2.2, -2.2], 2e-3)  # double root: √(fd error)


def test_unicycle_rule_puts_the_slowest_kinematic_pole_at_alpha():
    nu = 0.1
    for law in (KanayamaTracking(Unicycle(), uni_rule.kanayama_gains(1.5, 2.2, nu, c_V=0.0)),
                SamsonTracking(Unicycle(), uni_rule.samson_gains(1.5, 2.2, nu, c_V=0.0))):
        assert jacobian(law, nu=nu)["rate"] == pytest.approx(1.5, rel=2e-3)


def test_geometric_unicycle_has_no_jacobian():
    law = SlidingModeTracking(Unicycle(), SE2LogController(), SlidingModeGains(1.5, 2.2))
    j = jacobian(law, nu=0.1)
    assert not j["smooth"] and np.isnan(j["rate"])
