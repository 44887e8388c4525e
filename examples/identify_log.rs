//! Identification of a rig log from Rust: synthesize a 10 s log of a rig with
//! friction (multisine torque, ×4 encoders of 500 and 1024 lines, 1 mN·m
//! torque noise), identify I0, J1, l1 and the joint friction from it, and
//! print the estimates against the true values. Given a file name, also writes the
//! figure of the logged angles and the fitted model's free run there (an SVG); it
//! writes nothing else.
//!
//!     cargo run --release --example identify_log
//!     cargo run --release --example identify_log -- figure.svg

#[path = "support/figure.rs"]
mod figure;

use furuta_ident::pipeline::{IdentifySettings, identify};
use furuta_ident::synth::{SynthSettings, synthesize};
use furuta_model::Excitation;
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let figure: Option<PathBuf> = std::env::args_os().nth(1).map(PathBuf::from);
    if let Some(path) = &figure {
        figure::check(path)?;
    }
    // A rig that is not Table I: heavier arm, lighter and shorter pendulum, friction on both joints.
    let truth = furuta_ident::synth::example_rig();
    let log = synthesize(&SynthSettings {
        parameters: truth,
        excitation: Excitation::Multisine { rms: 0.05, f_min: 0.2, f_max: 4.0, count: 20 },
        duration: 10.0,
        seed: 2,
        ..SynthSettings::default()
    })?;
    println!("log: {} samples, {} s", log.t.len(), log.t.last().copied().unwrap_or_default());

    // Start from Table I (no friction) and fit I0, J1, l1, b0, fc0, b1, fc1; L0, m1, g are known.
    let fit =
        identify(std::slice::from_ref(&log), &IdentifySettings::default(), &mut |stage| println!("stage: {stage}"))?;
    println!("status: {}", fit.status.name());
    println!("{:<5} {:>13} {:>13} {:>12}  unit", "name", "true", "identified", "std. error");
    for e in fit.estimates.iter().filter(|e| !e.fixed) {
        let true_value = truth.get(&e.name).map_or("-".to_string(), |v| format!("{v:.6e}"));
        let value = e.value.map_or("-".to_string(), |v| format!("{v:.6e}"));
        let stderr = e.stderr.map_or("-".to_string(), |s| format!("{s:.2e}"));
        println!("{:<5} {:>13} {:>13} {:>12}  {}", e.name, true_value, value, stderr, e.unit);
    }
    println!(
        "free-run NRMSE: θ0 {:.3} %, θ1 {:.3} %",
        100.0 * fit.quality.nrmse_theta0,
        100.0 * fit.quality.nrmse_theta1
    );
    if let (Some(path), Some(x0)) = (figure, fit.initial_states.first()) {
        let run = furuta_ident::quality::free_run(&log, &fit.parameters, *x0)?;
        let logged = |y: &[f64]| -> Vec<(f64, f64)> { log.t.iter().copied().zip(y.iter().copied()).collect() };
        let simulated = |j: usize| -> Vec<(f64, f64)> {
            log.t.iter().zip(&run).map(|(&t, r)| (t, if j == 0 { r.0 } else { r.1 })).collect()
        };
        figure::write_svg(
            &path,
            "Synthetic rig log and the identified model's free run",
            &[
                ("θ0 [rad]", vec![("logged", logged(&log.theta0)), ("identified model", simulated(0))]),
                ("θ1 [rad]", vec![("logged", logged(&log.theta1)), ("identified model", simulated(1))]),
            ],
        )?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
