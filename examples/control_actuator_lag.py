"""A python-control loop with an actuator lag τ̇ = (τ_cmd − τ)/T_a inserted between the geometric SMC and the plant.

    python examples/control_actuator_lag.py [--t-end 30]

Prints the linearized loop's poles for three parameter sets (the lag and the gains are ``params`` of the
interconnected system, changed at linearization / simulation time) and the decay of W over a simulated response.
Per body axis the poles are the roots of T_a s³ + s² + (λ + k_s) s + λ k_s + a²/(2m) (tests/analysis).
"""
import argparse

import control
import numpy as np

from geosmc.analysis.iosys import loop_poles, spacecraft_loop
from geosmc.systems import Spacecraft


def actuator_lag(T_a=0.05):
    """A first-order lag per axis as a named ``control.NonlinearIOSystem`` (inputs tau_cmd[i], outputs tau[i])."""
    return control.nlsys(lambda t, x, u, params: (u - x) / params["T_a"], lambda t, x, u, params: x,
                         states=[f"tau_act[{i}]" for i in range(3)], inputs=[f"tau_cmd[{i}]" for i in range(3)],
                         outputs=[f"tau[{i}]" for i in range(3)], params={"T_a": T_a}, name="actuator")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-end", type=float, default=30.0, help="horizon of the simulated response, s")
    a = ap.parse_args(argv)

    sc = Spacecraft(np.diag([10.0, 20.0, 30.0]))  # hub inertia, kg m²; HR16 wheels
    loop = spacecraft_loop(sc, lambda_=0.5, k_s=1.0, tau_name="tau_cmd", extra=[actuator_lag()])
    poles = {}
    for params in ({}, {"T_a": 0.5}, {"T_a": 0.5, "lambda": 0.2}):
        p = np.sort_complex(loop_poles(loop, params=params)["poles"])
        poles[str(params)] = p
        print(params, np.round(p, 4))
    t = np.linspace(0.0, a.t_end, int(10 * a.t_end) + 1)
    resp = control.input_output_response(loop, t, 0, [0.3, -0.2, 0.4] + [0.0] * 6, params={"T_a": 0.5})
    W = resp.outputs[loop.output_labels.index("W")]
    print(f"W(0) = {W[0]:.4g}, W({a.t_end:g} s) = {W[-1]:.4g}")
    return loop, poles, t, W


if __name__ == "__main__":
    main()
