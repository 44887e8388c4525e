"""Drive FMUs in FMPy: `furuta fmu --params rig.toml` with a voltage or current drive
gives an FMU that FMPy validates without problems, whose input is the drive's command,
and which Co-Simulation and Model Exchange (CVode, an independent integrator) simulate
alike, with the motor current output i = (v - km*omega0)/Rm."""

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu
from test_fmpy import SPARSE_SAMPLES

STATES = ["theta0", "omega0", "theta1", "omega1"]
KM, RM, V_MAX = 0.05, 2.0, 12.0
VOLTAGE_RIG = f'drive = "voltage"\nkm = {KM}\nRm = {RM}\nv_max = {V_MAX}\n'


def pulse(name, amplitude):
    """`amplitude` on the input `name` over [0, 0.2 s), then 0, to 3 s."""
    dtype = [("time", np.double), (name, np.double)]
    return np.array([(0.0, amplitude), (0.2, amplitude), (0.2, 0.0), (3.0, 0.0)], dtype=dtype)


def at(result, t):
    i = int(np.argmin(np.abs(result["time"] - t)))
    assert abs(result["time"][i] - t) < 1e-12, f"no sample at {t} s"
    return result[i]


@pytest.fixture(scope="module")
def voltage_fmu(build_fmu):
    return build_fmu(VOLTAGE_RIG)


def test_drive_fmus_validate_without_problems(build_fmu, voltage_fmu):
    assert validate_fmu(voltage_fmu) == []
    assert validate_fmu(build_fmu('drive = "current"\nkm = 0.05\ni_max = 2.5\n')) == []
    # Without v_max the limit's start value is INF.
    unlimited = build_fmu('drive = "voltage"\nkm = 0.05\nRm = 2\n')
    assert validate_fmu(unlimited) == []
    starts = {v.name: v.start for v in read_model_description(unlimited).modelVariables}
    assert float(starts["v_max"]) == float("inf")


def test_the_voltage_fmu_has_the_voltage_as_input_and_the_current_as_output(voltage_fmu, fmu_path):
    md = read_model_description(voltage_fmu, validate=True)
    v = {sv.name: sv for sv in md.modelVariables}
    assert [n for n, sv in v.items() if sv.causality == "input"] == ["voltage"]
    assert (v["voltage"].unit, v["current"].unit, v["tau"].unit) == ("V", "A", "N.m")
    assert (v["current"].causality, v["tau"].causality) == ("output", "output")
    assert (float(v["km"].start), float(v["Rm"].start), float(v["v_max"].start)) == (KM, RM, V_MAX)
    assert md.guid[:19] != read_model_description(fmu_path).guid[:19], "another interface"


def test_co_simulation_and_cvode_agree_and_the_current_follows_the_back_emf(voltage_fmu):
    out = STATES + ["voltage", "current", "tau"]
    cs = simulate_fmu(voltage_fmu, fmi_type="CoSimulation", input=pulse("voltage", 6.0), output_interval=1e-3,
                      relative_tolerance=1e-10, output=out)
    me = simulate_fmu(voltage_fmu, fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-10,
                      input=pulse("voltage", 6.0), output_interval=1e-3, output=out, start_values=SPARSE_SAMPLES)
    assert cs["time"][-1] == pytest.approx(3.0, abs=1e-12)
    assert at(cs, 0.1)["voltage"] == 6.0 and at(cs, 0.3)["voltage"] == 0.0
    assert np.max(np.abs(cs["omega0"])) > 1.0, "the pulse moves the arm"
    expected = (cs["voltage"] - KM * cs["omega0"]) / RM
    assert np.max(np.abs(cs["current"] - expected)) < 1e-12
    assert np.max(np.abs(cs["tau"] - KM * cs["current"])) < 1e-14
    assert np.min(at(cs, 0.5)["current"]) < 0.0, "with 0 V the back-EMF brakes the arm"
    for t in [0.2, 0.5, 1.0, 2.0, 3.0]:
        a, b = at(cs, t), at(me, t)
        for name, tol in zip(STATES, [1e-6, 1e-5, 1e-6, 1e-5]):
            assert abs(a[name] - b[name]) < tol, f"{name}({t}): CS {a[name]!r}, ME {b[name]!r}"
