"""The examples in the public docstrings run (make test runs them through this file)."""
import doctest
import importlib

import pytest

MODULES = ["geosmc", "geosmc.spec.load", "geosmc.simulate.simulator", "geosmc.control.sliding_mode",
           "geosmc.kinematic.checker", "geosmc.systems.spacecraft.mrp_feedback", "geosmc.compare.metrics", "geosmc.systems.kit"]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    res = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert res.attempted > 0 and res.failed == 0
