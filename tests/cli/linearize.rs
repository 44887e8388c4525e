//! `furuta linearize` as a process: for Table I the unstable upright pole is the
//! closed form of the linearized eqs. (10)–(11); hanging, the pendulum
//! oscillates at its pivot frequency; the JSON has the documented shape; bad
//! `--at` values are refused.

#![allow(clippy::unwrap_used)] // a test fails loudly on purpose

use furuta_model::table1;
use serde_json::Value;
use std::process::Command;

fn linearize(args: &[&str]) -> (Value, String) {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("lin.json");
    let out = Command::new(env!("CARGO_BIN_EXE_furuta"))
        .arg("linearize")
        .args(args)
        .arg("--json")
        .arg(&json)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    (v, String::from_utf8(out.stdout).unwrap())
}

fn matrix(v: &Value) -> Vec<Vec<f64>> {
    v.as_array().unwrap().iter().map(|r| r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()).collect()
}

/// Upright and at rest, without friction: θ̈1 = M11 m1 g l1 / det(M) · θ1 with
/// M11 = I0 + m1 L0², M12 = m1 L0 l1, M22 = J1 + m1 l1² at θ1 = 0, and θ0 does
/// not enter; so the eigenvalues are 0, 0 and ±√(M11 m1 g l1 / det M).
fn upright_pole() -> f64 {
    let p = table1();
    let m11 = p.i0 + p.m1 * p.l0 * p.l0;
    let m12 = p.m1 * p.l0 * p.l1;
    let m22 = p.j1 + p.m1 * p.l1 * p.l1;
    (m11 * p.m1 * p.g * p.l1 / (m11 * m22 - m12 * m12)).sqrt()
}

#[test]
fn upright_pole_of_table1_is_the_closed_form() {
    let (v, text) = linearize(&[]);
    assert_eq!(v["state"], serde_json::json!(["theta0", "omega0", "theta1", "omega1"]));
    assert_eq!(
        (v["input"].clone(), v["output"].clone()),
        (serde_json::json!(["tau"]), serde_json::json!(["theta0", "theta1"]))
    );
    let eig = matrix(&v["eigenvalues"]);
    let lambda = upright_pole();
    assert!((eig[0][0] - lambda).abs() <= 1e-12 * lambda, "{} vs closed form {lambda}", eig[0][0]);
    assert!((eig[3][0] + lambda).abs() <= 1e-12 * lambda, "{} vs -{lambda}", eig[3][0]);
    for e in &eig {
        assert!(e[1].abs() < 1e-12);
    }
    assert!(eig[1][0].abs() < 1e-9 && eig[2][0].abs() < 1e-9, "the arm's double integrator: {eig:?}");
    assert_eq!(v["controllability_rank"], 4, "one torque controls arm and pendulum upright");
    let (c, d) = (matrix(&v["C"]), matrix(&v["D"]));
    assert_eq!(c, [[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]]);
    assert_eq!(d, [[0.0], [0.0]]);
    let a = matrix(&v["A"]);
    assert_eq!((a[0][1], a[2][3]), (1.0, 1.0), "d(theta)/dt = omega");
    assert!(text.contains("controllability rank: 4 of 4"), "{text}");
}

#[test]
fn hanging_the_pendulum_oscillates() {
    let (v, _) = linearize(&["--at", "hanging"]);
    let eig = matrix(&v["eigenvalues"]);
    let omega = upright_pole();
    let imag: Vec<f64> = eig.iter().map(|e| e[1]).collect();
    assert!(eig.iter().all(|e| e[0].abs() < 1e-9), "no friction, no growth or decay: {eig:?}");
    assert!(imag.iter().any(|&w| (w - omega).abs() <= 1e-9 * omega), "{imag:?} vs {omega}");
}

#[test]
fn friction_and_any_state_are_accepted() {
    let dir = tempfile::tempdir().unwrap();
    let params = dir.path().join("rig.toml");
    std::fs::write(&params, "b0 = 1e-4\nb1 = 5e-5\n").unwrap();
    let (v, text) = linearize(&["--params", params.to_str().unwrap(), "--at", "theta1=0.1,omega0=2"]);
    assert!(text.contains("not an equilibrium"), "{text}");
    assert_eq!(v["x"], serde_json::json!([0.0, 2.0, 0.1, 0.0]));
    let eig = matrix(&v["eigenvalues"]);
    assert!(eig.iter().any(|e| e[0] < 0.0), "viscous friction damps: {eig:?}");
}

#[test]
fn a_bad_state_is_refused_with_the_reason() {
    for (at, reason) in [("sideways", "NAME=VALUE"), ("theta2=1", "unknown state"), ("theta1=one", "not a number")] {
        let out = Command::new(env!("CARGO_BIN_EXE_furuta")).args(["linearize", "--at", at]).output().unwrap();
        assert!(!out.status.success(), "{at}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(reason), "{at}: {err}");
    }
}
