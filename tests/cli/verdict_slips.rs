//! The usual slips of reading a log (issue 13, items 1–3): θ1 zero hanging, a reversed θ0 or θ1,
//! a negated torque, a torque in other units, an angle scaled by a wrong resolution, degrees read
//! as radians. Each ends in `status: poor fit` naming the slip and the option that repairs it,
//! exit 3, and no fitted value in the table, the JSON or a parameter file; the repaired reading
//! converges.

use serde_json::Value;
use std::path::{Path, PathBuf};

use crate::support::RIG_TRUTH;
use crate::{furuta, ok, p, text};

/// The parameters `furuta identify` fits by default.
const FREE: [&str; 7] = ["I0", "l1", "J1", "b0", "fc0", "b1", "fc1"];

/// A 4 s log of the rig of the tests (1 kHz, ×4 encoders of 500 and 1024 lines) with each row's
/// (t, τ, θ0, θ1) passed through `damage`.
fn damaged(dir: &Path, name: &str, damage: impl Fn([f64; 4]) -> [f64; 4]) -> PathBuf {
    let clean = dir.join(format!("clean-{name}"));
    let set = RIG_TRUTH.iter().map(|(n, v)| format!("{n}={v}")).collect::<Vec<_>>().join(",");
    ok(&furuta(&["synth", "--set", &set, "--duration", "4", "--seed", "3", "-o", p(&clean)]));
    let mut csv = String::from("t,tau,theta0,theta1\n");
    for line in std::fs::read_to_string(&clean).unwrap().lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
        let [t, tau, th0, th1] = damage([v[0], v[1], v[2], v[3]]);
        csv.push_str(&format!("{t},{tau},{th0},{th1}\n"));
    }
    let path = dir.join(name);
    std::fs::write(&path, csv).unwrap();
    path
}

/// Identifies `log` with `extra` options (`--json`, `--params-out`), and asserts the verdict of a
/// slip: exit 3, a poor-fit status that contains every one of `named`, no fitted value in the
/// table or the JSON, no parameter file. Returns the status line.
fn assert_poor_fit_naming(dir: &Path, log: &Path, extra: &[&str], named: &[&str]) -> String {
    let (json, params) = (dir.join("fit.json"), dir.join("fit.toml"));
    let _ = std::fs::remove_file(&json);
    let mut args = vec!["identify", p(log), "--json", p(&json), "--params-out", p(&params), "--quiet"];
    args.extend_from_slice(extra);
    let out = furuta(&args);
    assert_eq!(out.status.code(), Some(3), "{}", text(&out));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let status = stdout.lines().find(|l| l.starts_with("status:")).unwrap_or_else(|| panic!("{stdout}"));
    assert!(status.starts_with("status: poor fit"), "{status}");
    for n in named {
        assert!(status.contains(n), "the status names {n}: {status}");
    }
    for name in FREE {
        let row = stdout.lines().find(|l| l.split_whitespace().next() == Some(name)).unwrap();
        assert!(row.contains("not identified") && row.contains("not fitted"), "{name} printed as fitted: {row}");
    }
    let fit: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(fit["status"], "poor_fit", "{fit}");
    for name in FREE {
        assert!(fit["parameters"][name]["value"].is_null(), "{name}: {}", fit["parameters"][name]);
        assert_eq!(fit["parameters"][name]["fitted"], false, "{name}");
    }
    assert!(!params.exists(), "a parameter file from a poor fit");
    assert!(String::from_utf8_lossy(&out.stderr).contains("not writing"), "{}", text(&out));
    status.to_string()
}

/// The log read with `repair` converges, with I0 within 0.5 % of the rig's.
fn assert_repaired(dir: &Path, log: &Path, repair: &[&str]) {
    let json = dir.join("repaired.json");
    let mut args = vec!["identify", p(log), "--json", p(&json), "--quiet"];
    args.extend_from_slice(repair);
    ok(&furuta(&args));
    let fit: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(fit["status"], "converged", "{repair:?}: {}", fit["notes"]);
    let i0 = fit["parameters"]["I0"]["value"].as_f64().unwrap();
    assert!((i0 / 6e-4 - 1.0).abs() < 5e-3, "{repair:?}: I0 = {i0:e}");
    assert_eq!(fit["parameters"]["I0"]["fitted"], true);
}

#[test]
fn theta1_zero_hanging_read_as_upright_is_a_poor_fit_naming_theta1_zero_hanging() {
    let dir = tempfile::tempdir().unwrap();
    let log = damaged(dir.path(), "hanging.csv", |[t, tau, a, b]| [t, tau, a, b - std::f64::consts::PI]);
    let status = assert_poor_fit_naming(dir.path(), &log, &[], &["hanging", "--theta1-zero-hanging"]);
    assert!(!status.contains("--reverse-theta0"), "one slip fits the signs: {status}");
    assert_repaired(dir.path(), &log, &["--theta1-zero-hanging"]);
}

#[test]
fn a_reversed_pendulum_angle_is_a_poor_fit_naming_reverse_theta1() {
    let dir = tempfile::tempdir().unwrap();
    let log = damaged(dir.path(), "rev1.csv", |[t, tau, a, b]| [t, tau, a, -b]);
    let status = assert_poor_fit_naming(dir.path(), &log, &[], &["θ1 turns the other way", "--reverse-theta1"]);
    assert!(!status.contains("--theta1-zero-hanging"), "{status}");
    assert_repaired(dir.path(), &log, &["--reverse-theta1"]);
}

#[test]
fn a_reversed_arm_angle_is_a_poor_fit_naming_reverse_theta0() {
    let dir = tempfile::tempdir().unwrap();
    let log = damaged(dir.path(), "rev0.csv", |[t, tau, a, b]| [t, tau, -a, b]);
    let status = assert_poor_fit_naming(dir.path(), &log, &[], &["θ0 turns the other way", "--reverse-theta0"]);
    assert!(!status.contains("--reverse-theta1"), "{status}");
    assert_repaired(dir.path(), &log, &["--reverse-theta0"]);
}

#[test]
fn a_negated_torque_is_a_poor_fit_naming_tau_scale_minus_one() {
    let dir = tempfile::tempdir().unwrap();
    let log = damaged(dir.path(), "negtau.csv", |[t, tau, a, b]| [t, -tau, a, b]);
    assert_poor_fit_naming(dir.path(), &log, &[], &["opposite sign", "--tau-scale -1"]);
    assert_repaired(dir.path(), &log, &["--tau-scale", "-1"]);
}

#[test]
fn a_torque_scaled_tenfold_gives_disagreeing_l1_estimates_and_names_the_torque_scale() {
    let dir = tempfile::tempdir().unwrap();
    let log = damaged(dir.path(), "log.csv", |row| row);
    // N·m logged as if in units of 0.1 N·m: the pendulum's three estimates of l1 part by √10.
    for method in ["ls", "oe"] {
        let status = assert_poor_fit_naming(
            dir.path(),
            &log,
            &["--tau-scale", "10", "--method", method],
            &["estimates of l1 disagree", "--tau-scale", "resolution"],
        );
        assert!(status.contains("m1*g*l1") && status.contains("m1*l1^2"), "{status}");
    }
    assert_repaired(dir.path(), &log, &[]);
}

#[test]
fn an_arm_angle_four_times_too_small_gives_disagreeing_l1_estimates_and_names_the_resolution() {
    // What raw counts of a 500-line encoder read as 2000 lines give: θ0 a quarter of the truth.
    let dir = tempfile::tempdir().unwrap();
    let log = damaged(dir.path(), "quarter.csv", |[t, tau, a, b]| [t, tau, a / 4.0, b]);
    for method in ["ls", "cls", "oe"] {
        assert_poor_fit_naming(
            dir.path(),
            &log,
            &["--method", method],
            &["estimates of l1 disagree", "encoder resolution", "--lines0/--lines1"],
        );
    }
}

#[test]
fn least_squares_on_degrees_read_as_radians_reports_no_fitted_value() {
    let dir = tempfile::tempdir().unwrap();
    let log = damaged(dir.path(), "deg.csv", |[t, tau, a, b]| [t, tau, a.to_degrees(), b.to_degrees()]);
    for method in ["ls", "oe"] {
        assert_poor_fit_naming(dir.path(), &log, &["--method", method], &["no gravity torque", "--degrees"]);
    }
    let json = dir.path().join("deg.json");
    ok(&furuta(&["identify", p(&log), "--degrees", "--method", "ls", "--json", p(&json), "--quiet"]));
    let fit: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(fit["status"], "converged");
    // Every value shown as fitted is the fit's, not the given Table I one.
    for (name, table1) in [("I0", 0.4592e-3), ("J1", 0.2755e-3)] {
        let e = &fit["parameters"][name];
        if e["fitted"] == true {
            assert_ne!(e["value"].as_f64().unwrap(), table1, "{name} shown fitted at its given value");
        } else {
            assert!(e["value"].is_null(), "{name}: {e}");
        }
    }
}

#[test]
fn the_real_drop_test_read_without_theta1_zero_hanging_or_degrees_is_a_poor_fit_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("drop.json");
    for (left_out, named) in [("--theta1-zero-hanging", "--theta1-zero-hanging"), ("--degrees", "give --degrees")] {
        let mut args = vec!["identify", crate::DROP_TEST, "--known", "l1=0.08", "--json", p(&json), "--quiet"];
        args.extend(crate::DROP_TEST_FORMAT.iter().copied().filter(|&a| a != left_out));
        let out = furuta(&args);
        assert_eq!(out.status.code(), Some(3), "without {left_out}: {}", text(&out));
        let stdout = String::from_utf8_lossy(&out.stdout);
        let status = stdout.lines().find(|l| l.starts_with("status:")).unwrap();
        assert!(status.starts_with("status: poor fit") && status.contains(named), "without {left_out}: {status}");
        let fit: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        for name in ["J1", "b1", "fc1", "omega1_sq"] {
            assert!(fit["parameters"][name]["value"].is_null(), "without {left_out}: {name}");
        }
    }
}
