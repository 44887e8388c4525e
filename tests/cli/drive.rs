//! Drives in parameter files, through the command line: `furuta simulate` runs a voltage or
//! current drive (the pulse is then the drive's command, its column named for it), the
//! commands that take torque-drive files only refuse a drive at its `drive` key, and invalid
//! drive settings are refused naming the key and its line.

use crate::{furuta, ok, p, text};
use std::path::{Path, PathBuf};

/// Writes `contents` to `name` in `dir` and returns its path.
fn write(dir: &Path, name: &str, contents: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, contents).unwrap();
    path
}

/// The numbers of a trajectory CSV: its header and its rows.
fn table(csv: &[u8]) -> (Vec<String>, Vec<Vec<f64>>) {
    let s = String::from_utf8_lossy(csv);
    let mut lines = s.lines();
    let header = lines.next().unwrap().split(',').map(str::to_string).collect();
    let rows = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    (header, rows)
}

/// Largest difference of the state columns (3 and on) of two trajectories on the same grid.
fn state_difference(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .flat_map(|(r, s)| {
            assert_eq!(r[0], s[0], "same time grid");
            r[2..].iter().zip(&s[2..]).map(|(x, y)| (x - y).abs()).collect::<Vec<_>>()
        })
        .fold(0.0, f64::max)
}

#[test]
fn simulate_runs_a_voltage_drive_with_the_amplitude_in_volts() {
    let dir = tempfile::tempdir().unwrap();
    let (km, rm) = (0.042, 8.4);
    let rig =
        write(dir.path(), "rig.toml", &format!("b0 = 2e-5\ndrive = \"voltage\"\nkm = {km}\nRm = {rm}\nv_max = 10\n"));
    let args = ["simulate", "--stop", "1", "--step", "0.01", "--tolerance", "1e-10"];
    let out = furuta(&[&args[..], &["--params", p(&rig), "--amplitude", "8"]].concat());
    ok(&out);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("voltage 8 V"), "{stderr}");
    let (header, volts) = table(&out.stdout);
    assert_eq!(header, ["t", "voltage", "theta0", "omega0", "theta1", "omega1"]);
    assert_eq!(volts[0][1], 8.0);
    // The quasi-static motor is the torque model with the torque km·v/Rm and the back-EMF's
    // damping km²/Rm added to b0.
    let torque = write(dir.path(), "torque.toml", &format!("b0 = {:e}\n", 2e-5 + km * km / rm));
    let tau = format!("{:e}", km * 8.0 / rm);
    let out = furuta(&[&args[..], &["--params", p(&torque), "--amplitude", &tau]].concat());
    ok(&out);
    let (header, torque) = table(&out.stdout);
    assert_eq!(header[1], "tau");
    let d = state_difference(&volts, &torque);
    assert!(d < 1e-8, "largest difference {d:e}");
    // Beyond ±v_max the amplifier clamps: 30 V is 10 V.
    let run = |v: &str, file: &Path| {
        let out = furuta(&[&args[..], &["--params", p(file), "--amplitude", v]].concat());
        ok(&out);
        table(&out.stdout).1
    };
    assert_eq!(state_difference(&run("30", &rig), &run("10", &rig)), 0.0);
    assert!(state_difference(&run("10", &rig), &run("8", &rig)) > 1e-3);
}

#[test]
fn simulate_runs_an_ideal_current_drive_as_km_times_the_command() {
    let dir = tempfile::tempdir().unwrap();
    let rig = write(dir.path(), "rig.toml", "drive = \"current\"\nkm = 0.085\ni_max = 1.5\n");
    let args = ["simulate", "--stop", "1", "--step", "0.01"];
    let out = furuta(&[&args[..], &["--params", p(&rig), "--amplitude", "1.25"]].concat());
    ok(&out);
    assert!(String::from_utf8_lossy(&out.stderr).contains("current command 1.25 A"), "{}", text(&out));
    let (header, amps) = table(&out.stdout);
    assert_eq!(header[1], "current_command");
    let tau = format!("{:e}", 0.085 * 1.25);
    let out = furuta(&[&args[..], &["--amplitude", &tau]].concat());
    ok(&out);
    let d = state_difference(&amps, &table(&out.stdout).1);
    assert!(d < 1e-12, "largest difference {d:e}");
    // 2 A through the 1.5 A limit is 1.5 A
    let clamped = furuta(&[&args[..], &["--params", p(&rig), "--amplitude", "2"]].concat());
    let limit = furuta(&[&args[..], &["--params", p(&rig), "--amplitude", "1.5"]].concat());
    ok(&clamped);
    ok(&limit);
    assert_eq!(state_difference(&table(&clamped.stdout).1, &table(&limit.stdout).1), 0.0);
}

#[test]
fn commands_that_take_torque_drives_only_refuse_a_drive_at_its_key() {
    let dir = tempfile::tempdir().unwrap();
    let rig = write(dir.path(), "rig.toml", "b0 = 1e-4\n\ndrive = \"voltage\"\nkm = 0.042\nRm = 8.4\n");
    let log = dir.path().join("log.csv");
    ok(&furuta(&["synth", "--duration", "1", "-o", p(&log)]));
    let fmu = dir.path().join("rig.fmu");
    let html = dir.path().join("rig.html");
    // `furuta fmu` exports drive FMUs (tests/cli/fmu_drive.rs); `synth` writes drive logs
    // (tests/cli/synth_drive.rs); `identify` and `validate` fit drive logs with it
    // (tests/cli/drive_ident.rs) and say that a torque log does not use it.
    for args in [vec!["identify", p(&log), "--method", "ls"], vec!["validate", p(&log)]] {
        let out = furuta(&[&args[..], &["--params", p(&rig)]].concat());
        ok(&out);
        assert!(text(&out).contains("voltage drive of the parameters given is not used"), "{args:?}: {}", text(&out));
    }
    // `linearize` takes the drive's command as its input (tests/cli/linearize_drive.rs).
    let commands: [Vec<&str>; 1] = [vec!["animate", p(&log), "-o", p(&html)]];
    for args in commands {
        let out = furuta(&[&args[..], &["--params", p(&rig)]].concat());
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", text(&out));
        assert!(stderr.contains("rig.toml") && stderr.contains("line 3"), "{args:?}: {stderr}");
        assert!(stderr.contains("`drive = \"voltage\"`") && stderr.contains("torque"), "{args:?}: {stderr}");
    }
    assert!(!fmu.exists() && !html.exists(), "nothing written on refusal");
    // simulate runs the drive, but does not replay a torque log through it
    let out = furuta(&["simulate", "--params", p(&rig), "--input", p(&log)]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("--input") && stderr.contains("drive = \"voltage\""), "{stderr}");
    // drive = "torque" is the file without a drive key
    let torque = write(dir.path(), "torque.toml", "b0 = 1e-4\ndrive = \"torque\"\n");
    ok(&furuta(&["fmu", "-o", p(&fmu), "--params", p(&torque)]));
    assert!(fmu.exists());
}

#[test]
fn invalid_drive_settings_are_refused_naming_the_key_and_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&str, &str, &[&str]); 5] = [
        ("b0 = 0\ndrive = \"servo\"\n", "line 2", &["servo", "\"voltage\""]),
        ("drive = \"voltage\"\nkm = 0.042\nRm = 0\n", "line 3", &["`Rm` = 0", "> 0"]),
        ("drive = \"current\"\nkm = -0.1\n", "line 2", &["`km` = -0.1", "> 0"]),
        ("drive = \"voltage\"\nRm = 8.4\n", "line 1", &["`km`", "missing"]),
        ("m1 = 0.04\nkm = 0.042\n", "line 2", &["`km`", "`drive`"]),
    ];
    for (contents, line, words) in cases {
        let rig = write(dir.path(), "rig.toml", contents);
        let fmu = dir.path().join("rig.fmu");
        // `simulate` and the FMU both carry the motor current of a current loop (wc > 0) and of a
        // motor with inductance (Lm > 0) as a state: neither refuses those
        for command in [vec!["simulate"], vec!["fmu", "-o", p(&fmu)]] {
            let out = furuta(&[&command[..], &["--params", p(&rig)]].concat());
            let stderr = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{contents:?} {command:?}: {}", text(&out));
            assert!(stderr.contains(line), "{contents:?} {command:?}: {stderr}");
            for w in words {
                assert!(stderr.contains(w), "{contents:?} {command:?}: {stderr} lacks {w}");
            }
        }
        assert!(!fmu.exists(), "{contents:?}: no FMU written");
    }
}
