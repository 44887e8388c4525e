"""Fixtures for the tests of the Python package `furuta` (installed into the test venv by
tests/run.sh with `pip install ./python`): the repository, and the command line to compare
with (FURUTA_CLI, a command prefix split like a shell would; else `cargo run --release -q --`)."""

import os
import shlex
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def run_cli(*args, check=True):
    """Runs the command line with `args`; fails the test with its output if it fails."""
    prefix = shlex.split(os.environ["FURUTA_CLI"]) if os.environ.get("FURUTA_CLI") else [
        "cargo", "run", "--release", "-q", "--"]
    cmd = prefix + [str(a) for a in args]
    proc = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True)
    if check and proc.returncode != 0:
        pytest.fail(f"{' '.join(cmd)} failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}")
    return proc


@pytest.fixture(scope="session")
def log12(tmp_path_factory):
    """The 12 s, 1 kHz synthetic log of `furuta synth --duration 12` (Table I with friction), as a CSV."""
    import furuta

    rig = furuta.Rig(b0=4e-4, fc0=2e-3, b1=3e-5, fc1=1e-4)
    path = tmp_path_factory.mktemp("log") / "log12.csv"
    furuta.synth(rig, duration=12.0).to_csv(path)
    return path
