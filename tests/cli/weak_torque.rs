//! A torque log whose input is too small for the encoders is a poor fit that says so, as a drive
//! log's is (`synth_default_amplitude.rs`): Table I's arm equation carries about 1.5 mN·m of
//! rounding from the 500- and 1024-line encoders, and a log of 0.5 mN·m RMS (a third of it) gets
//! "the input excites the rig too little", not the units hint. A slip in the units of a log with
//! the default 0.05 N·m (angles in degrees read as radians) keeps the units hint.

use crate::{furuta, ok, p, text};

/// The `status:` line of `identify`'s report.
fn status(out: &std::process::Output) -> String {
    text(out).lines().find(|l| l.starts_with("status:")).unwrap_or_default().to_string()
}

/// `log` with its angle columns (θ0, θ1) converted from radians to degrees, written to `out`.
fn in_degrees(log: &std::path::Path, out: &std::path::Path) {
    let s = std::fs::read_to_string(log).unwrap();
    let mut lines = s.lines();
    let mut csv = format!("{}\n", lines.next().unwrap());
    for l in lines {
        let c: Vec<&str> = l.split(',').collect();
        let deg = |x: &str| x.parse::<f64>().unwrap().to_degrees();
        csv.push_str(&format!("{},{},{},{}\n", c[0], c[1], deg(c[2]), deg(c[3])));
    }
    std::fs::write(out, csv).unwrap();
}

#[test]
fn a_barely_excited_torque_log_is_a_poor_fit_that_says_so() {
    let dir = tempfile::tempdir().unwrap();
    for amplitude in ["0.0005", "0.0002"] {
        let weak = dir.path().join("weak.csv");
        ok(&furuta(&["synth", "--amplitude", amplitude, "-o", p(&weak)]));
        let out = furuta(&["identify", p(&weak)]);
        assert_eq!(out.status.code(), Some(3), "{}", text(&out));
        let status = status(&out);
        assert!(status.contains("poor fit: the input excites the rig too little: the torque's RMS is"), "{status}");
        assert!(status.contains("that the encoders' steps alone put into the arm equation (below 1)"), "{status}");
        assert!(!status.contains("--degrees") && !status.contains("explains"), "{status}");
    }
    // The same at 2 mN·m, above the encoders' rounding, identifies.
    let log = dir.path().join("small.csv");
    ok(&furuta(&["synth", "--amplitude", "0.002", "-o", p(&log)]));
    ok(&furuta(&["identify", p(&log)]));
}

#[test]
fn a_torque_log_in_degrees_read_as_radians_keeps_the_units_hint() {
    let dir = tempfile::tempdir().unwrap();
    let (log, deg) = (dir.path().join("log.csv"), dir.path().join("deg.csv"));
    ok(&furuta(&["synth", "-o", p(&log)]));
    in_degrees(&log, &deg);
    let out = furuta(&["identify", p(&deg)]);
    assert_eq!(out.status.code(), Some(3), "{}", text(&out));
    let status = status(&out);
    assert!(status.contains("least squares explains") && status.contains("--degrees"), "{status}");
    assert!(!status.contains("excites the rig too little"), "{status}");
    ok(&furuta(&["identify", p(&deg), "--degrees"]));
}
