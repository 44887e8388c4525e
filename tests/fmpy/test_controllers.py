"""The controller examples run and keep their promises, and agree with the command line:
examples/fmpy_lqr_balance.py (numpy LQR on `furuta linearize --json`, the FMU of a rig with
friction as the plant at 1 ms) holds |theta1| <= 1e-3 rad after 2 s from 0.1 rad off upright,
with the gain that `furuta simulate --controller lqr` computes in Rust; examples/fmpy_swing_up.py
(the energy swing-up written in Python, the torque from the FMU's own der(omega0)) is upright
within 10 s with |tau| <= 0.2 N.m, when and as `furuta simulate --controller swing-up` is; both
drive the QUBE-Servo 2's voltage FMU (qube-servo-2.toml) as the command line does, with its gain."""

import os
import re
import subprocess
import sys
from pathlib import Path

from conftest import REPO, run_cli

RIG = REPO / "resources" / "rigs" / "table1-friction.toml"
NUMBER = r"(-?[0-9.]+(?:e[-+]?[0-9]+)?)"


def run_example(name, cwd, *args, status=0):
    """Runs examples/NAME [ARGS] with the command line of the tests; returns what it printed
    (stdout, or stderr when it is expected to fail with `status`)."""
    env = dict(os.environ)
    proc = subprocess.run([sys.executable, str(REPO / "examples" / name), *map(str, args)], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == status, f"{name} exited {proc.returncode}:\n{proc.stdout}\n{proc.stderr}"
    return proc.stdout if status == 0 else proc.stderr


def figure(text, before):
    m = re.search(re.escape(before) + NUMBER, text)
    assert m, f"no `{before}` in {text}"
    return float(m[1])


def gain(text):
    m = re.search(r"K = \[([^\]]*)\]", text)
    assert m, text
    return [float(v) for v in m[1].split(",")]


def test_lqr_example_holds_the_pendulum_with_the_command_lines_gain(tmp_path):
    out = run_example("fmpy_lqr_balance.py", tmp_path)
    assert "holds: |theta1| <= 1e-3 rad after 2 s" in out, out
    assert figure(out, "max |theta1| after 2 s = ") <= 1e-3
    assert figure(out, "peak |tau| = ") <= 0.2
    assert list(tmp_path.iterdir()) == [], "the example leaves no file behind"
    # numpy's Riccati iteration and the command line's doubling algorithm give one gain.
    cli = run_cli("simulate", "--controller", "lqr", "--params", RIG, "-o", tmp_path / "lqr.csv").stderr
    k_numpy, k_rust = gain(out), gain(cli)
    assert len(k_numpy) == len(k_rust) == 4
    for a, b in zip(k_numpy, k_rust):
        assert abs(a - b) <= 1e-7 * abs(b), (k_numpy, k_rust)


def test_swing_up_example_is_upright_within_10_s_as_the_command_line(tmp_path):
    out = run_example("fmpy_swing_up.py", tmp_path)
    assert "upright within 10 s with |tau| <= 0.2 N.m" in out, out
    upright_from = figure(out, "upright (|theta1| <= 0.1 rad) from t = ")
    assert upright_from <= 10.0
    assert figure(out, "peak |tau| = ") <= 0.2
    assert abs(figure(out, "theta1(12 s) = ")) <= 1e-3
    # The same law and rig closed in Rust: caught at the same time, to a few samples.
    csv = tmp_path / "swing_up.csv"
    cli = run_cli("simulate", "--controller", "swing-up", "--params", RIG, "--stop", "12", "-o", csv).stderr
    assert abs(figure(out, "caught by the LQR at t = ") - figure(cli, "caught: the LQR acts from t = ")) <= 0.01, \
        (out, cli)
    assert abs(upright_from - figure(cli, "upright (|theta1| <= 0.1 rad) from t = ")) <= 0.01, (out, cli)


def test_swing_up_example_takes_a_rig_file_that_gives_only_some_keys(tmp_path):
    # Keys a parameter file does not give keep their Table I value, in the example as in the
    # command line: a file with the friction alone runs as the command line runs it.
    partial = tmp_path / "friction_only.toml"
    partial.write_text("b0 = 4e-4\nfc0 = 3e-3\nb1 = 2e-5\nfc1 = 1e-4\n")
    out = run_example("fmpy_swing_up.py", tmp_path, partial)
    assert "upright within 10 s" in out, out
    cli = run_cli("simulate", "--controller", "swing-up", "--params", partial, "--stop", "12",
                  "-o", tmp_path / "swing_up.csv").stderr
    assert abs(figure(out, "caught by the LQR at t = ") - figure(cli, "caught: the LQR acts from t = ")) <= 0.01, \
        (out, cli)


QUBE = REPO / "resources" / "rigs" / "qube-servo-2.toml"


def test_lqr_example_balances_the_qubes_voltage_fmu_with_the_command_lines_gain(tmp_path):
    out = run_example("fmpy_lqr_balance.py", tmp_path, QUBE)
    assert "holds: |theta1| <= 1e-3 rad after 2 s" in out, out
    assert figure(out, "peak |voltage| = ") <= 10.0
    cli = run_cli("simulate", "--controller", "lqr", "--params", QUBE, "-o", tmp_path / "lqr.csv").stderr
    k_numpy, k_rust = gain(out), gain(cli)
    assert len(k_numpy) == len(k_rust) == 4
    for a, b in zip(k_numpy, k_rust):
        assert abs(a - b) <= 1e-7 * abs(b), (k_numpy, k_rust)
    assert abs(figure(out, "peak |voltage| = ") - figure(cli, "peak |voltage| = ")) <= 1e-6, (out, cli)


def test_swing_up_example_swings_the_qube_up_through_its_voltage_as_the_command_line(tmp_path):
    out = run_example("fmpy_swing_up.py", tmp_path, QUBE)
    assert "upright within 10 s with |voltage| <= 10 V" in out, out
    assert abs(figure(out, "theta1(12 s) = ")) <= 1e-3
    cli = run_cli("simulate", "--controller", "swing-up", "--params", QUBE, "--stop", "12",
                  "-o", tmp_path / "swing_up.csv").stderr
    assert abs(figure(out, "caught by the LQR at t = ") - figure(cli, "caught: the LQR acts from t = ")) <= 0.01, \
        (out, cli)
    assert abs(figure(out, "upright (|theta1| <= 0.1 rad) from t = ")
               - figure(cli, "upright (|theta1| <= 0.1 rad) from t = ")) <= 0.01, (out, cli)


def test_examples_refuse_a_drive_with_a_current_state_and_a_missing_file_naming_it(tmp_path):
    rigs = REPO / "resources" / "rigs"
    for name in ["fmpy_lqr_balance.py", "fmpy_swing_up.py"]:
        for rig, words in [(rigs / "table1-current.toml", 'drive = "current"'),
                           (rigs / "qube-servo-2-inductance.toml", "Lm > 0")]:
            err = run_example(name, tmp_path, rig, status=1)
            assert str(rig) in err and words in err and "Traceback" not in err, err
        missing = tmp_path / "no_such_rig.toml"
        err = run_example(name, tmp_path, missing, status=1)
        assert str(missing) in err and "Traceback" not in err, err
