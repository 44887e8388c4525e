"""furuta.Rig, simulate, synth, validate, linearize and fmu, against the command line's
results where it has the same command, with their exceptions."""

import json
import subprocess
import sys
import zipfile

import numpy as np
import pytest

import furuta
from conftest import REPO, run_cli

RIGS = REPO / "resources" / "rigs"


def test_rig_from_values_table1_and_files(tmp_path):
    assert furuta.Rig.table1()["I0"] == pytest.approx(0.4592e-3)
    rig = furuta.Rig(b1=3e-5, fc1=1e-4)
    assert rig["b1"] == 3e-5 and rig.drive == "torque"
    qube = furuta.Rig.from_toml(RIGS / "qube-servo-2.toml")
    assert qube.drive == "voltage" and qube["km"] > 0 and qube.cpr == (512, 512)
    path = tmp_path / "rig.toml"
    rig.write(path)
    assert furuta.Rig.from_toml(path).values == rig.values
    assert furuta.Rig.units()["b1"] == "N.m.s/rad"
    assert "b1" in repr(rig) or "Rig(" in repr(rig)


def test_rig_errors():
    with pytest.raises(ValueError, match="I0"):
        furuta.Rig(I0=-1.0)
    with pytest.raises(ValueError, match="colour"):
        furuta.Rig(colour=1.0)
    with pytest.raises(FileNotFoundError, match="missing.toml"):
        furuta.Rig.from_toml("missing.toml")
    with pytest.raises(KeyError):
        furuta.Rig.table1()["km"]


def test_simulate_matches_the_command_lines_pulse(tmp_path):
    out = tmp_path / "sim.csv"
    run_cli("simulate", "-o", out, "--amplitude", "0.17", "--duration", "0.2", "--stop", "1", "--step", "0.01")
    cli = np.genfromtxt(out, delimiter=",", names=True)
    t = np.round(np.arange(0, 101) * 0.01, 10)
    u = np.where(t < 0.2 - 1e-12, 0.17, 0.0)
    x0 = [cli["theta0"][0], cli["omega0"][0], cli["theta1"][0], cli["omega1"][0]] if "omega0" in cli.dtype.names \
        else None
    r = furuta.simulate(furuta.Rig.table1(), t, u, x0=x0)
    assert set(r) >= {"t", "u", "theta0", "omega0", "theta1", "omega1"}
    assert np.allclose(r["theta1"], cli["theta1"], atol=1e-9) and np.allclose(r["theta0"], cli["theta0"], atol=1e-9)
    with pytest.raises(ValueError, match="starts at"):
        furuta.simulate(furuta.Rig.table1(), t + 1, u)
    with pytest.raises(ValueError, match="samples"):
        furuta.simulate(furuta.Rig.table1(), t, u[:-1])


def test_simulate_a_drive_rig_returns_its_current():
    qube = furuta.Rig.from_toml(RIGS / "qube-servo-2-inductance.toml")
    t = np.arange(0, 51) * 0.004
    r = furuta.simulate(qube, t, np.full(51, 1.0))
    assert "current" in r and r["current"].shape == t.shape


def test_synth_is_the_command_lines_synth(tmp_path):
    out = tmp_path / "synth.csv"
    run_cli("synth", "-o", out, "--duration", "2", "--seed", "3")
    log = furuta.synth(duration=2.0, seed=3)
    cli = furuta.Log.read(out)
    assert np.array_equal(log.theta1, cli.theta1) and np.array_equal(log.u, cli.u)
    with pytest.raises(ValueError, match="excitation"):
        furuta.synth(excitation="square")
    with pytest.raises(ValueError, match="drive log"):
        furuta.synth(current=True)


def test_synth_of_a_drive_rig_is_the_command_lines(tmp_path):
    out = tmp_path / "qube.csv"
    qube = RIGS / "qube-servo-2.toml"
    run_cli("synth", "--params", qube, "-o", out, "--amplitude", "2", "--current-column", "--delay", "current=1",
            "--rate", "250", "--seed", "11", "--duration", "4")
    log = furuta.synth(furuta.Rig.from_toml(qube), amplitude=2.0, current=True, current_delay=1, rate=250.0, seed=11,
                       duration=4.0)
    cli = furuta.Log.read(out)
    assert log.drive == cli.drive == "voltage"
    for name in ["u", "theta0", "theta1", "current"]:
        assert np.array_equal(getattr(log, name), getattr(cli, name)), name


def test_validate_is_the_command_lines_validate(log12, tmp_path):
    rig = tmp_path / "rig.toml"
    furuta.Rig(b0=4e-4, fc0=2e-3, b1=3e-5, fc1=1e-4).write(rig)
    out = tmp_path / "v.json"
    run_cli("validate", log12, "--params", rig, "--json", out)
    v = furuta.validate(furuta.Log.read(str(log12)), furuta.Rig.from_toml(rig))
    assert v == json.loads(out.read_text())
    with pytest.raises(TypeError):
        furuta.validate(furuta.Log.read(log12), 3.0)


def test_linearize_gives_the_command_lines_matrices(tmp_path):
    out = tmp_path / "lin.json"
    run_cli("linearize", "--json", out)
    cli = json.loads(out.read_text())
    lin = furuta.linearize(furuta.Rig.table1(), at="upright")
    assert lin["A"].shape == (4, 4) and lin["B"].shape == (4, 1) and lin["C"].shape == (2, 4)
    a = np.array(cli["A"]) if "A" in cli else np.array(cli["a"])
    assert np.allclose(lin["A"], a)
    hanging = furuta.linearize(at="hanging")
    assert hanging["A"][3, 2] < 0 < lin["A"][3, 2]
    assert furuta.linearize(at=[0, 0, 0.1, 0])["x"][2] == 0.1
    with pytest.raises(ValueError, match="at"):
        furuta.linearize(at="sideways")


def test_fmu_packs_the_library_the_package_carries(tmp_path):
    fmpy = pytest.importorskip("fmpy")
    path = furuta.fmu(tmp_path / "Furuta.fmu", rig=furuta.Rig(b1=3e-5))
    md = fmpy.read_model_description(str(path))
    assert md.fmiVersion == "2.0"
    assert float({v.name: v.start for v in md.modelVariables}["b1"]) == 3e-5
    v3 = furuta.fmu(tmp_path / "Furuta3.fmu", fmi_version=3)
    assert fmpy.read_model_description(str(v3)).fmiVersion == "3.0"
    with zipfile.ZipFile(path) as z:
        assert any(n.endswith(".so") for n in z.namelist())
    furuta.fmu(tmp_path / "file.fmu", rig=str(RIGS / "table1-friction.toml"))
    with pytest.raises(ValueError, match="fmi_version"):
        furuta.fmu(tmp_path / "x.fmu", fmi_version=4)
    with pytest.raises(OSError):
        furuta.fmu(tmp_path / "no" / "such" / "folder" / "x.fmu")


def test_design_is_the_command_lines_design(tmp_path):
    csv, out = tmp_path / "d.csv", tmp_path / "d.json"
    run_cli("design", "-o", csv, "--json", out, "--evaluations", "2", "--duration", "5")
    d = furuta.design(evaluations=2, duration=5.0)
    assert d["report"] == json.loads(out.read_text())
    cli = np.genfromtxt(csv, delimiter=",", names=True)
    # The CSV's times are rounded to the nanosecond, its values written exactly.
    assert np.allclose(d["t"], cli["t"], rtol=0, atol=1e-9) and np.array_equal(d["u"], cli["tau"])
    assert "b1" in d["table"]
    qube = furuta.design(RIGS / "qube-servo-2.toml", evaluations=1, duration=3.0)
    assert qube["report"]["limits"]["max_command"] == 10.0
    with pytest.raises(ValueError, match="max_command"):
        furuta.design(max_command=1.0, evaluations=1)
    with pytest.raises(ValueError, match="target"):
        furuta.design(target="m9", evaluations=1)
    with pytest.raises(ValueError, match="criterion"):
        furuta.design(criterion="e", evaluations=1)


def test_the_example_runs_the_fmpy_loop(tmp_path):
    pytest.importorskip("fmpy")
    proc = subprocess.run([sys.executable, str(REPO / "examples" / "python_identify.py"), str(tmp_path)],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    lines = [l for l in proc.stdout.splitlines() if l.startswith("largest")]
    assert len(lines) == 2
    for line in lines:
        assert float(line.split(": ")[1].split()[0]) < 1e-3, line
    assert "converged" in proc.stdout
    assert (tmp_path / "fitted.toml").is_file() and (tmp_path / "fitted.fmu").is_file()
