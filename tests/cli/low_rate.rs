//! Logs sampled as slowly as lab rigs often log (20 and 50 Hz): the regression's prefilter
//! follows the sample rate instead of refusing the log with an error about an option that
//! does not exist.

use serde_json::Value;
use std::process::Command;

#[test]
fn logs_at_20_and_50_hz_identify() {
    let dir = tempfile::tempdir().unwrap();
    let set = crate::support::RIG_TRUTH.iter().map(|(n, v)| format!("{n}={v}")).collect::<Vec<_>>().join(",");
    for rate in ["20", "50"] {
        let log = dir.path().join(format!("log{rate}.csv"));
        let json = dir.path().join(format!("fit{rate}.json"));
        let run = |args: &[&str]| Command::new(env!("CARGO_BIN_EXE_furuta")).args(args).output().unwrap();
        let out = run(&["synth", "--rate", rate, "--duration", "20", "--set", &set, "-o", log.to_str().unwrap()]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let out = run(&["identify", log.to_str().unwrap(), "--json", json.to_str().unwrap(), "--quiet"]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{rate} Hz: {err}");
        assert!(!err.contains("cutoff"), "{err}");
        let fit: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        assert_eq!(fit["status"], "converged", "{rate} Hz");
        let i0 = fit["parameters"]["I0"]["value"].as_f64().unwrap();
        let j1 = fit["parameters"]["J1"]["value"].as_f64().unwrap();
        assert!((i0 / 6e-4 - 1.0).abs() < 0.005, "{rate} Hz: I0 {i0:e}");
        assert!((j1 / 2.2e-4 - 1.0).abs() < 0.01, "{rate} Hz: J1 {j1:e}");
    }
}
