//! `furuta identify` on the real drop test with Table I's l1 (0.1475 m, the default), which is
//! too long for the measured frequency: J1 is reported as not determined, the fit is reported,
//! exit 0.

use serde_json::Value;

use crate::{DROP_TEST as DROP, DROP_TEST_FORMAT as FORMAT};
use crate::{furuta, text};
use std::process::Output;

fn identify(extra: &[&str], json: &std::path::Path) -> Output {
    let mut args = vec!["identify", DROP, "--json", json.to_str().unwrap(), "--quiet"];
    args.extend_from_slice(&FORMAT);
    args.extend_from_slice(extra);
    furuta(&args)
}

#[test]
fn drop_test_with_the_default_l1_reports_j1_not_determined_and_exits_0() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("drop.json");
    let out = identify(&[], &json);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("J1 not determined"), "{stdout}");
    assert!(!text(&out).contains("check --degrees"), "the log is not blamed: {}", text(&out));
    let fit: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    for name in ["J1", "b1", "fc1"] {
        assert!(fit["parameters"][name]["value"].is_null(), "{name}: {}", fit["parameters"][name]);
    }
    let w2 = fit["parameters"]["omega1_sq"]["value"].as_f64().unwrap();
    let l1_max = fit["parameters"]["l1_max"]["value"].as_f64().unwrap();
    assert!((90.0..110.0).contains(&w2) && l1_max < 0.1475, "ω² = {w2}, l1_max = {l1_max}");
    let note = fit["notes"].as_array().unwrap().iter().filter_map(Value::as_str).find(|n| n.starts_with("J1 not"));
    assert!(note.is_some_and(|n| n.contains("l1 ≤ g/ω²")), "{}", fit["notes"]);
    let nrmse = fit["fit"]["nrmse_theta1"].as_f64().unwrap();
    assert!(nrmse > 0.0 && nrmse <= 0.005, "free-run NRMSE of θ1 {nrmse}");
}

#[test]
fn drop_test_with_a_consistent_l1_gives_j1() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("drop.json");
    let out = identify(&["--known", "l1=0.08"], &json);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    let fit: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let j1 = fit["parameters"]["J1"]["value"].as_f64().unwrap();
    let w2 = fit["parameters"]["omega1_sq"]["value"].as_f64().unwrap();
    let expect = 0.038 * 0.08 * (9.81 / w2 - 0.08);
    assert!(j1 > 0.0 && (j1 - expect).abs() < 1e-6 * expect, "J1 = {j1:e}, m1·l1·(g/ω² − l1) = {expect:e}");
    assert!(fit["parameters"]["fc1"]["value"].as_f64().unwrap() > 0.0);
    assert!(!String::from_utf8_lossy(&out.stdout).contains("J1 not determined"));
}
