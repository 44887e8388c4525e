//! `furuta simulate`: the paper's open-loop experiment (or another pulse) as CSV.

use crate::cli::SimulateArgs;
use crate::output::write_or_stdout;
use anyhow::{Result, bail};
use furuta_model::{Excitation, Pulse, Tolerances, simulate};
use std::fmt::Write;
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
    let tol = Tolerances::uniform(a.tolerance).map_err(|e| anyhow::anyhow!("--tolerance: {e}"))?;
    let input = Excitation::Pulse(Pulse { amplitude: a.amplitude, start: 0.0, duration: a.duration });
    let x0 = [a.theta0, a.omega0, a.theta1, a.omega1];
    let tr = simulate(&p, x0, &input, a.stop, a.step, tol).map_err(|e| anyhow::anyhow!("{e}"))?;
    let mut csv = String::from("t,tau,theta0,omega0,theta1,omega1\n");
    for ((t, tau), x) in tr.t.iter().zip(&tr.tau).zip(&tr.x) {
        let _ = writeln!(csv, "{t},{tau},{},{},{},{}", x[0], x[1], x[2], x[3]);
    }
    write_or_stdout(a.output.as_deref(), csv.as_bytes())?;
    Ok(ExitCode::SUCCESS)
}
