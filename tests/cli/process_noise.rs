//! `furuta identify --process-noise`: the disturbance torque the fit allows between its
//! shooting segments, estimated, given or none, as the table and the JSON report it.

use crate::{furuta, ok};
use serde_json::Value;

#[test]
fn the_disturbance_torque_is_estimated_given_or_none_and_reported() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("log.csv");
    let log = log.to_str().unwrap();
    let set = crate::support::RIG_TRUTH.iter().map(|(n, v)| format!("{n}={v}")).collect::<Vec<_>>().join(",");
    ok(&furuta(&["synth", "--set", &set, "--duration", "4", "--excitation", "multisine", "-o", log]));
    let json = dir.path().join("fit.json");
    let json = json.to_str().unwrap();
    let mut found = Vec::new();
    for noise in ["auto", "none", "2e-3"] {
        let out = furuta(&["identify", log, "--process-noise", noise, "--json", json, "--quiet"]);
        ok(&out);
        let table = String::from_utf8_lossy(&out.stdout);
        assert!(table.contains("noise: disturbance torque"), "{table}");
        let fit: Value = serde_json::from_str(&std::fs::read_to_string(json).unwrap()).unwrap();
        let std = fit["noise"]["process_torque_std"].as_f64().unwrap();
        assert!(fit["noise"]["theta0"].as_f64().unwrap() > 0.0 && fit["noise"]["theta1"].as_f64().unwrap() > 0.0);
        found.push(std);
    }
    // synth's default unlogged torque noise is 1 mN·m per sample.
    assert!(found[0] > 0.7e-3 && found[0] < 1.4e-3, "estimated {:e} N·m", found[0]);
    assert_eq!(found[1], 0.0);
    assert_eq!(found[2], 2e-3);
}

#[test]
fn a_bad_process_noise_is_refused_naming_the_option() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("log.csv");
    let log = log.to_str().unwrap();
    ok(&furuta(&["synth", "--duration", "1", "-o", log]));
    for bad in ["-1e-3", "lots", "nan", "inf"] {
        let out = furuta(&["identify", log, "--process-noise", bad, "--quiet"]);
        assert_eq!(out.status.code(), Some(2), "--process-noise {bad}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("--process-noise") && err.contains(bad), "{err}");
    }
}
