"""Comparing sets of poles (imported as `poletools`: tests/ is on sys.path through tests/conftest.py)."""
import numpy as np


def pole_distance(got, expected) -> float:
    """The largest |p − q| over the one-to-one pairing of the poles ``got`` with ``expected`` (multisets of complex
    numbers) of least total distance (scipy's linear_sum_assignment on |p_i − q_j|). Unlike comparing
    ``np.sort_complex`` arrays it does not depend on an order: poles that share a real part up to round-off (−0.75
    and −0.7500000000000002) sort by that round-off first and pair with the wrong partners. Sets of different sizes
    are infinitely far apart."""
    from scipy.optimize import linear_sum_assignment

    a = np.asarray(got, complex).ravel()
    b = np.asarray(expected, complex).ravel()
    if a.size != b.size:
        return float("inf")
    if a.size == 0:
        return 0.0
    d = np.abs(a[:, None] - b[None, :])
    rows, cols = linear_sum_assignment(d)
    return float(np.max(d[rows, cols]))
