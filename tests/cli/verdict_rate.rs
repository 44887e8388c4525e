//! A log sampled at 10 Hz, too coarsely for the pendulum (issue 13, item 5): the verdict names
//! the sample rate as the cause, with the rate the pendulum's linearised frequency asks for,
//! and reports no fitted value.

use serde_json::Value;

use crate::{furuta, ok, p, text};

#[test]
fn a_log_at_10_hz_is_a_poor_fit_naming_the_sample_rate_and_the_rate_needed() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("log10.csv");
    ok(&furuta(&["synth", "--rate", "10", "--duration", "30", "-o", p(&log)]));
    let (json, params) = (dir.path().join("fit.json"), dir.path().join("fit.toml"));
    for (method, named) in [("oe", "10 Hz is too coarse"), ("ls", "at 10 Hz the log has")] {
        let out = furuta(&[
            "identify",
            p(&log),
            "--method",
            method,
            "--json",
            p(&json),
            "--params-out",
            p(&params),
            "--quiet",
        ]);
        assert_eq!(out.status.code(), Some(3), "{method}: {}", text(&out));
        let stdout = String::from_utf8_lossy(&out.stdout);
        let status = stdout.lines().find(|l| l.starts_with("status:")).unwrap();
        assert!(status.starts_with("status: poor fit") && status.contains(named), "{method}: {status}");
        // Table I's pendulum swings at 1.54 Hz linearised: the status gives the rate it needs.
        assert!(status.contains("1.54 Hz") && status.contains("at least"), "{method}: {status}");
        assert!(!status.contains("--degrees") || method == "ls", "{method}: the units are not blamed first: {status}");
        let fit: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        assert_eq!(fit["status"], "poor_fit");
        for name in ["I0", "J1", "l1"] {
            assert!(fit["parameters"][name]["value"].is_null(), "{method}: {name} {}", fit["parameters"][name]);
        }
        assert!(!params.exists(), "{method}: a parameter file from a poor fit");
    }
}
