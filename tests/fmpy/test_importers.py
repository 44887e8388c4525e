"""The Furuta FMU (FMI 2.0 Co-Simulation) in importers of other ecosystems than FMPy:
libcosim (the Open Simulation Platform's co-simulation engine, through `libcosimpy`),
Ecos (through `ecospy`) and fmu-manipulation-toolbox's FMI checker (`fmutool -check`).

Each simulator runs the paper's experiment (0.17 N.m on [0, 0.2 s), 1 ms steps, to 3 s)
and meets the reference table of test_fmpy.py to 1e-6 rad, agrees with FMPy's run of the
same FMU at every step, and runs two instances of the FMU side by side in one simulation,
each matching its own single-instance run.

How each importer feeds an input (measured here, step by step):
- FMPy (`simulate_fmu` with an input table): fmi2SetReal at the step's start with the
  table's value at that time; a step at t = 0.2 s in the table (two rows at 0.2) acts
  from the step [0.2, 0.201) on. The FMU holds the input over the step.
- libcosim, a value given by the override manipulator (`slave_real_values`) before
  `step()`: set at the start of that step, like FMPy.
- Ecos, a value given by `set_real` before `step()`: set at the start of that step, like
  FMPy.
- libcosim and Ecos, an input fed by a connection from another FMU's output: the output
  the source had at the end of the previous step, so the input lags the source by one
  step. A source holding the pulse on [0, 0.2 s) gives the plant the pulse on
  [1 ms, 0.201 s) (measured: the plant's arm angle after the first step is that of a zero
  input, and its run is FMPy's run of the pulse one step later). The reference is met when
  the source carries the pulse one step earlier, on [-1 ms, 0.199 s): its start value is
  the pulse's amplitude (the output the plant gets in its first step) and its command
  falls to 0 one step before 0.2 s.
The source in those tests is a current-drive FMU with km = 1 N.m/A and an ideal current
loop, whose output `tau` is the command it was stepped with (a relay).

The libcosim wheel's FMI Library logs "Start attribute is required for this causality,
variability and initial combination" while it reads the model description: its parser
demands a start value for the independent variable `time`, which FMI 2.0 forbids (fixed in
later FMI Library releases); the variable is read all the same.
"""

import re
import shutil
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

from test_fmpy import REFERENCE, STATES

from ecospy import EcosLib, EcosSimulation, EcosSimulationStructure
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


def test_libcosim_runs_the_papers_experiment(fmu_path):
    r = cosim_run({"a": (fmu_path, {}, {"tau": pulse(AMPLITUDE, PULSE_STEPS)})})["a"]
    check_reference(r[:, :4], "libcosim")
    # The input was set at each step's start: tau after step k is the one step k took.
    assert (r[PULSE_STEPS - 1, 4], r[PULSE_STEPS, 4]) == (AMPLITUDE, 0.0)
    assert np.max(np.abs(r[:, :4] - fmpy_run(fmu_path))) < 1e-12, "FMPy's run, step by step"


def test_libcosim_runs_two_instances_side_by_side(fmu_path):
    a = (fmu_path, {}, {"tau": pulse(AMPLITUDE, PULSE_STEPS)})
    b = (fmu_path, {"m1": OTHER_M1}, {"tau": pulse(OTHER_AMPLITUDE, OTHER_STEPS)})
    both = cosim_run({"a": a, "b": b})
    alone_a, alone_b = cosim_run({"a": a})["a"], cosim_run({"b": b})["b"]
    assert np.array_equal(both["a"], alone_a) and np.array_equal(both["b"], alone_b)
    check_reference(both["a"][:, :4], "libcosim, instance a")
    other = fmpy_run(fmu_path, OTHER_AMPLITUDE, OTHER_STEPS, start_values={"m1": OTHER_M1})
    assert np.max(np.abs(both["b"][:, :4] - other)) < 1e-12
    assert abs(both["b"][-1, 0] - both["a"][-1, 0]) > 1.0, "another input and mass, another motion"


def test_libcosim_feeds_a_connected_input_the_output_of_the_previous_step(fmu_path, build_fmu):
    relay = build_fmu(RELAY_RIG)
    link = [("src", "tau", "plant", "tau")]
    # The pulse on the source's command over [0, 0.2 s): the plant gets it one step late.
    late = cosim_run({"src": (relay, {}, {"current_command": pulse(AMPLITUDE, PULSE_STEPS)}),
                      "plant": (fmu_path, {}, {})}, link)
    assert np.array_equal(late["src"][:, 4], [pulse(AMPLITUDE, PULSE_STEPS)(k) for k in range(N)])
    assert abs(late["plant"][0, 0]) < 1e-18, "the first step of the plant had no torque"
    assert np.max(np.abs(late["plant"][:, :4] - fmpy_run(fmu_path, delay=1))) < 1e-12
    assert abs(late["plant"][-1, 0] - REFERENCE[-1][1]) > 1e-2
    # The pulse one step earlier on the source: its start value, then the command to 0.199 s.
    early = cosim_run({"src": (relay, {"current_command": AMPLITUDE},
                               {"current_command": pulse(AMPLITUDE, PULSE_STEPS, shift=1)}),
                       "plant": (fmu_path, {}, {})}, link)
    check_reference(early["plant"][:, :4], "libcosim, connected input")
    assert np.max(np.abs(early["plant"][:, :4] - fmpy_run(fmu_path))) < 1e-12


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


def test_ecos_runs_the_papers_experiment(fmu_path):
    r = ecos_run({"a": (fmu_path, {}, {"tau": pulse(AMPLITUDE, PULSE_STEPS)})})["a"]
    check_reference(r[:, :4], "Ecos")
    assert (r[PULSE_STEPS - 1, 4], r[PULSE_STEPS, 4]) == (AMPLITUDE, 0.0)
    assert np.max(np.abs(r[:, :4] - fmpy_run(fmu_path))) < 1e-12, "FMPy's run, step by step"


def test_ecos_runs_two_instances_side_by_side(fmu_path):
    a = (fmu_path, {}, {"tau": pulse(AMPLITUDE, PULSE_STEPS)})
    b = (fmu_path, {"m1": OTHER_M1}, {"tau": pulse(OTHER_AMPLITUDE, OTHER_STEPS)})
    both = ecos_run({"a": a, "b": b})
    alone_a, alone_b = ecos_run({"a": a})["a"], ecos_run({"b": b})["b"]
    assert np.array_equal(both["a"], alone_a) and np.array_equal(both["b"], alone_b)
    check_reference(both["a"][:, :4], "Ecos, instance a")
    other = fmpy_run(fmu_path, OTHER_AMPLITUDE, OTHER_STEPS, start_values={"m1": OTHER_M1})
    assert np.max(np.abs(both["b"][:, :4] - other)) < 1e-12
    assert abs(both["b"][-1, 0] - both["a"][-1, 0]) > 1.0, "another input and mass, another motion"


def test_ecos_feeds_a_connected_input_the_output_of_the_previous_step(fmu_path, build_fmu):
    relay = build_fmu(RELAY_RIG)
    link = [("src", "tau", "plant", "tau")]
    late = ecos_run({"src": (relay, {}, {"current_command": pulse(AMPLITUDE, PULSE_STEPS)}),
                     "plant": (fmu_path, {}, {})}, link)
    assert abs(late["plant"][0, 0]) < 1e-18, "the first step of the plant had no torque"
    assert np.max(np.abs(late["plant"][:, :4] - fmpy_run(fmu_path, delay=1))) < 1e-12
    assert abs(late["plant"][-1, 0] - REFERENCE[-1][1]) > 1e-2
    early = ecos_run({"src": (relay, {"current_command": AMPLITUDE},
                              {"current_command": pulse(AMPLITUDE, PULSE_STEPS, shift=1)}),
                      "plant": (fmu_path, {}, {})}, link)
    check_reference(early["plant"][:, :4], "Ecos, connected input")
    assert np.max(np.abs(early["plant"][:, :4] - fmpy_run(fmu_path))) < 1e-12
