"""The bench's compiled-limit baseline (a hand-written C master over the same FMUs) reproduces the project's master
bitwise — an independent check of the master's connections and Gauss–Seidel order. No timing is asserted."""
import shutil

import numpy as np
import pytest
from importers import require

from geosmc.cosim.scenarios import unicycle_cosim, unicycle_parameters
from geosmc.cli import benchmarks

bench = benchmarks("bench")


@pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler")
def test_limit_program_reproduces_master(fmu_dir, tmp_path):
    exe = bench.build_limit(tmp_path)
    sim = unicycle_cosim(fmu_dir)
    P = unicycle_parameters(1e-3, gains={"k_s": 3.0}, x0=(0.3, -0.4, 2.0))
    cfg, outs = bench.limit_config(fmu_dir, tmp_path / "fmus", sim.connections, P, 3.0, 1e-3, 7, runs=2)
    (tmp_path / "cfg").write_text(cfg)
    runs = bench.run_limit(exe, tmp_path / "cfg", tmp_path / "rec")
    assert len(runs) == 2 and all(r["steps"] == 3000 and r["rows"] == 3000 // 7 + 2 for r in runs)
    rec = np.fromfile(tmp_path / "rec").reshape(-1, len(outs) + 1)
    res = sim.run(3.0, 1e-3, stride=7, parameters=P)
    assert outs == list(res.series)
    assert rec[:, 0].tobytes() == res.t.tobytes()
    for j, n in enumerate(outs):
        assert rec[:, 1 + j].tobytes() == res.series[n].tobytes(), n
    assert np.ptp(res.series["Unicycle.x"]) > 0.1  # a moving closed loop


def test_format_report_without_evaluation_counts():
    per_step = {"compiled_limit_baseline": 0.4, "master_compiled_loop": 0.5, "master_compiled_loop_fmi3": None,
                "master_python_loop": 7.0, "ecospy": None, "python_sampled_data_simulator": 200.0}
    ratios = {"master_compiled_loop": 1.25, "master_compiled_loop_fmi3": None, "master_python_loop": 17.5,
              "python_sampled_data_simulator": 500.0}
    setup = {k: 1.0 for k in ("master_fresh_load_instantiate_initialize", "master_fresh_one_step_run_total",
                              "master_reused_reset_parameters_initialize", "limit_fresh_dlopen_instantiate_initialize",
                              "limit_reused_reset_parameters_initialize")}
    r = {"us_per_step_cpu": per_step, "us_per_step_wall": per_step, "ratio_to_compiled_limit": ratios,
         "ratio_to_compiled_limit_wall": ratios, "setup_ms_per_run_wall": setup, "setup_ms_per_run_cpu": setup,
         "horizons_s": {"limit_and_master": 200.0, "python_loop": 20.0, "simulator": 1.0, "runs": 20.0},
         "system": "unicycle", "h_s": 1e-3, "repeat": 5, "ecospy": "skipped: not importable",
         "whole_process_s": {"python_api (20 s run)": {"cpu": 0.5, "wall": 1.0}}, "targets": bench.TARGETS,
         "model_evaluations_per_step": {"Lemniscate": None, "total": None},
         "reused_20s_runs": {"runs_per_minute_per_core": 6000.0, "runs_per_minute_wall": 3000.0,
                             "median_cpu_s": 0.01, "n_runs": 10},
         "limit_reproduces_master_bitwise": True, "targets_met": {"master_over_limit": True, "runs_per_minute": None}}
    text = bench.format_report(r)
    assert "n/a (the FMUs do not export" in text and "1.25" in text and "6000 runs/min per core" in text
    assert "bitwise: yes" in text and "runs_per_minute n/a" in text and "no FMI 3.0 FMUs" in text


def test_bench_measures_ecospy_on_the_exported_ssp(fmu_dir, tmp_path):
    require("ecospy")  # installed (a test dependency) but its system library libtbb.so.12 may be missing: skip, say so
    res = bench.ecospy_per_step(fmu_dir, tmp_path, 0.2, 1e-3)  # ecospy is a test dependency: it must run here
    assert isinstance(res, tuple), res
    wall, cpu = res
    assert 0 < wall < 1e-3 and 0 <= cpu < 1e-3  # seconds per 1 ms step of a loop that runs faster than real time
