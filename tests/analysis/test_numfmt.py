"""The report pages' number and pole formatter (geosmc.analysis.numfmt): 4 significant digits; poles as a ± bi with
each conjugate pair once, real poles as plain numbers."""
import numpy as np

from geosmc.analysis.numfmt import num, poles


def test_numbers_to_four_significant_digits():
    assert num(5.412929619662061e-05) == "5.413e-05"
    assert num(0.0078554083566133) == "0.007855"
    assert num(1234567.0) == "1.235e+06"
    assert num(-2.0) == "-2" and num(0.5) == "0.5" and num(3) == "3"
    assert num(None) == "—" and num(float("nan")) == "nan" and num(float("inf")) == "inf"
    assert num(-float("inf")) == "-inf"


def test_conjugate_pairs_are_merged_and_real_poles_are_plain():
    # s² + 2s + 2 = 0: s = −1 ± i; s² + 3s + 2 = 0: s = −1, −2 (companion matrices, eigenvalues by numpy)
    A = np.zeros((4, 4))
    A[:2, :2] = [[0.0, 1.0], [-2.0, -2.0]]
    A[2:, 2:] = [[0.0, 1.0], [-2.0, -3.0]]
    ev = sorted(np.linalg.eigvals(A), key=lambda z: (round(z.real, 9), -z.imag))
    text = poles([[z.real, z.imag] for z in ev])
    assert sorted(text.split(", ")) == sorted(["-2", "-1 ± 1i", "-1"])
    assert "+0i" not in text and "-1i" not in text
    # the pair's halves given in either order, apart, or as complex numbers
    assert poles([[-0.5, -2.0], [-3.0, 0.0], [-0.5, 2.0]]) == "-0.5 ± 2i, -3"
    assert poles([complex(-0.01, 0.0), complex(-0.02, 0.123456), complex(-0.02, -0.123456)]) == "-0.01, -0.02 ± 0.1235i"
    # an imaginary part within round-off of zero is a real pole; a lone complex pole keeps its sign
    assert poles([[-0.01, 1e-19], [-0.01, -3e-18]]) == "-0.01, -0.01"
    assert poles([[-1.0, 2.0]]) == "-1 + 2i"
