//! Logs that break the solvers: a regression that is singular (the arm never
//! moves; torque while the pendulum is locked in a log not declared arm-locked;
//! all zeros), absurd starting parameters, friction so large the arm barely
//! moves, pure noise, huge values. Through `pipeline::identify` with every
//! method, each ends with a status
//! or an error that explains itself: no panic, no NaN or infinity in the table
//! or the JSON.
//!
//! `furuta identify` as a process on such logs (exit code 2 or 3 where the data
//! cannot determine the parameters) is in `tests/cli/ident_robust.rs`.

use crate::support::{assert_finite_json, log_from, multisine, noise, non_finite_word};
use furuta_ident::pipeline::{IdentifySettings, identify};
use furuta_ident::{FitStatus, Method, RigLog, report};
use furuta_model::Parameters;
use serde_json::Value;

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
