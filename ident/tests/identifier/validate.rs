//! Validation of given parameters on logs they were not fitted on: parameters fitted on one
//! synthetic log predict another seed's log of the same rig well; wrong parameters do not.

use crate::support::rig;
use furuta_ident::oe::OutputErrorSettings;
use furuta_ident::pipeline::{IdentifySettings, identify};
use furuta_ident::synth::{SynthSettings, synthesize};
use furuta_ident::validate::validate;
use furuta_ident::{FitQuality, RigLog};
use furuta_model::{Excitation, Parameters};

fn log(seed: u64) -> RigLog {
    let excitation = Excitation::Multisine { rms: 0.05, f_min: 0.2, f_max: 4.0, count: 12 };
    let mut l =
        synthesize(&SynthSettings { parameters: rig(), excitation, duration: 4.0, seed, ..SynthSettings::default() })
            .unwrap();
    l.source = format!("seed{seed}.csv");
    l
}

fn worst_prediction(q: &FitQuality) -> f64 {
    q.nrmse_theta0_prediction.max(q.nrmse_theta1_prediction)
}

#[test]
fn fitted_parameters_predict_another_log_and_wrong_ones_do_not() {
    let (train, test) = (log(1), log(7));
    let fit = identify(std::slice::from_ref(&train), &IdentifySettings::default(), &mut |_| {}).unwrap();
    let settings = OutputErrorSettings::default();
    let good = validate(&[test.clone(), train.clone()], &fit.parameters, &settings).unwrap();
    assert_eq!(good.logs.len(), 2);
    assert_eq!(good.logs[0].source, "seed7.csv");
    let held_out = &good.logs[0].quality;
    // As well as the fit itself predicts the log it was fitted on, within a factor 2.
    assert!(
        worst_prediction(held_out) < 2.0 * worst_prediction(&fit.quality).max(1e-4),
        "{held_out:?} vs {:?}",
        fit.quality
    );
    assert!(worst_prediction(held_out) < 0.01, "{held_out:?}");
    assert!(held_out.nrmse_theta0.is_finite() && held_out.nrmse_theta1.is_finite(), "{held_out:?}");
    assert!(held_out.prediction_horizon > 0.0);
    // The overall figure lies between the logs' own.
    let (a, b) = (good.logs[0].quality.nrmse_theta1_prediction, good.logs[1].quality.nrmse_theta1_prediction);
    let all = good.quality.nrmse_theta1_prediction;
    assert!(all >= 0.5 * a.min(b) && all <= 2.0 * a.max(b), "{all} vs {a}, {b}");

    // Wrong inertias and friction reproduce the held-out log clearly worse in free run (the
    // short-horizon prediction, with its estimated disturbance torque, absorbs part of the error).
    let p = fit.parameters;
    let wrong = Parameters { i0: 1.3 * p.i0, j1: 0.7 * p.j1, b0: 3.0 * p.b0, fc1: 3.0 * p.fc1, ..p };
    let bad = validate(&[test], &wrong, &settings).unwrap();
    let free = |q: &FitQuality| q.nrmse_theta0.max(q.nrmse_theta1);
    let (w, g) = (free(&bad.logs[0].quality), free(held_out));
    assert!(g < 0.02 && w > 5.0 * g, "free run: wrong parameters {w}, fitted ones {g}");
    assert!(worst_prediction(&bad.logs[0].quality) > worst_prediction(held_out), "{bad:?}");
}

#[test]
fn validation_refuses_no_logs_and_invalid_parameters() {
    let settings = OutputErrorSettings::default();
    assert!(validate(&[], &rig(), &settings).is_err());
    let bad = Parameters { j1: -1.0, ..rig() };
    let e = validate(&[log(1)], &bad, &settings).unwrap_err();
    assert!(e.to_string().contains("J1"), "{e}");
}
