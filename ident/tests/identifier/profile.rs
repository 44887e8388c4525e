//! The profile likelihood (`furuta_ident::profile`) on synthetic logs of a known rig: with
//! independent measurement noise (where the reported standard error is the classical one) the
//! 95 % interval of a well-determined parameter brackets the truth and is the estimate ± 1.96
//! standard errors; a friction coefficient whose truth is 0 has an interval open below.

use crate::support::{noise, rig};
use furuta_ident::pipeline::{IdentifySettings, identify};
use furuta_ident::profile::{self, CHI2_1_95, Profile, ProfileSettings};
use furuta_ident::synth::{SynthSettings, synthesize};
use furuta_ident::{Fit, RigLog};
use furuta_model::{Excitation, ParameterId, Parameters};

/// A 4 s, 1 kHz multisine log of `parameters` with exact angles plus independent uniform noise of
/// standard deviation `sigma` [rad] on each angle, and no torque noise: residuals that are
/// independent, so the reported standard error is the classical σ²(JᵀJ)⁻¹ one.
fn white_noise_log(parameters: Parameters, sigma: f64, seed: u64) -> RigLog {
    let excitation = Excitation::Multisine { rms: 0.05, f_min: 0.2, f_max: 4.0, count: 12 };
    let mut log = synthesize(&SynthSettings {
        parameters,
        excitation,
        duration: 4.0,
        cpr0: None,
        cpr1: None,
        torque_noise: 0.0,
        seed,
        ..SynthSettings::default()
    })
    .unwrap();
    // Uniform on [-1, 1) has variance 1/3.
    let a = sigma * 3f64.sqrt();
    for (k, v) in log.theta0.iter_mut().enumerate() {
        *v += a * noise(seed, 2 * k);
    }
    for (k, v) in log.theta1.iter_mut().enumerate() {
        *v += a * noise(seed, 2 * k + 1);
    }
    log
}

/// Identifies `log` with the default settings and profiles `ids`.
fn fit_and_profile(log: &RigLog, ids: &[ParameterId]) -> (Fit, Vec<Profile>) {
    let settings = IdentifySettings::default();
    let names: Vec<&str> = ids.iter().map(|id| id.name()).collect();
    let checked = profile::check(&names, &settings, std::slice::from_ref(log)).unwrap();
    assert_eq!(checked, ids);
    let fit = identify(std::slice::from_ref(log), &settings, &mut |_| {}).unwrap();
    let profiles =
        profile::profile(std::slice::from_ref(log), &settings, &fit, &checked, &ProfileSettings::default()).unwrap();
    (fit, profiles)
}

fn stderr(fit: &Fit, id: ParameterId) -> f64 {
    fit.estimates.iter().find(|e| e.name == id.name()).and_then(|e| e.stderr).unwrap()
}

#[test]
fn the_interval_of_a_well_determined_parameter_brackets_the_truth_and_is_1_96_standard_errors() {
    let truth = rig();
    let log = white_noise_log(truth, 1e-3, 7);
    let ids = [ParameterId::J1, ParameterId::B0];
    let (fit, profiles) = fit_and_profile(&log, &ids);
    for (p, id) in profiles.iter().zip(ids) {
        assert_eq!(p.parameter, id);
        let [Some(lo), Some(hi)] = p.interval95 else { panic!("{id}: an open end: {p:?}") };
        let se = stderr(&fit, id);
        let (v, t) = (p.estimate, truth[id]);
        assert!(lo < t && t < hi, "{id}: the interval [{lo:e}, {hi:e}] misses the truth {t:e}");
        assert!(lo < v && v < hi, "{id}: the interval [{lo:e}, {hi:e}] misses the estimate {v:e}");
        // Quadratic regime: each end is 1.96 σ from the estimate, to within 5 %.
        let z = CHI2_1_95.sqrt();
        for (end, half) in [("lower", v - lo), ("upper", hi - v)] {
            let ratio = half / (z * se);
            eprintln!(
                "{id}: {end} half-width {half:e} = {ratio:.4} × 1.96 σ (σ = {se:e}); truth {t:e}, estimate {v:e}"
            );
            assert!((0.95..1.05).contains(&ratio), "{id}: {end} half-width {half:e} is {ratio:.3} × 1.96 σ = {se:e}");
        }
        // The statistic is 0 at the estimate, the threshold at the ends, and rises away from the estimate.
        assert!(p.points.iter().any(|q| q.value == v && q.lr == 0.0), "{id}: {:?}", p.points);
        assert!(p.points.len() >= 10, "{id}: {} points", p.points.len());
        for w in p.points.windows(2) {
            let rising = if w[0].value >= v { w[1].lr >= w[0].lr - 1e-3 } else { w[1].lr <= w[0].lr + 1e-3 };
            assert!(rising, "{id}: the profile is not unimodal: {w:?}");
        }
        assert!(p.points.first().unwrap().lr > CHI2_1_95 && p.points.last().unwrap().lr > CHI2_1_95, "{id}");
        assert!(p.variance_factor >= 1.0 && p.variance_factor < 2.0, "{id}: s² = {}", p.variance_factor);
    }
}

#[test]
fn a_friction_whose_truth_is_0_has_an_interval_open_below() {
    let truth = Parameters { fc1: 0.0, ..rig() };
    let log = white_noise_log(truth, 1e-3, 3);
    let (fit, profiles) = fit_and_profile(&log, &[ParameterId::Fc1]);
    let p = &profiles[0];
    let [lower, Some(upper)] = p.interval95 else { panic!("the upper end is open: {p:?}") };
    assert_eq!(lower, None, "{p:?}");
    assert!(upper > 0.0 && upper > p.estimate, "{p:?}");
    assert!(p.notes.iter().any(|n| n.contains("from below") || n.contains("open below")), "{:?}", p.notes);
    // Nothing was tried below the bound, and the bound itself was.
    assert!(p.points.iter().all(|q| q.value >= 0.0), "{:?}", p.points);
    assert!(p.points.iter().any(|q| q.value == 0.0), "{:?}", p.points);
    let json: serde_json::Value = serde_json::from_str(&furuta_ident::report::json(&Fit { profiles, ..fit })).unwrap();
    let interval = &json["parameters"]["fc1"]["interval95"];
    assert!(interval[0].is_null() && interval[1].as_f64() == Some(upper), "{interval}");
    assert!(json["parameters"]["J1"].get("interval95").is_none(), "a parameter not profiled has no interval95");
}

#[test]
fn parameters_that_cannot_be_profiled_are_refused_before_the_fit() {
    let log = white_noise_log(rig(), 1e-3, 1);
    let logs = std::slice::from_ref(&log);
    let settings = IdentifySettings::default();
    let refused =
        |names: &[&str], settings: &IdentifySettings| profile::check(names, settings, logs).unwrap_err().to_string();
    let e = refused(&["fc1", "J2"], &settings);
    assert!(e.contains("J2") && e.contains("unknown"), "{e}");
    let e = refused(&["m1"], &settings);
    assert!(e.contains("m1") && e.contains("not fitted"), "{e}");
    let ls = IdentifySettings { method: furuta_ident::Method::LeastSquares, ..IdentifySettings::default() };
    let e = refused(&["b1"], &ls);
    assert!(e.contains("b1") && e.contains("--method ls"), "{e}");
    let locked = RigLog { arm_locked: true, ..log.clone() };
    let e = profile::check(&["I0"], &settings, std::slice::from_ref(&locked)).unwrap_err().to_string();
    assert!(e.contains("I0") && e.contains("arm-locked"), "{e}");
    assert!(refused(&[], &settings).contains("no parameter"));
    assert_eq!(profile::check(&["b1", "b1"], &settings, logs).unwrap(), [ParameterId::B1]);
}
