//! `furuta identify --method ls` on a log of pure noise: a poor fit (status `poor_fit`, exit 3,
//! no parameter file), not "converged"; a log of the rig is not.

use crate::support::noise;
use crate::{furuta, p, text};
use serde_json::Value;
use std::path::Path;

/// 5 s at 1 kHz of seeded uniform noise: torque in ±0.1 N·m, angles in ±3 rad.
fn noise_log(path: &Path, seed: u64) {
    let mut csv = String::from("t,tau,theta0,theta1\n");
    for k in 0..5000 {
        let t = k as f64 * 1e-3;
        let (tau, th0, th1) = (0.1 * noise(seed, 3 * k), 3.0 * noise(seed, 3 * k + 1), 3.0 * noise(seed, 3 * k + 2));
        csv.push_str(&format!("{t},{tau},{th0},{th1}\n"));
    }
    std::fs::write(path, csv).unwrap();
}

#[test]
fn least_squares_on_pure_noise_is_a_poor_fit() {
    let dir = tempfile::tempdir().unwrap();
    for seed in [1, 2] {
        let log = dir.path().join(format!("noise{seed}.csv"));
        noise_log(&log, seed);
        let (json, params) = (dir.path().join("fit.json"), dir.path().join("fit.toml"));
        let out =
            furuta(&["identify", "--method", "ls", p(&log), "--json", p(&json), "--params-out", p(&params), "-q"]);
        assert_eq!(out.status.code(), Some(3), "{}", text(&out));
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(stdout.contains("status: poor fit"), "{stdout}");
        assert!(stdout.lines().any(|l| l.starts_with("note: poor fit")), "{stdout}");
        let fit: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        assert_eq!(fit["status"], "poor_fit", "{fit}");
        assert!(fit["status_detail"]["reason"].as_str().is_some_and(|r| r.contains("R²")), "{fit}");
        assert!(!params.exists(), "no parameter file from a poor fit");
    }
}

#[test]
fn least_squares_on_a_log_of_the_rig_is_not_a_poor_fit() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("ms.csv");
    // The encoders' edges on the rest: with the phases seed 1 draws, stage 2's l1 iteration on
    // this frictionless rig does not settle in its 30 solves (an iteration limit, exit 3).
    let synth = ["synth", "--encoder-phase0", "0", "--encoder-phase1", "0", "-o", p(&log)];
    assert!(furuta(&synth).status.success());
    let json = dir.path().join("fit.json");
    for method in ["ls", "cls"] {
        let out = furuta(&["identify", "--method", method, p(&log), "--json", p(&json), "-q"]);
        assert_eq!(out.status.code(), Some(0), "{}", text(&out));
        let fit: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        assert_eq!(fit["status"], "converged", "{method}: {}", fit["notes"]);
        assert!(!String::from_utf8_lossy(&out.stdout).contains("poor fit"), "{}", text(&out));
    }
}

/// `log` (a CSV with a header) written to `out` with its second column, the input, negated
/// and its columns after the angles dropped.
fn negated_input(log: &Path, out: &Path) {
    let text = std::fs::read_to_string(log).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').take(4).collect();
    let mut csv = header.join(",") + "\n";
    for l in lines {
        let c: Vec<&str> = l.split(',').collect();
        let u: f64 = c[1].parse().unwrap();
        csv.push_str(&format!("{},{},{},{}\n", c[0], -u, c[2], c[3]));
    }
    std::fs::write(out, csv).unwrap();
}

#[test]
fn a_drive_log_of_the_opposite_sign_is_a_poor_fit_whose_hint_names_the_drives_option() {
    let dir = tempfile::tempdir().unwrap();
    let rigs = concat!(env!("CARGO_MANIFEST_DIR"), "/resources/rigs/");
    for (rig, amplitude, words) in [
        ("qube-servo-2.toml", "4", &["the voltage has the opposite sign", "--voltage-scale -1"][..]),
        ("table1-current.toml", "0.5", &["the current command has the opposite sign", "current_command column"][..]),
    ] {
        let rig = format!("{rigs}{rig}");
        let (log, flipped) = (dir.path().join("drive.csv"), dir.path().join("flipped.csv"));
        let out = furuta(&["synth", "--params", &rig, "--amplitude", amplitude, "--duration", "5", "-o", p(&log)]);
        assert!(out.status.success(), "{}", text(&out));
        negated_input(&log, &flipped);
        let json = dir.path().join("fit.json");
        let out = furuta(&["identify", p(&flipped), "--params", &rig, "--json", p(&json), "-q"]);
        assert_eq!(out.status.code(), Some(3), "{}", text(&out));
        let fit: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        let reason = fit["status_detail"]["reason"].as_str().unwrap_or_default().to_string();
        assert_eq!(fit["status"], "poor_fit", "{fit}");
        for w in words {
            assert!(reason.contains(w) && text(&out).contains(w), "{rig}: lacks {w}: {reason}");
        }
        assert!(!text(&out).contains("--tau-scale"), "{rig}: a drive log has no torque to scale: {}", text(&out));
        // The option named repairs the voltage log.
        if rig.ends_with("qube-servo-2.toml") {
            let out = furuta(&["identify", p(&flipped), "--params", &rig, "--voltage-scale", "-1", "-q"]);
            assert!(out.status.success(), "{}", text(&out));
        }
    }
}
