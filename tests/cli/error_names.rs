//! Errors name what is wrong: a log when the log is the cause, an option only when it is one
//! the command line has.

use crate::{furuta, ok, p, text};

#[test]
fn logs_of_two_sample_rates_are_blamed_on_the_log_not_on_an_option() {
    let dir = tempfile::tempdir().unwrap();
    let fast = dir.path().join("fast.csv");
    let slow = dir.path().join("slow.csv");
    ok(&furuta(&["synth", "--duration", "2", "-o", p(&fast)]));
    ok(&furuta(&["synth", "--duration", "4", "--rate", "200", "-o", p(&slow)]));
    let out = furuta(&["identify", p(&fast), p(&slow), "--quiet"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("slow.csv: sampled every 0.005 s"), "{err}");
    assert!(err.contains("one sample rate"), "{err}");
    assert!(!err.contains("invalid option"), "{err}");
}

#[test]
fn a_horizon_longer_than_the_log_names_the_option_given() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("log.csv");
    ok(&furuta(&["synth", "--duration", "1", "-o", p(&log)]));
    let out = furuta(&["identify", p(&log), "--horizons", "5", "--quiet"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("`horizons`") && err.contains("longer than the longest log"), "{err}");
}

#[test]
fn a_starting_angle_that_is_not_a_number_names_its_option_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("log.csv");
    for (option, value) in [("--theta0", "nan"), ("--theta1", "inf")] {
        let out = furuta(&["synth", option, value, "-o", p(&log)]);
        assert_eq!(out.status.code(), Some(2), "{}", text(&out));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(option) && err.contains("finite angle"), "{err}");
        assert!(!err.contains("initial-state"), "{err}");
        assert!(!log.exists(), "{option} {value}: a log was written");
    }
}
