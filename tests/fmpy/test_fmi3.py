"""The FMI 3.0 FMU (`furuta fmu --fmi-version 3`) in FMPy: it validates without problems
(torque and drive FMUs), its Co-Simulation and its Model Exchange interface (FMPy's CVode)
reproduce the paper's experiment to the reference table, it agrees with the FMI 2.0 FMU, and
fmi3GetDirectionalDerivative / fmi3GetAdjointDerivative agree with central differences of
fmi3GetContinuousStateDerivatives."""

import ctypes
import zipfile

import numpy as np
import pytest
from conftest import run_cli
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi3 import FMU3Model, FMU3Slave
from fmpy.validation import validate_fmu

from test_fmpy import REFERENCE, SPARSE_SAMPLES, STATES, at, paper_pulse

DERIVATIVES = [f"der({s})" for s in STATES]
VOLTAGE_RIG = 'drive = "voltage"\nkm = 0.05\nRm = 2\nv_max = 12\n'
CURRENT_RIG = 'drive = "current"\nkm = 0.05\ni_max = 2.5\n'


def build3(tmp_path_factory, params_toml=None):
    """An FMI 3.0 FMU built by the command line, with `params_toml` baked in if given."""
    d = tmp_path_factory.mktemp("fmi3")
    out = d / "Furuta3.fmu"
    args = ["fmu", "--fmi-version", "3", "-o", out]
    if params_toml is not None:
        (d / "rig.toml").write_text(params_toml)
        args += ["--params", d / "rig.toml"]
    run_cli(*args)
    return str(out)


@pytest.fixture(scope="module")
def fmu3(tmp_path_factory):
    return build3(tmp_path_factory)


@pytest.fixture(scope="module")
def voltage3(tmp_path_factory):
    return build3(tmp_path_factory, VOLTAGE_RIG)


def test_validate_fmu_reports_no_problems_for_fmi3_fmus(fmu3, voltage3, tmp_path_factory):
    for path in [fmu3, voltage3, build3(tmp_path_factory, CURRENT_RIG)]:
        problems = validate_fmu(path)
        print("validate_fmu", path, problems)
        assert problems == []


def test_the_description_is_fmi3_with_both_interfaces(fmu3, fmu_path):
    md = read_model_description(fmu3, validate=True)
    assert md.fmiVersion == "3.0"
    assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier == "Furuta"
    assert md.coSimulation.providesAdjointDerivatives and md.modelExchange.canGetAndSetFMUstate
    # FMPy 0.3.32 reads FMI 2.0's singular providesDirectionalDerivative only: the XML itself.
    with zipfile.ZipFile(fmu3) as z:
        xml = z.read("modelDescription.xml").decode()
    assert xml.count('providesDirectionalDerivatives="true"') == 2
    assert xml.count('providesAdjointDerivatives="true"') == 2
    assert md.guid == read_model_description(fmu_path).guid, "instantiationToken = the FMI 2.0 GUID"
    types = {v.name: v.type for v in md.modelVariables}
    assert types["theta0"] == "Float64" and types["counts0"] == "Int32" and types["cpr1"] == "Int32"
    assert [d.variable.name for d in md.derivatives] == DERIVATIVES
    assert [d.variable.derivative.name for d in md.derivatives] == STATES
    deps = {d.variable.name: sorted(v.name for v in d.dependencies) for d in md.derivatives}
    assert deps["der(theta0)"] == ["omega0"]
    assert deps["der(omega0)"] == ["omega0", "omega1", "tau", "theta0", "theta1"]


def check_reference(r, label):
    worst = 0.0
    for t, *x_ref in REFERENCE:
        row = at(r, t)
        for name, ref, tol in zip(STATES, x_ref, [1e-6, 1e-5, 1e-6, 1e-5]):
            err = abs(row[name] - ref)
            if name.startswith("theta"):
                worst = max(worst, err)
            assert err < tol, f"{label}: {name}({t}) = {row[name]!r}, reference {ref}"
    print(f"FMI 3.0 {label}: max angle error {worst:.1e} rad")
    return worst


def test_co_simulation_reproduces_the_papers_experiment_as_fmi2_does(fmu3, fmu_path):
    kw = dict(input=paper_pulse(), output_interval=1e-3, output=STATES + ["tau", "energy"])
    r3 = simulate_fmu(fmu3, fmi_type="CoSimulation", **kw)
    r2 = simulate_fmu(fmu_path, fmi_type="CoSimulation", **kw)
    assert r3["time"][-1] == pytest.approx(3.0, abs=1e-12)
    assert at(r3, 0.1)["tau"] == 0.17 and at(r3, 0.3)["tau"] == 0.0
    check_reference(r3, "Co-Simulation")
    for name in STATES + ["energy"]:
        assert np.max(np.abs(r3[name] - r2[name])) <= 1e-12, name


def test_cvode_reproduces_the_papers_experiment_through_fmi3(fmu3):
    r = simulate_fmu(fmu3, fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-10,
                     input=paper_pulse(), output_interval=1e-3, output=STATES + ["tau"], start_values=SPARSE_SAMPLES)
    assert r["time"][-1] == pytest.approx(3.0, abs=1e-12)
    assert check_reference(r, "Model Exchange (CVode, rtol 1e-10)") <= 1e-6


def test_the_voltage_fmu_runs_in_both_interfaces(voltage3):
    out = STATES + ["voltage", "current"]
    dtype = [("time", np.double), ("voltage", np.double)]
    pulse = np.array([(0.0, 6.0), (0.2, 6.0), (0.2, 0.0), (3.0, 0.0)], dtype=dtype)
    cs = simulate_fmu(voltage3, fmi_type="CoSimulation", input=pulse, output_interval=1e-3, output=out)
    me = simulate_fmu(voltage3, fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-10,
                      input=pulse, output_interval=1e-3, output=out, start_values=SPARSE_SAMPLES)
    assert np.max(np.abs(cs["omega0"])) > 1.0, "the pulse moves the arm"
    assert np.max(np.abs(cs["current"] - (cs["voltage"] - 0.05 * cs["omega0"]) / 2.0)) < 1e-12
    for t in [0.5, 1.0, 3.0]:
        for name, tol in zip(STATES, [1e-6, 1e-5, 1e-6, 1e-5]):
            assert abs(at(cs, t)[name] - at(me, t)[name]) < tol, f"{name}({t})"


def model_exchange_instance(fmu3, tmp_path):
    md = read_model_description(fmu3)
    unzipdir = extract(fmu3, unzipdir=str(tmp_path / "me"))
    fmu = FMU3Model(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier="Furuta", instanceName="me")
    fmu.instantiate()
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    fmu.updateDiscreteStates()
    fmu.enterContinuousTimeMode()
    return md, fmu, {v.name: v.valueReference for v in md.modelVariables}


def test_directional_and_adjoint_derivatives_match_central_differences(fmu3, tmp_path):
    md, fmu, vr = model_exchange_instance(fmu3, tmp_path)
    assert fmu.getNumberOfContinuousStates() == 4 and fmu.getNumberOfEventIndicators() == 0
    x, tau, h = [0.3, 1.7, 2.1, -3.2], 0.05, 1e-6
    unknowns = [vr[n] for n in DERIVATIVES + ["energy"]]
    knowns = STATES + ["tau"]

    def evaluate(xs, u):
        fmu.setContinuousStates((ctypes.c_double * 4)(*xs), 4)
        fmu.setFloat64([vr["tau"]], [u])
        dx = (ctypes.c_double * 4)()
        fmu.getContinuousStateDerivatives(dx, 4)
        return np.array(list(dx[:]) + fmu.getFloat64([vr["energy"]]))

    jacobian = np.zeros((len(unknowns), len(knowns)))
    worst = 0.0
    for j, known in enumerate(knowns):
        evaluate(x, tau)
        exact = np.array(fmu.getDirectionalDerivative(unknowns, [vr[known]], [1.0]))
        jacobian[:, j] = exact
        xp, xm, up, um = list(x), list(x), tau, tau
        if j < 4:
            xp[j] += h
            xm[j] -= h
        else:
            up, um = tau + h, tau - h
        fd = (evaluate(xp, up) - evaluate(xm, um)) / (2 * h)
        rel = np.abs(exact - fd) / np.maximum(np.maximum(np.abs(fd), np.abs(exact)), 1e-3)
        worst = max(worst, float(rel.max()))
        assert rel.max() < 1e-6, f"d / d {known}: {exact} vs {fd}"
    evaluate(x, tau)
    seed = [0.5, -2.0, 1.5, 0.25, 3.0]
    adjoint = fmu.getAdjointDerivative(unknowns, [vr[k] for k in knowns], seed, nSensitivity=len(knowns))
    assert np.allclose(adjoint, jacobian.T @ np.array(seed), rtol=1e-12, atol=1e-12)
    print(f"fmi3GetDirectionalDerivative vs central differences: max relative error {worst:.1e}")
    fmu.enterEventMode()
    fmu.terminate()
    fmu.freeInstance()


def test_do_step_reports_no_event_and_its_end_and_state_round_trips(fmu3, tmp_path):
    md = read_model_description(fmu3)
    unzipdir = extract(fmu3, unzipdir=str(tmp_path / "cs"))
    fmu = FMU3Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier="Furuta", instanceName="cs")
    fmu.instantiate()
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu.setFloat64([vr["tau"]], [0.17])
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    for k in range(10):
        event, terminate, early, last = fmu.doStep(currentCommunicationPoint=k * 1e-3, communicationStepSize=1e-3)
        assert (event, terminate, early) == (False, False, False)
        assert last == pytest.approx((k + 1) * 1e-3, abs=1e-15)
    blob = fmu.serializeFMUState(state := fmu.getFMUState())
    fmu.freeFMUState(state)
    before = fmu.getFloat64([vr[n] for n in STATES + ["time"]])
    fmu.doStep(currentCommunicationPoint=1e-2, communicationStepSize=0.1)
    restored = fmu.deserializeFMUState(blob)
    fmu.setFMUState(restored)
    fmu.freeFMUState(restored)
    assert fmu.getFloat64([vr[n] for n in STATES + ["time"]]) == before
    assert fmu.getInt32([vr["cpr0"]]) == [500]
    fmu.terminate()
    fmu.reset()
    fmu.freeInstance()
