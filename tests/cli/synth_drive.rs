//! `furuta synth` with a drive, through the command line: the QUBE-Servo 2 parameter file
//! (resources/rigs/qube-servo-2.toml) gives voltage logs `t,voltage,theta0,theta1[,current]`
//! whose angles are those of `furuta simulate` driven by the same voltage, whose current is
//! (clamp(v) − km·θ̇0)/Rm, whose delays shift the columns by whole samples and whose voltage
//! the model clamps at ±v_max; `furuta identify` reads such a log as a drive's log.

use crate::{furuta, ok, p, text};
use std::path::{Path, PathBuf};

/// The QUBE-Servo 2 parameter file.
const QUBE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/resources/rigs/qube-servo-2.toml");

/// km [N·m/A] and Rm [Ω] of the QUBE-Servo 2 (Quanser's values, as in [`QUBE`]).
const KM: f64 = 0.042;
/// Rm [Ω].
const RM: f64 = 8.4;

/// A CSV's header and rows of numbers.
fn table(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let s = std::fs::read_to_string(path).unwrap();
    let mut lines = s.lines();
    let header = lines.next().unwrap().split(',').map(str::to_string).collect();
    let rows = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    (header, rows)
}

/// Runs `furuta synth --params QUBE` with a 1 s, 1 kHz pulse of `volts` [V] for 0.2 s, no
/// torque noise and exact angles, plus `extra`; returns the log's path.
fn synth(dir: &Path, name: &str, volts: f64, extra: &[&str]) -> PathBuf {
    let out = dir.join(name);
    let v = volts.to_string();
    let mut args = vec![
        "synth",
        "--params",
        QUBE,
        "--excitation",
        "pulse",
        "--amplitude",
        &v,
        "--width",
        "0.2",
        "--duration",
        "1",
        "--rate",
        "1000",
        "--torque-noise",
        "0",
        "--lines0",
        "0",
        "--lines1",
        "0",
        "-o",
        p(&out),
    ];
    args.extend_from_slice(extra);
    ok(&furuta(&args));
    out
}

/// Column `name` of a table.
fn column(t: &(Vec<String>, Vec<Vec<f64>>), name: &str) -> Vec<f64> {
    let j = t.0.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name} in {:?}", t.0));
    t.1.iter().map(|r| r[j]).collect()
}

#[test]
fn the_qube_file_gives_voltage_logs_in_volts_on_its_encoder_grid() {
    let dir = tempfile::tempdir().unwrap();
    // `furuta simulate` reads the file.
    let sim = furuta(&["simulate", "--params", QUBE, "--amplitude", "2", "--stop", "0.1"]);
    ok(&sim);
    assert!(String::from_utf8_lossy(&sim.stdout).starts_with("t,voltage,theta0,omega0,theta1,omega1\n"));
    let log = dir.path().join("qube.csv");
    let out = furuta(&["synth", "--params", QUBE, "--duration", "2", "--amplitude", "4", "-o", p(&log)]);
    ok(&out);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("voltage [V]") && stderr.contains("4 V") && stderr.contains("10 V"), "{stderr}");
    let t = table(&log);
    assert_eq!(t.0, ["t", "voltage", "theta0", "theta1"]);
    assert_eq!(t.1.len(), 2001);
    // The multisine's RMS is the amplitude in volts.
    let v = column(&t, "voltage");
    let rms = (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
    assert!((rms / 4.0 - 1.0).abs() < 0.1, "RMS {rms} V");
    // The encoders are the file's 512 lines ×4: 2048 counts per revolution.
    let q = 2.0 * std::f64::consts::PI / 2048.0;
    let th0 = column(&t, "theta0");
    for (k, x) in th0.iter().chain(&column(&t, "theta1")).enumerate() {
        assert!(((x / q) - (x / q).round()).abs() < 1e-6, "{k}: {x} is off the 2048-count grid");
    }
    assert!(th0.iter().any(|&x| x.abs() > 10.0 * q), "the voltage moves the arm");
    let help = text(&furuta(&["synth", "--help"]));
    assert!(help.contains("voltage [V]") && help.contains("--current-noise") && help.contains("--delay"), "{help}");
}

#[test]
fn without_noise_the_angles_are_those_of_simulate_driven_by_the_same_voltage() {
    let dir = tempfile::tempdir().unwrap();
    let log = table(&synth(dir.path(), "qube.csv", 5.0, &["--current-column", "--current-noise", "0"]));
    let sim = dir.path().join("sim.csv");
    ok(&furuta(&[
        "simulate",
        "--params",
        QUBE,
        "--amplitude",
        "5",
        "--duration",
        "0.2",
        "--stop",
        "1",
        "--step",
        "1e-3",
        "--tolerance",
        "1e-11",
        "-o",
        p(&sim),
    ]));
    let sim = table(&sim);
    assert_eq!(sim.1.len(), log.1.len());
    let (omega0, v) = (column(&sim, "omega0"), column(&log, "voltage"));
    assert_eq!(v, column(&sim, "voltage"), "the same voltage");
    for name in ["theta0", "theta1"] {
        let d = column(&log, name).iter().zip(column(&sim, name)).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(d < 1e-7, "{name} differs by {d} rad");
    }
    assert!(column(&log, "theta0").iter().any(|x| x.abs() > 0.1), "the pulse swings the arm");
    // The current is (v − km·θ̇0)/Rm with θ̇0 from the simulation.
    let current = column(&log, "current");
    for k in 0..current.len() {
        let i = (v[k] - KM * omega0[k]) / RM;
        assert!((current[k] - i).abs() < 1e-7, "row {k}: current {} A, (v − km·θ̇0)/Rm = {i} A", current[k]);
    }
    // With noise, the current differs from it by white noise of the given σ.
    let noisy = table(&synth(dir.path(), "noisy.csv", 5.0, &["--current-column", "--current-noise", "0.005"]));
    let e: Vec<f64> = column(&noisy, "current").iter().zip(&current).map(|(a, b)| a - b).collect();
    let rms = (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt();
    assert!((rms / 0.005 - 1.0).abs() < 0.1, "current noise of RMS {rms} A");
    assert_eq!(column(&noisy, "theta0"), column(&log, "theta0"), "the current noise does not act on the rig");
}

#[test]
fn the_delays_shift_the_columns_by_one_sample() {
    let dir = tempfile::tempdir().unwrap();
    let base = ["--current-column", "--current-noise", "0"];
    let plain = table(&synth(dir.path(), "plain.csv", 5.0, &base));
    let delayed_current = table(&synth(dir.path(), "dc.csv", 5.0, &[&base[..], &["--delay", "current=1"]].concat()));
    let (i, di) = (column(&plain, "current"), column(&delayed_current, "current"));
    assert_eq!(di[0], i[0]);
    assert_eq!(di[1..], i[..i.len() - 1], "row k holds the current of row k − 1");
    assert_eq!(column(&delayed_current, "theta0"), column(&plain, "theta0"));
    // The voltage delay: the voltage logged at row k acts from t_(k+1); the rig moves a sample later.
    let delayed_voltage = table(&synth(dir.path(), "dv.csv", 5.0, &[&base[..], &["--delay", "voltage=1"]].concat()));
    assert_eq!(column(&delayed_voltage, "voltage"), column(&plain, "voltage"), "the logged voltage is the command");
    for name in ["theta0", "theta1", "current"] {
        let (a, b) = (column(&plain, name), column(&delayed_voltage, name));
        let d = (0..a.len() - 1).map(|k| (b[k + 1] - a[k]).abs()).fold(0.0, f64::max);
        assert!(d < 1e-8, "{name}: delayed row k + 1 differs from row k by {d}");
        assert!((0..a.len() - 1).any(|k| (b[k] - a[k]).abs() > 1e-4), "{name} is shifted");
    }
    assert_eq!(column(&delayed_voltage, "current")[0], 0.0, "no voltage acts before t_1");
    // Delays are named and bounded.
    for (delay, says) in [("voltage=4", "0 to 3"), ("voltage=0.5", "whole number"), ("tau=1", "no channel `tau`")] {
        let out = furuta(&["synth", "--params", QUBE, "--duration", "0.1", "--delay", delay]);
        assert_eq!(out.status.code(), Some(2), "{delay}: {}", text(&out));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains("--delay") && stderr.contains(says), "{delay}: {stderr}");
    }
}

#[test]
fn the_model_clamps_the_voltage_at_ten_volts() {
    let dir = tempfile::tempdir().unwrap();
    let args = ["--current-column", "--current-noise", "0"];
    let at_limit = table(&synth(dir.path(), "v10.csv", 10.0, &args));
    let beyond = table(&synth(dir.path(), "v25.csv", 25.0, &args));
    let below = table(&synth(dir.path(), "v9.csv", 9.0, &args));
    assert_eq!(column(&beyond, "voltage")[0], 25.0, "the log holds the command");
    for name in ["theta0", "theta1", "current"] {
        assert_eq!(column(&beyond, name), column(&at_limit, name), "{name}: 25 V acts as 10 V");
    }
    assert_ne!(column(&below, "theta0"), column(&at_limit, "theta0"), "below the limit the voltage counts");
    assert!((column(&beyond, "current")[0] - 10.0 / RM).abs() < 1e-12, "at rest i = 10 V / Rm");
}

#[test]
fn a_current_drive_logs_its_command_and_torque_files_refuse_the_drive_options() {
    let dir = tempfile::tempdir().unwrap();
    let rig = dir.path().join("servo.toml");
    std::fs::write(&rig, "drive = \"current\"\nkm = 0.085\ni_max = 1.5\n").unwrap();
    let log = dir.path().join("servo.csv");
    let out = furuta(&[
        "synth",
        "--params",
        p(&rig),
        "--excitation",
        "pulse",
        "--amplitude",
        "2",
        "--duration",
        "0.3",
        "--current-column",
        "--current-noise",
        "0",
        "-o",
        p(&log),
    ]);
    ok(&out);
    assert!(String::from_utf8_lossy(&out.stderr).contains("current command [A]"), "{}", text(&out));
    let t = table(&log);
    assert_eq!(t.0, ["t", "current_command", "theta0", "theta1", "current"]);
    assert_eq!(column(&t, "current_command")[0], 2.0);
    assert_eq!(column(&t, "current")[0], 1.5, "the ideal loop clamps the command at i_max");
    for extra in [["--current-column", ""], ["--delay", "current=1"]] {
        let args: Vec<&str> =
            ["synth", "--duration", "0.1"].into_iter().chain(extra).filter(|a| !a.is_empty()).collect();
        let out = furuta(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(extra[0]) && stderr.contains("drive = \"voltage\""), "{stderr}");
    }
}

#[test]
fn identify_reads_a_drive_log_as_one_and_asks_for_the_drives_parameter_file() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("qube.csv");
    ok(&furuta(&["synth", "--params", QUBE, "--duration", "1", "--amplitude", "3", "-o", p(&log)]));
    let out = furuta(&["identify", p(&log)]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    let stderr = String::from_utf8_lossy(&out.stderr);
    // Read as a voltage drive's log, not as a torque column under another name to point --tau-column at.
    assert!(
        stderr.contains("a voltage drive's log (its input is `voltage` [V])") && !stderr.contains("give --tau-column"),
        "{stderr}"
    );
    let current = dir.path().join("servo.csv");
    let servo = dir.path().join("servo.toml");
    std::fs::write(&servo, "drive = \"current\"\nkm = 0.05\n").unwrap();
    ok(&furuta(&["synth", "--params", p(&servo), "--duration", "1", "--amplitude", "0.5", "-o", p(&current)]));
    let out = furuta(&["identify", p(&current)]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("a current drive's log (its input is `current_command` [A])"), "{stderr}");
}
