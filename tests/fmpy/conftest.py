"""Fixtures for the FMPy tests: the FMU under test, and a way to build more.

The FMU comes from the environment variable FURUTA_FMU if set; otherwise it is
built with the command line, ``furuta fmu -o <tmp>/Furuta.fmu``. The command
line is ``cargo run --release -q --`` from the repository root unless
FURUTA_CLI names another one (a command prefix, split like a shell would).
"""

import os
import shlex
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def cli_prefix():
    """The command that runs the `furuta` command line."""
    if os.environ.get("FURUTA_CLI"):
        return shlex.split(os.environ["FURUTA_CLI"])
    return ["cargo", "run", "--release", "-q", "--"]


def run_cli(*args):
    """Runs the command line with `args`; fails the test with its output if it fails."""
    cmd = cli_prefix() + [str(a) for a in args]
    proc = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True)
    if proc.returncode != 0:
        pytest.fail(f"{' '.join(cmd)} failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}")
    return proc


@pytest.fixture(scope="session")
def fmu_path(tmp_path_factory):
    """Path of the FMU with the Table I defaults."""
    if os.environ.get("FURUTA_FMU"):
        path = Path(os.environ["FURUTA_FMU"])
        assert path.is_file(), f"FURUTA_FMU={path} does not exist"
        return str(path)
    out = tmp_path_factory.mktemp("fmu") / "Furuta.fmu"
    run_cli("fmu", "-o", out)
    return str(out)


@pytest.fixture(scope="session")
def build_fmu(tmp_path_factory):
    """A function that builds an FMU with the given parameter file text baked in."""

    def build(params_toml):
        d = tmp_path_factory.mktemp("baked")
        params = d / "params.toml"
        params.write_text(params_toml)
        out = d / "Furuta.fmu"
        run_cli("fmu", "--params", params, "-o", out)
        return str(out)

    return build
