//! `furuta validate` as a process: the JSON's shape (the keys of `identify`'s fit, per log and
//! overall), a table line per log, a bad parameter file named, a missing log named.

use crate::{furuta, p, text};
use serde_json::Value;

fn keys(v: &Value) -> Vec<String> {
    let mut k: Vec<String> = v.as_object().unwrap_or_else(|| panic!("not an object: {v}")).keys().cloned().collect();
    k.sort();
    k
}

#[test]
fn validate_writes_the_fit_of_every_log_and_of_all() {
    let dir = tempfile::tempdir().unwrap();
    let (train, a, b) = (dir.path().join("train.csv"), dir.path().join("a.csv"), dir.path().join("b.csv"));
    for (path, seed) in [(&train, "1"), (&a, "2"), (&b, "3")] {
        let out = furuta(&["synth", "--duration", "4", "--seed", seed, "-o", p(path)]);
        assert!(out.status.success(), "{}", text(&out));
    }
    let (fit_json, params) = (dir.path().join("fit.json"), dir.path().join("rig.toml"));
    let out = furuta(&["identify", p(&train), "--json", p(&fit_json), "--params-out", p(&params), "-q"]);
    assert!(out.status.success(), "{}", text(&out));
    let json = dir.path().join("validation.json");
    let out = furuta(&["validate", p(&a), p(&b), "--params", p(&params), "--json", p(&json)]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    let stdout = String::from_utf8_lossy(&out.stdout);
    for name in ["a.csv: fit: NRMSE", "b.csv: fit: NRMSE", "all logs: fit: NRMSE"] {
        assert!(stdout.contains(name), "{name}: {stdout}");
    }
    let identified: Value = serde_json::from_str(&std::fs::read_to_string(&fit_json).unwrap()).unwrap();
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(keys(&v), ["fit", "logs"]);
    assert_eq!(keys(&v["fit"]), keys(&identified["fit"]), "the keys of identify's fit");
    let logs = v["logs"].as_array().unwrap();
    assert_eq!(logs.len(), 2);
    for (entry, path) in logs.iter().zip([&a, &b]) {
        assert_eq!(keys(entry), ["fit", "path"]);
        assert_eq!(entry["path"], p(path));
        assert_eq!(keys(&entry["fit"]), keys(&identified["fit"]));
        for key in ["nrmse_theta0", "nrmse_theta1", "nrmse_theta0_prediction", "nrmse_theta1_prediction"] {
            let x = entry["fit"][key].as_f64().unwrap_or_else(|| panic!("{key}: {entry}"));
            assert!(x > 0.0 && x.is_finite(), "{key} = {x}");
        }
        assert!(entry["fit"]["nrmse_theta1_prediction"].as_f64().unwrap() < 0.01, "{entry}");
    }
}

#[test]
fn validate_names_a_bad_parameter_file_and_a_missing_log() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("log.csv");
    assert!(furuta(&["synth", "--duration", "2", "-o", p(&log)]).status.success());
    let bad = dir.path().join("bad_rig.toml");
    std::fs::write(&bad, "I0 = -1\n").unwrap();
    let json = dir.path().join("v.json");
    let out = furuta(&["validate", p(&log), "--params", p(&bad), "--json", p(&json)]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad_rig.toml") && err.contains("I0"), "{err}");
    assert!(!json.exists());

    let absent = dir.path().join("absent_rig.toml");
    let out = furuta(&["validate", p(&log), "--params", p(&absent)]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("absent_rig.toml"), "{}", text(&out));

    let good = dir.path().join("rig.toml");
    std::fs::write(&good, "I0 = 6e-4\n").unwrap();
    let missing = dir.path().join("no_such_log.csv");
    let out = furuta(&["validate", p(&missing), "--params", p(&good), "--json", p(&json)]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no_such_log.csv"), "{}", text(&out));
    assert!(!json.exists());

    let out = furuta(&["validate", p(&log), "--params", p(&good), "--json", p(&dir.path().join("no/dir/v.json"))]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("v.json"), "{}", text(&out));
}

#[test]
fn validate_takes_an_arm_locked_log() {
    let dir = tempfile::tempdir().unwrap();
    let params = dir.path().join("rig.toml");
    std::fs::write(&params, "l1 = 0.08\nJ1 = 5.06e-5\nb1 = 3.64e-5\nfc1 = 3.89e-4\n").unwrap();
    let json = dir.path().join("v.json");
    let mut args = vec!["validate", crate::DROP_TEST, "--params", p(&params), "--json", p(&json)];
    args.extend(crate::DROP_TEST_FORMAT);
    let out = furuta(&args);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert!(v["fit"]["nrmse_theta0"].is_null(), "no θ0 in a drop test: {v}");
    let nrmse = v["fit"]["nrmse_theta1"].as_f64().unwrap();
    assert!(nrmse > 0.0 && nrmse < 0.01, "the parameters identified from the drop test reproduce it: {nrmse}");
}
