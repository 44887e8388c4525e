//! `furuta synth`: a synthetic rig log, as a rig with the given parameters would record it.

use crate::cli::SynthArgs;
use anyhow::{Result, bail};
use furuta_ident::synth::{SynthSettings, synthesize};
use furuta_model::{Excitation, Pulse};
use std::process::ExitCode;

/// Runs `furuta synth`.
pub fn run(a: &SynthArgs) -> Result<ExitCode> {
    let mut params = super::load_params(a.params.as_deref())?;
    if let Some(list) = &a.set {
        super::apply_assignments(&mut params, list, "--set")?;
    }
    for (name, v) in [
        ("--amplitude", a.amplitude),
        ("--width", a.width),
        ("--period", a.period),
        ("--f-min", a.f_min),
        ("--f-max", a.f_max),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            bail!("{name} must be a non-negative number, not {v}");
        }
    }
    if matches!(a.excitation.as_str(), "multisine" | "chirp") {
        if !(a.f_max > a.f_min) {
            bail!("--f-max ({} Hz) must be above --f-min ({} Hz)", a.f_max, a.f_min);
        }
        if a.f_max > 0.5 * a.rate {
            bail!(
                "--f-max ({} Hz) is above half the sample rate --rate ({} Hz): the log could not represent it",
                a.f_max,
                a.rate
            );
        }
    }
    if a.arm_locked && a.excitation != "none" && a.excitation != "multisine" {
        bail!("--arm-locked holds the arm, so it takes no torque: leave out --excitation {}", a.excitation);
    }
    let excitation = match a.excitation.as_str() {
        "none" => Excitation::Zero,
        "pulse" => Excitation::Pulse(Pulse { amplitude: a.amplitude, start: 0.0, duration: a.width }),
        "pulse-train" => {
            if !(a.period > 0.0 && a.width <= 0.5 * a.period) {
                bail!("--width ({} s) must be at most half of --period ({} s) for a pulse train", a.width, a.period);
            }
            Excitation::PulseTrain { amplitude: a.amplitude, period: a.period, width: a.width }
        }
        "chirp" => {
            if a.period <= 0.0 {
                bail!("--period (the sweep length) must be > 0 s");
            }
            Excitation::Chirp { amplitude: a.amplitude, f0: a.f_min, f1: a.f_max, duration: a.period }
        }
        _ => Excitation::Multisine { rms: a.amplitude, f_min: a.f_min, f_max: a.f_max, count: 20 },
    };
    let settings = SynthSettings {
        parameters: params,
        excitation,
        duration: a.duration,
        sample_rate: a.rate,
        cpr0: (a.lines0 > 0).then_some(a.lines0),
        cpr1: (a.lines1 > 0).then_some(a.lines1),
        torque_noise: a.torque_noise,
        seed: a.seed,
        initial_state: [0.0, 0.0, a.theta1, 0.0],
        arm_locked: a.arm_locked,
    };
    let log = synthesize(&settings)?;
    crate::output::write_or_stdout(a.output.as_deref(), log.to_csv_string().as_bytes())?;
    Ok(ExitCode::SUCCESS)
}
