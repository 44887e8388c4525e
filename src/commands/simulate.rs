//! `furuta simulate`: the paper's open-loop experiment (or another pulse) as CSV.

use crate::cli::SimulateArgs;
use crate::output::write_or_stdout;
use anyhow::{Result, bail};
use furuta_model::{Excitation, Pulse, Tolerances, simulate};
use std::process::ExitCode;

/// Runs `furuta simulate`.
pub fn run(a: &SimulateArgs) -> Result<ExitCode> {
    let p = super::load_params(a.params.as_deref())?;
    for (name, v) in [("--amplitude", a.amplitude), ("--duration", a.duration)] {
        if !v.is_finite() {
            bail!("{name} must be a finite number, not {v}");
        }
    }
    if a.duration < 0.0 {
        bail!("--duration must be >= 0 s, not {}", a.duration);
    }
    if !(a.step.is_finite() && a.step > 0.0) {
        bail!("--step must be a positive number of seconds, not {}", a.step);
    }
    if !(a.stop.is_finite() && a.stop >= 0.0) {
        bail!("--stop must be a time >= 0 s, not {}", a.stop);
    }
    if a.stop / a.step >= furuta_model::MAX_SAMPLES as f64 {
        bail!(
            "--stop {:e} s with --step {:e} s would be {:.3e} rows; one run writes at most {} (raise --step)",
            a.stop,
            a.step,
            a.stop / a.step,
            furuta_model::MAX_SAMPLES
        );
    }
    let tol = Tolerances::uniform(a.tolerance).map_err(|e| anyhow::anyhow!("--tolerance: {e}"))?;
    let input = Excitation::Pulse(Pulse { amplitude: a.amplitude, start: 0.0, duration: a.duration });
    let x0 = [a.theta0, a.omega0, a.theta1, a.omega1];
    let tr = simulate(&p, x0, &input, a.stop, a.step, tol).map_err(|e| anyhow::anyhow!("{e}"))?;
    let csv = super::trajectory_csv(&tr);
    write_or_stdout(a.output.as_deref(), csv.as_bytes())?;
    Ok(ExitCode::SUCCESS)
}
