"""The peak rule's bisection (geosmc.baselines.gains.match_peak) on peak functions whose root is known in closed
form: it returns that α to the stated tolerance, and refuses, with the reason, a target it cannot bracket."""
import math

import pytest

from geosmc.baselines.gains import match_peak


@pytest.mark.parametrize("alpha0, target", [(0.01, 0.05), (1.5, 0.977), (0.3, 2.9)])
def test_returns_the_root_of_an_increasing_peak(alpha0, target):
    """peak(α) = c α²: the root is √(target/c); the bisection stops when hi/lo ≤ 1 + rtol, so the answer is within
    that ratio of it."""
    c = 3.0 / alpha0**2  # the peak at α₀ is 3, so the root lies inside [α₀/10, 10 α₀] for the targets above
    a = match_peak(lambda x: x, alpha0, target, lambda law: c * law**2)
    assert abs(math.log(a / math.sqrt(target / c))) <= math.log1p(1e-3)


def test_a_diverged_loop_counts_as_too_large():
    """A non-finite peak above α = 0.05 (the loop diverged) is treated as above the target: the root of
    peak(α) = α below it is still found."""
    a = match_peak(lambda x: x, 0.02, 0.03, lambda law: law if law < 0.05 else math.nan)
    assert a == pytest.approx(0.03, rel=1e-3)


def test_a_peak_independent_of_alpha_is_refused_with_the_reason():
    with pytest.raises(ValueError, match=r"does not depend on α .* use --gain-rule rate"):
        match_peak(lambda x: x, 0.01, 0.06049, lambda law: 0.06049)


def test_an_unbracketed_target_is_refused():
    with pytest.raises(ValueError, match=r"target peak 50 N m not bracketed by α ∈ \[0\.001, 0\.1\]"):
        match_peak(lambda x: x, 0.01, 50.0, lambda law: law)
