//! The output-error estimator's noise models: continuity as equality constraints reaches
//! single shooting's optimum, and the disturbance torque is estimated at its true level.

use crate::support::rig;
use furuta_ident::ParameterMask;
use furuta_ident::oe::{OutputErrorSettings, ProcessNoise, fit};
use furuta_ident::synth::{SynthSettings, synthesize};
use furuta_model::{Excitation, Pulse};

#[test]
fn without_process_noise_the_segments_reach_single_shootings_optimum() {
    // The paper's kind of experiment: a pulse from rest, then free motion, no torque noise.
    let log = synthesize(&SynthSettings {
        parameters: rig(),
        excitation: Excitation::Pulse(Pulse { amplitude: 0.17, start: 0.0, duration: 0.2 }),
        duration: 3.0,
        torque_noise: 0.0,
        ..SynthSettings::default()
    })
    .unwrap();
    let mut start = rig();
    start.b1 *= 1.2;
    start.fc1 *= 0.8;
    start.b0 *= 1.1;
    let mask = ParameterMask::default();
    let segments = OutputErrorSettings { process_noise: ProcessNoise::None, ..Default::default() };
    let whole = OutputErrorSettings { horizons: vec![log.duration()], ..segments.clone() };
    let a = fit(std::slice::from_ref(&log), &start, &mask, &segments).unwrap();
    // Single shooting from the same start ends in a local minimum (I0 off by 45 % here); from
    // the segments' result it stays there: the same optimum.
    let b = fit(std::slice::from_ref(&log), &a.parameters, &mask, &whole).unwrap();
    assert_eq!(a.noise.process_torque_std, 0.0);
    for (i, id) in a.free.iter().enumerate() {
        let (va, vb) = (a.parameters[*id], b.parameters[*id]);
        // Equal to a small fraction of the uncertainty: the state noise left on the defects
        // (1e-6 rad per segment) is all that separates them.
        assert!(
            (va - vb).abs() <= 0.1 * a.stderr[i],
            "{id}: {va:e} in segments, {vb:e} in one piece (σ {:e})",
            a.stderr[i]
        );
    }
}

#[test]
fn the_disturbance_torque_is_estimated_at_its_true_level_and_a_given_one_is_kept() {
    for (seed, noise) in [(1, 1e-3), (2, 5e-4)] {
        let log = synthesize(&SynthSettings {
            parameters: rig(),
            excitation: Excitation::Multisine { rms: 0.05, f_min: 0.2, f_max: 4.0, count: 20 },
            duration: 6.0,
            torque_noise: noise,
            seed,
            ..SynthSettings::default()
        })
        .unwrap();
        let mask = ParameterMask::default();
        let auto = fit(std::slice::from_ref(&log), &rig(), &mask, &OutputErrorSettings::default()).unwrap();
        let found = auto.noise.process_torque_std;
        assert!(found > 0.7 * noise && found < 1.4 * noise, "σ_τ {found:e} N·m for a true {noise:e}");
        let given = OutputErrorSettings { process_noise: ProcessNoise::TorqueStd(2e-3), ..Default::default() };
        let kept = fit(std::slice::from_ref(&log), &rig(), &mask, &given).unwrap();
        assert_eq!(kept.noise.process_torque_std, 2e-3);
    }
}
