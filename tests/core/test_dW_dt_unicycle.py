"""The law's dW_dt_theory diagnostic for the nonholonomic loop (Thm 4.2), whose cross term
⟨dV, ξ_d − Ad_{g_e⁻¹}ξ_d⟩ vanishes only in the unconstrained case: checked against a central difference of W along an
accurate trajectory (an independent derivation), for the paper's and the smooth SE(2) controller. docs/errata.md item 11
("Where the paper is wrong") rests on this diagnostic."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from geosmc.control import SlidingModeGains, SlidingModeTracking
from geosmc.kinematic import SE2LogController, SE2SmoothController
from geosmc.lie import SE2
from geosmc.references import Lemniscate
from geosmc.simulate.simulator import ClosedLoop, InitialState
from geosmc.systems import Unicycle


@pytest.mark.parametrize("kin,t_end", [(SE2SmoothController(), 20.0), (SE2LogController(), 4.0)])
def test_dW_dt_theory_matches_finite_difference_of_W(kin, t_end):
    law = SlidingModeTracking(Unicycle(), kin, SlidingModeGains(1.5, 2.2))
    cl = ClosedLoop(law, Lemniscate())
    y0 = cl.pack(InitialState(SE2.from_pose(-1.0, -1.0, -math.pi / 4), np.zeros(2), np.zeros(2), np.zeros(0)))
    sol = solve_ivp(cl.rhs, (0, t_end), y0, method="DOP853", rtol=1e-12, atol=1e-13, dense_output=True)
    d = lambda s: cl.control(s, sol.sol(s))[1]
    n_cross, worst, h = 0, 0.0, 1e-5
    for t in np.linspace(0.2, t_end - 0.2, 25):
        dt = d(t)
        z = SE2.log(dt["g_e"])
        if abs(z[0]) < 1e-3:  # the paper's β jumps where z_x changes sign: W has no derivative there
            continue
        fd = (d(t + h)["W"] - d(t - h)["W"]) / (2 * h)
        th = dt["dW_dt_theory"]
        cross = float(dt["dV"] @ (np.asarray(Lemniscate()(t).xi_d) - SE2.adjoint(SE2.inverse(dt["g_e"]))
                                 @ np.asarray(Lemniscate()(t).xi_d)))
        if abs(cross) > 1e-2 * abs(th):
            n_cross += 1
            # the diagnostic with the cross term's sign flipped would be off by 2|cross|
            assert abs(fd - (th - 2 * cross)) > 100 * abs(fd - th)
        worst = max(worst, abs(fd - th) / max(abs(th), 1e-12))
    assert worst < 1e-5
    assert n_cross >= 5  # the cross term matters at enough samples for the check to pin its sign
