"""The Furuta FMU's Model Exchange interface and its directional derivatives
in FMPy: CVode integrates fmi2GetDerivatives through the paper's experiment to
the reference table, the model description declares Model Exchange beside
Co-Simulation, and fmi2GetDirectionalDerivative agrees with central
differences of fmi2GetDerivatives."""

import ctypes

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Model, FMU2Slave
from fmpy.validation import validate_fmu

from test_fmpy import REFERENCE, SPARSE_SAMPLES, STATES, at, paper_pulse

DERIVATIVES = [f"der({s})" for s in STATES]


def test_validate_fmu_reports_no_problems_with_model_exchange(fmu_path):
    problems = validate_fmu(fmu_path)
    print("validate_fmu:", problems)
    assert problems == []


def test_model_exchange_is_declared_beside_co_simulation(fmu_path):
    md = read_model_description(fmu_path, validate=True)
    assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier == "Furuta"
    assert md.numberOfEventIndicators == 0 and md.numberOfContinuousStates == 4
    assert md.modelExchange.providesDirectionalDerivative and md.coSimulation.providesDirectionalDerivative
    assert md.modelExchange.canGetAndSetFMUstate and md.modelExchange.canSerializeFMUstate
    assert [d.variable.name for d in md.derivatives] == DERIVATIVES
    assert [d.variable.derivative.name for d in md.derivatives] == STATES
    deps = {d.variable.name: sorted(v.name for v in d.dependencies) for d in md.derivatives}
    assert deps["der(theta0)"] == ["omega0"] and deps["der(theta1)"] == ["omega1"]
    # theta0 through the arm spring k0 (0 by default, tunable).
    assert deps["der(omega0)"] == deps["der(omega1)"] == ["omega0", "omega1", "tau", "theta0", "theta1"]


def test_cvode_reproduces_the_papers_experiment(fmu_path):
    # The encoders sampled every 10 ms (SPARSE_SAMPLES): FMPy re-initialises CVode at every
    # event, and the default samples every 1 ms (the test of the counts below) add the restarts'
    # errors.
    r = simulate_fmu(fmu_path, fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-10,
                     input=paper_pulse(), output_interval=1e-3, output=STATES + ["tau"],
                     start_values=SPARSE_SAMPLES)
    assert r["time"][-1] == pytest.approx(3.0, abs=1e-12)
    assert at(r, 0.1)["tau"] == 0.17 and at(r, 0.3)["tau"] == 0.0
    worst = 0.0
    for t, *x_ref in REFERENCE:
        row = at(r, t)
        for name, ref, tol in zip(STATES, x_ref, [1e-6, 1e-5, 1e-6, 1e-5]):
            err = abs(row[name] - ref)
            if name.startswith("theta"):
                worst = max(worst, err)
            assert err < tol, f"{name}({t}) = {row[name]!r}, reference {ref}"
    print(f"Model Exchange (CVode, rtol 1e-10): max angle error {worst:.1e} rad")


def instantiate(cls, fmu_path, tmp_path, name):
    md = read_model_description(fmu_path)
    unzipdir = extract(fmu_path, unzipdir=str(tmp_path / name))
    fmu = cls(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier="Furuta", instanceName=name)
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    return md, fmu, {v.name: v.valueReference for v in md.modelVariables}


def test_directional_derivatives_match_central_differences(fmu_path, tmp_path):
    md, fmu, vr = instantiate(FMU2Model, fmu_path, tmp_path, "me")
    fmu.newDiscreteStates()
    fmu.enterContinuousTimeMode()
    x = [0.3, 1.7, 2.1, -3.2]
    tau = 0.05
    fmu.setReal([vr["tau"]], [tau])
    unknowns = [vr[n] for n in DERIVATIVES]
    knowns = STATES + ["tau"]

    def derivatives(xs, u):
        fmu.setContinuousStates((ctypes.c_double * 4)(*xs), 4)
        fmu.setReal([vr["tau"]], [u])
        dx = (ctypes.c_double * 4)()
        fmu.getDerivatives(dx, 4)
        return np.array(dx[:])

    worst = 0.0
    h = 1e-6
    for j, known in enumerate(knowns):
        derivatives(x, tau)
        exact = np.array(fmu.getDirectionalDerivative(unknowns, [vr[known]], [1.0]))
        xp, xm, up, um = list(x), list(x), tau, tau
        if j < 4:
            xp[j] += h
            xm[j] -= h
        else:
            up, um = tau + h, tau - h
        fd = (derivatives(xp, up) - derivatives(xm, um)) / (2 * h)
        rel = np.abs(exact - fd) / np.maximum(np.maximum(np.abs(fd), np.abs(exact)), 1e-3)
        worst = max(worst, float(rel.max()))
        assert rel.max() < 1e-6, f"d der / d {known}: {exact} vs {fd}"
    # A combined seed is the Jacobian times the seed.
    derivatives(x, tau)
    seed = [0.5, -2.0, 1.5, 0.25, 3.0]
    combined = np.array(fmu.getDirectionalDerivative(unknowns, [vr[k] for k in knowns], seed))
    columns = sum(s * np.array(fmu.getDirectionalDerivative(unknowns, [vr[k]], [1.0])) for k, s in zip(knowns, seed))
    assert np.allclose(combined, columns, rtol=1e-12, atol=1e-12)
    print(f"fmi2GetDirectionalDerivative vs central differences: max relative error {worst:.1e}")
    fmu.terminate()
    fmu.freeInstance()


def test_co_simulation_gives_directional_derivatives_of_its_outputs(fmu_path, tmp_path):
    md, fmu, vr = instantiate(FMU2Slave, fmu_path, tmp_path, "cs")
    fmu.setReal([vr["tau"]], [0.17])
    for k in range(100):
        fmu.doStep(currentCommunicationPoint=k * 1e-3, communicationStepSize=1e-3)
    theta1, omega0, omega1 = fmu.getReal([vr["theta1"], vr["omega0"], vr["omega1"]])
    p = {v.name: float(v.start) for v in md.modelVariables if v.causality == "parameter" and v.type == "Real"}
    # dE/domega1 of K = 1/2 J1 w1^2 + 1/2 m1 ((l1 w1)^2 + 2 w0 w1 L0 l1 cos th1 + ...): closed form.
    expected = p["J1"] * omega1 + p["m1"] * (p["l1"] ** 2 * omega1 + omega0 * p["L0"] * p["l1"] * np.cos(theta1))
    (de,) = fmu.getDirectionalDerivative([vr["energy"]], [vr["omega1"]], [1.0])
    assert de == pytest.approx(expected, rel=1e-12)
    assert fmu.getDirectionalDerivative([vr["theta0"]], [vr["theta0"], vr["tau"]], [2.0, 5.0]) == [2.0]
    fmu.terminate()
    fmu.freeInstance()


def test_fmu_state_round_trip_in_model_exchange(fmu_path, tmp_path):
    md, fmu, vr = instantiate(FMU2Model, fmu_path, tmp_path, "state")
    fmu.newDiscreteStates()
    fmu.enterContinuousTimeMode()
    fmu.setTime(0.25)
    fmu.setContinuousStates((ctypes.c_double * 4)(0.1, 0.2, 3.0, -0.4), 4)
    blob = fmu.serializeFMUstate(state := fmu.getFMUstate())
    fmu.freeFMUstate(state)
    before = fmu.getReal([vr[n] for n in STATES + DERIVATIVES + ["time"]])
    fmu.setContinuousStates((ctypes.c_double * 4)(5.0, 6.0, 7.0, 8.0), 4)
    restored = fmu.deSerializeFMUstate(blob)
    fmu.setFMUstate(restored)
    fmu.freeFMUstate(restored)
    assert fmu.getReal([vr[n] for n in STATES + DERIVATIVES + ["time"]]) == before
    fmu.enterEventMode()
    fmu.terminate()
    fmu.freeInstance()


def build(version, params, tmp_path_factory, name):
    """An FMU of FMI `version` (2 or 3) built with the parameter file text `params`."""
    from conftest import run_cli

    d = tmp_path_factory.mktemp(name)
    args = ["fmu", "--fmi-version", str(version), "-o", d / "Furuta.fmu"]
    if params:
        (d / "params.toml").write_text(params)
        args[3:3] = ["--params", d / "params.toml"]
    run_cli(*args)
    return str(d / "Furuta.fmu")


RIGS = {
    "torque": "",
    "current": 'drive = "current"\nkm = 0.05\ni_max = 2.5\n',
    "voltage": 'drive = "voltage"\nkm = 0.05\nRm = 2.0\nv_max = 12.0\n',
    "current_loop": 'drive = "current"\nkm = 0.05\ni_max = 2.5\nwc = 200.0\n',
    "inductance": 'drive = "voltage"\nkm = 0.05\nRm = 2.0\nLm = 1e-3\nv_max = 12.0\n',
}


@pytest.mark.parametrize("version", [2, 3], ids=["fmi2", "fmi3"])
@pytest.mark.parametrize("rig", list(RIGS))
def test_every_fmu_validates_and_state_outputs_depend_on_their_states(version, rig, tmp_path_factory):
    path = build(version, RIGS[rig], tmp_path_factory, f"{rig}{version}")
    problems = validate_fmu(path)
    print(f"validate_fmu {rig} FMI {version}.0:", problems)
    assert problems == []
    md = read_model_description(path, validate=True)
    states = {d.variable.derivative.name for d in md.derivatives}
    assert states >= set(STATES) and len(states) == md.numberOfContinuousStates
    # An output that is a continuous state depends on that state, a known of Outputs (FMI 2.0.4
    # §2.2.8, FMI 3.0 §2.4.8): never the empty list, which says "on none of the knowns".
    deps = {u.variable.name: [v.name for v in u.dependencies] for u in md.outputs}
    for s in states:
        assert deps[s] == [s], f"{s}: {deps[s]}"
    assert deps["counts0"] == ["theta0"] and deps["counts1"] == ["theta1"]
    period = next(v for v in md.modelVariables if v.name == "encoder_period")
    assert (period.causality, period.variability, float(period.start), period.unit) == ("parameter", "fixed", 1e-3, "s")


def test_model_exchange_counts_change_only_at_the_encoders_time_events(fmu_path):
    md = read_model_description(fmu_path)
    cpr = {v.name: int(v.start) for v in md.modelVariables if v.name in ("cpr0", "cpr1")}
    period = 1e-3
    r = simulate_fmu(fmu_path, fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-10,
                     input=paper_pulse(), output_interval=2.5e-4, output=STATES + ["counts0", "counts1"])
    t = r["time"]
    changes = 0
    for name, angle, lines in [("counts0", "theta0", cpr["cpr0"]), ("counts1", "theta1", cpr["cpr1"])]:
        c = r[name]
        for i in np.nonzero(np.diff(c))[0] + 1:
            # A change is recorded between the rows FMPy records before and after an event, at
            # one of the time events k * encoder_period.
            k = round(t[i] / period)
            assert t[i] == t[i - 1] and abs(t[i] - k * period) < 1e-12, f"{name} changed at t = {t[i]!r}"
            assert c[i] == np.floor(r[angle][i] / (2 * np.pi) * 4 * lines), f"{name} at t = {t[i]}"
            changes += 1
        # Between events (the output points 0.25, 0.5, 0.75 ms past each) the count is the last sample's.
        off_grid = np.abs(t / period - np.round(t / period)) > 1e-6
        assert off_grid.sum() > 5000
        for i in np.nonzero(off_grid)[0]:
            assert c[i] == c[i - 1], f"{name} between events at t = {t[i]}"
    assert changes > 1000, changes
    worst = 0.0
    for t_ref, *x_ref in REFERENCE:
        row = at(r, t_ref)
        for name, ref in zip(STATES[::2], x_ref[::2]):
            worst = max(worst, abs(row[name] - ref))
    print(f"Model Exchange with the encoders' time events (CVode, rtol 1e-10): max angle error {worst:.1e} rad")
    # 3.9e-6 rad measured: FMPy re-initialises CVode at each of the 3000 events (and returns
    # there from an interpolation past the event); with samples every 10 ms it is 3.9e-7 rad,
    # at rtol 1e-11 every 1 ms 7.5e-7 rad.
    assert worst < 5e-6


def test_model_exchange_time_only_moves_forward(fmu_path, tmp_path):
    md, fmu, vr = instantiate(FMU2Model, fmu_path, tmp_path, "time")
    info = fmu.newDiscreteStates()
    assert info[4] and info[5] == 1e-3, info
    fmu.enterContinuousTimeMode()
    for t in (0.1, 0.2, 0.3):
        fmu.setTime(t)
        fmu.completedIntegratorStep()
    from fmpy.fmi1 import FMICallException

    for t in (-1.0, 0.15):
        with pytest.raises(FMICallException):
            fmu.setTime(t)
    assert fmu.getReal([vr["time"]]) == [0.3]
    fmu.setTime(0.2)
    fmu.terminate()
    fmu.freeInstance()
