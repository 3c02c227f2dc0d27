"""Campaigns with the integral geometric SMC (issue 18, docs/integral_smc.md §6): the almost-global campaign with
controller.kind = integral_smc converges on every sample of a small draw (the full 2000-sample count is in the note),
runs the SpacecraftISMC FMU (not SpacecraftSMC), and `--controllers …,integral_smc` rows equal the same runs done by
geosmc compare's FMU backend (its own wiring and gains; nominal plant)."""
import math

import numpy as np

from geosmc.campaign import controllers as ctl
from geosmc.campaign.running import run_sample
from geosmc.campaign.sampling import sample
from geosmc.compare.fmu_backend import run_fmu
from geosmc.compare.scenario import build_scenario, make_controllers
from geosmc.lie import SO3
from geosmc.spec import load_spec

N = 6
SEED = 0


def test_almost_global_campaign_with_integral_smc_converges_on_every_sample(fmu_dir):
    spec = load_spec("spacecraft_almost_global", ["controller.kind=integral_smc"])
    geo = load_spec("spacecraft_almost_global")
    rows, angles = [], []
    for i in range(N):
        s = sample(spec.data, SEED, i)
        rows.append(run_sample(spec.data, s, str(fmu_dir)))
        angles.append(SO3.angle(SO3.from_quaternion(s.data["initial"]["q0"])))
    assert not any(r["failed"] for r in rows), [r["failure"] for r in rows]
    assert all(r["converged"] for r in rows), [r["final_pose_error"] for r in rows]
    assert max(angles) > 2.5  # the draw includes attitudes near the singular set (θ near π)
    # the integral law ran, not the geometric one: the same sample with geometric_smc ends elsewhere
    g = run_sample(geo.data, sample(geo.data, SEED, 0), str(fmu_dir))
    assert g["converged"] and g["final_pose_error"] != rows[0]["final_pose_error"]


def test_controllers_integral_smc_rows_equal_compare_runs(fmu_dir):
    spec = load_spec("spacecraft_almost_global", ["run.t_end=300.0"])
    names = ctl.resolve("spacecraft", "geometric_smc,integral_smc")
    assert names == ["geometric_smc", "integral_smc"]
    for i in range(2):
        s = sample(spec.data, SEED, i)
        row = ctl.run_controller(spec.data, s, str(fmu_dir), "integral_smc")
        assert row["controller"] == "integral_smc" and not row["failed"], row["failure"]
        sc = build_scenario(s.data)
        law = make_controllers(sc, ["integral_smc"])["integral_smc"]
        f = run_fmu(sc, law, sc.t_end, fmu_dir)
        assert f["controller_fmu"] == "SpacecraftISMC"
        # the same FMUs and parameters: compare's per-step torques give the row's peak bitwise (compare records
        # t_0 … t_{n−1}; the last command, at t_n, is below the peak here)
        assert math.isfinite(row["final_pose_error"])
        assert row["peak_tau"] == float(np.max(np.linalg.norm(f["tau"], axis=1)))
