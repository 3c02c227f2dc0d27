"""`make bench`: wall time of each way of running the paper's unicycle loop, as ratios to a baseline measured in the
same run (the Python sampled-data simulator). No timing is asserted anywhere; this only reports."""
from __future__ import annotations

import json
import time
from pathlib import Path


def run_bench(out_dir, t_end: float = 5.0, h: float = 1e-3, fmu_dir: str = "build/fmus") -> dict:
    from .unicycle import paper_unicycle

    rows = {}
    t0 = time.perf_counter()
    paper_unicycle(t_end=t_end, sample_time=h, n_out=101)
    rows["python_sampled_rk4"] = time.perf_counter() - t0
    try:
        from ..cosim.scenarios import unicycle_fmu

        t0 = time.perf_counter()
        unicycle_fmu(t_end=t_end, h=h, fmu_dir=fmu_dir, n_out=101)
        rows["fmu_cosim_fmpy"] = time.perf_counter() - t0
    except FileNotFoundError as exc:  # FMUs not built
        rows["fmu_cosim_fmpy"] = None
        print(f"bench: skipping FMU run ({exc})")
    base = rows["python_sampled_rk4"]
    report = {"t_end_s": t_end, "h_s": h, "baseline": "python_sampled_rk4",
              "wall_s": rows, "ratio_to_baseline": {k: (v / base if v else None) for k, v in rows.items()},
              "real_time_factor": {k: (t_end / v if v else None) for k, v in rows.items()}}
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "bench.json").write_text(json.dumps(report, indent=2))
    for k, v in rows.items():
        if v:
            print(f"{k:<22} wall {v:7.2f} s   ratio {v / base:6.3f}   real-time factor {t_end / v:8.1f}")
    return report
