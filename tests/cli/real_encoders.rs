//! Logs as real encoders and loggers record them, through `furuta synth` and `furuta identify`
//! as processes: a pendulum encoder whose count edges sit at any phase to the hanging rest and
//! a zero set by hand off hanging (the log's θ1 offset, estimated), a torque logged out of step
//! with the angles (its delay, estimated), a fit that needs a disturbance torque of the input's
//! size (a poor fit), and one that stops at its iteration limit (not a result).

use serde_json::Value;
use std::path::{Path, PathBuf};

use crate::{furuta, ok, p};

/// The example rig (not Table I).
const RIG: &str = "I0=6e-4,J1=2.2e-4,l1=0.13,b0=4e-4,fc0=3e-3,b1=2e-5,fc1=1e-4";

/// Its values to check, with the first identification issue's targets [relative].
const TARGETS: [(&str, f64, f64); 7] = [
    ("I0", 6e-4, 1e-3),
    ("J1", 2.2e-4, 1e-3),
    ("l1", 0.13, 1e-3),
    ("b0", 4e-4, 0.02),
    ("fc0", 3e-3, 0.02),
    ("b1", 2e-5, 0.15),
    ("fc1", 1e-4, 0.15),
];

/// Pendulum encoder step of 1024 lines decoded ×4 [rad].
const DELTA1: f64 = 2.0 * std::f64::consts::PI / 4096.0;

/// A 12 s multisine log of the example rig written by `furuta synth` with `extra` options.
fn synth(dir: &Path, name: &str, extra: &[&str]) -> PathBuf {
    let path = dir.join(name);
    let mut args = vec!["synth", "--set", RIG, "-o", p(&path)];
    if !extra.contains(&"--duration") {
        args.extend_from_slice(&["--duration", "12"]);
    }
    args.extend_from_slice(extra);
    ok(&furuta(&args));
    path
}

/// `furuta identify LOG --json … EXTRA`: its exit code and JSON.
fn identify(log: &Path, extra: &[&str]) -> (Option<i32>, Value, String) {
    let json = log.with_extension("json");
    let mut args = vec!["identify", p(log), "--json", p(&json)];
    args.extend_from_slice(extra);
    let out = furuta(&args);
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap_or_else(|e| panic!("{e}: {text}")))
        .unwrap_or_else(|e| panic!("{e}: {text}"));
    (out.status.code(), v, text)
}

/// The targets missed by the fit `v`: each estimate within its target and within 3 of its
/// reported standard errors of the truth (or within a tenth of the target, where the error
/// is far below anything a user would see).
fn missed(v: &Value) -> Vec<String> {
    let mut out = Vec::new();
    for (name, truth, target) in TARGETS {
        let e = &v["parameters"][name];
        let value = e["value"].as_f64().unwrap_or(f64::NAN);
        let stderr = e["stderr"].as_f64().unwrap_or(f64::NAN);
        let rel = (value - truth) / truth;
        let sigmas = (value - truth).abs() / stderr;
        if !(rel.abs() <= target) || !(sigmas <= 3.0 || rel.abs() <= 0.1 * target) {
            out.push(format!("{name} {:+.3} % ({sigmas:.1} stderr)", 100.0 * rel));
        }
    }
    out
}

fn offset(v: &Value) -> (f64, f64, bool) {
    let o = &v["logs"][0]["theta1_offset"];
    (o["value"].as_f64().unwrap(), o["stderr"].as_f64().unwrap_or(f64::NAN), o["estimated"].as_bool().unwrap())
}

#[test]
fn an_encoder_at_any_phase_and_a_zero_set_by_hand_fit_the_truth_with_the_offset_estimated() {
    let dir = tempfile::tempdir().unwrap();
    for (phase, zero_deg) in [("0", "0"), ("0.25", "0"), ("0.5", "0"), ("0.75", "0"), ("0.25", "0.5")] {
        let name = format!("phase{phase}_zero{zero_deg}.csv");
        let log = synth(
            dir.path(),
            &name,
            &["--torque-noise", "0", "--encoder-phase1", phase, "--theta1-zero", zero_deg, "--encoder-phase0", "0.37"],
        );
        let (code, v, text) = identify(&log, &[]);
        assert_eq!(code, Some(0), "{name}: {text}");
        assert_eq!(v["status"], "converged", "{name}: {text}");
        let m = missed(&v);
        assert!(m.is_empty(), "{name}: {m:?}\n{text}");
        // The offset as the log holds it: θ1 read as the cell's centre less the phase and the zero error.
        let truth = -(zero_deg.parse::<f64>().unwrap().to_radians() + phase.parse::<f64>().unwrap() * DELTA1);
        let (c, se, estimated) = offset(&v);
        assert!(estimated, "{name}: {}", v["logs"]);
        assert!((c - truth).abs() <= 3.0 * se.max(1e-6), "{name}: offset {c:e} ± {se:e}, truth {truth:e}");
        // No torque noise: no disturbance either.
        let sigma = v["noise"]["process_torque_std"].as_f64().unwrap();
        assert!(sigma < 1e-5, "{name}: disturbance {sigma:e} N·m");
        assert!(text.contains("θ1 offset of"), "{text}");
    }
}

#[test]
fn a_pendulum_zeroed_while_it_swung_fits_instead_of_blaming_the_units() {
    // Zeroed 25° off hanging (the counter reset while the pendulum swung), with torque noise.
    let dir = tempfile::tempdir().unwrap();
    let log = synth(dir.path(), "z25.csv", &["--theta1-zero", "25", "--encoder-phase1", "0.3"]);
    let (code, v, text) = identify(&log, &[]);
    assert_eq!(code, Some(0), "{text}");
    assert_eq!(v["status"], "converged", "{text}");
    let m = missed(&v);
    assert!(m.is_empty(), "{m:?}\n{text}");
    let (c, se, _) = offset(&v);
    let truth = -(25f64.to_radians() + 0.3 * DELTA1);
    assert!((c - truth).abs() <= 3.0 * se, "offset {c:e} ± {se:e}, truth {truth:e}");
    // Held at 0, the same log fails the plausibility checks, as it did before the offset.
    let (code, v, _) = identify(&log, &["--theta1-offset", "none"]);
    assert_eq!((code, v["status"].as_str()), (Some(3), Some("poor_fit")));
}

#[test]
fn a_zero_off_hanging_fitted_without_its_offset_is_a_poor_fit_that_names_the_pendulum_zero() {
    let dir = tempfile::tempdir().unwrap();
    let log =
        synth(dir.path(), "zero.csv", &["--torque-noise", "0", "--encoder-phase1", "0.25", "--theta1-zero", "0.5"]);
    let params = dir.path().join("r.toml");
    let (code, v, text) = identify(&log, &["--theta1-offset", "none", "--params-out", p(&params)]);
    // The offset held at 0 as told, reported as given.
    let (c, _, estimated) = offset(&v);
    assert!(c == 0.0 && !estimated, "{}", v["logs"]);
    // Without it the fit needs a disturbance of the input's size: not a result.
    assert_eq!(v["status"], "poor_fit", "{text}");
    assert_eq!(code, Some(3), "{text}");
    let reason = v["status_detail"]["reason"].as_str().unwrap();
    assert!(reason.contains("disturbance torque") && reason.contains("--theta1-offset"), "{reason}");
    assert!(!params.exists(), "a poor fit writes no parameter file");
}

#[test]
fn the_torque_logged_out_of_step_with_the_angles_is_found_and_can_be_given() {
    let dir = tempfile::tempdir().unwrap();
    let log = synth(dir.path(), "aligned.csv", &["--torque-noise", "0"]);
    let text = std::fs::read_to_string(&log).unwrap();
    let rows: Vec<Vec<&str>> = text.lines().skip(1).map(|l| l.split(',').collect()).collect();
    // The torque column moved by d rows: row k logs the torque that acted from row k + d on
    // (d = 2: a command applied two samples late; d = −1: FMPy's result-file convention).
    for d in [2i64, -1] {
        let n = rows.len() as i64;
        let mut out = String::from("t,tau,theta0,theta1\n");
        for (k, r) in rows.iter().enumerate() {
            let j = k as i64 + d;
            let tau = if (0..n).contains(&j) { rows[j as usize][1] } else { "0" };
            out.push_str(&format!("{},{tau},{},{}\n", r[0], r[2], r[3]));
        }
        let shifted = dir.path().join(format!("delay{d}.csv"));
        std::fs::write(&shifted, out).unwrap();
        let (code, v, text) = identify(&shifted, &[]);
        assert_eq!(code, Some(0), "{text}");
        assert_eq!(v["tau_delay"]["samples"], d, "{text}");
        assert_eq!(v["tau_delay"]["estimated"], true);
        assert!(missed(&v).is_empty(), "delay {d}: {:?}", missed(&v));
        // Given, it is not searched.
        let given = format!("tau={d}");
        let (code, v, text) = identify(&shifted, &["--delay", &given]);
        assert_eq!(code, Some(0), "{text}");
        assert_eq!(v["tau_delay"]["samples"], d);
        assert_eq!(v["tau_delay"]["estimated"], false);
        assert!(!text.contains("torque delay estimated"), "{text}");
    }
    // The aligned log keeps its alignment.
    let (_, v, _) = identify(&log, &[]);
    assert_eq!(v["tau_delay"]["samples"], 0);
    // A delay out of range is refused, naming the option and the range.
    let out = furuta(&["identify", p(&log), "--delay", "tau=4"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--delay") && err.contains("tau=4") && err.contains("-1 to 3"), "{err}");
}

#[test]
fn a_fit_that_stops_at_its_iteration_limit_is_not_a_result() {
    let dir = tempfile::tempdir().unwrap();
    let log = synth(dir.path(), "log.csv", &[]);
    let params = dir.path().join("r.toml");
    let (code, v, text) = identify(&log, &["--max-iterations", "1", "--params-out", p(&params)]);
    assert_eq!(v["status"], "iteration_limit", "{text}");
    assert_eq!(code, Some(3), "{text}");
    assert!(!params.exists(), "{text}");
    assert!(text.contains("not converged") && text.contains("did not converge"), "{text}");
    assert!(
        v["notes"].as_array().unwrap().iter().any(|n| n.as_str().unwrap().contains("iteration limit")),
        "{}",
        v["notes"]
    );
}

#[test]
fn synth_draws_each_encoders_phase_from_the_seed_unless_given() {
    let dir = tempfile::tempdir().unwrap();
    let theta1 = |path: &Path| -> Vec<f64> {
        std::fs::read_to_string(path)
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| l.split(',').nth(3).unwrap().parse().unwrap())
            .collect()
    };
    // The pendulum hangs still without torque: its reading is the rest's count.
    let quiet = ["--excitation", "none", "--torque-noise", "0", "--duration", "0.01"];
    let on_edge = synth(dir.path(), "edge.csv", &[&quiet[..], &["--encoder-phase1", "0"]].concat());
    assert!(theta1(&on_edge).iter().all(|&v| v == std::f64::consts::PI), "edges on the rest");
    let half = synth(dir.path(), "half.csv", &[&quiet[..], &["--encoder-phase1", "0.5"]].concat());
    assert!(
        theta1(&half).iter().all(|&v| (v - (std::f64::consts::PI - DELTA1)).abs() < 1e-12),
        "{:?}",
        &theta1(&half)[..2]
    );
    let zeroed =
        synth(dir.path(), "zeroed.csv", &[&quiet[..], &["--encoder-phase1", "0", "--theta1-zero", "1"]].concat());
    let read = theta1(&zeroed)[0];
    // Zeroed 1° past the rest: the rest reads 1° below π, to within a count.
    assert!((read - (std::f64::consts::PI - 1f64.to_radians())).abs() <= DELTA1, "{read}");
    // Drawn from the seed: the same again for the seed, and not the edges on the rest (the same
    // motion and noise, read with both phases 0, differs).
    let moving = ["--duration", "1", "--seed", "3"];
    let read = |extra: &[&str], name: &str| {
        std::fs::read_to_string(synth(dir.path(), name, &[&moving[..], extra].concat())).unwrap()
    };
    assert_eq!(read(&[], "a.csv"), read(&[], "b.csv"));
    assert_ne!(read(&[], "c.csv"), read(&["--encoder-phase0", "0", "--encoder-phase1", "0"], "d.csv"));
    // A phase outside a count is refused, naming the option.
    let out = furuta(&["synth", "--encoder-phase1", "1.5"]);
    assert_ne!(out.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--encoder-phase1"));
}
