"""geosmc.cosim.loops.port_connections: the wiring of a loop by port name (an output feeds every input of its name in
another model), on hand-written port tables, and its refusals."""
import pytest

from geosmc.cosim.loops import port_connections, ports
from geosmc.systems.kit import KitError

DECL = {"Ref": {"inputs": [], "outputs": ["x_d", "v_d"]},
        "Ctl": {"inputs": ["x", "x_d", "v_d"], "outputs": ["tau"]},
        "Plant": {"inputs": ["tau"], "outputs": ["x"]}}


def test_each_input_is_fed_by_the_one_output_of_its_name():
    assert port_connections(("Ref", "Ctl", "Plant"), DECL) == [
        ("Plant.x", "Ctl.x"), ("Ref.x_d", "Ctl.x_d"), ("Ref.v_d", "Ctl.v_d"), ("Ctl.tau", "Plant.tau")]


def test_an_unfed_or_doubly_fed_input_is_refused():
    with pytest.raises(KitError, match=r"input Ctl\.x is fed by 0 outputs \(none\); need exactly one"):
        port_connections(("Ref", "Ctl"), DECL)
    two = {**DECL, "Obs": {"inputs": [], "outputs": ["x"]}}
    with pytest.raises(KitError, match=r"input Ctl\.x is fed by 2 outputs \(Plant, Obs\)"):
        port_connections(("Ref", "Ctl", "Plant", "Obs"), two)


def test_ports_read_a_models_variables_json():
    from geosmc.fmus.sources import model_dir

    p = ports(model_dir("AngleReference"))
    assert p["inputs"] == [] and "theta_d" in p["outputs"]
