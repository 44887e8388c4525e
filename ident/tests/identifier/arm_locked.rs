//! The real drop test (`resources/real/drop_test_data.csv`, arm locked) with a given l1 that is
//! too long for its frequency (Table I's 0.1475 m: J1 would be < 0) and with one that fits.

use furuta_ident::log::{AngleUnit, Column, LogFormat, TimeBase, read_log};
use furuta_ident::pipeline::{IdentifySettings, identify};
use furuta_ident::{FitStatus, RigLog};
use furuta_model::ParameterId;
use std::path::Path;

/// The drop test as its README says to read it.
fn drop_test() -> RigLog {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../resources/real/drop_test_data.csv");
    let format = LogFormat {
        header: false,
        time: TimeBase::Column { column: Column::Index(1), scale: 0.01 },
        theta1: Column::Index(2),
        angle1: AngleUnit::Degrees,
        theta1_hanging_zero: true,
        ..LogFormat::arm_locked()
    };
    read_log(&path, &format).unwrap()
}

fn value(fit: &furuta_ident::Fit, name: &str) -> Option<f64> {
    fit.estimates.iter().find(|e| e.name == name).unwrap_or_else(|| panic!("no estimate {name}")).value
}

#[test]
fn a_given_l1_too_long_for_the_drop_test_leaves_j1_undetermined_and_still_fits() {
    let log = drop_test();
    let settings = IdentifySettings::default();
    assert_eq!(settings.known.l1, 0.1475, "the default l1 is Table I's");
    let fit = identify(&[log], &settings, &mut |_| {}).unwrap();
    assert!(matches!(fit.status, FitStatus::Converged), "{:?}", fit.status);
    for name in ["J1", "b1", "fc1"] {
        assert_eq!(value(&fit, name), None, "{name} has no value when the given l1 is too long");
    }
    let w2 = value(&fit, "omega1_sq").unwrap();
    let l1_max = value(&fit, "l1_max").unwrap();
    assert!((90.0..110.0).contains(&w2), "ω² = {w2}");
    assert!((l1_max - 9.81 / w2).abs() < 1e-12 && l1_max < 0.1475, "l1_max = {l1_max}");
    assert!(value(&fit, "b1_rel").unwrap() > 0.0 && value(&fit, "fc1_rel").unwrap() > 0.0);
    let nrmse = fit.quality.nrmse_theta1;
    assert!(nrmse > 0.0 && nrmse <= 0.005, "free-run NRMSE of θ1 {nrmse}");
    let note = fit.notes.iter().find(|n| n.starts_with("J1 not determined")).expect("a note gives the reason");
    assert!(note.contains("l1 ≤ g/ω²") && note.contains(&format!("{l1_max:.4}")), "{note}");
    // The parameter set to simulate with keeps the given values of what is not determined.
    assert_eq!(fit.parameters.j1, settings.known.j1);
    assert!(fit.parameters.validate().is_ok());
}

#[test]
fn a_consistent_l1_gives_j1_from_the_same_frequency() {
    let log = drop_test();
    let mut settings = IdentifySettings::default();
    settings.known.l1 = 0.08;
    settings.mask.set(ParameterId::L1, false);
    let fit = identify(std::slice::from_ref(&log), &settings, &mut |_| {}).unwrap();
    let w2 = value(&fit, "omega1_sq").unwrap();
    let (m1, g, l1) = (settings.known.m1, settings.known.g, 0.08);
    let j1 = value(&fit, "J1").unwrap();
    // J1 = m1·l1·(g/ω² − l1), to the precision of the fit.
    assert!((j1 - m1 * l1 * (g / w2 - l1)).abs() < 1e-9 * j1.abs().max(1e-3), "J1 = {j1:e}, ω² = {w2}");
    assert!(j1 > 0.0 && value(&fit, "b1").unwrap() > 0.0 && value(&fit, "fc1").unwrap() > 0.0);
    let m = j1 + m1 * l1 * l1;
    let b1_rel = value(&fit, "b1_rel").unwrap();
    assert!((value(&fit, "b1").unwrap() / m - b1_rel).abs() < 1e-9 * b1_rel);
    assert!(fit.quality.nrmse_theta1 <= 0.005, "{:?}", fit.quality);
    assert!(!fit.notes.iter().any(|n| n.starts_with("J1 not determined")), "{:?}", fit.notes);
    // The frequency and relative friction do not depend on the l1 given.
    let other = identify(&[log], &IdentifySettings::default(), &mut |_| {}).unwrap();
    for name in ["omega1_sq", "b1_rel", "fc1_rel"] {
        let (a, b) = (value(&fit, name).unwrap(), value(&other, name).unwrap());
        assert!((a - b).abs() < 1e-6 * a.abs(), "{name}: {a} for l1 = 0.08 m, {b} for 0.1475 m");
    }
}
