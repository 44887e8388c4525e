//! Experiment design: the input signal that identifies a rig's chosen parameters best
//! within the rig's limits.
//!
//! # Criterion
//! At a design point (the rig's parameters, its encoders and its torque noise) the
//! Cramér–Rao bound of the free parameters ([`crate::crb`]) for a candidate signal is the
//! covariance C an efficient estimator reaches on a log driven by it. The other free
//! parameters and the log's initial state are nuisance: the criterion is computed from the
//! targets' block C_TT of the whole inverse information, so it is the information on the
//! targets that is left once the nuisance parameters are estimated too:
//!
//! - D-optimal ([`Criterion::D`]): log det of C_TT in relative units, C_ij/(θ_i θ_j) (a
//!   parameter at 0 in its own unit), the log volume of the targets' confidence ellipsoid;
//! - A-optimal ([`Criterion::A`]): Σ C_ii/θ_i², the sum of the targets' relative variances.
//!
//! # Signal
//! A multisine Σ a_k sin(2π f_k t + φ_k) over `count` frequencies evenly spaced in a band
//! (those of [`Excitation::Multisine`](furuta_model::Excitation::Multisine)), its amplitudes a_k and phases φ_k free, or
//! ([`SignalKind::Steps`]) the same sum sampled at the start of each hold period and held
//! there: a piecewise-constant signal at that period. The signal's overall scale is not a
//! free parameter: each candidate shape is scaled to the largest amplitude within the
//! limits.
//!
//! # Limits
//! The limits hold on the simulated response (the noise-free simulation of the design
//! point, from rest hanging): peak input ≤ `max_input`, |θ̇0| ≤ `max_arm_speed`, θ0 in
//! `arm_range`, and with `keep_hanging` the pendulum short of the upright (|θ1 − π| < π).
//! The response limits are met with the margin [`LIMIT_MARGIN`], so that the unlogged torque
//! noise of a real or synthetic log does not carry the response over them. A candidate is
//! simulated at the peak input allowed, then scaled down (and back up, bisecting) until the
//! response keeps the limits.
//!
//! # Optimiser
//! A seeded (1+1) evolution strategy on the log-amplitudes and phases (Rechenberg's 1/5
//! success rule for its step), from the best of the Schroeder-phased flat multisine of the
//! band and one probe per frequency (most of the power on it), so the design is never worse
//! than the flat multisine at the limits. Each evaluation is one to a few simulations and
//! one Cramér–Rao bound, so it is derivative-free on a modest number (2·count) of signal
//! parameters.
//!
//! # Drive rigs
//! For a rig with a current or voltage drive ([`DesignPoint::drive`]) the signal is the drive's
//! command (current command [A] or voltage [V]) and `max_input` limits it; the torque on the
//! arm is the drive's at the command and the arm rate, plus the unlogged torque noise. The bound
//! is that of the drive log (`crate::crb::bound_with_drive`), with the drive parameters
//! `furuta identify` fits on a log without a current column ([`crate::drive_fit::default_free`])
//! as nuisance.
//!
//! # Comparisons
//! The design is reported beside three signals of the same log length at the same design point:
//! the band's flat multisine at the designed signal's RMS (shapes compared at equal power; where
//! the limits bind, its response may break them, and the report says which), the same flat
//! multisine at the largest RMS whose response keeps the limits (what the rig can play without a
//! design), and the paper's pulse.

mod evaluate;
mod limits;
mod report;
mod search;
mod settings;
mod signals;

pub use evaluate::{Prediction, RESPONSE_TOLERANCE};
pub use limits::{HELD_SPEED, LIMIT_MARGIN, Limits, Reached, input_limit_option, input_unit};
pub use report::{json, table};
pub use search::{Design, design};
pub use settings::{
    Criterion, DEFAULT_FREE, DesignPoint, DesignSettings, SignalKind, drive_parameter_ids, point_from_fit,
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::IdentError;
    use crate::synth::{SynthSettings, example_rig, synthesize_with_truth};
    use ParameterId::*;
    use core::f64::consts::PI;
    use furuta_model::{DriveKind, Excitation, ParameterId, Parameters};

    fn settings(duration: f64, limits: Limits) -> DesignSettings {
        let point = DesignPoint::torque_rig(example_rig());
        DesignSettings { evaluations: 12, ..DesignSettings::new(point, duration, 1000.0, limits) }
    }

    const LIMITS: Limits = Limits { max_input: 0.1, max_arm_speed: 20.0, arm_range: [-3.0, 3.0], keep_hanging: true };

    #[test]
    fn the_design_keeps_the_limits_in_the_synthetic_rigs_own_simulation_and_beats_its_start() {
        let s = settings(4.0, Limits { arm_range: [-0.5, 1.0], ..LIMITS });
        let d = design(&s).unwrap();
        // The synthetic rig's own integrator (tolerance 1e-11), without noise: the limits hold.
        let exact =
            SynthSettings { cpr0: None, cpr1: None, torque_noise: 0.0, ..s.synth(d.designed.excitation.clone(), 1) };
        let (log, truth) = synthesize_with_truth(&exact).unwrap();
        assert_eq!(log.tau, d.u);
        let r = Reached::of(&truth.x, &log.tau[..log.tau.len() - 1], HELD_SPEED * s.point.parameters.eps);
        assert!(
            r.violations(&s.limits, DriveKind::Torque).is_empty(),
            "{:?}",
            r.violations(&s.limits, DriveKind::Torque)
        );
        assert!(r.arm[0] >= -0.5 * LIMIT_MARGIN - 1e-3 && r.arm[1] <= LIMIT_MARGIN + 1e-3, "{:?}", r.arm);
        assert!(r.peak_input <= 0.1);
        // The criterion, recomputed from the reported bound: log det of the targets' relative covariance.
        let std = d.designed.std.clone().unwrap();
        let b1 = s.free.iter().position(|&id| id == B1).unwrap();
        let fc1 = s.free.iter().position(|&id| id == Fc1).unwrap();
        let bound =
            crate::crb::bound_from_truth(&[(&s.synth(d.designed.excitation.clone(), 1), &truth)], &s.free).unwrap();
        let c = &bound.covariance;
        let (p1, p2) = (s.point.parameters.b1, s.point.parameters.fc1);
        let det = c[(b1, b1)] * c[(fc1, fc1)] / (p1 * p1 * p2 * p2) - (c[(b1, fc1)] / (p1 * p2)).powi(2);
        assert!((det.ln() - d.designed.criterion.unwrap()).abs() < 1e-3, "{} vs {:?}", det.ln(), d.designed.criterion);
        assert!((bound.std[b1] / std[b1] - 1.0).abs() < 1e-3);
        // No worse than the flat multisine it starts from, scaled to the limits (the first evaluation).
        let mut flat = s.clone();
        flat.evaluations = 1;
        let start = design(&flat).unwrap();
        assert!(d.designed.criterion.unwrap() <= start.designed.criterion.unwrap());
        assert_eq!(d.sines.len(), s.count);
    }

    #[test]
    fn the_flat_multisine_at_the_limits_keeps_them_as_the_synthetic_rig_plays_it_and_uses_them() {
        let limits = Limits { arm_range: [-0.5, 1.0], keep_hanging: false, ..LIMITS };
        let s = DesignSettings { evaluations: 2, ..settings(4.0, limits) };
        let d = design(&s).unwrap();
        let l = d.limited_multisine.clone().unwrap();
        let Excitation::Multisine { rms, f_min, f_max, count } = l.excitation else { panic!("{:?}", l.excitation) };
        assert_eq!((f_min, f_max, count), (s.f_min, s.f_max, s.count));
        // `furuta synth --excitation multisine --amplitude RMS` without noise: the same response,
        // within the limits.
        let exact = SynthSettings { cpr0: None, cpr1: None, torque_noise: 0.0, ..s.synth(l.excitation.clone(), 1) };
        let (log, truth) = synthesize_with_truth(&exact).unwrap();
        let r = Reached::of(&truth.x, &log.tau[..log.tau.len() - 1], HELD_SPEED * s.point.parameters.eps);
        assert!(r.violations(&limits, DriveKind::Torque).is_empty(), "{:?}", r.violations(&limits, DriveKind::Torque));
        assert!((r.rms_input - l.reached.rms_input).abs() < 1e-12 && (r.arm[1] - l.reached.arm[1]).abs() < 1e-6);
        // At the limits: its tightest response limit used to within 2 % of the margin, or the
        // peak torque at its limit.
        let used = 1.0 / l.reached.room(&limits, LIMIT_MARGIN);
        assert!(
            used > 0.98 || l.reached.peak_input > 0.99 * limits.max_input,
            "uses {used} of the margin, {rms} N·m RMS"
        );
        assert!(l.std.is_ok() && l.criterion.is_some());
        // The report shows it beside the others, and the JSON under its key.
        assert!(table(&d).contains("flat at limits"));
        let v: serde_json::Value = serde_json::from_str(&json(&d)).unwrap();
        assert_eq!(v["signals"]["limited_multisine"]["reached"]["rms_input"].as_f64(), Some(l.reached.rms_input));
    }

    #[test]
    fn reached_and_violations_follow_the_states() {
        let x = [[0.0, 1.0, PI, 0.0], [-0.4, -21.0, PI + 3.2, 0.0], [2.0, 0.0, PI, 0.0]];
        let r = Reached::of(&x, &[0.05, -0.2], 0.5);
        assert!((r.held - 1.0 / 3.0).abs() < 1e-12, "{}", r.held);
        assert_eq!((r.peak_input, r.peak_arm_speed, r.arm), (0.2, 21.0, [-0.4, 2.0]));
        assert!(r.over_the_top && (r.peak_swing - 3.2).abs() < 1e-12);
        let v = r.violations(&Limits { arm_range: [-0.3, 3.0], ..LIMITS }, DriveKind::Torque);
        assert_eq!(v.len(), 4, "{v:?}");
        assert!(Reached::of(&x[..1], &[0.0], 0.5).violations(&LIMITS, DriveKind::Torque).is_empty());
    }

    #[test]
    fn bad_settings_are_named_as_their_options() {
        let name = |s: DesignSettings| match design(&s) {
            Err(IdentError::InvalidOption { name, .. }) => name,
            other => panic!("{other:?}"),
        };
        let s = settings(2.0, LIMITS);
        assert_eq!(name(DesignSettings { limits: Limits { max_input: 0.0, ..LIMITS }, ..s.clone() }), "max-torque");
        assert_eq!(
            name(DesignSettings { limits: Limits { arm_range: [0.0, 1.0], ..LIMITS }, ..s.clone() }),
            "arm-range"
        );
        assert_eq!(name(DesignSettings { duration: -1.0, ..s.clone() }), "duration");
        assert_eq!(name(DesignSettings { f_max: 0.1, ..s.clone() }), "f-max");
        assert_eq!(name(DesignSettings { signal: SignalKind::Steps { hold: 1e-4 }, ..s.clone() }), "hold");
        assert_eq!(name(DesignSettings { targets: vec![B1, B1], ..s.clone() }), "target");
        assert_eq!(name(DesignSettings { max_held: Some(1.5), ..s.clone() }), "max-held");
        let mut zero = s.clone();
        zero.point.parameters.b1 = 0.0;
        zero.criterion = Criterion::A;
        assert_eq!(name(zero), "target");
    }

    #[test]
    fn a_fits_json_gives_the_design_point() {
        let fallback = DesignPoint {
            parameters: Parameters::default(),
            lines0: 500,
            lines1: 1024,
            torque_noise: 1e-3,
            drive: furuta_model::Drive::TORQUE,
        };
        // The encoders are the fit's record of them, never the residuals' quantisation.
        let text = r#"{"parameters": {"b1": {"value": 3e-5}, "I0": {"value": null}},
            "noise": {"process_torque_std": 2e-4, "theta0": 0.5, "theta1": 0.5},
            "encoders": {"lines0": 1000, "lines1": 2048, "source0": "log", "source1": "parameter file"}}"#;
        let (p, notes) = point_from_fit(text, &fallback).unwrap();
        assert_eq!((p.parameters.b1, p.parameters.i0), (3e-5, furuta_model::table1().i0));
        assert_eq!((p.lines0, p.lines1, p.torque_noise), (1000, 2048, 2e-4));
        assert!(notes[0].contains("design point from the fit"), "{notes:?}");
        assert!(notes[1].contains("2048 lines (from the parameter file)"), "{notes:?}");
        let (p, notes) = point_from_fit(r#"{"parameters": {}, "noise": null}"#, &fallback).unwrap();
        assert_eq!(p, fallback);
        assert!(notes[0].contains("no noise estimates"));
        assert!(notes[1].contains("assumed: the fit records no encoder"), "{notes:?}");
        let bad = r#"{"parameters": {}, "encoders": {"lines0": 0}}"#;
        assert!(point_from_fit(bad, &fallback).unwrap_err().to_string().contains("encoders.lines0"));
        assert!(point_from_fit("[1]", &fallback).is_err());
        assert!(point_from_fit(r#"{"parameters": {"zz": {"value": 1}}}"#, &fallback).is_err());
    }

    #[test]
    fn the_standard_errors_are_honest_on_a_log_whose_arm_starts_held_by_its_friction() {
        // The output-error stage's standard errors on a designed log (a test of the design's module,
        // which is above the output-error stage and the pipeline).
        // A multisine faded in over the first second, as `furuta design` writes its signals: the
        // arm starts held by its Coulomb friction (|θ̇0| < ε), where a segment's transition
        // contracts θ̇0 by e⁻¹⁵. Its defects' covariances once came out indefinite, the state
        // noise alone stood in for them, and those defects made the variance factor 3e3–6e4 on
        // these logs: b1 reported 335 % against an RMS error of 3.5 %. Now the ratio RMS error /
        // RMS reported is 1.45 (b1) and 1.56 (fc1) over these 4 seeds.
        use crate::pipeline::{IdentifySettings, identify};
        let truth = crate::synth::example_rig();
        let duration = 20.0;
        let point = DesignPoint::torque_rig(truth);
        let limits = Limits { max_input: 0.1, max_arm_speed: 20.0, arm_range: [-3.0, 3.0], keep_hanging: false };
        let mut s = DesignSettings::new(point, duration, 1000.0, limits);
        // One evaluation: the band's flat multisine, faded in and scaled to the limits.
        s.evaluations = 1;
        let d = design(&s).unwrap();
        let excitation = d.designed.excitation.clone();
        let targets = [ParameterId::B1, ParameterId::Fc1];
        let (mut errors, mut reported) = ([0.0; 2], [0.0; 2]);
        let seeds = 4;
        for seed in 1..=seeds {
            let log = crate::synth::synthesize(&s.synth(excitation.clone(), seed)).unwrap();
            let fit = identify(&[log], &IdentifySettings::default(), &mut |_| {}).unwrap();
            for (j, id) in targets.iter().enumerate() {
                let e = fit.estimates.iter().find(|e| e.name == id.name()).unwrap();
                errors[j] += ((e.value.unwrap() - truth[*id]) / truth[*id]).powi(2);
                reported[j] += (e.stderr.unwrap() / truth[*id]).powi(2);
            }
        }
        for (j, id) in targets.iter().enumerate() {
            let ratio = (errors[j] / reported[j]).sqrt();
            // Over 4 seeds the ratio of an honest standard error is within 0.35–1.7 (95 %).
            assert!(
                (1.0 / 3.0..=3.0).contains(&ratio),
                "{id}: RMS error {:.3} %, RMS reported {:.3} %",
                100.0 * (errors[j] / seeds as f64).sqrt(),
                100.0 * (reported[j] / seeds as f64).sqrt()
            );
        }
    }
}
