//! `furuta linearize` of drive rigs as a process: the input is the drive's command (named in
//! the text and the JSON), a quasi-static drive keeps 4 states and a drive with a current
//! state has the fifth `current`; the voltage drive's B is km/Rm times the torque's and its A
//! holds the back-EMF damping; the Coulomb slope's pole is there only with --coulomb-slope.

#![allow(clippy::unwrap_used)] // a test fails loudly on purpose

use super::{furuta, ok, p};
use serde_json::Value;

fn rig(name: &str) -> String {
    format!("{}/resources/rigs/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// `linearize --params FILE ARGS --json`: the JSON and the text printed.
fn linearize(params: &str, args: &[&str]) -> (Value, String) {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("lin.json");
    let out = furuta(&[&["linearize", "--params", params], args, &["--json", p(&json)]].concat());
    ok(&out);
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    (v, String::from_utf8(out.stdout).unwrap())
}

fn matrix(v: &Value) -> Vec<Vec<f64>> {
    v.as_array().unwrap().iter().map(|r| r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()).collect()
}

/// A value of the rig's parameter file, read here from its text.
fn value(file: &str, key: &str) -> f64 {
    let text = std::fs::read_to_string(file).unwrap();
    let line = text.lines().find(|l| l.split('=').next().unwrap().trim() == key).unwrap();
    line.split('=').nth(1).unwrap().split('#').next().unwrap().trim().parse().unwrap()
}

/// The QUBE's file without its drive: the same mechanics driven by the torque.
fn torque_twin(dir: &std::path::Path, file: &str) -> String {
    let text: String = std::fs::read_to_string(file)
        .unwrap()
        .lines()
        .filter(|l| !["drive", "km", "Rm", "Lm", "v_max"].contains(&l.split('=').next().unwrap().trim()))
        .map(|l| format!("{l}\n"))
        .collect();
    let path = dir.join("torque.toml");
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_string()
}

#[test]
fn the_voltage_drive_is_the_input_with_its_back_emf_in_a() {
    let qube = rig("qube-servo-2.toml");
    let (v, text) = linearize(&qube, &[]);
    assert_eq!(v["input"], serde_json::json!(["voltage"]));
    assert_eq!(v["state"], serde_json::json!(["theta0", "omega0", "theta1", "omega1"]));
    assert!(text.contains("u = (voltage) [V]") && text.contains("back-EMF"), "{text}");
    let dir = tempfile::tempdir().unwrap();
    let (t, _) = linearize(&torque_twin(dir.path(), &qube), &[]);
    assert_eq!(t["input"], serde_json::json!(["tau"]));
    let (km, rm) = (value(&qube, "km"), value(&qube, "Rm"));
    let (a, b, at, bt) = (matrix(&v["A"]), matrix(&v["B"]), matrix(&t["A"]), matrix(&t["B"]));
    for i in 0..4 {
        let want = km / rm * bt[i][0];
        assert!((b[i][0] - want).abs() <= 1e-12 * want.abs().max(1e-300), "B[{i}]: {} vs {want}", b[i][0]);
        // The back-EMF: a torque −km²/Rm·θ̇0 on the arm, so A's θ̇0 column gains −km²/Rm times B_tau.
        let emf = -km * km / rm * bt[i][0];
        assert!((a[i][1] - at[i][1] - emf).abs() <= 1e-12 * emf.abs().max(1e-300), "A[{i}][1]");
        for j in [0, 2, 3] {
            assert_eq!(a[i][j], at[i][j], "A[{i}][{j}] is the mechanics'");
        }
    }
    assert!((v["torque_per_input"].as_f64().unwrap() - km / rm).abs() < 1e-15);
    assert_eq!(v["controllability_rank"], 4);
}

#[test]
fn a_drive_with_a_current_state_has_five_states() {
    let coil = rig("qube-servo-2-inductance.toml");
    let (v, text) = linearize(&coil, &[]);
    assert_eq!(v["state"], serde_json::json!(["theta0", "omega0", "theta1", "omega1", "current"]));
    assert!(text.contains("controllability rank: 5 of 5"), "{text}");
    let (a, b) = (matrix(&v["A"]), matrix(&v["B"]));
    let (km, rm, lm) = (value(&coil, "km"), value(&coil, "Rm"), value(&coil, "Lm"));
    assert!((a[4][4] + rm / lm).abs() <= 1e-9 * rm / lm, "di/dt per i: {}", a[4][4]);
    assert!((a[4][1] + km / lm).abs() <= 1e-9 * km / lm, "the back-EMF in di/dt: {}", a[4][1]);
    assert!((b[4][0] - 1.0 / lm).abs() <= 1e-9 / lm);
    assert!(b[..4].iter().all(|r| r[0] == 0.0), "the voltage acts through the current only: {b:?}");
    let current = rig("table1-current.toml");
    let (c, text) = linearize(&current, &[]);
    assert_eq!(c["input"], serde_json::json!(["current_command"]));
    assert_eq!(c["state"].as_array().unwrap().len(), 5);
    assert!(text.contains("u = (current_command) [A]"), "{text}");
    let (a, b) = (matrix(&c["A"]), matrix(&c["B"]));
    let wc = value(&current, "wc");
    assert_eq!((a[4][4], b[4][0]), (-wc, wc));
    assert!(text.contains("Coulomb slope dropped"), "{text}");
}

#[test]
fn the_coulomb_slope_is_in_a_only_when_asked() {
    let friction = rig("table1-friction.toml");
    let (fc0, eps, i0) = (value(&friction, "fc0"), value(&friction, "eps"), value(&friction, "I0"));
    // The slope's pole: of the order of −fc0/eps over the arm's inertia (−653 1/s with I0 alone).
    let slope_pole = -fc0 / eps / i0;
    let fastest = |v: &Value| matrix(&v["eigenvalues"]).iter().map(|e| e[0]).fold(f64::INFINITY, f64::min);
    let (dropped, text) = linearize(&friction, &[]);
    let (kept, kept_text) = linearize(&friction, &["--coulomb-slope"]);
    assert!(text.contains("Coulomb slope dropped") && text.contains("--coulomb-slope"), "{text}");
    assert!(kept_text.contains("Coulomb slope kept"), "{kept_text}");
    assert_eq!((dropped["coulomb_slope"].clone(), kept["coulomb_slope"].clone()), (false.into(), true.into()));
    assert!(fastest(&dropped) > 0.05 * slope_pole, "no slope pole: {}", fastest(&dropped));
    assert!(
        fastest(&kept) < 0.5 * slope_pole && fastest(&kept) > 2.0 * slope_pole,
        "{} vs {slope_pole}",
        fastest(&kept)
    );
    // Both are fully controllable, as the rank says (tests/fmpy checks it against numpy).
    assert_eq!((dropped["controllability_rank"].clone(), kept["controllability_rank"].clone()), (4.into(), 4.into()));
    assert!(kept_text.contains("controllability rank: 4 of 4") && kept_text.contains("matrix_rank"), "{kept_text}");
}

#[test]
fn the_at_option_takes_the_drives_input_by_name() {
    let qube = rig("qube-servo-2.toml");
    let (v, text) = linearize(&qube, &["--at", "voltage=1"]);
    assert_eq!(v["u"], serde_json::json!([1.0]));
    assert!(text.contains("not an equilibrium"), "{text}");
    let out = furuta(&["linearize", "--params", &qube, "--at", "tau=1"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("tau") && err.contains("voltage"), "{err}");
}
