//! Angles a logger wrapped into one turn ((−π, π], [0, 2π), or in degrees) are unwrapped on
//! reading, with a note, and identify as the unwrapped log does.

use std::f64::consts::PI;

use crate::log_common::{assert_same_fit, fit, rows, synth, write};
use crate::{furuta, ok, p, text};

/// `x` [rad] wrapped into [lo, lo + 2π).
fn wrap(x: f64, lo: f64) -> f64 {
    lo + (x - lo).rem_euclid(2.0 * PI)
}

/// How many times consecutive wrapped values jump by more than π.
fn jumps(v: &[f64]) -> usize {
    v.windows(2).filter(|w| (w[1] - w[0]).abs() > PI).count()
}

#[test]
fn a_wrapped_log_identifies_as_the_unwrapped_one_and_the_reader_says_so() {
    let dir = tempfile::tempdir().unwrap();
    // Hanging at π, the pendulum crosses the wrap of (−π, π] at every swing.
    let log = synth(dir.path(), "log.csv", &["--duration", "4"]);
    let data = rows(&log);
    let th1: Vec<f64> = data.iter().map(|r| wrap(r[3], -PI)).collect();
    let th0: Vec<f64> = data.iter().map(|r| wrap(r[2], 0.0)).collect();
    let n1 = jumps(&th1);
    assert!(n1 >= 2, "the test log crosses the wrap: {n1}");
    let mut k = 0;
    let wrapped = write(dir.path(), "wrapped.csv", "t,tau,theta0,theta1", &data, |r| {
        k += 1;
        format!("{},{},{},{}", r[0], r[1], th0[k - 1], th1[k - 1])
    });
    let (reference, _) = fit(&[&log], &[]);
    let (unwrapped, printed) = fit(&[&wrapped], &[]);
    // The unwrapped angles differ from the originals in their last bits (whole turns taken off
    // and put back), and the output-error fit stops at a relative step small against its
    // standard errors but not at round-off: 1.7e-6 of I0 here, as for the pieces in log_gaps.rs.
    assert_same_fit(&reference, &unwrapped, 1e-5, "wrapped into (−π, π]");
    assert_eq!(unwrapped["status"], "converged", "{printed}");
    let note = format!("θ1 of {} was wrapped into (−π, π] by the logger: unwrapped at {n1} points", p(&wrapped));
    assert!(printed.contains(&note), "{printed}");
    // The arm turns several times: wrapped into [0, 2π) at every turn.
    let n0 = jumps(&th0);
    assert!(n0 >= 2, "the arm crosses the wrap: {n0}");
    let note0 = format!("θ0 of {} was wrapped into [0, 2π) by the logger: unwrapped at {n0} points", p(&wrapped));
    assert!(printed.contains(&note0), "{printed}");
    // `validate` reads logs the same way and prints the same notes.
    let params = dir.path().join("fit.toml");
    ok(&furuta(&["identify", p(&log), "--method", "ls", "--params-out", p(&params), "--quiet"]));
    let out = furuta(&["validate", p(&wrapped), "--params", p(&params)]);
    ok(&out);
    assert!(text(&out).contains(&note), "{}", text(&out));
}

#[test]
fn a_pendulum_angle_in_degrees_wrapped_into_0_360_from_hanging_is_unwrapped() {
    let dir = tempfile::tempdir().unwrap();
    let log = synth(dir.path(), "log.csv", &["--duration", "3", "--seed", "2"]);
    let data = rows(&log);
    // Zero hanging, in degrees, wrapped into [0°, 360°): every swing through hanging wraps.
    let th1: Vec<f64> = data.iter().map(|r| wrap(r[3] - PI, 0.0).to_degrees()).collect();
    let n1 = jumps(&th1.iter().map(|d| d.to_radians()).collect::<Vec<_>>());
    let mut k = 0;
    let wrapped = write(dir.path(), "deg.csv", "t,tau,theta0,theta1", &data, |r| {
        k += 1;
        format!("{},{},{},{}", r[0], r[1], r[2].to_degrees(), th1[k - 1])
    });
    let (reference, _) = fit(&[&log], &["--method", "ls"]);
    let (b, printed) = fit(&[&wrapped], &["--method", "ls", "--degrees", "--theta1-zero-hanging"]);
    assert_same_fit(&reference, &b, 1e-6, "degrees wrapped into [0°, 360°)");
    assert!(
        printed.contains(&format!("was wrapped into [0°, 360°) by the logger: unwrapped at {n1} points")),
        "{printed}"
    );
}
