"""Drive FMUs whose motor current is a state, in FMPy: `furuta fmu --params` with a motor
inductance (Lm > 0, the QUBE-Servo 2 of resources/rigs/qube-servo-2-inductance.toml) or a
current loop of finite bandwidth (wc > 0) gives FMI 2.0 and FMI 3.0 FMUs that FMPy validates
without problems, with five continuous states (the motor current i the fifth), and whose
Co-Simulation and Model Exchange (FMPy's CVode, an independent integrator) agree."""

import numpy as np
import pytest
from conftest import REPO, run_cli
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu
from test_fmpy import SPARSE_SAMPLES

QUBE = REPO / "resources" / "rigs" / "qube-servo-2-inductance.toml"
LOOP_RIG = 'b0 = 4e-4\nfc0 = 3e-3\nb1 = 2e-5\nfc1 = 1e-4\ndrive = "current"\nkm = 0.05\ni_max = 2\nwc = 200\n'
STATES = ["theta0", "omega0", "theta1", "omega1", "current"]


def build(tmp_path_factory, params, version):
    """The FMU of FMI `version` (2 or 3) that `furuta fmu` writes for the parameter file `params`."""
    d = tmp_path_factory.mktemp(f"five{version}")
    out = d / "Furuta.fmu"
    run_cli("fmu", "--fmi-version", str(version), "--params", params, "-o", out)
    return str(out)


@pytest.fixture(scope="module")
def loop_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("loop") / "loop.toml"
    path.write_text(LOOP_RIG)
    return path


@pytest.fixture(scope="module", params=[2, 3], ids=["fmi2", "fmi3"])
def qube_fmu(request, tmp_path_factory):
    return build(tmp_path_factory, QUBE, request.param)


@pytest.fixture(scope="module", params=[2, 3], ids=["fmi2", "fmi3"])
def loop_fmu(request, tmp_path_factory, loop_file):
    return build(tmp_path_factory, loop_file, request.param)


def pulse(name, amplitude):
    """`amplitude` on the input `name` over [0, 0.2 s), then 0, to 3 s."""
    dtype = [("time", np.double), (name, np.double)]
    return np.array([(0.0, amplitude), (0.2, amplitude), (0.2, 0.0), (3.0, 0.0)], dtype=dtype)


def derivatives(md):
    """The names of the state derivatives in ModelStructure, and of their states."""
    return [(d.variable.name, d.variable.derivative.name) for d in md.derivatives]


def test_five_state_fmus_validate_without_problems(qube_fmu, loop_fmu):
    for path in [qube_fmu, loop_fmu]:
        assert validate_fmu(path) == []
        md = read_model_description(path, validate=True)
        assert derivatives(md) == [(f"der({s})", s) for s in STATES]
        v = {sv.name: sv for sv in md.modelVariables}
        assert (v["current"].causality, v["current"].initial, float(v["current"].start)) == ("output", "exact", 0.0)
        assert (v["der(current)"].unit,) == ("A/s",)
    v = {sv.name: sv for sv in read_model_description(qube_fmu).modelVariables}
    assert float(v["Lm"].start) == 1.16e-3 and v["Lm"].unit == "H"
    # Lm must be > 0 in this FMU: its description does not offer 0 (the quasi-static motor).
    assert "> 0" in v["Lm"].description and "quasi-static" not in v["Lm"].description
    w = {sv.name: sv for sv in read_model_description(loop_fmu).modelVariables}
    assert "> 0" in w["wc"].description and "ideal" not in w["wc"].description
    assert (float(v["km"].start), float(v["Rm"].start), float(v["v_max"].start)) == (0.042, 8.4, 10.0)


def test_the_torque_depends_on_the_current_state_only(qube_fmu):
    md = read_model_description(qube_fmu)
    outputs = {u.variable.name: sorted(d.name for d in u.dependencies) for u in md.outputs}
    assert outputs["tau"] == ["current"]
    assert outputs["current"] == ["current"], "the output is the continuous state itself, a known"
    ders = {u.variable.name: sorted(d.name for d in u.dependencies) for u in md.derivatives}
    assert ders["der(current)"] == ["current", "omega0", "voltage"]
    assert ders["der(omega0)"] == ["current", "omega0", "omega1", "theta0", "theta1"]


def test_co_simulation_and_cvode_agree_for_the_qube_with_inductance(qube_fmu):
    agree(qube_fmu, "qube", "voltage", 8.0)


def test_co_simulation_and_cvode_agree_for_the_current_loop(loop_fmu):
    agree(loop_fmu, "loop", "current_command", 3.0)


def agree(path, which, name, amplitude):
    """CS and ME (CVode, rtol 1e-10) of the FMU at `path` under a 0.2 s pulse of `amplitude`
    on its input `name` agree to 1e-6 rad at 0.1-3 s."""
    out = STATES + ["tau"]
    cs = simulate_fmu(path, fmi_type="CoSimulation", input=pulse(name, amplitude), output_interval=1e-3,
                      relative_tolerance=1e-10, output=out)
    me = simulate_fmu(path, fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-10,
                      input=pulse(name, amplitude), output_interval=1e-3, output=out, start_values=SPARSE_SAMPLES)
    assert cs["time"][-1] == pytest.approx(3.0, abs=1e-12)
    assert np.max(np.abs(cs["theta1"] - np.pi)) > 0.3, "the pulse swings the pendulum"
    assert np.max(np.abs(cs["current"])) > 0.3, "a current flows"
    assert np.max(np.abs(cs["tau"] - cs["current"] * (0.042 if which == "qube" else 0.05))) < 1e-15
    worst = {}
    for t in [0.1, 0.2, 0.5, 1.0, 2.0, 3.0]:
        a = cs[int(np.argmin(np.abs(cs["time"] - t)))]
        b = me[int(np.argmin(np.abs(me["time"] - t)))]
        assert abs(a["time"] - t) < 1e-12 and abs(b["time"] - t) < 1e-12
        for s in ["theta0", "theta1"]:
            worst[s] = max(worst.get(s, 0.0), abs(a[s] - b[s]))
    print(f"{which}: CS vs CVode, max |difference| at 0.1-3 s:", worst)
    assert max(worst.values()) <= 1e-6, worst


def qube_rhs(y, v):
    """The five-state QUBE (qube-servo-2-inductance.toml, no friction) written out here from the
    paper's eqs. (10)-(11) and Lm di/dt = clamp(v, +-v_max) - Rm i - km dtheta0/dt, independently
    of the FMU's code: the derivative of (theta0, omega0, theta1, omega1, i)."""
    I0, L0, m1, l1, J1, g = 2.3339166666666672e-4, 0.085, 0.024, 0.0645, 3.3282e-5, 9.81
    km, Rm, Lm, v_max = 0.042, 8.4, 1.16e-3, 10.0
    _, w0, th1, w1, i = y
    s, c = np.sin(th1), np.cos(th1)
    M = np.array([[I0 + m1 * L0**2 + m1 * l1**2 * s * s, m1 * L0 * l1 * c], [m1 * L0 * l1 * c, J1 + m1 * l1**2]])
    rhs = np.array([km * i - 2 * m1 * l1**2 * s * c * w1 * w0 + m1 * L0 * l1 * s * w1**2,
                    m1 * l1**2 * s * c * w0**2 + m1 * g * l1 * s])
    a0, a1 = np.linalg.solve(M, rhs)
    return [w0, a0, w1, a1, (min(max(v, -v_max), v_max) - Rm * i - km * w0) / Lm]


# A voltage that changes at multiples of 0.1 s only, beyond the +-10 V limit on [0.5, 0.6).
VOLTAGE_STEPS = [(0.0, 8.0), (0.2, -6.0), (0.5, 12.0), (0.6, 0.0)]


def voltage_at(t):
    return [v for (t0, v) in VOLTAGE_STEPS if t0 <= t + 1e-12][-1]


TIMES = [0.5, 1.0, 2.0, 3.0]


@pytest.fixture(scope="module")
def qube_reference():
    """scipy's DOP853 (rtol 1e-13) of `qube_rhs` under VOLTAGE_STEPS from hanging at rest: the
    five states at each of TIMES."""
    from scipy.integrate import solve_ivp
    ref, y = {}, [0.0, 0.0, np.pi, 0.0, 0.0]
    edges = [t for t, _ in VOLTAGE_STEPS] + [3.0]
    for a, b, (_, v) in zip(edges[:-1], edges[1:], VOLTAGE_STEPS):
        r = solve_ivp(lambda t, y: qube_rhs(y, v), (a, b), y, method="DOP853", rtol=1e-13, atol=1e-14,
                      dense_output=True)
        ref.update({t: r.sol(t) for t in TIMES if a < t <= b})
        y = r.y[:, -1]
    return ref


@pytest.mark.parametrize("h", [1e-4, 1e-3, 1e-2, 0.1])
def test_co_simulation_of_the_stiff_qube_motor_is_exact_at_every_communication_step(qube_fmu, qube_reference, h):
    """fmi2DoStep / fmi3DoStep of the QUBE with Lm/Rm = 0.138 ms, communication steps of 0.1 ms to
    0.1 s, against scipy's DOP853 (rtol 1e-13) of the model written out above: the step size does
    not limit the accuracy (the FMU's error-controlled integrator subdivides)."""
    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave
    from fmpy.fmi3 import FMU3Slave
    times, ref = TIMES, qube_reference
    md = read_model_description(qube_fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    three = md.fmiVersion.startswith("3")
    slave = (FMU3Slave if three else FMU2Slave)(guid=md.guid, unzipDirectory=extract(qube_fmu),
                                                 modelIdentifier=md.coSimulation.modelIdentifier, instanceName="q")
    slave.instantiate()
    if three:
        slave.enterInitializationMode(startTime=0.0)
    else:
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
    slave.exitInitializationMode()
    set_real, get_real = (slave.setFloat64, slave.getFloat64) if three else (slave.setReal, slave.getReal)
    worst = np.zeros(5)
    n = int(round(3.0 / h))
    for k in range(n):
        set_real([vr["voltage"]], [voltage_at(k * h)])
        slave.doStep(k * h, h)
        for t in times:
            if abs((k + 1) * h - t) < 1e-9:
                x = np.array(get_real([vr[s] for s in STATES]))
                worst = np.maximum(worst, np.abs(x - ref[t]))
    slave.terminate()
    slave.freeInstance()
    print(f"h = {h:g} s: max |FMU - DOP853| at 0.5-3 s:", dict(zip(STATES, worst)))
    assert max(abs(ref[t][1]) for t in times) > 1.0, "the arm turns"
    assert worst[[0, 2]].max() <= 1e-9 and worst[[1, 3]].max() <= 1e-8 and worst[4] <= 1e-6, worst
