"""The plant's flow with the torque held (imported as `plantflow` by the baseline tests): the reference the
Lyapunov-rate tests differentiate W along."""
import numpy as np


def flow_held(cl, t, y, tau, h, n=20, orthonormalize=False):
    """``y`` advanced from ``t`` by ``h`` (negative: backwards) under ``cl.plant_rhs`` with ``tau`` held: n classic
    RK4 steps; ``orthonormalize`` projects the rotation block y[:9] back onto SO(3) (RK4 drift ~1e-12)."""
    yy, s = y.copy(), h / n
    for i in range(n):
        ti = t + i * s
        k1 = cl.plant_rhs(ti, yy, tau)
        k2 = cl.plant_rhs(ti + s / 2, yy + s / 2 * k1, tau)
        k3 = cl.plant_rhs(ti + s / 2, yy + s / 2 * k2, tau)
        k4 = cl.plant_rhs(ti + s, yy + s * k3, tau)
        yy = yy + s / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    if orthonormalize:
        U, _, Vt = np.linalg.svd(yy[:9].reshape(3, 3))
        yy[:9] = (U @ Vt).reshape(9)
    return yy
