"""The co-simulation master itself: ordering, naming, errors, cleanup."""
import numpy as np
import pytest

from geosmc.cosim import master as M
from geosmc.cosim.master import CoSimulation, FMUError, FMUInstance, group_series
from geosmc.cosim.scenarios import unicycle_fmu


@pytest.fixture
def closes(monkeypatch):
    """Count FMUInstance.close calls that actually free an instance."""
    freed = []
    orig = M.FMUInstance.close

    def close(self):
        if self.fmu is not None:
            freed.append(self.name)
        orig(self)

    monkeypatch.setattr(M.FMUInstance, "close", close)
    return freed


def uni_loop(fmu_dir, **params):
    fmus = {n: str(fmu_dir / f"{n}.fmu") for n in ("Lemniscate", "UnicycleSMC", "Unicycle")}
    conns = [(f"Lemniscate.{v}", f"UnicycleSMC.{v}")
             for v in ("x_d", "y_d", "theta_d", "nu_d", "omega_d", "nu_d_dot", "omega_d_dot")]
    conns += [(f"Unicycle.{v}", f"UnicycleSMC.{v}") for v in ("x", "y", "theta", "sigma_dot")]
    conns += [("UnicycleSMC.tau", "Unicycle.tau")]
    return CoSimulation(fmus, conns, params)


def test_feedthrough_classification(fmu_dir):
    kinds = {}
    for n in ("Lemniscate", "UnicycleSMC", "Unicycle", "Spacecraft3RW", "SpacecraftSMC", "AttitudeReference"):
        inst = FMUInstance(n, fmu_dir / f"{n}.fmu")
        try:
            kinds[n] = inst.feedthrough
        finally:
            inst.close()
    assert kinds == {"Lemniscate": True, "UnicycleSMC": True, "Unicycle": False, "Spacecraft3RW": False,
                     "SpacecraftSMC": True, "AttitudeReference": True}


def test_order_and_initial_outputs(fmu_dir, closes):
    res = uni_loop(fmu_dir).run(0.01, 1e-3)
    assert res.meta["order"] == ["Unicycle", "Lemniscate", "UnicycleSMC"]
    assert sorted(closes) == ["Lemniscate", "Unicycle", "UnicycleSMC"]
    # at t = 0 the controller already sees the plant's initial state and the reference at 0 (no delay):
    # its pose error is that of (−1, −1, −π/4) against the lemniscate's start, not of the default inputs (0, 0, 0)
    assert res.series["UnicycleSMC.pose_error_fro"][0] == pytest.approx(3.3269245745502243, rel=1e-12)
    assert res.series["Unicycle.x"][0] == -1.0
    # and τ(0) was applied over the first step: σ̇ grows from 0
    assert res.series["Unicycle.sigma_dot[1]"][1] != 0.0
    assert len(res.t) == 11 and res.t[-1] == pytest.approx(0.01)


def test_group_series():
    g = group_series({"R[1,1]": np.ones(3), "R[1,2]": np.zeros(3), "x": np.arange(3.0)})
    assert g["R"].shape == (3, 2) and g["x"].shape == (3,)


def test_bad_names(fmu_dir, closes):
    sim = uni_loop(fmu_dir)
    sim.connections = sim.connections + [("Unicycle.nope", "UnicycleSMC.x")]
    with pytest.raises(KeyError, match="nope"):
        sim.run(0.01, 1e-3)
    assert len(closes) == 3  # everything freed although the run never started
    with pytest.raises(KeyError):
        uni_loop(fmu_dir, **{"Nobody.k": 1.0}).run(0.01, 1e-3)
    with pytest.raises(ValueError, match="multiple"):
        uni_loop(fmu_dir).run(0.0105, 1e-3)


def test_double_connection_rejected(fmu_dir):
    sim = uni_loop(fmu_dir)
    sim.connections = sim.connections + [("Lemniscate.x_d", "UnicycleSMC.x")]
    with pytest.raises(ValueError, match="connected twice"):
        sim.run(0.01, 1e-3)


def test_invalid_parameter_reports_and_frees(fmu_dir, closes):
    with pytest.raises(FMUError, match="k_b|lambda|must be"):
        uni_loop(fmu_dir, **{"UnicycleSMC.lambda": -1.0}).run(0.01, 1e-3)
    assert sorted(closes) == ["Lemniscate", "Unicycle", "UnicycleSMC"]


def test_error_during_run_frees(fmu_dir, closes):
    # an absurd reaching gain at a coarse step blows the loop up within a few steps: the FMUs refuse the
    # non-finite values, the master raises, and every instance is still terminated and freed
    with pytest.raises(FMUError):
        uni_loop(fmu_dir, **{"UnicycleSMC.k_s": 1e6, "Unicycle.h_int": 0.1}).run(50.0, 0.1)
    assert sorted(closes) == ["Lemniscate", "Unicycle", "UnicycleSMC"]


def test_thinning_and_meta(fmu_dir):
    r = unicycle_fmu(t_end=2.0, h=1e-2, fmu_dir=fmu_dir, n_out=21)
    assert len(r.t) == 21 and np.allclose(np.diff(r.t), 0.1)
    assert r.meta["backend"] == "fmu" and r.meta["communication_step"] == 1e-2
    assert r.meta["wall_time_s"] > 0 and r.meta["real_time_factor"] > 1
    assert set(r.meta["fmus"]) == {"Lemniscate", "UnicycleSMC", "Unicycle"}
