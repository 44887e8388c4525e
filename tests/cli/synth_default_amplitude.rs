//! `furuta synth`'s default amplitude comes from the drive: 0.05 N·m on a torque rig, 20 % of
//! v_max on a voltage drive (2 V on the QUBE-Servo 2), 20 % of i_max on a current drive; a log
//! of the QUBE so excited identifies, while one of 0.05 V (0.5 % of its ±10 V) is a poor fit
//! that names the weak excitation, not the units.

use crate::{furuta, ok, p, text};

/// The QUBE-Servo 2 parameter file (a voltage drive, ±10 V).
const QUBE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/resources/rigs/qube-servo-2.toml");
/// Table I on a current loop (±2 A).
const CURRENT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/resources/rigs/table1-current.toml");

/// The RMS of column `col` of a CSV log.
fn rms(path: &std::path::Path, col: usize) -> f64 {
    let s = std::fs::read_to_string(path).unwrap();
    let v: Vec<f64> = s.lines().skip(1).map(|l| l.split(',').nth(col).unwrap().parse().unwrap()).collect();
    (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
}

#[test]
fn the_default_amplitude_is_a_share_of_the_drives_limit_and_said_so() {
    let dir = tempfile::tempdir().unwrap();
    for (params, amplitude, unit) in [(None, 0.05, "N·m"), (Some(QUBE), 2.0, "V"), (Some(CURRENT), 0.4, "A")] {
        let log = dir.path().join("log.csv");
        let mut args = vec!["synth", "-o", p(&log)];
        args.extend(params.map(|f| ["--params", f]).iter().flatten());
        let out = furuta(&args);
        ok(&out);
        let got = rms(&log, 1);
        assert!((got / amplitude - 1.0).abs() < 0.03, "{params:?}: RMS {got} {unit}, expected {amplitude}");
        if params.is_some() {
            assert!(text(&out).contains(&format!("amplitude {amplitude} {unit} (the default")), "{}", text(&out));
        }
    }
    let help = text(&furuta(&["synth", "--help"]));
    assert!(help.contains("0.2 × v_max") && help.contains("0.05 N·m"), "{help}");
}

#[test]
fn a_barely_excited_drive_log_is_a_poor_fit_that_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let known = "L0=0.085,m1=0.024,l1=0.0645";
    let good = dir.path().join("good.csv");
    ok(&furuta(&["synth", "--params", QUBE, "-o", p(&good)]));
    ok(&furuta(&["identify", p(&good), "--params", QUBE, "--known", known]));
    let weak = dir.path().join("weak.csv");
    ok(&furuta(&["synth", "--params", QUBE, "--amplitude", "0.05", "-o", p(&weak)]));
    let out = furuta(&["identify", p(&weak), "--params", QUBE, "--known", known]);
    assert_eq!(out.status.code(), Some(3), "{}", text(&out));
    let status = text(&out).lines().find(|l| l.starts_with("status:")).unwrap_or_default().to_string();
    assert!(
        status.contains("the input excites the rig too little: the voltage's RMS is 0.050 V, 0.5 % of v_max"),
        "{status}"
    );
    assert!(!status.contains("--degrees"), "{status}");
}
