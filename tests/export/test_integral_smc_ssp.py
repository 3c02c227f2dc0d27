"""The integral SMC's loop exported as SSP (issue 18): AttitudeReference → SpacecraftISMC ⇄ Spacecraft3RW with the
spec's k_i and integral_limit in the parameter set, run by libcosim equal to the same FMUs stepped in its (Jacobi)
order, as tests/export/test_importers.py does for the paper's loops."""
import zipfile

import pytest
from importers import require

from geosmc.fmus import interop as I
from geosmc.fmus.ssp import loop_of, write_ssp
from geosmc.spec import load_spec


@pytest.mark.parametrize("name", ["spacecraft_slew", "rotor_slew"])
def test_integral_smc_ssp_components_parameters_and_libcosim_run(tmp_path, fmu_dir, name):
    spec = load_spec(name, ["controller.kind=integral_smc", "controller.k_i=0.007",
                            "controller.integral_limit=0.05"])
    loop = loop_of(spec, fmu_dir)
    ctl = {"spacecraft_slew": "SpacecraftISMC", "rotor_slew": "RotorISMC"}[name]
    assert loop.models["controller"] == ctl
    assert loop.parameters["controller"]["k_i"] == 0.007 and loop.parameters["controller"]["integral_limit"] == 0.05
    ssp = write_ssp(spec, fmu_dir, tmp_path / f"{name}.ssp")
    with zipfile.ZipFile(ssp) as z:
        assert f"resources/{ctl}.fmu" in z.namelist()
    require("libcosimpy")
    n = 300 if name == "spacecraft_slew" else 1000
    h = float(spec["run"]["h"])
    imp = I.run_libcosim_ssp(ssp, n, h)
    jac = I.run_jacobi(loop, fmu_dir, n, "transfer")
    assert I.deviation(imp, jac) <= 1e-12
