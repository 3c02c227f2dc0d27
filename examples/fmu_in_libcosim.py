"""The exported unicycle closed loop (SSP of the three FMUs) in another importer, libcosim (``geosmc[interop]``),
next to geosmc's own master.

    python examples/fmu_in_libcosim.py [--t-end 20] [--out DIR]

``geosmc fmus --out DIR`` writes the FMUs and DIR/ssp/unicycle.ssp (done here through ``geosmc.fmus.export``);
libcosim loads the .ssp as written. libcosim steps every FMU and then transfers the outputs (Jacobi), so its torque
lags geosmc's Gauss–Seidel master by one step h: the two paths differ by a small first-order delay effect.
"""
import argparse
import tempfile
from pathlib import Path


def libcosim_run(ssp, t_end, h=1e-3):
    """(t, x, y) of the unicycle plant at t_end, libcosim's fixed-step algorithm at step h (s)."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.WARNING)
    step_ns = int(round(h * 1e9))
    ex = CosimExecution.from_ssp_file(ssp_path=str(ssp), step_size=step_ns)
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    ex.simulate_until(int(round(t_end / h)) * step_ns)
    plant = ex.slave_index_from_instance_name("plant")
    vr = {v.name.decode(): v.reference for v in ex.slave_variables(plant)}
    x, y = obs.last_real_values(plant, [vr["x"], vr["y"]])
    return ex.status().current_time * 1e-9, x, y


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-end", type=float, default=20.0, help="horizon, s (h = 1 ms)")
    ap.add_argument("--out", default=None, help="export folder (default: a temporary one)")
    a = ap.parse_args(argv)

    from geosmc.extras import require

    require("interop", "examples/fmu_in_libcosim.py")
    from geosmc.cosim import unicycle_fmu
    from geosmc.fmus import ensure_built
    from geosmc.fmus.export import export

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(a.out or Path(tmp) / "fmus")
        export(out)
        t, x, y = libcosim_run(out / "ssp" / "unicycle.ssp", a.t_end)
        own = unicycle_fmu(fmu_dir=str(ensure_built()), t_end=a.t_end)
        xm, ym = float(own["x"][-1]), float(own["y"][-1])
    print(f"libcosim     t = {t:.3f} s: x = {x:.6f} m, y = {y:.6f} m")
    print(f"geosmc master t = {own.t[-1]:.3f} s: x = {xm:.6f} m, y = {ym:.6f} m")
    return (t, x, y), (float(own.t[-1]), xm, ym)


if __name__ == "__main__":
    main()
