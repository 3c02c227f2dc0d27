"""The unicycle closed loop on a second importer, libcosim (libcosimpy, a test dependency).

libcosim's fixed-step algorithm steps every slave and then transfers outputs to inputs, so the controller output
applied over [t_k, t_{k+1}] was computed from the inputs at t_{k−1} (Jacobi scheme, one-step delay); its initial
value transfer makes the first step use the law at t_0. The reference loop below reproduces exactly that:
τ on [t_k, t_{k+1}] = law(x(t_{max(k−1, 0)}), ref(t_{max(k−1, 0)})).
"""
import math

import numpy as np

import libcosimpy  # noqa: E402,F401  (a test dependency: a missing libcosimpy fails, never skips)

from geosmc.control import SlidingModeGains, SlidingModeTracking  # noqa: E402
from geosmc.cosim.libcosim import unicycle_libcosim  # noqa: E402
from geosmc.cosim.scenarios import unicycle_fmu  # noqa: E402
from geosmc.kinematic import SE2LogController  # noqa: E402
from geosmc.lie import SE2  # noqa: E402
from geosmc.references import Lemniscate  # noqa: E402
from geosmc.simulate.simulator import ClosedLoop, InitialState  # noqa: E402
from geosmc.systems import Unicycle  # noqa: E402

H = 1e-3
T = 4.0
STRIDE = 10


def python_loop(delay: int, hold_first: bool):
    """Sampled-data loop with RK4 at H; τ applied on step k is the law at step max(k − delay, 0) (hold_first) or 0
    before the first delayed sample."""
    law = SlidingModeTracking(Unicycle(), SE2LogController(10.0, 0.01, 0.1), SlidingModeGains(1.5, 2.2))
    cl = ClosedLoop(law, Lemniscate())
    y = cl.pack(InitialState(SE2.from_pose(-1.0, -1.0, -math.pi / 4), np.zeros(2), np.zeros(2), np.zeros(0)))
    taus, out = [], {}
    n = int(round(T / H))
    for k in range(n):
        taus.append(cl.control(k * H, y)[0])
        j = k - delay
        tau = taus[max(j, 0)] if (j >= 0 or hold_first) else np.zeros(2)
        f = cl.plant_rhs
        t = k * H
        k1 = f(t, y, tau)
        k2 = f(t + H / 2, y + H / 2 * k1, tau)
        k3 = f(t + H / 2, y + H / 2 * k2, tau)
        k4 = f(t + H, y + H * k3, tau)
        y = y + H / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        if (k + 1) % STRIDE == 0:
            out[k + 1] = y.copy()
    return out


def test_libcosim_unicycle(fmu_dir):
    lib = unicycle_libcosim(t_end=T, h=H, fmu_dir=fmu_dir, stride=STRIDE)
    steps = np.round(lib.t / H).astype(int)
    state = np.column_stack([lib["x"], lib["y"], lib["theta"], lib["sigma"], lib["sigma_dot"]])

    def err(ref):
        Y = np.array([ref[s] for s in steps])
        return float(np.max(np.abs(state - Y) / np.maximum(np.max(np.abs(Y), axis=0), 1e-12)))

    e_jacobi = err(python_loop(1, hold_first=True))
    e_nodelay = err(python_loop(0, hold_first=True))
    # and the geosmc master (no delay) on the same FMUs
    f = unicycle_fmu(t_end=T, h=H, fmu_dir=fmu_dir, n_out=None, stride=STRIDE)
    fi = np.round(f.t / H).astype(int)
    common, ia, ib = np.intersect1d(steps, fi, return_indices=True)
    e_master = float(np.max(np.abs(lib["sigma_dot"][ia] - f["sigma_dot"][ib])))
    print(f"libcosim vs Python one-step-delay (hold first): {e_jacobi:.3g}; vs no delay: {e_nodelay:.3g}; "
          f"|sigma_dot libcosim - geosmc master| = {e_master:.3g}; wall {lib.meta['wall_time_s']:.2f} s")
    assert e_jacobi < 1e-9
    assert e_nodelay > 1e-4
