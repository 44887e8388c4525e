"""The Furuta FMU (FMI 2.0 Co-Simulation) in importers of other ecosystems than FMPy:
libcosim (the Open Simulation Platform's co-simulation engine, through `libcosimpy`),
Ecos (through `ecospy`) and fmu-manipulation-toolbox (its FMI checker `fmutool -check`,
and its FMU container, an FMU that runs other FMUs, here run by FMPy).

The FMI 3.0 FMU (`furuta fmu --fmi-version 3`, Co-Simulation) runs in Ecos (ecospy 0.7.2
reads FMI 3.0, "partial support" in its description, and runs the same tests as for the
FMI 2.0 FMU) and passes `fmutool -check` (fmu-manipulation-toolbox 2.0 checks FMI 3.0
against fmi3ModelDescription.xsd and the standard's rules). libcosimpy 0.0.6 does not
take FMI 3.0: its library looks up only fmiGetVersion and fmi2GetVersion, libcosim's
issue #741 ("Implement partial FMI 3.0 support") is open, and `add_local_slave` of the
FMI 3.0 FMU ends the Python process with a segmentation fault (tried), so it has no test.

Each simulator runs the paper's experiment (0.17 N.m on [0, 0.2 s), 1 ms steps, to 3 s)
and meets the reference table of test_fmpy.py to 1e-6 rad, agrees with FMPy's run of the
same FMU at every step to 1e-12, and runs two instances of the FMU side by side in one
simulation (another input and another pendulum mass on the second), each matching its own
single-instance run exactly. The checker reports the FMUs compliant and broken copies not.

How each importer feeds an input (measured here, step by step):
- FMPy (`simulate_fmu` with an input table): fmi2SetReal at the step's start with the
  table's value at that time; a step at t = 0.2 s in the table (two rows at 0.2) acts
  from the step [0.2, 0.201) on. The FMU holds the input over the step.
- libcosim, a value given by the override manipulator (`slave_real_values`) before
  `step()`: set at the start of that step, like FMPy.
- Ecos, a value given by `set_real` before `step()`: set at the start of that step, like
  FMPy (the FMI 2.0 and the FMI 3.0 FMU alike).
- libcosim and Ecos, an input fed by a connection from another FMU's output: the output
  the source had at the end of the previous step, so the input lags the source by one
  step. A source holding the pulse on [0, 0.2 s) gives the plant the pulse on
  [1 ms, 0.201 s) (measured: the plant's arm angle after the first step is that of a zero
  input, and its run is FMPy's run of the pulse one step later). The reference is met when
  the source carries the pulse one step earlier, on [-1 ms, 0.199 s): its start value is
  the pulse's amplitude (the output the plant gets in its first step) and its command
  falls to 0 one step before 0.2 s.
- fmu-manipulation-toolbox's container: FMPy sets the container's inputs at the step's
  start and the container passes them to its FMUs before their step, like FMPy. A link
  between two of its FMUs lags one step in the default (parallel) mode: the plant gets
  the source's output of the previous step, in the first step the source's output after
  initialization (where FMPy has set the input's value at t = 0), so the paper's command
  gives the plant the pulse on [0, 0.201 s); the command falling to 0 one step earlier,
  at 0.199 s, meets the reference. In sequential mode the source steps first and the plant
  gets its output of the same step: no lag.
The source in those tests is a current-drive FMU with km = 1 N.m/A and an ideal current
loop, whose output `tau` is the command it was stepped with (a relay).

The libcosim wheel's FMI Library logs "Start attribute is required for this causality,
variability and initial combination" while it reads the model description: its parser
demands a start value for the independent variable `time`, which FMI 2.0 forbids (fixed in
later FMI Library releases); the variable is read all the same.
Ecos prints "Function "fmi3GetVersion" is not provided by this FMU." for the FMI 3.0 FMU
before its "Loading FMI version 3...": its fmi4c calls the stand-in it keeps for a function
before it has loaded the library; the FMU exports fmi3GetVersion, and the run is right.
"""

import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu

from test_fmi3 import build3
from test_fmpy import REFERENCE, STATES

from ecospy import EcosLib, EcosSimulation, EcosSimulationStructure
from fmu_manipulation_toolbox.assembly import AssemblyNode
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimManipulator import CosimManipulator
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

log_output_level(CosimLogLevel.ERROR)
EcosLib.set_log_level("warn")

H = 1e-3  # communication step [s]
N = 3000  # steps to 3 s
AMPLITUDE = 0.17  # the paper's pulse [N.m]
PULSE_STEPS = 200  # the pulse's steps: [0, 0.2 s) in 1 ms steps
# The second instance: another pendulum mass [kg] and another pulse [N.m] on [0, 0.3 s).
OTHER_M1, OTHER_AMPLITUDE, OTHER_STEPS = 0.05, -0.1, 300
# The relay: a current drive with km = 1 N.m/A and an ideal loop outputs tau = its command.
RELAY_RIG = 'drive = "current"\nkm = 1.0\n'
OUT = STATES + ["tau"]


def pulse(amplitude, steps, shift=0):
    """The input of step k (on [k h, (k+1) h)): `amplitude` for k + shift < `steps`, else 0."""
    return lambda k: amplitude if k + shift < steps else 0.0


def fmpy_run(fmu, amplitude=AMPLITUDE, steps=PULSE_STEPS, delay=0, start_values=None):
    """FMPy's run of `fmu` with the pulse on [delay h, (steps + delay) h): the states after
    each step, an array of N rows."""
    dtype = [("time", np.double), ("tau", np.double)]
    t_on, t_off = delay * H, (steps + delay) * H
    rows = [(0.0, 0.0), (t_on, 0.0)] if delay else []
    rows += [(t_on, amplitude), (t_off, amplitude), (t_off, 0.0), (N * H, 0.0)]
    r = simulate_fmu(fmu, fmi_type="CoSimulation", input=np.array(rows, dtype=dtype), output_interval=H,
                     stop_time=N * H, start_values=start_values or {}, output=STATES)
    assert len(r) == N + 1
    return np.array([[row[s] for s in STATES] for row in r[1:]])


def check_reference(states, label):
    """The paper's experiment: the states after each step meet the reference table."""
    for t, *ref in REFERENCE:
        row = states[round(t / H) - 1]
        for name, x, x_ref, tol in zip(STATES, row, ref, [1e-6, 1e-5, 1e-6, 1e-5]):
            assert abs(x - x_ref) < tol, f"{label}: {name}({t}) = {x!r}, reference {x_ref}"


# libcosim ------------------------------------------------------------------------------

def cosim_run(models, connections=()):
    """One libcosim execution with 1 ms steps to 3 s. `models` maps an instance name to
    (FMU path, {variable: initial value}, {input: function of the step index k giving the
    input on step k} set by the override manipulator before step k); `connections` are
    (source instance, output, sink instance, input). Returns for each instance the values
    of OUT after each step (N rows)."""
    ex = CosimExecution.from_step_size(round(H * 1e9))
    index, vr = {}, {}
    for name, (path, _, _) in models.items():
        index[name] = ex.add_local_slave(CosimLocalSlave(fmu_path=path, instance_name=name))
        assert index[name] >= 0, f"libcosim did not load {path}"
        vr[name] = {v.name.decode(): v.reference for v in ex.slave_variables(index[name])}
    for src, out, dst, inp in connections:
        # This one returns libcosim's status code: 0 for success.
        assert ex.connect_real_variables(index[src], vr[src][out], index[dst], vr[dst][inp]) == 0
    manipulator = CosimManipulator.create_override()
    observer = CosimObserver.create_last_value()
    assert ex.add_manipulator(manipulator) and ex.add_observer(observer)
    for name, (_, initial, _) in models.items():
        for var, value in initial.items():
            assert ex.real_initial_value(index[name], vr[name][var], value)
    out = {name: np.zeros((N, len(OUT))) for name in models}
    for k in range(N):
        for name, (_, _, inputs) in models.items():
            for var, u in inputs.items():
                assert manipulator.slave_real_values(index[name], [vr[name][var]], [u(k)])
        assert ex.step(1), f"libcosim step {k} failed: {ex.status()}"
        for name in models:
            out[name][k] = observer.last_real_values(index[name], [vr[name][v] for v in OUT])
    status = ex.status()
    assert status.current_time == N * round(H * 1e9), status
    return out


# Ecos ----------------------------------------------------------------------------------

def ecos_run(models, connections=()):
    """One Ecos simulation with 1 ms steps to 3 s, with `models` and `connections` as in
    cosim_run; the initial values go in through a parameter set at `init`, the inputs
    through `set_real` before each step. Returns for each instance the values of OUT after
    each step (N rows)."""
    ss = EcosSimulationStructure()
    initial = {}
    for name, (path, init, _) in models.items():
        ss.add_model(name, path)
        initial.update({f"{name}::{var}": value for var, value in init.items()})
    for src, out, dst, inp in connections:
        ss.make_real_connection(f"{src}::{out}", f"{dst}::{inp}")
    if initial:
        assert ss.add_parameter_set("initial", initial), EcosLib.get_last_error()
    sim = EcosSimulation(structure=ss, step_size=H)
    assert sim.init(parameter_set="initial" if initial else None), EcosLib.get_last_error()
    out = {name: np.zeros((N, len(OUT))) for name in models}
    for k in range(N):
        for name, (_, _, inputs) in models.items():
            for var, u in inputs.items():
                sim.set_real(f"{name}::{var}", u(k))
        t = sim.step()
        assert abs(t - (k + 1) * H) < 1e-9, f"Ecos at {t} s after step {k}"
        for name in models:
            out[name][k] = [sim.get_real(f"{name}::{v}") for v in OUT]
    sim.terminate()
    return out


# libcosim and Ecos: the same tests through each one's runner ---------------------------

@pytest.fixture(scope="module")
def build_fmu3(tmp_path_factory):
    """A function that builds an FMI 3.0 FMU (`furuta fmu --fmi-version 3`) with the given
    parameter file text baked in (None: the Table I defaults)."""
    return lambda params_toml=None: build3(tmp_path_factory, params_toml)


@pytest.fixture(scope="module")
def fmu3_path(build_fmu3):
    """Path of the FMI 3.0 FMU with the Table I defaults."""
    return build_fmu3()


@pytest.fixture()
def plant(fmi, fmu_path, fmu3_path):
    """The FMU of FMI version `fmi` (2 or 3) with the Table I defaults."""
    return fmu_path if fmi == 2 else fmu3_path


# libcosim takes FMI 2.0 only; Ecos FMI 2.0 and 3.0.
RUNNERS = pytest.mark.parametrize(
    "label, run, fmi", [("libcosim", cosim_run, 2), ("Ecos", ecos_run, 2), ("Ecos, FMI 3.0", ecos_run, 3)]
)


@RUNNERS
def test_runs_the_papers_experiment(label, run, plant):
    r = run({"a": (plant, {}, {"tau": pulse(AMPLITUDE, PULSE_STEPS)})})["a"]
    check_reference(r[:, :4], label)
    # The input was set at each step's start: tau after step k is the one step k took.
    assert (r[PULSE_STEPS - 1, 4], r[PULSE_STEPS, 4]) == (AMPLITUDE, 0.0)
    assert np.max(np.abs(r[:, :4] - fmpy_run(plant))) < 1e-12, "FMPy's run, step by step"


@RUNNERS
def test_runs_two_instances_side_by_side(label, run, plant):
    a = (plant, {}, {"tau": pulse(AMPLITUDE, PULSE_STEPS)})
    b = (plant, {"m1": OTHER_M1}, {"tau": pulse(OTHER_AMPLITUDE, OTHER_STEPS)})
    both = run({"a": a, "b": b})
    alone_a, alone_b = run({"a": a})["a"], run({"b": b})["b"]
    assert np.array_equal(both["a"], alone_a) and np.array_equal(both["b"], alone_b)
    check_reference(both["a"][:, :4], f"{label}, instance a")
    other = fmpy_run(plant, OTHER_AMPLITUDE, OTHER_STEPS, start_values={"m1": OTHER_M1})
    assert np.max(np.abs(both["b"][:, :4] - other)) < 1e-12
    assert abs(both["b"][-1, 0] - both["a"][-1, 0]) > 1.0, "another input and mass, another motion"


@RUNNERS
def test_feeds_a_connected_input_the_output_of_the_previous_step(label, run, fmi, plant, build_fmu, build_fmu3):
    relay = (build_fmu if fmi == 2 else build_fmu3)(RELAY_RIG)
    link = [("src", "tau", "plant", "tau")]
    # The pulse on the source's command over [0, 0.2 s): the plant gets it one step late.
    late = run({"src": (relay, {}, {"current_command": pulse(AMPLITUDE, PULSE_STEPS)}),
                "plant": (plant, {}, {})}, link)
    assert np.array_equal(late["src"][:, 4], [pulse(AMPLITUDE, PULSE_STEPS)(k) for k in range(N)])
    assert abs(late["plant"][0, 0]) < 1e-18, "the first step of the plant had no torque"
    assert np.max(np.abs(late["plant"][:, :4] - fmpy_run(plant, delay=1))) < 1e-12
    assert abs(late["plant"][-1, 0] - REFERENCE[-1][1]) > 1e-2
    # The pulse one step earlier on the source: its start value, then the command to 0.199 s.
    early = run({"src": (relay, {"current_command": AMPLITUDE},
                         {"current_command": pulse(AMPLITUDE, PULSE_STEPS, shift=1)}),
                 "plant": (plant, {}, {})}, link)
    check_reference(early["plant"][:, :4], f"{label}, connected input")
    assert np.max(np.abs(early["plant"][:, :4] - fmpy_run(plant))) < 1e-12


# fmu-manipulation-toolbox: its FMI checker and its FMU container ----------------------

FMUTOOL = Path(sys.executable).with_name("fmutool")


def fmutool_check(path):
    """`fmutool -input PATH -check` as a user types it: (exit status, what it printed)."""
    proc = subprocess.run([str(FMUTOOL), "-input", str(path), "-check"], capture_output=True, text=True,
                          timeout=120)
    return proc.returncode, proc.stdout + proc.stderr


def edited_copy(fmu, out, edit):
    """A copy of `fmu` at `out` whose modelDescription.xml is `edit(text)`; `edit` must change it."""
    with zipfile.ZipFile(fmu) as zin, zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as zout:
        for item in zin.infolist():
            data = zin.read(item)
            if item.filename == "modelDescription.xml":
                text = data.decode()
                data = edit(text).encode()
                assert data != text.encode(), "the edit changed nothing"
            zout.writestr(item, data)
    return str(out)


VOLTAGE_RIG = 'drive = "voltage"\nkm = 0.05\nRm = 2.0\nv_max = 12.0\n'
# The input's declaration in each version's modelDescription.xml.
TAU = {2: '<Real unit="N.m" start="0"/>',
       3: 'causality="input" variability="continuous" unit="N.m" start="0"/>'}
CHECKS = pytest.mark.parametrize("fmi", [2, 3])


@CHECKS
def test_fmutool_check_reports_the_fmus_compliant(fmi, plant, build_fmu, build_fmu3):
    build = build_fmu if fmi == 2 else build_fmu3
    for path in [plant, build(VOLTAGE_RIG), build(RELAY_RIG)]:
        status, out = fmutool_check(path)
        assert status == 0, out
        assert f"This FMU seems to be compliant with FMI-{fmi}.0." in out, out
        assert f"No semantic error against the FMI-{fmi} standard." in out, out
        assert not re.search(r"^(ERROR|WARNING)", out, re.M), out


@CHECKS
def test_fmutool_check_reports_broken_copies_not_compliant(fmi, plant, tmp_path):
    # Against the schema: a variability FMI has not.
    schema = edited_copy(plant, tmp_path / "schema.fmu",
                         lambda xml: xml.replace('variability="tunable"', 'variability="sometimes"', 1))
    status, out = fmutool_check(schema)
    assert status != 0 and "This FMU does not validate with FMI standard." in out, out
    assert "variability='sometimes'" in out, out
    # Valid for the schema, against the standard's rules: an input without a start value.
    no_start = edited_copy(plant, tmp_path / "no_start.fmu",
                           lambda xml: xml.replace(TAU[fmi], TAU[fmi].replace(' start="0"', ""), 1))
    status, out = fmutool_check(no_start)
    assert status != 0 and f"This FMU seems to be compliant with FMI-{fmi}.0." in out, out
    assert "Variable 'tau': a start value is required" in out, out
    assert f"1 semantic error(s) against the FMI-{fmi} standard." in out, out


def container(directory, name, fmus, inputs=(), outputs=(), links=(), starts=(), sequential=False):
    """An FMU container of fmu-manipulation-toolbox built in `directory` (which holds the
    FMU files) as `name` with 1 ms internal steps: `fmus` are (instance, FMU file) pairs;
    `inputs` (container input, instance, input), `outputs` (instance, output, container
    output), `links` (instance, output, instance, input), `starts` (instance, variable,
    value). Returns its path."""
    node = AssemblyNode(name, step_size=H, sequential=sequential, auto_link=False, auto_input=False,
                        auto_output=False)
    for instance, file in fmus:
        node.add_fmu(instance, file)
    for args in inputs:
        node.add_input(*args)
    for args in outputs:
        node.add_output(*args)
    for args in links:
        node.add_link(*args)
    for instance, var, value in starts:
        node.add_start_value(instance, var, repr(value))
    node.make_fmu(Path(directory))
    return str(Path(directory) / name)


def container_run(path, inputs, outputs):
    """FMPy's run of a container with the input table `inputs` (rows of time and the
    container's inputs); the values of `outputs` after each 1 ms step (N rows)."""
    r = simulate_fmu(path, fmi_type="CoSimulation", input=inputs, output_interval=H, stop_time=N * H,
                     output=outputs)
    assert len(r) == N + 1
    return np.array([[row[o] for o in outputs] for row in r[1:]])


def table(names, rows):
    """An input table with the columns time and `names`."""
    return np.array(rows, dtype=[("time", np.double)] + [(n, np.double) for n in names])


@pytest.fixture()
def fmu_dir(fmu_path, build_fmu, tmp_path):
    """A folder holding the FMU as Furuta.fmu and the relay as Relay.fmu."""
    shutil.copy(fmu_path, tmp_path / "Furuta.fmu")
    shutil.copy(build_fmu(RELAY_RIG), tmp_path / "Relay.fmu")
    return tmp_path


def test_fmu_container_runs_two_instances_side_by_side(fmu_path, fmu_dir):
    """The container takes its inputs at the step's start from FMPy and passes them to the
    instances before their step."""
    a, b = ("a.fmu", "Furuta.fmu"), ("b.fmu", "Furuta.fmu")
    outs = [(i, s, f"{s}_{i[0]}") for i in ("a.fmu", "b.fmu") for s in STATES]
    starts = [("b.fmu", "m1", OTHER_M1)]
    pair = container(fmu_dir, "Pair.fmu", [a, b], inputs=[("tau_a", "a.fmu", "tau"), ("tau_b", "b.fmu", "tau")],
                     outputs=outs, starts=starts)
    t_a, t_b = PULSE_STEPS * H, OTHER_STEPS * H
    inputs = table(["tau_a", "tau_b"], [(0.0, AMPLITUDE, OTHER_AMPLITUDE), (t_a, AMPLITUDE, OTHER_AMPLITUDE),
                                        (t_a, 0.0, OTHER_AMPLITUDE), (t_b, 0.0, OTHER_AMPLITUDE),
                                        (t_b, 0.0, 0.0), (N * H, 0.0, 0.0)])
    names_a, names_b = [f"{s}_a" for s in STATES], [f"{s}_b" for s in STATES]
    both = container_run(pair, inputs, names_a + names_b)
    only_a = container(fmu_dir, "A.fmu", [a], inputs=[("tau_a", "a.fmu", "tau")], outputs=outs[:4])
    only_b = container(fmu_dir, "B.fmu", [b], inputs=[("tau_b", "b.fmu", "tau")], outputs=outs[4:], starts=starts)
    alone_a = container_run(only_a, inputs[["time", "tau_a"]], names_a)
    alone_b = container_run(only_b, inputs[["time", "tau_b"]], names_b)
    assert np.array_equal(both[:, :4], alone_a) and np.array_equal(both[:, 4:], alone_b)
    check_reference(both[:, :4], "FMU container, instance a")
    assert np.max(np.abs(both[:, :4] - fmpy_run(fmu_path))) < 1e-12, "FMPy's run, step by step"
    other = fmpy_run(fmu_path, OTHER_AMPLITUDE, OTHER_STEPS, start_values={"m1": OTHER_M1})
    assert np.max(np.abs(both[:, 4:] - other)) < 1e-12


def test_fmu_container_links_lag_one_step_in_parallel_mode_and_none_in_sequential_mode(fmu_path, fmu_dir):
    """A link in the container's default (parallel) mode gives the plant the relay's output
    of the previous step; the relay's output at the first step is the one it has after
    initialization, where FMPy has set the input's value at t = 0. In sequential mode the
    relay steps first and the plant gets its output of the same step."""
    fmus = [("relay.fmu", "Relay.fmu"), ("plant.fmu", "Furuta.fmu")]
    wiring = dict(inputs=[("u", "relay.fmu", "current_command")], links=[("relay.fmu", "tau", "plant.fmu", "tau")],
                  outputs=[("plant.fmu", s, s) for s in STATES])
    t_off = PULSE_STEPS * H
    paper = table(["u"], [(0.0, AMPLITUDE), (t_off, AMPLITUDE), (t_off, 0.0), (N * H, 0.0)])
    # One step earlier: 0.17 at the initialization and up to 0.199 s.
    early = table(["u"], [(0.0, AMPLITUDE), (t_off - H, AMPLITUDE), (t_off - H, 0.0), (N * H, 0.0)])
    parallel = container(fmu_dir, "Parallel.fmu", fmus, **wiring)
    sequential = container(fmu_dir, "Sequential.fmu", fmus, sequential=True, **wiring)
    reference = fmpy_run(fmu_path)
    # The paper's command in parallel mode: the plant has the pulse on [0, 0.201 s).
    longer = container_run(parallel, paper, STATES)
    assert np.max(np.abs(longer - fmpy_run(fmu_path, steps=PULSE_STEPS + 1))) < 1e-12
    assert abs(longer[-1, 0] - REFERENCE[-1][1]) > 1e-2
    adjusted = container_run(parallel, early, STATES)
    check_reference(adjusted, "FMU container, parallel link, the command one step earlier")
    assert np.max(np.abs(adjusted - reference)) < 1e-12
    same_step = container_run(sequential, paper, STATES)
    check_reference(same_step, "FMU container, sequential link")
    assert np.max(np.abs(same_step - reference)) < 1e-12
