"""An FMPy result file of the FMU, as fmpy.util.write_csv writes it, identifies without
editing: `time` is read as the time column, and the input FMPy records at the end of the step
it acted on is found one sample early (the torque delay -1), or read so by `--tau-acts before`."""

import json

import numpy as np
from fmpy import read_model_description, simulate_fmu
from fmpy.util import write_csv

from conftest import run_cli


def identify(path, tmp_path, *args, delay=None):
    out = tmp_path / "fit.json"
    run_cli("identify", path, "--quiet", "--json", out, *args)
    fit = json.loads(out.read_text())
    if delay is not None:
        assert fit["tau_delay"]["samples"] == delay, fit["tau_delay"]
    return {name: p["value"] for name, p in fit["parameters"].items()}, fit["status"]


def test_an_fmpy_result_identifies_the_fmus_parameters_with_tau_acts_before(fmu_path, tmp_path):
    # A torque held over each 1 ms step (FMPy's Input sets it at the step's start).
    t = np.arange(0.0, 6.0005, 1e-3)
    u = 0.05 * (np.sin(2 * np.pi * 0.7 * t) + 0.6 * np.sin(2 * np.pi * 1.9 * t + 1) + 0.4 * np.sin(2 * np.pi * 3.3 * t + 2))
    signal = np.array(list(zip(t, u)), dtype=[("time", np.double), ("tau", np.double)])
    result = simulate_fmu(fmu_path, fmi_type="CoSimulation", stop_time=6.0, output_interval=1e-3,
                          input=signal, output=["theta0", "theta1", "tau"])
    # The recorded input at t_k is the one that acted on [t_k-1, t_k).
    assert np.allclose(result["tau"][1:], np.interp(result["time"][:-1], t, u))
    path = tmp_path / "result.csv"
    write_csv(str(path), result)
    assert path.read_text().startswith('"time",')
    truth = {v.name: float(v.start) for v in read_model_description(fmu_path).modelVariables
             if v.name in ("I0", "J1", "l1")}
    fitted, status = identify(path, tmp_path, "--tau-acts", "before")
    assert status == "converged"
    errors = {name: abs(fitted[name] / truth[name] - 1) for name in truth}
    assert all(e < 1e-5 for e in errors.values()), errors
    # Without the option the torque's delay is found, one sample early: the same fit.
    found, status = identify(path, tmp_path, delay=-1)
    assert status == "converged"
    assert all(abs(found[name] / truth[name] - 1) < 1e-5 for name in truth), found
    # Read as acting after its row (the delay held at 0), the torque is a step late: the fit is
    # visibly off.
    late, _ = identify(path, tmp_path, "--delay", "tau=0", delay=0)
    assert abs(late["I0"] / truth["I0"] - 1) > 100 * errors["I0"]
