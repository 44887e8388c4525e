"""The QUBE-Servo 2 reference rig round trip, as a lab would type it: a voltage log of the rig
(`synth`), its fit with the rig's file (`identify --params --params-out --json`), and the
written file used as the rig with no option retyped: an FMU of it run in FMPy (its encoders,
its drive's fitted values), `validate` of a held-out log (the logger's delays from the file),
`design --from-fit` (the encoders and the voltage limit from the fit) and the swing-up of the
rig through its voltage drive (`simulate --controller swing-up`)."""

import json

import numpy as np
from conftest import REPO, run_cli
from fmpy import read_model_description, simulate_fmu

QUBE = REPO / "resources" / "rigs" / "qube-servo-2.toml"


def synth(path, seed, excitation):
    run_cli("synth", "--params", QUBE, "-o", path, "--amplitude", "2", "--current-column", "--delay",
            "current=1", "--rate", "250", "--seed", seed, "--excitation", excitation)


def test_the_qube_round_trips_through_its_fitted_parameter_file(tmp_path):
    log, held = tmp_path / "log.csv", tmp_path / "held.csv"
    synth(log, 11, "multisine")
    synth(held, 12, "chirp")
    rig, fit_json = tmp_path / "rig.toml", tmp_path / "fit.json"
    run_cli("identify", log, "--params", QUBE, "--params-out", rig, "--json", fit_json, "-q")
    fit = json.loads(fit_json.read_text())
    assert fit["status"] == "converged", fit["status_detail"]

    # The FMU of the written file: the rig's 512-line encoders (1024 counts at hanging, not the
    # default 1024 lines' 2048) and the fitted motor.
    fmu = tmp_path / "rig.fmu"
    run_cli("fmu", "--params", rig, "-o", fmu)
    md = read_model_description(str(fmu))
    start = {v.name: v.start for v in md.modelVariables}
    assert (int(start["cpr0"]), int(start["cpr1"])) == (512, 512)
    for name in ["km", "Rm"]:
        assert float(start[name]) == fit["parameters"][name]["value"], name
    result = simulate_fmu(str(fmu), stop_time=0.05, output_interval=0.01, output=["counts0", "counts1"],
                          start_values={"theta1": np.pi, "voltage": 0.0})
    assert list(result["counts1"]) == [1024] * len(result)
    assert list(result["counts0"]) == [0] * len(result)

    # validate removes the file's delays: the current residual is the log's noise (3 mA).
    v_json = tmp_path / "v.json"
    out = run_cli("validate", held, "--params", rig, "--json", v_json).stdout
    assert "the logs' delays are" in out, out
    v = json.loads(v_json.read_text())
    assert v["logs"][0]["current_rms"] < 4e-3, v["logs"][0]

    # design --from-fit: the fit's encoders and the rig's ±10 V, without --max-command.
    d_json = tmp_path / "d.json"
    run_cli("design", "--from-fit", fit_json, "--evaluations", "2", "-o", tmp_path / "d.csv", "--json", d_json)
    d = json.loads(d_json.read_text())
    assert (d["design_point"]["lines0"], d["design_point"]["lines1"]) == (512, 512)
    assert d["limits"]["max_command"] == 10.0

    # The swing-up through the fitted rig's voltage drive catches the pendulum.
    proc = run_cli("simulate", "--controller", "swing-up", "--params", rig, "-o", tmp_path / "s.csv")
    assert "caught" in proc.stderr and "not caught" not in proc.stderr, proc.stderr
