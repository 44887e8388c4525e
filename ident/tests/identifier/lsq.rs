//! Stages 1 (least squares) and 2 (consistent least squares) on seeded synthetic
//! 10 s, 1 kHz logs of a rig with parameters other than Table I, ×4-decoded
//! 500/1024 CPR encoders and 1 mN·m torque noise; and a log without excitation.

use furuta_ident::consistent::{self, ConsistentSettings};
use furuta_ident::lsq::{self, LsqSettings};
use furuta_ident::regressor::{Regression, RegressionSettings};
use furuta_ident::synth::{SynthSettings, synthesize};
use furuta_ident::{FitStatus, ParameterMask};
use furuta_model::{Excitation, Parameters};

// A rig unlike Table I: heavier arm, shorter and lighter pendulum, with friction.
use crate::support::rig;

fn log(excitation: Excitation, seed: u64) -> furuta_ident::RigLog {
    let log = synthesize(&SynthSettings { parameters: rig(), excitation, seed, ..SynthSettings::default() }).unwrap();
    // Realistic speeds: the arm below 30 rad/s, the pendulum below 25 rad/s.
    let speed = |x: &[f64]| x.windows(2).map(|w| ((w[1] - w[0]) / log.dt).abs()).fold(0.0, f64::max);
    assert!(speed(&log.theta0) < 30.0 && speed(&log.theta1) < 25.0);
    log
}

fn rel_err(p: &Parameters, name: &str) -> f64 {
    let t = rig().get(name).unwrap();
    (p.get(name).unwrap() - t) / t
}

/// Stages 1 and 2 on one log; returns the relative errors of (I0, J1, l1) for both stages.
fn stages(log: &furuta_ident::RigLog) -> ([f64; 3], [f64; 3]) {
    let reg = Regression::from_logs(std::slice::from_ref(log), rig().eps, &RegressionSettings::default()).unwrap();
    // As the pipeline solves it: the optional terms' columns (k0, tau_bias) held at 0.
    let (fixed, _) = lsq::fixed_base_parameters(&ParameterMask::default(), &rig());
    let ls = lsq::solve_with(&reg, &fixed, &LsqSettings::default()).unwrap();
    assert_eq!(ls.rank, 9, "all nine base parameters are excited: {:?}", ls.unexcited);
    assert_eq!(ls.status(&ParameterMask::default()), FitStatus::Converged);
    let p1 = ls.physical(&rig()).parameters;
    let c = consistent::solve(&reg, &ls, &rig(), &ParameterMask::default(), &ConsistentSettings::default()).unwrap();
    assert_eq!(c.status, FitStatus::Converged, "{:?}", c.notes);
    assert_eq!(c.solver_status, "Solved");
    c.parameters.validate().unwrap();
    let p2 = c.parameters;
    let e = |p: &Parameters| ["I0", "J1", "l1"].map(|n| rel_err(p, n));
    (e(&p1), e(&p2))
}

#[test]
fn multisine_log_gives_inertias_within_one_percent() {
    let exc = Excitation::Multisine { rms: 0.03, f_min: 0.2, f_max: 4.0, count: 12 };
    for seed in [3, 4] {
        let (e1, e2) = stages(&log(exc.clone(), seed));
        println!("multisine seed {seed}: LS I0 J1 l1 {e1:+.4?}, CLS {e2:+.4?}");
        for e in e1.iter().chain(&e2) {
            assert!(e.abs() < 0.01, "seed {seed}: LS {e1:?} CLS {e2:?}");
        }
    }
}

#[test]
fn pulse_train_log_gives_inertias_within_a_few_percent() {
    let exc = Excitation::PulseTrain { amplitude: 0.06, period: 2.0, width: 0.15 };
    let (e1, e2) = stages(&log(exc, 5));
    println!("pulse train: LS I0 J1 l1 {e1:+.4?}, CLS {e2:+.4?}");
    for e in e1.iter().chain(&e2) {
        assert!(e.abs() < 0.04, "LS {e1:?} CLS {e2:?}");
    }
}

#[test]
fn arm_friction_is_close_on_a_multisine_log() {
    let reg = Regression::from_logs(
        &[log(Excitation::Multisine { rms: 0.03, f_min: 0.2, f_max: 4.0, count: 12 }, 3)],
        rig().eps,
        &RegressionSettings::default(),
    )
    .unwrap();
    let ls = lsq::solve(&reg, &LsqSettings::default()).unwrap();
    let c = consistent::solve(&reg, &ls, &rig(), &ParameterMask::default(), &ConsistentSettings::default()).unwrap();
    let (b0, fc0) = (rel_err(&c.parameters, "b0"), rel_err(&c.parameters, "fc0"));
    println!(
        "multisine: CLS b0 {b0:+.4}, fc0 {fc0:+.4}, b1 {:+.3}, fc1 {:+.3}",
        rel_err(&c.parameters, "b1"),
        rel_err(&c.parameters, "fc1")
    );
    assert!(b0.abs() < 0.1 && fc0.abs() < 0.1, "b0 {b0}, fc0 {fc0}");
}

#[test]
fn log_without_excitation_is_not_identifiable_and_names_the_parameters() {
    // τ ≡ 0 and no torque noise: the rig hangs at rest for 10 s.
    let log = synthesize(&SynthSettings { parameters: rig(), torque_noise: 0.0, ..SynthSettings::default() }).unwrap();
    let reg = Regression::from_logs(&[log], rig().eps, &RegressionSettings::default()).unwrap();
    let ls = lsq::solve(&reg, &LsqSettings::default()).unwrap();
    let mask = ParameterMask::default();
    let FitStatus::NotIdentifiable { parameters, reason } = ls.status(&mask) else {
        panic!("expected not identifiable, got {:?}", ls.status(&mask))
    };
    for name in ["I0", "J1", "l1", "b0", "fc0", "b1", "fc1"] {
        assert!(parameters.iter().any(|p| p == name), "{name} not named in {parameters:?}");
    }
    assert!(reason.contains("torque"), "{reason}");
    for fit in [ls.to_fit(&rig(), &mask), {
        let c = consistent::solve(&reg, &ls, &rig(), &mask, &ConsistentSettings::default()).unwrap();
        c.to_fit()
    }] {
        assert!(matches!(fit.status, FitStatus::NotIdentifiable { .. }));
        for e in fit.estimates.iter().filter(|e| !e.fixed) {
            assert!(e.value.is_none() && e.stderr.is_none(), "{} must carry no number", e.name);
        }
        let table = furuta_ident::report::table(&fit);
        assert!(table.contains("not identified") && table.contains("not identifiable"), "{table}");
        let json = furuta_ident::report::json(&fit);
        assert!(!json.contains("NaN"));
    }
}

/// Stage 1's plausibility check of `log` with the given parameters of the rig.
fn plausibility(log: &furuta_ident::RigLog) -> Option<lsq::Implausible> {
    let reg = Regression::from_logs(std::slice::from_ref(log), rig().eps, &RegressionSettings::default()).unwrap();
    lsq::solve(&reg, &LsqSettings::default()).unwrap().plausibility(&rig())
}

#[test]
fn the_signs_of_the_base_parameters_name_each_slip_and_a_log_read_right_passes() {
    let clean = log(Excitation::Multisine { rms: 0.05, f_min: 0.2, f_max: 4.0, count: 12 }, 3);
    for seed in [1, 2, 3] {
        let good = log(Excitation::Multisine { rms: 0.05, f_min: 0.2, f_max: 4.0, count: 12 }, seed);
        assert_eq!(plausibility(&good), None, "seed {seed}");
    }
    let pi = std::f64::consts::PI;
    type Slip = (&'static str, fn(&mut furuta_ident::RigLog));
    let slips: [Slip; 4] = [
        ("--theta1-zero-hanging", |l| l.theta1.iter_mut().for_each(|v| *v -= std::f64::consts::PI)),
        ("--reverse-theta1", |l| l.theta1.iter_mut().for_each(|v| *v = -*v)),
        ("--reverse-theta0", |l| l.theta0.iter_mut().for_each(|v| *v = -*v)),
        ("--tau-scale -1", |l| l.tau.iter_mut().for_each(|v| *v = -*v)),
    ];
    for (option, damage) in slips {
        let mut bad = clean.clone();
        damage(&mut bad);
        let found = plausibility(&bad).unwrap_or_else(|| panic!("{option}: passed"));
        assert!(!found.rate_may_explain, "{option}");
        assert_eq!(found.causes.len(), 1, "{option}: {:?}", found.causes);
        assert!(found.causes[0].contains(option), "{option}: {:?}", found.causes);
    }
    // Two slips at once: θ1 from hanging and reversed.
    let mut both = clean.clone();
    both.theta1.iter_mut().for_each(|v| *v = pi - *v);
    let found = plausibility(&both).unwrap();
    assert!(
        found.causes.iter().any(|c| c.contains("--theta1-zero-hanging") && c.contains("--reverse-theta1")),
        "{found:?}"
    );
}
