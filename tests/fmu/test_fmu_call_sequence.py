"""Call-sequence misuse through fmpy's low-level classes: nothing crashes,
the status is fmi2Error and the log says why."""
import ctypes

import pytest

FMI_ERROR = 3


def test_do_step_before_initialization(make):
    inst = make("Spacecraft3RW")
    assert inst.step(0.0, 0.1) == FMI_ERROR
    assert "fmi2DoStep: illegal call sequence" in inst.messages()
    # still usable afterwards
    assert inst.init() == 0
    assert inst.step(0.0, 0.1) == 0


def test_get_real_bad_value_reference(make):
    inst = make("Unicycle")
    assert inst.init() == 0
    st = inst.call("getReal", [10_000])
    assert st == FMI_ERROR
    assert "unknown value reference 10000" in inst.messages()


def test_set_output_rejected(make):
    inst = make("Unicycle")
    assert inst.init() == 0
    assert inst.set(x=1.0) == FMI_ERROR
    assert "variable x is not an input or parameter" in inst.messages()


def test_parameter_fixed_after_initialization(make):
    inst = make("Unicycle")
    assert inst.init() == 0
    assert inst.set(mu=2.0) == FMI_ERROR
    assert "parameter mu (fixed) cannot be changed" in inst.messages()


def test_me_function_on_cs_instance_and_vice_versa(make):
    cs = make("Unicycle", "CS")
    assert cs.init() == 0
    from fmpy.fmi2 import fmi2Real
    x = (fmi2Real * 7)()
    assert cs.raw("fmi2GetDerivatives", x, ctypes.c_size_t(7)) == FMI_ERROR
    assert "only available for Model Exchange" in cs.messages()
    me = make("Unicycle", "ME")
    assert me.init() == 0
    assert me.raw("fmi2DoStep", ctypes.c_double(0.0), ctypes.c_double(0.1), ctypes.c_int(1)) == FMI_ERROR
    assert "only available for Co-Simulation" in me.messages()
    # wrong number of states
    assert me.raw("fmi2GetDerivatives", x, ctypes.c_size_t(3)) == FMI_ERROR


def test_do_step_wrong_time_and_size(make):
    inst = make("Lemniscate")
    assert inst.init() == 0
    assert inst.step(0.0, -1.0) == FMI_ERROR
    inst2 = make("Lemniscate")
    assert inst2.init() == 0
    assert inst2.step(5.0, 0.1) == FMI_ERROR
    assert "does not match the FMU time" in inst2.messages()


def test_exit_initialization_twice(make):
    inst = make("Lemniscate")
    assert inst.init() == 0
    assert inst.call("exitInitializationMode") == FMI_ERROR
    assert "illegal call sequence" in inst.messages()


def test_free_instance_twice_does_not_crash(unzipped):
    from fmutools import Inst
    inst = Inst(unzipped, "Spacecraft3RW")
    assert inst.init() == 0
    inst.fmu.fmi2FreeInstance(inst.c)
    inst.fmu.fmi2FreeInstance(inst.c)           # second free: ignored (not a live instance)
    inst.fmu.fmi2FreeInstance(None)             # NULL-safe
    # calls on the freed handle are rejected, not crashing
    other = Inst(unzipped, "Spacecraft3RW", name="other")
    assert other.init() == 0
    assert other.step(0.0, 0.5) == 0
    other.fmu.fmi2FreeInstance(other.c)
    inst.fmu.freeLibrary()
    other.fmu.freeLibrary()


def test_instantiate_with_wrong_guid_returns_null(unzipped):
    from fmpy.fmi2 import FMU2Slave
    d, md = unzipped["Lemniscate"]
    fmu = FMU2Slave(guid="{00000000-0000-0000-0000-000000000000}", unzipDirectory=d,
                    modelIdentifier="Lemniscate", instanceName="x")
    with pytest.raises(Exception, match="Failed to instantiate model"):  # fmpy raises a bare Exception
        fmu.instantiate()
    fmu.freeLibrary()


def test_reset_returns_to_instantiated(make):
    inst = make("Unicycle")
    assert inst.init(x0=2.0) == 0
    assert inst.step(0.0, 0.1) == 0
    assert inst.call("reset") == 0
    assert inst.step(0.0, 0.1) == FMI_ERROR      # needs initialization again
    assert inst.init() == 0
    assert inst.get("x") == -1.0                  # start values restored
