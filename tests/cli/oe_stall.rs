//! An output-error fit whose iterates circle the minimum converges. On this QUBE-Servo 2 voltage
//! log (a flat multisine, seed 7 of docs/design.md's drive study) the re-weighed defect
//! covariances kept the predicted decrease above its tolerance while no parameter moved by more
//! than 0.04 of its standard error, and the fit ended at the iteration limit (exit 3) with values
//! within 1 σ of the rig's.

use crate::{furuta, p, text};

#[test]
fn a_fit_circling_its_minimum_by_hundredths_of_a_standard_error_converges() {
    let dir = tempfile::tempdir().unwrap();
    let rig = concat!(env!("CARGO_MANIFEST_DIR"), "/resources/rigs/qube-servo-2-friction.toml");
    let log = dir.path().join("flat7.csv");
    let synth = furuta(&[
        "synth",
        "--params",
        rig,
        "--excitation",
        "multisine",
        "--amplitude",
        "1.4599114176600727",
        "--duration",
        "20",
        "--seed",
        "7",
        "-o",
        p(&log),
    ]);
    assert!(synth.status.success(), "{}", text(&synth));
    let fit = dir.path().join("fit.json");
    let out = furuta(&["identify", p(&log), "--params", rig, "--json", p(&fit)]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&fit).unwrap()).unwrap();
    assert_eq!(report["status"], "converged");
    // The rig's values, within 3 standard errors.
    for (name, truth) in [("J1", 3.3282e-5), ("l1", 0.0645), ("fc0", 1e-3), ("b1", 5e-6), ("fc1", 2e-5)] {
        let e = &report["parameters"][name];
        let (v, se) = (e["value"].as_f64().unwrap(), e["stderr"].as_f64().unwrap());
        assert!((v - truth).abs() < 3.0 * se, "{name} = {v} ± {se}, the rig's {truth}");
    }
}
