"""The exported closed loops (.ssp) in three other importers, compared with geosmc's own master.

geosmc's master orders each communication point Gauss–Seidel along the direct-feedthrough graph: the torque held
over [t_k, t_k+1] is the law at t_k. fmpy's SSP runner, libcosim and ecos step every FMU and only then transfer
outputs to inputs (Jacobi): the torque over [t_k, t_k+1] is the law at t_k−1, a one-step delay. So each importer is
compared twice:

1. with ``run_jacobi`` — the same FMUs stepped in the importer's order and initialization (fmpy: every connector
   starts at 0; libcosim, ecos: one transfer at t_0) — equal to round-off, ``ROUNDOFF`` (the same calls in the
   same order; only the communication time differs in its last bit: libcosim's t_k = k h from integer
   nanoseconds, fmpy/ecos/run_jacobi accumulate t += h);
2. with the master, within the tolerance the delay implies: by the triangle inequality
   |dev(importer, master) − E| ≤ dev(importer, Jacobi), with E = dev(Jacobi, master) the measured effect of the
   one-step delay on the same FMUs.

E is itself checked to be the first-order effect of a delay of h: doubling h doubles it (measured ratios 2.01).
Measured (relative to each output's peak, `dev`): unicycle 2 s at 1 ms: E = 2.44e-3 (transfer at t_0),
1.48e-2 (zero initial connectors); spacecraft 30 s at 0.1 s: E = 6.96e-3 (slew), 6.41e-3 (track).
fmpy's container FMU of the FMI 3.0 FMUs steps in sequence, the master's ordering: equal to the master bitwise
(``test_fmpy_container_fmi3_equals_master``).
The importers are test dependencies (pyproject [test]): a missing or broken one fails these tests; ecospy's system
library libtbb.so.12 (Debian libtbb12, which pip cannot install) missing skips the ecos cases with the reason
(tests/importers.py).
"""
import functools
import re

import pytest
from importers import require

from geosmc.fmus import interop as I
from geosmc.fmus.ssp import loop_of
from geosmc.spec import load_spec

ROUNDOFF = 1e-12  # measured: 0 (fmpy, ecos: bitwise), <= 1.5e-14 (libcosim)
CASES = {  # scenario -> (spec, steps)
    "unicycle": ("unicycle", 2000),            # 2 s at h = 1 ms
    "mine": (None, 2000),                      # the user spec of conftest.py (non-default gains and state)
    "spacecraft_slew": ("spacecraft_slew", 300),  # 30 s at h = 0.1 s
    "spacecraft_track": ("spacecraft_track", 300),  # 30 s at h = 0.1 s, from a 10° initial error
}
INIT = {"fmpy": "zeros", "libcosim": "transfer", "ecos": "transfer"}
RUN = {"fmpy": I.run_fmpy_ssp, "libcosim": I.run_libcosim_ssp, "ecos": I.run_ecos_ssp}


@functools.cache
def _spec(scenario, tmpdir):
    from pathlib import Path

    return load_spec(CASES[scenario][0] or str(Path(tmpdir).parent / "mine.toml"))


@pytest.fixture(scope="module")
def runs(exported):
    """Results cached per (scenario, kind) for this module."""
    from geosmc.fmus import ensure_built

    fmu_dir = ensure_built()
    cache = {}

    def get(scenario, kind):
        key = (scenario, kind)
        if key not in cache:
            spec = _spec(scenario, str(exported))
            n = CASES[scenario][1]
            ssp = exported / "ssp" / f"{scenario}.ssp"
            if kind == "master":
                cache[key] = I.run_master(spec, fmu_dir, n)
            elif kind.startswith("jacobi-"):
                cache[key] = I.run_jacobi(loop_of(spec, fmu_dir), fmu_dir, n, kind.split("-")[1])
            else:
                cache[key] = RUN[kind](ssp, n, float(spec["run"]["h"]))
        return cache[key]

    return get


PAIRS = [(imp, sc) for imp in ("fmpy", "libcosim", "ecos") for sc in CASES
         if not (imp == "fmpy" and sc.startswith("spacecraft"))]


@pytest.mark.parametrize("importer,scenario", PAIRS, ids=[f"{i}-{s}" for i, s in PAIRS])
def test_importer_vs_master(runs, importer, scenario):
    if importer == "ecos":
        require("ecospy")
    imp = runs(scenario, importer)
    jac = runs(scenario, f"jacobi-{INIT[importer]}")
    master = runs(scenario, "master")
    same = I.deviation(imp, jac, scale=master)  # every deviation relative to the master's peaks
    E = I.deviation(jac, master)
    D = I.deviation(imp, master)
    print(f"{importer} {scenario}: vs its Jacobi ordering {same:.2e}; vs master {D:.3e}; one-step-delay effect "
          f"E = {E:.3e}")
    assert same <= ROUNDOFF
    assert abs(D - E) <= same + 1e-15
    assert E > 1e3 * ROUNDOFF  # the delay is visible: the comparison with the master is not vacuous


@pytest.mark.parametrize("scenario,overrides", [("unicycle", ["run.h=0.002"]),
                                                ("spacecraft_slew", ["run.h=0.2"])])
def test_delay_effect_is_first_order_in_h(runs, scenario, overrides):
    """E(2h) / E(h) = 2: the Jacobi importers' deviation from the master is the one-step delay, O(h)."""
    from geosmc.fmus import ensure_built

    fmu_dir = ensure_built()
    n = CASES[scenario][1] // 2
    spec2 = load_spec(scenario, overrides)
    E1 = I.deviation(runs(scenario, "jacobi-transfer"), runs(scenario, "master"))
    E2 = I.deviation(I.run_jacobi(loop_of(spec2, fmu_dir), fmu_dir, n, "transfer"), I.run_master(spec2, fmu_dir, n))
    print(f"{scenario}: E(h) = {E1:.3e}, E(2h) = {E2:.3e}, ratio {E2 / E1:.3f}")
    assert 1.9 < E2 / E1 < 2.1


def test_fmpy_ssp_runner_cannot_start_the_spacecraft_loop(exported, capfd):
    """fmpy's SSP runner starts every connector at 0, so the spacecraft controller's first step sees R = 0 (not a
    rotation) and the FMU refuses it (fmi2Error, naming the input) — a limit of that runner, not of the SSP: libcosim
    and ecos run the same file (above). If fmpy ever initializes connectors from the FMUs, this test fails and the
    comparison above should include fmpy."""
    from fmpy.fmi1 import FMICallException

    with pytest.raises(FMICallException, match="fmi2DoStep"):
        I.run_fmpy_ssp(exported / "ssp" / "spacecraft_slew.ssp", 5, 0.1)
    assert re.search(r"input R(_d)? is not a rotation matrix", capfd.readouterr().out)


@pytest.mark.parametrize("kind,scenario", [("unicycle", "unicycle"), ("spacecraft", "spacecraft_slew")])
def test_fmpy_container_fmi3_equals_master(runs, exported, tmp_path, kind, scenario):
    """fmpy's co-simulation of the FMI 3.0 FMUs (a container FMU, array connections, sequential doStep) orders the
    loop as geosmc's master does: its controller outputs equal the master's (FMI 2.0) bitwise-to-round-off, and
    the comparison discriminates — the Jacobi ordering of the same FMUs differs from the master by E."""
    from geosmc.fmus import ensure_built

    fmu_dir = ensure_built()
    spec = load_spec(scenario)
    n, h = CASES[scenario][1], float(spec["run"]["h"])
    cont = I.run_fmpy_container(kind, exported / "fmi3", n, h, tmp_path)
    master = I.run_master(spec, fmu_dir, n, role="controller")
    jac = I.run_jacobi(loop_of(spec, fmu_dir), fmu_dir, n, "transfer", role="controller")
    master = {k: master[k] for k in cont}
    same, E = I.deviation(cont, master), I.deviation({k: jac[k] for k in cont}, master)
    print(f"fmpy container (FMI 3.0) {scenario}: vs master {same:.2e}; Jacobi vs master {E:.3e} ({sorted(cont)})")
    assert same <= ROUNDOFF
    assert E > 1e3 * ROUNDOFF
