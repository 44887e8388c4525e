//! `furuta synth` and `furuta identify` as processes: accuracy on seeded
//! synthetic logs with parameters other than Table I, the real drop test,
//! no excitation, and bad input.

use serde_json::Value;
use std::path::{Path, PathBuf};

// The simulated rig: not Table I.
use crate::support::RIG_TRUTH as TRUTH;
use crate::{furuta, ok, p};

fn truth_list() -> String {
    TRUTH.iter().map(|(n, v)| format!("{n}={v}")).collect::<Vec<_>>().join(",")
}

fn synth(dir: &Path, name: &str, extra: &[&str]) -> PathBuf {
    let path = dir.join(name);
    let set = truth_list();
    let mut args = vec!["synth", "--set", &set, "-o", p(&path)];
    args.extend_from_slice(extra);
    ok(&furuta(&args));
    path
}

fn value(json: &Value, name: &str) -> f64 {
    json["parameters"][name]["value"].as_f64().unwrap_or_else(|| panic!("{name}: {json}"))
}

/// The accuracy targets: inertias and l1 0.1 %, arm friction 2 %, pendulum friction 15 %.
///
/// A fit of a log with torque noise is a random variable, so each estimate must
/// either be within the target, or be within three of its own standard errors
/// of the truth with a standard error that is itself within the target: the
/// reported uncertainty is honest and precise enough. (Over ten seeds the
/// targets themselves hold for the inertias and l1 in 9–10 of 10 logs and for
/// fc1 in 6 of 10; see the closing note of issue #3.)
fn check_accuracy(json: &Value) {
    for (name, truth) in TRUTH {
        let limit = match name {
            "I0" | "J1" | "l1" => 1e-3,
            "b0" | "fc0" => 0.02,
            _ => 0.15,
        };
        let v = value(json, name);
        let se = json["parameters"][name]["stderr"].as_f64().unwrap();
        assert!(se > 0.0 && se.is_finite(), "{name} has a standard error");
        let err = (v - truth).abs();
        let honest = err < 3.0 * se && se < limit * truth;
        assert!(
            err < limit * truth || honest,
            "{name} = {v:e} ± {se:e}, true {truth:e}: {:.3} % off (target {:.1} %)",
            100.0 * err / truth,
            100.0 * limit
        );
    }
}

#[test]
fn multisine_log_is_identified_within_the_stated_accuracy() {
    let dir = tempfile::tempdir().unwrap();
    let log = synth(dir.path(), "ms.csv", &["--excitation", "multisine", "--amplitude", "0.05", "--seed", "2"]);
    let json = dir.path().join("fit.json");
    let params = dir.path().join("fit.toml");
    let out = furuta(&["identify", p(&log), "--json", p(&json), "--params-out", p(&params), "--quiet"]);
    ok(&out);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("I0") && stdout.contains("kg.m2"), "{stdout}");
    let fit: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(fit["status"], "converged");
    assert_eq!(fit["method"], "oe");
    check_accuracy(&fit);
    // The parameter file feeds the simulator.
    ok(&furuta(&["simulate", "--params", p(&params), "--stop", "0.1"]));
}

#[test]
fn pulse_train_log_is_identified_within_its_standard_errors() {
    let dir = tempfile::tempdir().unwrap();
    let log = synth(
        dir.path(),
        "pt.csv",
        &["--excitation", "pulse-train", "--amplitude", "0.08", "--width", "0.15", "--period", "2", "--seed", "7"],
    );
    let json = dir.path().join("fit.json");
    ok(&furuta(&["identify", p(&log), "--json", p(&json), "--quiet"]));
    let fit: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    // A pulse train excites less than a multisine: over ten seeds the inertias
    // land within 0.1–0.5 % and the friction within 5 % (arm) and 35 % (pendulum)
    // (`cargo run --release -p furuta-ident --example accuracy pulse-train 0.08`).
    // What must hold on every log is that the reported uncertainty covers the error.
    for (name, truth) in TRUTH {
        let v = value(&fit, name);
        let se = fit["parameters"][name]["stderr"].as_f64().unwrap();
        assert!((v - truth).abs() < 3.0 * se, "{name} = {v:e} ± {se:e}, true {truth:e}");
        let limit = if ["I0", "J1", "l1"].contains(&name) { 0.005 } else { 0.4 };
        assert!((v - truth).abs() < limit * truth, "{name} = {v:e}, true {truth:e}");
    }
}

#[test]
fn a_log_without_excitation_is_not_identifiable() {
    let dir = tempfile::tempdir().unwrap();
    let log = synth(dir.path(), "rest.csv", &["--excitation", "none", "--torque-noise", "0"]);
    let json = dir.path().join("fit.json");
    let params = dir.path().join("p.toml");
    let out = furuta(&["identify", p(&log), "--json", p(&json), "--params-out", p(&params), "--quiet"]);
    assert_eq!(out.status.code(), Some(3), "{}", String::from_utf8_lossy(&out.stderr));
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(text.contains("not identifiable") || text.contains("not identified"), "{text}");
    let fit: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(fit["status"], "not_identifiable");
    assert!(fit["parameters"]["I0"]["value"].is_null(), "no number for an unexcited parameter");
    assert!(!params.exists(), "no parameter file from undetermined parameters");
}

#[test]
fn real_drop_test_fits_to_half_a_percent_in_free_run() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("drop.json");
    let mut args = vec!["identify"];
    args.extend(crate::DROP_TEST_FORMAT);
    args.extend(["--known", "l1=0.08", crate::DROP_TEST, "--json", p(&json), "--quiet"]);
    let out = furuta(&args);
    ok(&out);
    let fit: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let nrmse = fit["fit"]["nrmse_theta1"].as_f64().unwrap();
    assert!(nrmse > 0.0 && nrmse <= 0.005, "free-run NRMSE of θ1 {nrmse}");
    let w2 = value(&fit, "omega1_sq");
    // about 1.6 Hz: ω² ≈ 100 rad²/s²
    assert!((90.0..110.0).contains(&w2), "ω² = {w2}");
    assert!(value(&fit, "fc1") > 0.0);
}

#[test]
fn bad_logs_name_file_line_and_column_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "t,tau,theta0,theta1\n0,0,0,3.1\n0.001,0,zero,3.1\n").unwrap();
    let json = dir.path().join("fit.json");
    let out = furuta(&["identify", p(&bad), "--json", p(&json), "--quiet"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.csv") && err.contains("line 3") && err.contains("column 3"), "{err}");
    assert!(!json.exists());

    let missing = dir.path().join("missing.csv");
    std::fs::write(&missing, "t,tau,theta0\n0,0,0\n").unwrap();
    let out = furuta(&["identify", p(&missing), "--quiet"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("theta1"));

    let out = furuta(&["identify", p(&missing), "--known", "m9=1", "--quiet"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("m9"));
}

#[test]
fn logs_of_different_sample_rates_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let a = synth(dir.path(), "a.csv", &["--duration", "1"]);
    let b = synth(dir.path(), "b.csv", &["--duration", "1", "--rate", "500"]);
    let out = furuta(&["identify", p(&a), p(&b), "--quiet"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("sample"), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn several_logs_share_the_parameters() {
    let dir = tempfile::tempdir().unwrap();
    let a = synth(dir.path(), "a.csv", &["--duration", "5", "--seed", "11"]);
    let b = synth(
        dir.path(),
        "b.csv",
        &["--duration", "5", "--seed", "12", "--excitation", "chirp", "--amplitude", "0.08"],
    );
    let json = dir.path().join("fit.json");
    ok(&furuta(&["identify", p(&a), p(&b), "--json", p(&json), "--quiet"]));
    let fit: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(fit["logs"].as_array().unwrap().len(), 2);
    for (name, truth) in TRUTH.iter().take(3) {
        let v = value(&fit, name);
        assert!((v - truth).abs() < 3e-3 * truth, "{name} = {v:e}, true {truth:e}");
    }
}

#[test]
fn raw_encoder_counts_read_like_the_angles_they_encode() {
    let dir = tempfile::tempdir().unwrap();
    let log = synth(dir.path(), "rad.csv", &["--duration", "4", "--seed", "5"]);
    // The same log as a rig logs it: ×4 counts of the 500- and 1024-line encoders, time in ms.
    let text = std::fs::read_to_string(&log).unwrap();
    let mut counts = String::from("time_ms,torque,enc0,enc1\n");
    for line in text.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
        let q0 = 2.0 * std::f64::consts::PI / 2000.0;
        let q1 = 2.0 * std::f64::consts::PI / 4096.0;
        counts.push_str(&format!("{},{},{},{}\n", v[0] * 1e3, v[1], (v[2] / q0).round(), (v[3] / q1).round()));
    }
    let raw = dir.path().join("counts.csv");
    std::fs::write(&raw, counts).unwrap();
    let (ja, jb) = (dir.path().join("a.json"), dir.path().join("b.json"));
    ok(&furuta(&["identify", p(&log), "--json", p(&ja), "--quiet"]));
    ok(&furuta(&[
        "identify",
        p(&raw),
        "--json",
        p(&jb),
        "--quiet",
        "--time-column",
        "time_ms",
        "--time-scale",
        "0.001",
        "--tau-column",
        "torque",
        "--theta0-column",
        "enc0",
        "--theta1-column",
        "enc1",
        "--lines0",
        "500",
        "--lines1",
        "1024",
    ]));
    let a: Value = serde_json::from_str(&std::fs::read_to_string(&ja).unwrap()).unwrap();
    let b: Value = serde_json::from_str(&std::fs::read_to_string(&jb).unwrap()).unwrap();
    for (name, _) in TRUTH {
        let (va, vb) = (value(&a, name), value(&b, name));
        // The radians of a count and the count read back agree to the last bits only: the two fits
        // agree to the output-error stage's convergence (b0 within 2.5e-6 on this log).
        assert!((va - vb).abs() <= 1e-5 * va.abs(), "{name}: {va:e} from radians, {vb:e} from counts");
    }
}

#[test]
fn a_reversed_arm_angle_is_a_poor_fit_naming_reverse_theta0_which_repairs_it() {
    let dir = tempfile::tempdir().unwrap();
    let log = synth(dir.path(), "log.csv", &["--duration", "4", "--seed", "3"]);
    let text = std::fs::read_to_string(&log).unwrap();
    let mut flipped = String::from("t,tau,theta0,theta1\n");
    for line in text.lines().skip(1) {
        let v: Vec<&str> = line.split(',').collect();
        let th0: f64 = v[2].parse().unwrap();
        flipped.push_str(&format!("{},{},{},{}\n", v[0], v[1], -th0, v[3]));
    }
    let bad = dir.path().join("flipped.csv");
    std::fs::write(&bad, flipped).unwrap();
    // The signs of the base parameters give the mirrored arm away: a poor fit, naming the fix.
    let out = furuta(&["identify", p(&bad), "--quiet"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(3), "{text}");
    let status = text.lines().find(|l| l.starts_with("status:")).unwrap();
    assert!(status.contains("poor fit") && status.contains("--reverse-theta0"), "{text}");
    let json = dir.path().join("fit.json");
    ok(&furuta(&["identify", p(&bad), "--reverse-theta0", "--json", p(&json), "--quiet"]));
    let fit: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(fit["status"], "converged");
    assert!(!fit["notes"].to_string().contains("poor fit"));
    assert!((value(&fit, "I0") - 6e-4).abs() < 3e-3 * 6e-4);
}

#[test]
fn unusable_horizons_are_refused_and_a_long_log_is_fitted_whole() {
    let dir = tempfile::tempdir().unwrap();
    let log = synth(dir.path(), "log.csv", &["--duration", "2"]);
    for horizons in ["0.001", "1,0.3", "1e9", "-1"] {
        let out = furuta(&["identify", p(&log), "--horizons", horizons, "--quiet"]);
        assert_eq!(out.status.code(), Some(2), "--horizons {horizons}");
        assert!(String::from_utf8_lossy(&out.stderr).contains("horizon"), "{horizons}");
    }
    let long = synth(dir.path(), "long.csv", &["--duration", "150", "--rate", "200"]);
    let json = dir.path().join("fit.json");
    // 150 s: beyond what the dense solve of earlier versions took (1500 unknowns, 110 s).
    ok(&furuta(&["identify", p(&long), "--json", p(&json), "--quiet"]));
    let fit: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(fit["status"], "converged");
    assert!((value(&fit, "I0") - 6e-4).abs() < 3e-3 * 6e-4, "{}", value(&fit, "I0"));
}

#[test]
fn a_bad_output_path_is_refused_before_the_fit_and_leaves_no_other_output() {
    let dir = tempfile::tempdir().unwrap();
    let log = synth(dir.path(), "log.csv", &["--duration", "2"]);
    let json = dir.path().join("fit.json");
    for extra in
        [vec!["--params-out", "/nonexistent-folder/fit.toml"], vec!["--plot", "fit.bmp"], vec!["--plot", p(dir.path())]]
    {
        let mut args = vec!["identify", p(&log), "--json", p(&json), "--quiet"];
        args.extend(extra.iter().copied());
        let out = furuta(&args);
        assert_eq!(out.status.code(), Some(2), "{extra:?}");
        assert!(!out.stderr.is_empty());
        assert!(!json.exists(), "{extra:?} left the JSON behind");
    }
}

#[test]
fn a_parameter_both_freed_and_fixed_is_refused_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let log = synth(dir.path(), "log.csv", &["--duration", "2"]);
    let json = dir.path().join("fit.json");
    let out = furuta(&["identify", p(&log), "--free", "m1,J1", "--fix", "b1,J1", "--json", p(&json), "--quiet"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--fix J1") && err.contains("--free"), "{err}");
    assert!(!json.exists(), "no fit was run");
    // The table names its relative column.
    let out = furuta(&["identify", p(&log), "--quiet"]);
    ok(&out);
    assert!(String::from_utf8_lossy(&out.stdout).lines().nth(1).unwrap().contains("(stderr / |value|)"));
}

#[test]
fn a_drop_test_read_without_arm_locked_is_told_to_give_it() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("drop.csv");
    ok(&furuta(&["synth", "--arm-locked", "--theta1", "1.6", "--duration", "4", "-o", p(&log)]));
    let out = furuta(&["identify", p(&log), "--quiet"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(3), "{text}");
    assert!(text.contains("never moves") && text.contains("--arm-locked"), "{text}");
    // A log with a moving arm is not told so.
    let moving = synth(dir.path(), "log.csv", &["--duration", "2"]);
    let out = furuta(&["identify", p(&moving), "--quiet"]);
    assert!(!String::from_utf8_lossy(&out.stdout).contains("never moves"));
}

#[test]
fn a_noise_free_pulse_train_with_exact_angles_fits_the_friction_rig_to_its_truth() {
    // With one RK4 step per sample through the band where a joint rate crosses zero, the Coulomb
    // law's sign change is placed wrong in time: this log fitted b1 −0.79 % and fc1 +1.21 % from
    // the truth. The fit now cuts those samples into steps of at most eps in the rate.
    let dir = tempfile::tempdir().unwrap();
    let friction = concat!(env!("CARGO_MANIFEST_DIR"), "/resources/rigs/table1-friction.toml");
    let log = dir.path().join("pulses.csv");
    let args = ["--excitation", "pulse-train", "--amplitude", "0.08", "--width", "0.15"];
    let exact = ["--lines0", "0", "--lines1", "0", "--torque-noise", "0"];
    ok(&furuta(&[&["synth", "--params", friction, "-o", p(&log)][..], &args, &exact].concat()));
    let out = dir.path().join("fit.json");
    ok(&furuta(&["identify", p(&log), "--json", p(&out), "-q"]));
    let fit: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let truth = [
        ("I0", 0.4592e-3),
        ("J1", 0.2755e-3),
        ("l1", 0.1475),
        ("b0", 4e-4),
        ("fc0", 3e-3),
        ("b1", 2e-5),
        ("fc1", 1e-4),
    ];
    for (name, t) in truth {
        let error = (value(&fit, name) / t - 1.0) * 100.0;
        assert!(error.abs() < 0.005, "{name}: {error:+.5} % from the truth");
    }
}
