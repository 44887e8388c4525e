//! Tests of stage 1: the solve and its physical reading.

use super::*;
use crate::regressor::{BASE_COUNT, BASE_NAMES, Regression, RegressionSettings, Sample, base_parameters};
use crate::synth::{SynthSettings, synthesize};
use crate::{FitStatus, ParameterMask};
use furuta_model::{Excitation, Tolerances, accelerations, simulate, table1};
use furuta_model::{ParameterId, Parameters};
use nalgebra::DMatrix;

use crate::synth::example_rig as rig;

/// Exact kinematics of a simulated multisine run, accelerations from the model.
fn exact_samples(p: &Parameters) -> Vec<Sample> {
    let input = Excitation::Multisine { rms: 0.04, f_min: 0.2, f_max: 3.0, count: 8 };
    let tr = simulate(p, [0.0, 0.0, std::f64::consts::PI, 0.0], &input, 6.0, 2e-3, Tolerances::uniform(1e-10).unwrap())
        .unwrap();
    tr.x.iter()
        .zip(&tr.tau)
        .map(|(x, &tau)| {
            let (a0, a1) = accelerations(p, x[2], x[1], x[3], furuta_model::arm_torque(p, x[0], tau));
            Sample { theta0: x[0], theta1: x[2], omega0: x[1], omega1: x[3], alpha0: a0, alpha1: a1, tau }
        })
        .collect()
}

#[test]
fn recovers_p_exactly_from_noise_free_data_with_exact_derivatives() {
    // The arm spring and the bias torque are base parameters too (p10, p11).
    let mut p = rig();
    (p.k0, p.tau_bias) = (3e-3, 1e-3);
    let reg = Regression::from_samples(&exact_samples(&p), false, p.eps, 2e-3, "exact").unwrap();
    let ls = solve(&reg, &LsqSettings::default()).unwrap();
    let truth = base_parameters(&p);
    assert_eq!(ls.rank, BASE_COUNT, "{:?}", ls.singular_values);
    for j in 0..BASE_COUNT {
        assert!((ls.p[j] - truth[j]).abs() <= 1e-7 * truth[j].abs(), "{}: {} vs {}", BASE_NAMES[j], ls.p[j], truth[j]);
    }
    let ph = ls.physical(&p).parameters;
    for n in PHYSICAL_FITTED {
        let (a, b) = (ph[n], p[n]);
        assert!((a - b).abs() <= 1e-6 * b, "{n}: {a} vs {b}");
    }
    assert_eq!(ls.status(&ParameterMask::default()), FitStatus::Converged);
}

#[test]
fn fixed_base_parameters_are_kept_and_the_rest_still_recovered() {
    let p = rig();
    let reg = Regression::from_samples(&exact_samples(&p), false, p.eps, 2e-3, "exact").unwrap();
    let mut mask = ParameterMask::default();
    mask.set(ParameterId::Fc1, false);
    mask.set(ParameterId::L1, false);
    let (fixed, _) = fixed_base_parameters(&mask, &p);
    let ls = solve_with(&reg, &fixed, &LsqSettings::default()).unwrap();
    let truth = base_parameters(&p);
    assert_eq!(ls.p[8], truth[8]);
    assert_eq!(ls.free, 5);
    assert!((ls.p[0] - truth[0]).abs() < 1e-7 * truth[0]);
}

#[test]
fn a_rig_at_rest_without_torque_is_not_identifiable() {
    let log = synthesize(&SynthSettings { torque_noise: 0.0, duration: 2.0, ..SynthSettings::default() }).unwrap();
    let reg = Regression::from_logs(&[log], 0.01, &RegressionSettings::default()).unwrap();
    let (fixed, _) = fixed_base_parameters(&ParameterMask::default(), &table1());
    let ls = solve_with(&reg, &fixed, &LsqSettings::default()).unwrap();
    assert_eq!(ls.rank, 0);
    let FitStatus::NotIdentifiable { parameters, reason } = ls.status(&ParameterMask::default()) else {
        panic!("expected not identifiable")
    };
    for n in ["I0", "J1", "l1", "b0", "fc0", "b1", "fc1"] {
        assert!(parameters.iter().any(|x| x == n), "{n} missing from {parameters:?}");
    }
    assert!(!reason.is_empty());
    let fit = ls.to_fit(&table1(), &ParameterMask::default());
    for e in fit.estimates.iter().filter(|e| !e.fixed) {
        assert_eq!(e.value, None, "{} must have no number", e.name);
    }
}

#[test]
fn regression_rank_zero_note_printed_an_infinite_condition_number() {
    let log = synthesize(&SynthSettings { torque_noise: 0.0, duration: 2.0, ..SynthSettings::default() }).unwrap();
    let reg = Regression::from_logs(&[log], 0.01, &RegressionSettings::default()).unwrap();
    let (fixed, _) = fixed_base_parameters(&ParameterMask::default(), &table1());
    let ls = solve_with(&reg, &fixed, &LsqSettings::default()).unwrap();
    assert_eq!(ls.rank, 0);
    let notes = ls.notes(&table1());
    assert!(notes[0].contains("no condition number"), "{}", notes[0]);
    for n in &notes {
        assert!(!n.contains("inf") && !n.contains("NaN"), "{n}");
    }
}

#[test]
fn an_arm_that_never_moves_leaves_arm_parameters_unexcited() {
    // Free swing of the pendulum with the arm locked, and no torque: nothing sets the scale.
    let log = synthesize(&SynthSettings {
        arm_locked: true,
        initial_state: [0.0, 0.0, std::f64::consts::PI + 1.2, 0.0],
        duration: 4.0,
        parameters: rig(),
        ..SynthSettings::default()
    })
    .unwrap();
    let reg = Regression::from_logs(&[log], 0.01, &RegressionSettings::default()).unwrap();
    let ls = solve(&reg, &LsqSettings::default()).unwrap();
    assert!(ls.no_torque);
    let status = ls.status(&ParameterMask::default());
    assert!(
        matches!(status, FitStatus::NotIdentifiable { ref parameters, .. } if parameters.contains(&"I0".to_string()))
    );
}

#[test]
fn correlation_is_unit_on_the_diagonal_and_bounded() {
    let cov = DMatrix::from_row_slice(2, 2, &[4.0, 1.0, 1.0, 1.0]);
    let c = correlation(&cov, &[0, 1]);
    assert_eq!(c[0][0], 1.0);
    assert!((c[0][1] - 0.5).abs() < 1e-15);
}

#[test]
fn the_explained_torque_variance_separates_a_rig_from_noise() {
    let p = rig();
    let exact = Regression::from_samples(&exact_samples(&p), false, p.eps, 2e-3, "exact").unwrap();
    let ls = solve(&exact, &LsqSettings::default()).unwrap();
    assert!(ls.explained > 1.0 - 1e-9, "R² = {}", ls.explained);
    assert_eq!(ls.status(&ParameterMask::default()), FitStatus::Converged);
    // The same motion with the torque of another time: nothing explains it.
    let mut samples = exact_samples(&p);
    let tau: Vec<f64> = samples.iter().map(|s| s.tau).collect();
    let n = samples.len();
    for (k, s) in samples.iter_mut().enumerate() {
        s.tau = tau[(k * 7919 + n / 3) % n];
    }
    let shuffled = Regression::from_samples(&samples, false, p.eps, 2e-3, "shuffled").unwrap();
    let ls = solve(&shuffled, &LsqSettings::default()).unwrap();
    assert!(ls.explained < POOR_FIT_EXPLAINED, "R² = {}", ls.explained);
    let FitStatus::PoorFit { reason } = ls.status(&ParameterMask::default()) else {
        panic!("{:?}", ls.status(&ParameterMask::default()))
    };
    assert!(reason.contains("R²"), "{reason}");
    assert!(ls.notes(&p).iter().any(|n| n.starts_with("poor fit")), "{:?}", ls.notes(&p));
}
