//! Logs that break the solvers: a regression that is singular (the arm never
//! moves; torque while the pendulum is locked in a log not declared arm-locked;
//! all zeros), absurd starting parameters, friction so large the arm barely
//! moves, pure noise, huge values. Through `pipeline::identify` with every
//! method and through `furuta identify` as a process, each ends with a status
//! or an error that explains itself: no panic, no NaN or infinity in the table
//! or the JSON, exit code 2 or 3 where the data cannot determine the parameters.

use furuta_ident::pipeline::{IdentifySettings, identify};
use furuta_ident::synth::{SynthSettings, synthesize};
use furuta_ident::{FitStatus, Method, RigLog, report};
use furuta_model::{Excitation, Parameters};
use serde_json::Value;
use std::process::Command;

/// A log of `n` samples at 1 kHz from per-sample functions of k.
fn log_from(
    name: &str,
    n: usize,
    tau: impl Fn(usize) -> f64,
    th0: impl Fn(usize) -> f64,
    th1: impl Fn(usize) -> f64,
) -> RigLog {
    RigLog {
        source: name.into(),
        dt: 1e-3,
        t: (0..n).map(|k| k as f64 * 1e-3).collect(),
        tau: (0..n).map(&tau).collect(),
        theta0: (0..n).map(&th0).collect(),
        theta1: (0..n).map(&th1).collect(),
        arm_locked: false,
        resolution0: None,
        resolution1: None,
    }
}

/// Seeded uniform noise in [-1, 1) (splitmix64), a pure function of (seed, k).
fn noise(seed: u64, k: usize) -> f64 {
    let mut z = seed.wrapping_add((k as u64 + 1).wrapping_mul(0x9e37_79b9_7f4a_7c15));
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

fn multisine(parameters: Parameters, seconds: f64) -> RigLog {
    let excitation = Excitation::Multisine { rms: 0.05, f_min: 0.2, f_max: 4.0, count: 12 };
    synthesize(&SynthSettings { parameters, excitation, duration: seconds, ..SynthSettings::default() }).unwrap()
}

/// Every number in a JSON value is finite (serde_json writes non-finite floats as null;
/// this checks none slipped through as a string or a huge stand-in either).
fn assert_finite_json(v: &Value, path: &str) {
    match v {
        Value::Number(n) => {
            let x = n.as_f64().unwrap_or(f64::NAN);
            assert!(x.is_finite() && x.abs() < 1e300, "{path} = {n}");
        }
        Value::String(s) => assert!(!["NaN", "inf", "-inf", "Infinity"].contains(&s.as_str()), "{path} = {s}"),
        Value::Array(a) => a.iter().enumerate().for_each(|(i, x)| assert_finite_json(x, &format!("{path}[{i}]"))),
        Value::Object(o) => o.iter().for_each(|(k, x)| assert_finite_json(x, &format!("{path}.{k}"))),
        _ => {}
    }
}

/// Whether `text` spells a non-finite number (`NaN`, `inf`, `-inf`, `infinity`) as a word.
fn non_finite_word(text: &str) -> bool {
    text.split(|c: char| !c.is_ascii_alphanumeric())
        .any(|w| ["nan", "inf", "infinity"].contains(&w.to_ascii_lowercase().as_str()))
}

/// Runs every method on `logs`: each ends with a fit whose table and JSON hold only
/// finite numbers, or with an error that says which stage and what; returns the statuses.
fn identify_all_methods(logs: &[RigLog], settings: &IdentifySettings) -> Vec<Result<FitStatus, String>> {
    let mut statuses = Vec::new();
    for method in [Method::LeastSquares, Method::Consistent, Method::OutputError] {
        let settings = IdentifySettings { method, ..settings.clone() };
        match identify(logs, &settings, &mut |_| {}) {
            Ok(fit) => {
                let table = report::table(&fit);
                assert!(!non_finite_word(&table), "{method:?}: a non-finite number in the table:\n{table}");
                let text = report::json(&fit);
                let v: Value = serde_json::from_str(&text).unwrap();
                assert_finite_json(&v, "fit");
                if let FitStatus::NotIdentifiable { parameters, reason } = &fit.status {
                    assert!(!parameters.is_empty() && !reason.is_empty(), "{method:?}: {:?}", fit.status);
                }
                fit.parameters.validate().unwrap_or_else(|e| panic!("{method:?}: the fit's parameters: {e}"));
                statuses.push(Ok(fit.status));
            }
            Err(e) => {
                let message = e.to_string();
                assert!(message.len() > 10 && !non_finite_word(&message), "{method:?}: {message}");
                statuses.push(Err(message));
            }
        }
    }
    eprintln!("{}: {statuses:?}", logs[0].source);
    statuses
}

fn settings() -> IdentifySettings {
    let mut s = IdentifySettings::default();
    s.output_error.max_iterations = 30;
    s
}

fn not_determined(statuses: &[Result<FitStatus, String>]) -> bool {
    statuses.iter().all(|s| matches!(s, Ok(FitStatus::NotIdentifiable { .. }) | Err(_)))
}

#[test]
fn arm_never_moves_is_not_identifiable() {
    let log = log_from("still.csv", 2000, |k| 0.05 * noise(1, k), |_| 0.3, |_| std::f64::consts::PI);
    let statuses = identify_all_methods(&[log], &settings());
    assert!(not_determined(&statuses), "{statuses:?}");
}

#[test]
fn torque_with_the_pendulum_locked_in_a_free_log_is_not_identifiable() {
    let mut log = multisine(Parameters::default(), 2.0);
    log.theta1.iter_mut().for_each(|x| *x = std::f64::consts::PI);
    let statuses = identify_all_methods(&[log], &settings());
    assert!(not_determined(&statuses), "{statuses:?}");
}

#[test]
fn all_zero_log_is_not_identifiable() {
    let log = log_from("zeros.csv", 1000, |_| 0.0, |_| 0.0, |_| 0.0);
    let statuses = identify_all_methods(&[log], &settings());
    assert!(not_determined(&statuses), "{statuses:?}");
}

#[test]
fn pure_noise_ends_with_a_status() {
    let log = log_from("noise.csv", 2000, |k| noise(1, k), |k| noise(2, k), |k| 3.0 + noise(3, k));
    identify_all_methods(&[log], &settings());
}

#[test]
fn huge_values_end_with_a_status() {
    let log = log_from("huge.csv", 1000, |k| 1e6 * noise(4, k), |k| 1e6 * k as f64, |k| 1e8 * noise(5, k));
    identify_all_methods(&[log], &settings());
}

#[test]
fn huge_friction_ends_with_a_status() {
    let p = Parameters { b0: 10.0, fc0: 1.0, b1: 1.0, fc1: 0.5, ..Parameters::default() };
    identify_all_methods(&[multisine(p, 2.0)], &settings());
}

#[test]
fn absurd_starting_parameters_end_with_a_status() {
    let log = multisine(Parameters::default(), 2.0);
    for known in [
        Parameters { i0: 1e3, j1: 1e-12, l1: 50.0, b0: 1e3, ..Parameters::default() },
        Parameters { m1: 1e-9, l0: 1e4, eps: 1e-9, ..Parameters::default() },
    ] {
        let s = IdentifySettings { known, ..settings() };
        identify_all_methods(std::slice::from_ref(&log), &s);
    }
}

/// Through the command line: exit code 2 or 3 with a message for the logs that do not
/// determine the parameters, and a JSON (when written) of finite numbers or null.
#[test]
fn command_line_exits_2_or_3_and_writes_finite_json() {
    let dir = tempfile::tempdir().unwrap();
    let mut locked = multisine(Parameters::default(), 2.0);
    locked.theta1.iter_mut().for_each(|x| *x = std::f64::consts::PI);
    let cases = [
        (log_from("still.csv", 2000, |k| 0.05 * noise(1, k), |_| 0.3, |_| 3.0), true),
        (locked, true),
        (log_from("noise.csv", 2000, |k| noise(1, k), |k| noise(2, k), |k| 3.0 + noise(3, k)), false),
    ];
    for (i, (log, undetermined)) in cases.into_iter().enumerate() {
        let path = dir.path().join(format!("case{i}.csv"));
        log.write_csv(&path).unwrap();
        for method in ["ls", "cls", "oe"] {
            let json = dir.path().join(format!("case{i}-{method}.json"));
            let out = Command::new(env!("CARGO_BIN_EXE_furuta"))
                .args(["identify", "-q", "--method", method, path.to_str().unwrap(), "--json", json.to_str().unwrap()])
                .output()
                .unwrap();
            let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
            assert!(!text.contains("panicked") && !non_finite_word(&text), "case {i} {method}: {text}");
            let code = out.status.code();
            if undetermined {
                assert!(matches!(code, Some(2 | 3)), "case {i} {method}: {code:?}\n{text}");
                assert!(text.contains("not identifiable") || text.contains("error:"), "case {i} {method}: {text}");
            } else {
                assert!(matches!(code, Some(0 | 2 | 3)), "case {i} {method}: {code:?}\n{text}");
            }
            if json.exists() {
                let v: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
                assert_finite_json(&v, &format!("case {i} {method}"));
            }
        }
    }
}
