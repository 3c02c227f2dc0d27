"""The rotor's PD baseline (geosmc.systems.rotor.pd): from J θ̈ = −τ (hub and wheel equations of
L = ½Jθ̇² + ½J_s(θ̇ + φ̇)² with τ on φ), τ = −J(ω̇_d − K_d ė − K_p e) gives ë + K_d ė + K_p e = 0: the matched gains
put the poles of the linearized closed loop at −α, −β and the energy ½(K_p e² + ė²) decays as −K_d ė²."""
import numpy as np
import pytest

from geosmc.baselines.linear import jacobian
from geosmc.spec import load_spec
from geosmc.systems import kit


@pytest.mark.parametrize("alpha,beta", [(0.5, 1.2), (0.3, 0.3), (2.0, 0.7)])
def test_pd_poles_are_the_matched_rates(alpha, beta):
    from geosmc.systems.rotor.pd import RotorPD, RotorPDGains

    rotor = kit.get("rotor")
    plant = rotor.build(load_spec("rotor_slew")).plant
    law = RotorPD(plant, RotorPDGains.matched(alpha, beta))
    j = jacobian(law, nu=0.0)
    assert j["smooth"]
    assert np.allclose(np.sort(j["poles"].real), np.sort([-alpha, -beta]), atol=1e-5)
    assert np.allclose(j["poles"].imag, 0.0, atol=1e-3 * max(alpha, beta))


def test_compare_runs_the_pd_against_the_geometric_law():
    from geosmc.compare.run import compare

    rows = {r["controller"]: r for r in compare("rotor_slew", t_end=20.0)["rows"]}
    assert set(rows) == {"geometric_smc", "pd"}
    # the PD is matched to the geometric loop's local rates (the default SystemKit.compare_law): its slowest linear
    # rate is the geometric loop's — not λ = 0.5 1/s, which the geometric loop beats (its gradient term 𝕄♯Aᵀ dV
    # moves its poles to −0.680, −1.820 for λ = 0.5, k_s = 2)
    assert rows["pd"]["slowest_linear_rate_per_s"] == pytest.approx(rows["geometric_smc"]["slowest_linear_rate_per_s"],
                                                                    rel=1e-5)
    spec = load_spec("rotor_slew")
    assert rows["geometric_smc"]["slowest_linear_rate_per_s"] > spec["controller"]["lambda"] * 1.3
