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
    assert outputs["current"] == []
    ders = {u.variable.name: sorted(d.name for d in u.dependencies) for u in md.derivatives}
    assert ders["der(current)"] == ["current", "omega0", "voltage"]
    assert ders["der(omega0)"] == ["current", "omega0", "omega1", "theta1"]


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
                      input=pulse(name, amplitude), output_interval=1e-3, output=out)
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
