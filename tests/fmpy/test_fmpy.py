"""The Furuta FMU in FMPy, the reference importer: it validates without
problems, reproduces the paper's experiment, and honours start values and
baked parameters."""

import math

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy import extract
from fmpy.validation import validate_fmu

# SEED.md: independent DOP853 solution (tolerance 1e-13) of the paper's experiment.
REFERENCE = [
    (0.2, 2.442770492, 16.350494708, 5.114448771, 8.452987219),
    (0.5, 8.246068718, 24.825131314, 3.872705231, 9.171351726),
    (1.0, 17.889288389, 16.050959034, 4.915409918, 10.662695730),
    (2.0, 36.884164664, 15.808038282, 4.457467603, -12.471104678),
    (3.0, 56.438953137, 19.862566922, 4.296623577, 12.353177153),
]
STATES = ["theta0", "omega0", "theta1", "omega1"]

# Model Exchange runs that check the integration against a reference sample the encoders every
# 10 ms instead of the default 1 ms: FMPy re-initialises CVode at every time event, and 3000 of
# them in the paper's 3 s add 3.9e-6 rad to the angles at rtol 1e-10 (3.9e-7 rad at 10 ms).
# test_model_exchange.py runs the default samples and checks the counts.
SPARSE_SAMPLES = {"encoder_period": 0.01}


def paper_pulse():
    """tau = 0.17 N.m on [0, 0.2 s), then 0. Two rows at t = 0.2 make a step:
    FMPy's Input takes the value after the event there, and holds it constant
    over each communication step (it sets the input at the step's start)."""
    dtype = [("time", np.double), ("tau", np.double)]
    return np.array([(0.0, 0.17), (0.2, 0.17), (0.2, 0.0), (3.0, 0.0)], dtype=dtype)


def simulate(path, **kwargs):
    kwargs.setdefault("output_interval", 1e-3)
    kwargs.setdefault("output", STATES + ["energy", "counts0", "counts1", "tau"])
    return simulate_fmu(path, fmi_type="CoSimulation", **kwargs)


def at(result, t):
    i = int(np.argmin(np.abs(result["time"] - t)))
    assert abs(result["time"][i] - t) < 1e-12, f"no sample at {t} s"
    return result[i]


def test_validate_fmu_reports_no_problems(fmu_path):
    assert validate_fmu(fmu_path) == []


def test_model_description_as_fmpy_reads_it(fmu_path):
    md = read_model_description(fmu_path, validate=True)
    assert md.fmiVersion == "2.0"
    cs = md.coSimulation
    assert cs.modelIdentifier == "Furuta"
    assert cs.canHandleVariableCommunicationStepSize
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
    exp = md.defaultExperiment
    assert (float(exp.startTime), float(exp.stopTime), float(exp.stepSize), float(exp.tolerance)) == (0, 3, 1e-3, 1e-8)
    v = {sv.name: sv for sv in md.modelVariables}
    assert {"time", "tau", "I0", "L0", "m1", "l1", "J1", "g", "b0", "fc0", "b1", "fc1", "eps", "cpr0", "cpr1",
            "theta0", "omega0", "theta1", "omega1", "energy", "counts0", "counts1",
            "der(theta0)", "der(omega0)", "der(theta1)", "der(omega1)", "encoder_period",
            "k0", "tau_bias", "fs0", "fs1", "vs0", "vs1"} == set(v)
    assert (v["tau"].causality, v["tau"].unit, float(v["tau"].start)) == ("input", "N.m", 0.0)
    assert (v["theta1"].causality, v["theta1"].initial, float(v["theta1"].start)) == ("output", "exact", math.pi)
    assert v["b0"].variability == "tunable" and v["I0"].variability == "fixed"
    assert (v["counts1"].type, v["cpr1"].type, int(v["cpr1"].start)) == ("Integer", "Integer", 1024)
    assert v["energy"].unit == "J" and v["J1"].unit == "kg.m2"


def test_papers_experiment_matches_the_reference(fmu_path):
    r = simulate(fmu_path, input=paper_pulse())
    assert r["time"][-1] == pytest.approx(3.0, abs=1e-12)
    assert at(r, 0.1)["tau"] == 0.17 and at(r, 0.3)["tau"] == 0.0
    for t, *x_ref in REFERENCE:
        row = at(r, t)
        for name, ref, tol in zip(STATES, x_ref, [1e-6, 1e-5, 1e-6, 1e-5]):
            assert abs(row[name] - ref) < tol, f"{name}({t}) = {row[name]!r}, reference {ref}"
    # The encoder outputs follow the angles (x4 quadrature of 500 and 1024 CPR).
    row = at(r, 3.0)
    assert row["counts0"] == math.floor(row["theta0"] / (2 * math.pi) * 2000)
    assert row["counts1"] == math.floor(row["theta1"] / (2 * math.pi) * 4096)


def test_a_parameter_start_value_takes_effect(fmu_path):
    r = simulate(fmu_path, input=paper_pulse(), start_values={"m1": 0.05, "b0": 1e-4},
                 output=STATES + ["m1", "b0"])
    assert r["m1"][0] == 0.05 and r["m1"][-1] == 0.05
    assert r["b0"][-1] == 1e-4
    theta0 = at(r, 3.0)["theta0"]
    assert abs(theta0 - REFERENCE[-1][1]) > 0.1, "another mass and friction give another motion"


def test_an_initial_state_start_value_takes_effect(fmu_path):
    # Released from 3 rad (near hanging) with the arm turning: a free, frictionless swing.
    r = simulate(fmu_path, start_values={"theta1": 3.0, "omega0": 1.0}, stop_time=1.0,
                 output=STATES + ["energy"])
    assert (r["theta1"][0], r["omega0"][0], r["theta0"][0]) == (3.0, 1.0, 0.0)
    assert np.ptp(r["theta1"]) > 0.1, "the pendulum swings"
    assert np.ptp(r["energy"]) < 1e-7, "no input, no friction: energy is conserved"


def test_without_start_values_the_state_starts_hanging_at_rest(fmu_path):
    r = simulate(fmu_path, stop_time=0.5)
    assert r["theta1"][0] == math.pi and r["theta0"][0] == 0.0
    # sin(pi) is 1.2e-16 in floating point, so "at rest" holds to rounding only.
    assert np.max(np.abs(r["theta1"] - math.pi)) < 1e-12 and np.max(np.abs(r["theta0"])) < 1e-12


def test_baked_parameters_are_used_without_start_values(build_fmu, fmu_path):
    baked = build_fmu("m1 = 0.05\nb1 = 1e-4\nfc0 = 2e-3\n")
    assert validate_fmu(baked) == []
    md = read_model_description(baked)
    starts = {v.name: v.start for v in md.modelVariables}
    assert (float(starts["m1"]), float(starts["b1"]), float(starts["fc0"]), float(starts["l1"])) == (0.05, 1e-4, 2e-3, 0.1475)
    table1 = read_model_description(fmu_path).guid
    assert md.guid != table1, "another description, another GUID"
    assert md.guid[:19] == table1[:19], "the same interface: the same structural part"
    r = simulate(baked, input=paper_pulse(), stop_time=1.0, output=["m1", "b1", "fc0", "theta0"])
    assert (r["m1"][0], r["b1"][0], r["fc0"][0]) == (0.05, 1e-4, 2e-3)
    default = simulate(fmu_path, input=paper_pulse(), stop_time=1.0, output=["theta0"])
    assert abs(r["theta0"][-1] - default["theta0"][-1]) > 0.1


def test_state_serialization_round_trip_through_fmpy(fmu_path, tmp_path):
    md = read_model_description(fmu_path)
    unzipdir = extract(fmu_path, unzipdir=str(tmp_path / "unzipped"))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier="Furuta", instanceName="a")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.setReal([vr["tau"]], [0.17])
    for k in range(100):
        fmu.doStep(currentCommunicationPoint=k * 1e-3, communicationStepSize=1e-3)
    state = fmu.getFMUstate()
    blob = fmu.serializeFMUstate(state)
    fmu.freeFMUstate(state)
    for k in range(100, 300):
        fmu.doStep(currentCommunicationPoint=k * 1e-3, communicationStepSize=1e-3)
    expected = fmu.getReal([vr[n] for n in STATES])
    restored = fmu.deSerializeFMUstate(blob)
    fmu.setFMUstate(restored)
    fmu.freeFMUstate(restored)
    assert fmu.getReal([vr["time"]]) == [pytest.approx(0.1, abs=1e-15)]
    for k in range(100, 300):
        fmu.doStep(currentCommunicationPoint=k * 1e-3, communicationStepSize=1e-3)
    assert fmu.getReal([vr[n] for n in STATES]) == expected
    with pytest.raises(FMICallException):
        fmu.deSerializeFMUstate(blob[:-3])
    fmu.terminate()
    fmu.freeInstance()


def test_errors_reach_fmpys_logger_as_text(fmu_path, tmp_path, capsys):
    md = read_model_description(fmu_path)
    unzipdir = extract(fmu_path, unzipdir=str(tmp_path / "unzipped"))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier="Furuta", instanceName="b")
    fmu.instantiate(loggingOn=True)
    with pytest.raises(FMICallException) as e:
        fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
    assert e.value.status == 3
    out = capsys.readouterr().out
    assert "[ERROR] fmi2DoStep: not allowed in mode Instantiated" in out, out
    fmu.freeInstance()


def test_other_start_values_other_guids_all_instantiate_and_a_tampered_guid_is_refused(build_fmu, fmu_path, tmp_path):
    """Two FMUs that differ only in start values (a parameter, the encoder lines) carry
    different GUIDs; FMPy instantiates each; a GUID whose structural part was changed is
    refused at fmi2Instantiate."""
    friction = build_fmu("b0 = 1e-4\n")
    encoders = build_fmu("b0 = 1e-4\ncpr0 = 250\ncpr1 = 2048\n")
    guids = [read_model_description(f).guid for f in (fmu_path, friction, encoders)]
    assert len(set(guids)) == 3, guids
    assert validate_fmu(encoders) == []
    starts = {v.name: v.start for v in read_model_description(encoders).modelVariables}
    assert (int(starts["cpr0"]), int(starts["cpr1"])) == (250, 2048)
    r = simulate(encoders, input=paper_pulse(), stop_time=1.0, output=["cpr0", "cpr1", "theta1", "counts1"])
    assert (r["cpr0"][-1], r["cpr1"][-1]) == (250, 2048)
    assert abs(r["counts1"][-1] - r["theta1"][-1] / (2 * math.pi) * 4 * 2048) <= 1.0
    for i, path in enumerate((friction, encoders)):
        md = read_model_description(path)
        unzipdir = extract(path, unzipdir=str(tmp_path / f"unzipped{i}"))
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier="Furuta", instanceName="g")
        fmu.instantiate()
        fmu.freeInstance()
        flipped = "1" if md.guid[1] == "0" else "0"
        tampered = FMU2Slave(guid="{" + flipped + md.guid[2:], unzipDirectory=unzipdir, modelIdentifier="Furuta",
                             instanceName="t")
        with pytest.raises(Exception):
            tampered.instantiate()
