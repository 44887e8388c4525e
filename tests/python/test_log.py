"""furuta.Log: read from CSV and MAT-files with the format options of `identify`, and built
from numpy arrays, lists, dicts, structured arrays and pandas frames; bad input raises
ValueError naming the line, column or channel, a missing file FileNotFoundError."""

import numpy as np
import pytest

import furuta
from conftest import REPO


def arrays(n=200, h=1e-3):
    t = np.arange(n) * h
    return t, 0.01 * np.sin(2 * np.pi * 3 * t), 0.1 * np.sin(t), np.pi + 0.05 * np.cos(t)


def test_log_from_arrays_keeps_the_values_and_the_period():
    t, tau, th0, th1 = arrays()
    log = furuta.Log(t, tau=tau, theta0=th0, theta1=th1)
    assert len(log) == 200 and log.dt == pytest.approx(1e-3) and log.drive == "torque"
    assert np.array_equal(log.theta1, th1) and np.array_equal(log.u, tau) and log.current is None


def test_arrays_out_are_read_only_views_of_the_log_without_copies():
    t, tau, th0, th1 = arrays()
    log = furuta.Log(t, tau=tau, theta0=th0, theta1=th1)
    a, b = log.theta1, log.theta1
    assert np.shares_memory(a, b) and not a.flags.writeable and a.base is log
    with pytest.raises(ValueError):
        a[0] = 0.0
    del log
    assert a[0] == th1[0]  # the array keeps the log alive


def test_log_from_lists_dicts_and_structured_arrays_agree():
    t, tau, th0, th1 = arrays()
    a = furuta.Log(list(t), tau=list(tau), theta0=list(th0), theta1=list(th1))
    b = furuta.Log({"t": t, "tau": tau, "theta0": th0, "theta1": th1})
    s = np.array(list(zip(t, tau, th0, th1)), dtype=[(n, float) for n in ["time", "tau", "theta0", "theta1"]])
    c = furuta.Log(s)
    for other in [b, c]:
        assert np.array_equal(other.theta0, a.theta0) and np.array_equal(other.t, a.t)


def test_log_from_a_pandas_frame_reads_columns_by_name():
    pd = pytest.importorskip("pandas")
    t, tau, th0, th1 = arrays()
    frame = pd.DataFrame({"time_s": t, "torque": tau, "theta0": th0, "theta1": th1})
    log = furuta.Log(frame, time_column="time_s", tau_column="torque")
    assert np.array_equal(log.u, tau)


def test_drive_logs_take_voltage_and_current():
    t, u, th0, th1 = arrays()
    log = furuta.Log(t, voltage=100 * u, current=u, theta0=th0, theta1=th1)
    assert log.drive == "voltage" and np.array_equal(log.current, u)
    assert furuta.Log(t, current_command=u, theta0=th0, theta1=th1).drive == "current"


def test_tau_acts_before_drops_the_last_row():
    t, tau, th0, th1 = arrays()
    log = furuta.Log(t, tau=tau, theta0=th0, theta1=th1, tau_acts="before")
    assert len(log) == 199 and np.array_equal(log.u, tau[1:])


def test_counts_and_degrees_are_converted():
    t, tau, th0, th1 = arrays()
    log = furuta.Log(t, tau=tau, theta0=np.round(th0 * 2000 / (2 * np.pi)), theta1=np.degrees(th1),
                     counts0=2000, degrees=True)
    assert np.allclose(log.theta1, th1)


def test_bad_arrays_raise_value_error_naming_the_channel_and_sample():
    t, tau, th0, th1 = arrays()
    bad = th1.copy()
    bad[5] = np.nan
    with pytest.raises(ValueError, match=r"`theta1`, sample 6"):
        furuta.Log(t, tau=tau, theta0=th0, theta1=bad)
    with pytest.raises(ValueError, match="different numbers of samples"):
        furuta.Log(t, tau=tau[:-1], theta0=th0, theta1=th1)
    with pytest.raises(ValueError, match="one input"):
        furuta.Log(t, tau=tau, voltage=tau, theta0=th0, theta1=th1)
    with pytest.raises(ValueError, match="no `theta0`"):
        furuta.Log(t, tau=tau, theta1=th1)
    with pytest.raises(ValueError, match="not a whole number of counts"):
        furuta.Log(t, tau=tau, theta0=th0, theta1=th1, lines0=500)
    with pytest.raises(TypeError, match="unknown format option"):
        furuta.Log(t, tau=tau, theta0=th0, theta1=th1, colour="red")


def test_read_csv_with_the_command_lines_format_options(tmp_path):
    path = tmp_path / "log.csv"
    t, tau, th0, th1 = arrays()
    path.write_text("ms;torque;arm;pend\n" + "".join(
        f"{1000 * a};{b};{c};{d}\n" for a, b, c, d in zip(t, tau, th0, th1)))
    log = furuta.Log.read(path, time_column="ms", time_scale=1e-3, tau_column="torque", theta0_column=3,
                          theta1_column="pend")
    assert np.allclose(log.theta1, th1) and log.dt == pytest.approx(1e-3)


def test_read_errors_name_the_file_line_and_column(tmp_path):
    with pytest.raises(FileNotFoundError, match="nothing.csv"):
        furuta.Log.read(tmp_path / "nothing.csv")
    path = tmp_path / "bad.csv"
    path.write_text("t,tau,theta0,theta1\n0,0,0,3\n0.001,0,x,3\n")
    with pytest.raises(ValueError, match=r"bad.csv.*line 3"):
        furuta.Log.read(path)


def test_read_a_mat_file_with_a_selection():
    path = REPO / "tests" / "data" / "mat" / "columns.mat"
    log = furuta.Log.read(path, mat="t=Y(:,1),tau=Y(:,2),theta0=Y(:,3),theta1=Y(:,4)")
    assert len(log) > 10 and log.drive == "torque"
    with pytest.raises(ValueError, match="--mat|mat"):
        furuta.Log.read(path)
    with pytest.raises(ValueError, match="mat: "):
        furuta.Log.read(path, mat="colour=Y(:,1)")


def test_read_the_real_drop_test_as_the_readme_does():
    log = furuta.Log.read(REPO / "resources" / "real" / "drop_test_data.csv", no_header=True, time_column=1,
                          time_scale=0.01, theta1_column=2, degrees=True, theta1_zero_hanging=True, arm_locked=True)
    assert len(log) > 100 and np.all(log.theta0 == 0)


def test_gaps_split_a_log_into_pieces():
    t, tau, th0, th1 = arrays()
    t = np.concatenate([t[:100], t[100:] + 1.0])
    log = furuta.Log(t, tau=tau, theta0=th0, theta1=th1)
    assert len(log.pieces) == 2 and log.notes
    with pytest.raises(ValueError, match="pieces"):
        log.t
