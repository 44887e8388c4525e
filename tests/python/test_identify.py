"""furuta.identify and furuta.Fit: the command line's fit, digit for digit, at no extra cost;
its report, parameter file and exceptions; the GIL released and Ctrl-C honoured."""

import json
import os
import signal
import threading
import time

import numpy as np
import pytest

import furuta
from conftest import run_cli


def test_the_python_fit_is_the_command_lines_to_the_last_digit(log12, tmp_path):
    fit = furuta.identify(furuta.Log.read(str(log12)))
    out = tmp_path / "cli.json"
    proc = run_cli("identify", str(log12), "--json", out, "--quiet")
    assert out.read_text() == fit.to_json()
    assert json.loads(out.read_text()) == fit.to_dict()
    assert proc.stdout == fit.table()


def test_a_fit_of_the_12_s_log_costs_no_more_through_python(log12):
    furuta.identify(furuta.Log.read(log12))  # warm: the module loaded, the file in the page cache
    runs = []
    for _ in range(3):
        start = time.perf_counter()
        furuta.identify(furuta.Log.read(log12))
        python = time.perf_counter() - start
        start = time.perf_counter()
        run_cli("identify", log12, "--quiet")
        cli = time.perf_counter() - start
        runs.append((python, cli))
    python, cli = min(p for p, _ in runs), min(c for _, c in runs)
    print(f"fit of the 12 s log: Python {python:.3f} s, command line {cli:.3f} s")
    assert python < 1.15 * cli + 0.05, runs


def test_fit_reports_parameters_correlation_noise_and_delays(log12, tmp_path):
    fit = furuta.identify(furuta.Log.read(log12), known={"m1": 0.038}, fix=["eps"])
    assert fit.status == "converged" and "converged" in fit.status_line
    b1 = fit.parameters["b1"]
    assert set(b1) == {"value", "stderr", "fitted", "unit"} and b1["fitted"] and b1["unit"] == "N.m.s/rad"
    assert b1["value"] == pytest.approx(3e-5, rel=0.05)
    assert not fit.parameters["m1"]["fitted"] and fit.parameters["m1"]["value"] == 0.038
    c = fit.correlation
    assert c.shape == (len(fit.correlation_names),) * 2 and np.allclose(np.diag(c), 1)
    assert set(fit.noise) == {"process_torque_std", "theta0", "theta1"}
    assert fit.delays["tau"] == 0
    assert set(fit.to_dict()) >= {"status", "parameters", "correlation", "noise"}
    path = tmp_path / "rig.toml"
    fit.write_params(path)
    assert path.read_text() == fit.to_toml()
    rig = furuta.Rig.from_toml(path)
    assert rig["b1"] == b1["value"] and fit.rig()["b1"] == b1["value"]


def test_identify_takes_the_command_lines_settings(log12):
    log = furuta.Log.read(log12)
    ls = furuta.identify(log, method="ls", tau_delay=0)
    assert ls.to_dict()["method"] == "ls"
    free = furuta.identify(log, method="ls", free="m1", fix="b0,fc0")
    assert free.parameters["m1"]["fitted"] and not free.parameters["b0"]["fitted"]
    with pytest.raises(ValueError, match="method"):
        furuta.identify(log, method="magic")
    with pytest.raises(ValueError, match="unknown parameter `m9`"):
        furuta.identify(log, fix=["m9"])
    with pytest.raises(ValueError, match="known"):
        furuta.identify(log, known={"I0": -1.0})
    with pytest.raises(ValueError, match="tau_delay"):
        furuta.identify(log, tau_delay=7)
    with pytest.raises(TypeError):
        furuta.identify("not a log")
    with pytest.raises(FileNotFoundError):
        furuta.identify(log, params="no/such/rig.toml")


def test_a_poor_fit_raises_poor_fit_carrying_the_fit():
    log = furuta.synth(furuta.Rig(b0=4e-4, fc0=2e-3), duration=4)
    mirrored = furuta.Log(log.t, tau=log.u, theta0=-log.theta0, theta1=log.theta1)
    with pytest.raises(furuta.PoorFit, match="reverse-theta0") as e:
        furuta.identify(mirrored)
    assert isinstance(e.value, ValueError) and e.value.fit.status == "poor_fit"


def test_a_log_without_excitation_is_not_identifiable_and_writes_no_parameters(tmp_path):
    fit = furuta.identify(furuta.synth(excitation="none", duration=2))
    assert fit.status == "not_identifiable"
    with pytest.raises(ValueError, match="not writing"):
        fit.write_params(tmp_path / "rig.toml")
    assert not (tmp_path / "rig.toml").exists()


def test_several_logs_fit_together(log12):
    a = furuta.synth(furuta.Rig(b0=4e-4, fc0=2e-3, b1=3e-5, fc1=1e-4), duration=3, seed=2)
    fit = furuta.identify([furuta.Log.read(log12), a])
    assert len(fit.to_dict()["logs"]) == 2


def test_ctrl_c_interrupts_a_fit_and_other_threads_run_meanwhile(log12):
    log = furuta.Log.read(log12)
    ticks = []
    stop = threading.Event()

    def tick():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.01)

    ticker = threading.Thread(target=tick)
    ticker.start()
    timer = threading.Timer(0.15, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.perf_counter()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            furuta.identify(log)
    finally:
        stop.set()
        ticker.join()
    elapsed = time.perf_counter() - start
    assert elapsed < 0.45, elapsed
    # The GIL was released: the other thread ran all the while.
    assert len(ticks) >= 5, len(ticks)


def test_identify_fits_the_optional_terms_as_the_command_line(tmp_path):
    rig = tmp_path / "spring.toml"
    rig.write_text("b0 = 4e-4\nfc0 = 3e-3\nb1 = 2e-5\nfc1 = 1e-4\nk0 = 5e-3\n")
    log = furuta.synth(str(rig), duration=8.0, seed=3)
    path = tmp_path / "spring.csv"
    log.to_csv(path)
    known = {"m1": 0.038, "L0": 0.1414, "g": 9.81, "eps": 0.01}
    fit = furuta.identify(furuta.Log.read(path), known=known, terms=["spring"])
    k0 = fit.parameters["k0"]
    assert k0["fitted"] and k0["unit"] == "N.m/rad" and k0["value"] == pytest.approx(5e-3, rel=0.05)
    out = tmp_path / "cli.json"
    run_cli("identify", path, "--known", "m1=0.038,L0=0.1414,g=9.81,eps=0.01", "--terms", "spring",
            "--json", out, "--quiet")
    assert out.read_text() == fit.to_json()
    with pytest.raises(ValueError, match="not a model term"):
        furuta.identify(furuta.Log.read(path), terms=["cable"])
