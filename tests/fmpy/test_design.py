"""A `furuta design` excitation table drives the FMU through FMPy
(examples/fmpy_design_input.py): the FMU's angles on the table's grid are those of
`furuta simulate --input excitation.csv` (the model integrated by the command line), and
the limits the design reported hold in the FMU's response too; a voltage rig's designed
voltage drives that rig's FMU alike."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

from conftest import run_cli

REPO = Path(__file__).resolve().parents[2]
EXAMPLE = REPO / "examples" / "fmpy_design_input.py"


def test_the_design_table_drives_the_fmu_as_simulate_replays_it(fmu_path, tmp_path):
    exc, report = tmp_path / "excitation.csv", tmp_path / "design.json"
    run_cli("design", "--duration", "4", "--evaluations", "4", "-o", exc, "--json", report)
    result = tmp_path / "fmu.csv"
    proc = subprocess.run([sys.executable, str(EXAMPLE), fmu_path, str(exc), str(result)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, f"{EXAMPLE.name} failed:\n{proc.stdout}\n{proc.stderr}"
    assert "design input: rows=4001 t_end=4.000" in proc.stdout, proc.stdout
    sim = tmp_path / "sim.csv"
    run_cli("simulate", "--input", exc, "--tolerance", "1e-10", "-o", sim)
    fmu = np.genfromtxt(result, delimiter=",", names=True)
    ref = np.genfromtxt(sim, delimiter=",", names=True)
    assert len(fmu) == len(ref) == 4001
    assert np.max(np.abs(fmu["t"] - ref["t"])) < 1e-9
    assert np.array_equal(fmu["tau"], ref["tau"])
    for name in ("theta0", "theta1", "omega0"):
        err = np.max(np.abs(fmu[name] - ref[name]))
        assert err < 1e-5, f"{name}: FMU and simulate differ by {err}"
    d = json.loads(report.read_text())
    limits = d["limits"]
    assert np.max(np.abs(fmu["tau"])) <= limits["max_torque"]
    assert np.max(np.abs(fmu["omega0"])) <= limits["max_arm_speed"]
    lo, hi = limits["arm_range"]
    assert lo <= np.min(fmu["theta0"]) and np.max(fmu["theta0"]) <= hi
    reached = d["signals"]["designed"]["reached"]
    assert abs(np.max(np.abs(fmu["omega0"])) - reached["peak_arm_speed"]) < 1e-3 * reached["peak_arm_speed"] + 1e-6


def test_a_voltage_rigs_designed_voltage_drives_its_fmu_as_simulate_replays_it(tmp_path):
    rig = REPO / "resources" / "rigs" / "qube-servo-2.toml"
    fmu = tmp_path / "Qube.fmu"
    run_cli("fmu", "--params", rig, "-o", fmu)
    exc, report = tmp_path / "excitation.csv", tmp_path / "design.json"
    run_cli("design", "--params", rig, "--duration", "3", "--evaluations", "3", "--max-command", "5",
            "-o", exc, "--json", report)
    result = tmp_path / "fmu.csv"
    proc = subprocess.run([sys.executable, str(EXAMPLE), str(fmu), str(exc), str(result)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, f"{EXAMPLE.name} failed:\n{proc.stdout}\n{proc.stderr}"
    assert "design input: rows=3001 t_end=3.000 peak_voltage=" in proc.stdout, proc.stdout
    sim = tmp_path / "sim.csv"
    run_cli("simulate", "--params", rig, "--input", exc, "--tolerance", "1e-10", "-o", sim)
    fmu_rows = np.genfromtxt(result, delimiter=",", names=True)
    ref = np.genfromtxt(sim, delimiter=",", names=True)
    assert len(fmu_rows) == len(ref) == 3001
    assert np.array_equal(fmu_rows["voltage"], ref["voltage"])
    assert np.max(np.abs(fmu_rows["voltage"])) <= json.loads(report.read_text())["limits"]["max_command"] == 5
    for name in ("theta0", "theta1", "omega0"):
        err = np.max(np.abs(fmu_rows[name] - ref[name]))
        assert err < 1e-5, f"{name}: FMU and simulate differ by {err}"
