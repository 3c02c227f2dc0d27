"""Your own spacecraft from a spec: another hub inertia and other gains on the built-in slew, on the Python simulator.

    python examples/own_spacecraft.py [--t-end 120] [--out DIR] [--backend python|fmu]

Writes DIR/my_spacecraft.png (‖I − R_e‖_F against t) and DIR/summary.json (final error, peak torque).
"""
import argparse
import json
from pathlib import Path

import numpy as np

import geosmc


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-end", type=float, default=120.0, help="horizon, s (a multiple of the spec's h = 0.1 s)")
    ap.add_argument("--out", default=".", help="output folder")
    ap.add_argument("--backend", default="python", choices=("python", "fmu"))
    a = ap.parse_args(argv)

    spec = geosmc.load_spec("spacecraft_slew", ["plant.J=[[10,0,0],[0,12,0],[0,0,8]]",
                                                "controller.lambda=0.2", "controller.k_s=0.4", f"run.t_end={a.t_end}"])
    res = geosmc.simulate(spec, backend=a.backend)
    final, peak = float(res.final()["pose_error_fro"]), float(np.max(res["tau_norm"]))
    print(f"final ‖I − R_e‖_F = {final:.3g}, peak ‖τ‖ = {peak:.3g} N m")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.semilogy(res.t, res["pose_error_fro"])
    ax.set_xlabel("t (s)")
    ax.set_ylabel("‖I − R_e‖_F")
    ax.set_title("spacecraft_slew, J = diag(10, 12, 8) kg m², λ = 0.2, k_s = 0.4")
    fig.tight_layout()
    fig.savefig(out / "my_spacecraft.png", dpi=100)
    (out / "summary.json").write_text(json.dumps({"t_end_s": a.t_end, "backend": a.backend,
                                                  "final_pose_error_fro": final, "peak_tau_norm_Nm": peak}, indent=2))
    return final, peak


if __name__ == "__main__":
    main()
