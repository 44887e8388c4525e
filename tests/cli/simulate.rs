//! `furuta simulate` as a process: the paper's experiment, options, bad input.

use furuta_model::reference::PAPER_EXPERIMENT;
use std::process::Command;

fn furuta() -> Command {
    Command::new(env!("CARGO_BIN_EXE_furuta"))
}

#[test]
fn default_run_is_the_papers_experiment() {
    let out = furuta().arg("simulate").output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,tau,theta0,omega0,theta1,omega1"));
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 3001);
    assert_eq!(rows[199][1], 0.17, "the pulse acts up to 0.2 s");
    assert_eq!(rows[200][1], 0.0, "and not from 0.2 s on");
    for (t, x) in PAPER_EXPERIMENT {
        let row = &rows[(t * 1000.0_f64).round() as usize];
        assert!((row[0] - t).abs() < 1e-12);
        // CSV columns: t, tau, θ0, θ̇0, θ1, θ̇1
        for (i, col) in [2, 3, 4, 5].into_iter().enumerate() {
            let tol = if i % 2 == 0 { 1e-6 } else { 1e-5 };
            assert!((row[col] - x[i]).abs() < tol, "t={t} column {col}: {} vs {}", row[col], x[i]);
        }
    }
}

#[test]
fn options_change_the_run_and_output_goes_to_a_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.csv");
    let params = dir.path().join("p.toml");
    std::fs::write(&params, "b0 = 1e-3\n").unwrap();
    let out = furuta()
        .args(["simulate", "--stop", "1", "--step", "0.01", "--amplitude", "-0.1", "--duration", "0.1"])
        .arg("--params")
        .arg(&params)
        .arg("-o")
        .arg(&path)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(&path).unwrap();
    let last: Vec<f64> = text.lines().last().unwrap().split(',').map(|v| v.parse().unwrap()).collect();
    assert_eq!(text.lines().count(), 102);
    assert!((last[0] - 1.0).abs() < 1e-12);
    assert!(last[2] < 0.0, "a negative pulse turns the arm the other way");
}

#[test]
fn bad_parameter_file_names_the_key_and_line_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let params = dir.path().join("bad.toml");
    std::fs::write(&params, "I0 = 4e-4\nJ2 = 1e-4\n").unwrap();
    let path = dir.path().join("out.csv");
    let out = furuta().arg("simulate").arg("--params").arg(&params).arg("-o").arg(&path).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.toml") && err.contains("line 2") && err.contains("J2"), "{err}");
    assert!(!path.exists());
}

#[test]
fn bad_values_are_rejected_with_exit_code_2() {
    for args in [
        &["simulate", "--step", "0"][..],
        &["simulate", "--tolerance", "-1"],
        &["simulate", "--stop", "nan"],
        &["simulate", "--amplitude", "inf"],
        &["simulate", "--no-such-option"],
    ] {
        let out = furuta().args(args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(!out.stderr.is_empty(), "{args:?} says why");
    }
}

#[test]
fn an_unwritable_output_leaves_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("missing-dir").join("run.csv");
    let out = furuta().arg("simulate").arg("-o").arg(&path).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing-dir"));
    assert!(!path.exists());
}

/// The rows of a CSV file with a header, as numbers.
fn rows(path: &std::path::Path) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines().skip(1).map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect()
}

#[test]
fn input_replays_a_logs_torque_on_its_time_grid_from_its_first_state() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("log.csv");
    // Exact angles, no torque noise: the log is the model's own response to its torque.
    let out = furuta()
        .args(["synth", "--duration", "2", "--rate", "200", "--lines0", "0", "--lines1", "0", "--torque-noise", "0"])
        .args(["--set", "b0=2e-4", "-o"])
        .arg(&log)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let params = dir.path().join("rig.toml");
    std::fs::write(&params, "b0 = 2e-4\ncpr0 = 250\n").unwrap();
    let sim = dir.path().join("sim.csv");
    let run = |extra: &[&str]| {
        furuta()
            .args(["simulate", "--input"])
            .arg(&log)
            .arg("--params")
            .arg(&params)
            .args(extra)
            .arg("-o")
            .arg(&sim)
            .output()
            .unwrap()
    };
    let out = run(&[]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("θ1 = 3.141592653589793 rad (the log's first row)"), "{stderr}");
    assert_eq!(std::fs::read_to_string(&sim).unwrap().lines().next(), Some("t,tau,theta0,omega0,theta1,omega1"));
    let (logged, simulated) = (rows(&log), rows(&sim));
    assert_eq!(logged.len(), 401);
    assert_eq!(simulated.len(), logged.len(), "one row per log sample");
    for (l, s) in logged.iter().zip(&simulated) {
        assert_eq!((s[0], s[1]), (l[0], l[1]), "the log's time and torque");
        assert!((s[2] - l[2]).abs() < 1e-6 && (s[4] - l[3]).abs() < 1e-6, "t = {}: {s:?} vs {l:?}", l[0]);
    }
    assert!(simulated.last().unwrap()[2].abs() > 1.0, "the torque moved the arm");

    // --theta1 replaces the log's first pendulum angle.
    let out = run(&["--theta1", "3.0"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(rows(&sim)[0][4], 3.0);

    // Pulse options do not mix with a replayed log, and the log is never the output.
    let out = run(&["--stop", "1"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("'--input <LOG>' cannot be used with '--stop <STOP>'"));
    let before = std::fs::read(&log).unwrap();
    let out = furuta().args(["simulate", "--input"]).arg(&log).arg("-o").arg(&log).output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("is an input of this command"));
    assert_eq!(std::fs::read(&log).unwrap(), before);
}

#[test]
fn input_replays_a_voltage_log_through_the_drive_of_its_parameter_file_and_never_as_torque() {
    let dir = tempfile::tempdir().unwrap();
    let qube = concat!(env!("CARGO_MANIFEST_DIR"), "/resources/rigs/qube-servo-2.toml");
    let log = dir.path().join("qube.csv");
    // Exact angles, no torque noise: the log is the model's own response to its voltage.
    let out = furuta()
        .args(["synth", "--params", qube, "--amplitude", "4", "--duration", "2", "--rate", "500"])
        .args(["--lines0", "0", "--lines1", "0", "--torque-noise", "0", "-o"])
        .arg(&log)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let sim = dir.path().join("sim.csv");
    let out = furuta().args(["simulate", "--params", qube, "--input"]).arg(&log).arg("-o").arg(&sim).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(std::fs::read_to_string(&sim).unwrap().lines().next(), Some("t,voltage,theta0,omega0,theta1,omega1"));
    let (logged, simulated) = (rows(&log), rows(&sim));
    assert_eq!(simulated.len(), logged.len(), "one row per log sample");
    for (l, s) in logged.iter().zip(&simulated) {
        assert_eq!((s[0], s[1]), (l[0], l[1]), "the log's time and voltage");
        assert!((s[2] - l[2]).abs() < 1e-6 && (s[4] - l[3]).abs() < 1e-6, "t = {}: {s:?} vs {l:?}", l[0]);
    }
    assert!(simulated.iter().any(|s| s[2].abs() > 0.5), "the voltage moved the arm");

    // Without the drive's parameter file the volts are not replayed as newton-metres, and a
    // torque log is not replayed as volts; nothing is written either way.
    let fresh = dir.path().join("fresh.csv");
    let out = furuta().args(["simulate", "--input"]).arg(&log).arg("-o").arg(&fresh).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("column `voltage` holds the input [V] of a voltage drive"), "{stderr}");
    assert!(stderr.contains("drive = \"voltage\""), "{stderr}");
    let torque_log = dir.path().join("torque.csv");
    let out = furuta().args(["synth", "--duration", "1", "-o"]).arg(&torque_log).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let out = furuta()
        .args(["simulate", "--params", qube, "--input"])
        .arg(&torque_log)
        .arg("-o")
        .arg(&fresh)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr)
            .contains("a voltage drive: give --params a parameter file with `drive = \"torque\"`")
    );
    assert!(!fresh.exists());
}
