"""Every parameter rule raises ValueError naming the parameter and the rule."""
import numpy as np
import pytest

from geosmc.control import Reference, SlidingModeGains, SlidingModeTracking
from geosmc.kinematic import SE2LogController, SO3LogController
from geosmc.lie import SO3
from geosmc.systems import Spacecraft, Unicycle


@pytest.mark.parametrize("J,msg", [
    (np.array([[900, 1, 0], [0, 800, 0], [0, 0, 600.0]]), "J: must be symmetric"),
    (np.diag([900, -800, 600.0]), "J: must be positive definite"),
    (np.diag([900, 0, 600.0]), "J: must be positive definite"),
    (np.diag([900, np.nan, 600.0]), "J: contains NaN or Inf"),
    (np.diag([900, np.inf, 600.0]), "J: contains NaN or Inf"),
    (np.eye(2), "J: expected shape (3, 3)"),
])
def test_spacecraft_inertia_rules(J, msg):
    with pytest.raises(ValueError, match=msg.replace("(", r"\(").replace(")", r"\)")):
        Spacecraft(J=J)


@pytest.mark.parametrize("Js,msg", [([0.1, 0, 0.1], "Js: all entries must be > 0"),
                                    ([0.1, -1, 0.1], "Js: all entries must be > 0"),
                                    ([0.1, 0.1], "Js: expected shape"), ([0.1, np.nan, 0.1], "Js: contains NaN")])
def test_wheel_inertia_rules(Js, msg):
    with pytest.raises(ValueError, match=msg):
        Spacecraft(Js=Js)


@pytest.mark.parametrize("name", ["mu", "J_R", "J_sigma", "rho", "d"])
@pytest.mark.parametrize("bad", [0.0, -1.0, np.nan, np.inf])
def test_unicycle_parameter_rules(name, bad):
    with pytest.raises(ValueError, match=f"{name}: must be"):
        Unicycle(**{name: bad})


@pytest.mark.parametrize("kw,msg", [({"lambda_": 0}, "lambda: must be > 0"), ({"lambda_": -1}, "lambda: must be > 0"),
                                    ({"k_s": 0}, "k_s: must be > 0"), ({"k_s": np.nan}, "k_s: must be finite"),
                                    ({"tau_max": -0.1}, "tau_max: must be ≥ 0")])
def test_gain_rules(kw, msg):
    args = {"lambda_": 1.0, "k_s": 1.0}
    args.update(kw)
    with pytest.raises(ValueError, match=msg):
        SlidingModeGains(**args)


@pytest.mark.parametrize("kw,msg", [({"k_b": 2.0}, "k_b: must be > 2"), ({"k_b": 1.0}, "k_b: must be > 2"),
                                    ({"k_b": -3}, "k_b: must be > 0"), ({"k_1": 0}, "k_1: must be > 0"),
                                    ({"k_2": -0.1}, "k_2: must be > 0"), ({"k_1": np.inf}, "k_1: must be finite")])
def test_se2_controller_gain_rules(kw, msg):
    with pytest.raises(ValueError, match=msg):
        SE2LogController(**kw)


def test_nan_measurement_is_rejected_by_name():
    law = SlidingModeTracking(Spacecraft(), SO3LogController(), SlidingModeGains(0.1, 0.2))
    ref = Reference(np.eye(3), np.zeros(3), np.zeros(3))
    with pytest.raises(ValueError, match="rdot: contains NaN"):
        law.evaluate(np.eye(3), np.zeros(3), np.array([0, np.nan, 0]), np.zeros(3), ref)
    with pytest.raises(ValueError, match="xi_d: contains NaN"):
        law.evaluate(np.eye(3), np.zeros(3), np.zeros(3), np.zeros(3),
                     Reference(np.eye(3), np.array([np.inf, 0, 0]), np.zeros(3)))


def test_rotation_validation():
    with pytest.raises(ValueError, match="R: not a rotation matrix"):
        SO3.validate(np.diag([1, 1, -1.0]))
    with pytest.raises(ValueError, match="R: not a rotation matrix"):
        SO3.validate(np.eye(3) * 1.001)
    SO3.validate(SO3.exp([0.1, 0.2, 0.3]))
