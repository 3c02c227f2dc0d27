"""The campaign's convergence criterion (issue 20): a run converged when its FINAL ‖I − g_e‖_F is below
campaign.converged_tol (docs/campaigns.md; geosmc.spec.campaign) — not its minimum over the run, and the tolerance
as given, not a looser one."""
import numpy as np
import pytest

from geosmc.campaign.running import metrics
from geosmc.simulate import SimulationResult

TOL = 1e-3


def _run(err):
    n = len(err)
    t = np.linspace(0.0, 10.0, n)
    z = np.zeros(n)
    series = {"pose_error_fro": np.asarray(err, float), "xi_e_norm": z, "tau": np.zeros((n, 2)),
              "sigma_dot": np.zeros((n, 2)), "x": z, "y": z, "x_d": z, "y_d": z}
    return SimulationResult(t=t, series=series)


DATA = {"plant": {"tau_max": 0.0}, "campaign": {"converged_tol": TOL}}


@pytest.mark.parametrize("err,converged", [
    ([1.0, 0.5, 1e-2, 0.9 * TOL], True),              # ends below the tolerance
    ([1.0, 1e-9, 1e-9, 2.0 * TOL], False),            # below it during the run, not at its end: not converged
    ([1.0, 0.1, 1e-2, 5.0 * TOL], False),             # within 10× the tolerance at the end: not converged
    ([1.0, 0.1, 1e-2, TOL], False),                   # at the tolerance: "below" is strict
])
def test_converged_is_the_final_error_below_the_tolerance(err, converged):
    m = metrics("unicycle", DATA, _run(err))
    assert m["converged"] is converged
    assert m["final_pose_error"] == err[-1]
