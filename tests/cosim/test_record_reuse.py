"""``CoSimulation.reuse_records`` (what campaign workers use): every run records into the same buffers, grown when a
run needs more rows, and each result equals a fresh run of its own bitwise — after a longer run, a shorter one, and a
failed one (whose partial record is a copy, not a view of the buffers)."""
import numpy as np
import pytest

from geosmc.cosim import FMUError, unicycle_cosim
from geosmc.cosim.scenarios import unicycle_fmu

BASE = dict(t_end=2.0, h=1e-3, n_out=None, stride=4)
LONG = dict(BASE, t_end=3.0, stride=1, gains={"lambda": 0.7})
BLOWUP = dict(t_end=50.0, h=0.1, gains={"k_s": 1e6}, h_int=0.1, n_out=None)  # non-finite torque at t = 0.6 s


def same(a, b):
    assert np.array_equal(a.t, b.t) and list(a.series) == list(b.series)
    for k in a.series:
        x, y = np.asarray(a.series[k]), np.asarray(b.series[k])
        assert x.shape == y.shape and x.tobytes() == y.tobytes(), k


def test_reused_records_equal_fresh_runs_in_one_buffer(fmu_dir):
    fresh, fresh_long = unicycle_fmu(fmu_dir=fmu_dir, **BASE), unicycle_fmu(fmu_dir=fmu_dir, **LONG)
    with pytest.raises(FMUError) as exc:
        unicycle_fmu(fmu_dir=fmu_dir, **BLOWUP)
    fresh_partial = exc.value.partial
    with unicycle_cosim(fmu_dir) as sim:
        sim.reuse_records = True
        r1 = unicycle_fmu(sim=sim, **BASE)
        same(r1, fresh)  # (compared now: a result is valid until the next run)
        t1 = r1.t
        r2 = unicycle_fmu(sim=sim, **BASE)
        same(r2, fresh)
        assert np.shares_memory(r2.t, t1)  # the same buffer, not a new record
        r3 = unicycle_fmu(sim=sim, **LONG)  # 3001 rows > 501: the buffer grows
        same(r3, fresh_long)
        with pytest.raises(FMUError) as exc:
            unicycle_fmu(sim=sim, **BLOWUP)
        partial = exc.value.partial
        r4 = unicycle_fmu(sim=sim, **BASE)  # fewer rows: the leading rows of the grown buffer
        same(r4, fresh)
        assert np.shares_memory(r4.t, r3.t)
        assert not np.shares_memory(partial.t, r4.t)  # the failed run's partial record was copied out
        same(partial, fresh_partial)
    # without the flag every run has its own record
    with unicycle_cosim(fmu_dir) as sim:
        a, b = unicycle_fmu(sim=sim, **BASE), unicycle_fmu(sim=sim, **BASE)
        assert not np.shares_memory(a.t, b.t)
        same(a, fresh)
