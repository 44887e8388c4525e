//! Raw encoder counts as lab loggers write them: `--lines0/1 N` (×4 counts of an N-line
//! encoder), `--counts0/1 N` (N counts per revolution), the deprecated `--cpr0/1` (lines, with a
//! note saying so), and the declared resolution checked against the counts in the log.

use std::f64::consts::PI;
use std::path::Path;

use crate::furuta;
use crate::log_common::{assert_same_fit, fit, rows, synth, write};

/// The log of `rows` as a rig logs it: time in ms, the angles as integer counts of
/// `per_rev0`/`per_rev1` per revolution times `k0` (a logger whose unit is finer than the encoder).
fn counts(dir: &Path, name: &str, rows: &[[f64; 4]], per_rev: [f64; 2], k0: f64) -> std::path::PathBuf {
    write(dir, name, "time_ms,torque,enc0,enc1", rows, |r| {
        let c0 = (r[2] / (2.0 * PI / per_rev[0])).round() * k0;
        let c1 = (r[3] / (2.0 * PI / per_rev[1])).round();
        format!("{},{},{c0},{c1}", r[0] * 1e3, r[1])
    })
}

const LAYOUT: [&str; 10] = [
    "--time-column",
    "time_ms",
    "--time-scale",
    "0.001",
    "--tau-column",
    "torque",
    "--theta0-column",
    "enc0",
    "--theta1-column",
    "enc1",
];

fn with<'a>(extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec!["--method", "ls"];
    v.extend_from_slice(&LAYOUT);
    v.extend_from_slice(extra);
    v
}

#[test]
fn lines_counts_and_the_cpr_alias_read_raw_counts_as_the_radians_log() {
    let dir = tempfile::tempdir().unwrap();
    // `furuta synth`'s encoders: 500 lines (2000 counts/rev) on the arm, 1024 (4096) on the pendulum.
    let log = synth(dir.path(), "log.csv", &["--duration", "4"]);
    let raw = counts(dir.path(), "counts.csv", &rows(&log), [2000.0, 4096.0], 1.0);
    let (reference, _) = fit(&[&log], &["--method", "ls"]);
    let (lines, _) = fit(&[&raw], &with(&["--lines0", "500", "--lines1", "1024"]));
    assert_same_fit(&reference, &lines, 1e-6, "--lines0 500 --lines1 1024");
    let (per_rev, _) = fit(&[&raw], &with(&["--counts0", "2000", "--counts1", "4096"]));
    assert_same_fit(&reference, &per_rev, 1e-6, "--counts0 2000 --counts1 4096");
    let (alias, printed) = fit(&[&raw], &with(&["--cpr0", "500", "--cpr1", "1024"]));
    assert_same_fit(&reference, &alias, 1e-6, "--cpr0 500 --cpr1 1024");
    assert!(
        printed.contains(
            "--cpr0 500 means an encoder of 500 lines, 4·500 = 2000 raw ×4 counts per revolution: it is --lines0 500"
        ),
        "{printed}"
    );
    // The alias is not advertised.
    let help = String::from_utf8_lossy(&furuta(&["identify", "--help"]).stdout).into_owned();
    assert!(help.contains("--lines0") && help.contains("--counts0") && !help.contains("--cpr0"), "{help}");
}

#[test]
fn counts_declared_for_an_angle_in_radians_are_refused_naming_the_option() {
    let dir = tempfile::tempdir().unwrap();
    // The arm's count edges on its zero, so that the first count off zero is on line 3.
    let log = synth(dir.path(), "log.csv", &["--duration", "1", "--encoder-phase0", "0"]);
    let out = furuta(&["identify", crate::p(&log), "--lines0", "500", "--quiet"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("line 3, column 3: θ0 `"), "{err}");
    assert!(err.contains("is not a whole number of counts, but `--lines0 500` declares raw encoder counts"), "{err}");
    assert!(err.contains("drop `--lines0`"), "{err}");
    // The line is quoted under the message.
    let third = std::fs::read_to_string(&log).unwrap().lines().nth(2).unwrap().to_string();
    assert!(err.contains(&format!("     3 | {third}")), "{err}");
}

#[test]
fn counts_in_steps_of_several_take_that_step_as_resolution_or_are_refused_if_it_does_not_divide_a_turn() {
    let dir = tempfile::tempdir().unwrap();
    let log = synth(dir.path(), "log.csv", &["--duration", "4"]);
    let data = rows(&log);
    // A logger writing the arm in 1/8000 turn of a 500-line encoder: steps of 4 units.
    let fine = counts(dir.path(), "fine.csv", &data, [2000.0, 4096.0], 4.0);
    let (reference, _) = fit(&[&log], &["--method", "ls"]);
    let (b, printed) = fit(&[&fine], &with(&["--counts0", "8000", "--lines1", "1024"]));
    assert_same_fit(&reference, &b, 1e-6, "--counts0 8000 on steps of 4");
    assert!(
        printed.contains("θ0 of ")
            && printed.contains("only takes multiples of 4 of the 8000 counts/rev that `--counts0 8000` declares"),
        "{printed}"
    );
    assert!(printed.contains("a 500-line encoder's ×4 step"), "{printed}");
    // Steps of 3 cannot be counts of an 8000-count revolution.
    let odd = counts(dir.path(), "odd.csv", &data, [2000.0, 4096.0], 3.0);
    let mut args = vec!["identify", crate::p(&odd), "--quiet"];
    args.extend(with(&["--counts0", "8000", "--lines1", "1024"]));
    let out = furuta(&args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("`--counts0 8000` declares 8000 counts/rev, but θ0 only takes multiples of 3 counts"),
        "{err}"
    );
}
