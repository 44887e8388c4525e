//! `furuta simulate`: the paper's open-loop experiment (or another pulse) as CSV, or the
//! torque of a rig log replayed on the log's time grid. A parameter file with a drive makes
//! the pulse the drive's command (a current command [A] or a voltage [V]).

use crate::cli::SimulateArgs;
use crate::output::write_or_stdout;
use anyhow::{Context, Result, bail};
use furuta_model::{
    DormandPrince, DriveKind, Excitation, Parameters, Pulse, Tolerances, Trajectory, advance, simulate_with_drive,
};
use std::path::Path;
use std::process::ExitCode;

/// Runs `furuta simulate`.
pub fn run(a: &SimulateArgs) -> Result<ExitCode> {
    let file = super::load_parameter_file(a.params.as_deref())?;
    let (p, drive) = (file.parameters, file.drive);
    for (name, v) in [("--theta0", a.theta0), ("--theta1", a.theta1)] {
        if let Some(v) = v.filter(|v| !v.is_finite()) {
            bail!("{name} must be a finite number, not {v}");
        }
    }
    if let Some(log) = &a.input {
        if drive.kind != DriveKind::Torque {
            bail!(
                "--input replays the torque column of a log, but {} sets `drive = \"{}\"`: replaying a drive's \
                 command is not supported yet (simulate a pulse of it with --amplitude, or use a torque-drive file)",
                a.params.as_deref().map_or_else(String::new, |p| p.display().to_string()),
                drive.kind
            );
        }
        return replay(a, &p, log);
    }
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
    let x0 = [a.theta0.unwrap_or(0.0), a.omega0, a.theta1.unwrap_or(std::f64::consts::PI), a.omega1];
    if drive.kind != DriveKind::Torque {
        eprintln!(
            "drive = \"{}\" ({}): the pulse is the {} {} {} for {} s; the column `{}` holds it",
            drive.kind,
            a.params.as_deref().map_or_else(String::new, |p| p.display().to_string()),
            drive.kind.input_name().replace('_', " "),
            a.amplitude,
            drive.kind.input_unit(),
            a.duration,
            drive.kind.input_name()
        );
    }
    let tr = simulate_with_drive(&p, &drive, x0, &input, a.stop, a.step, tol).map_err(|e| anyhow::anyhow!("{e}"))?;
    let csv = super::trajectory_csv_with_input(&tr, drive.kind.input_name());
    write_or_stdout(a.output.as_deref(), csv.as_bytes())?;
    Ok(ExitCode::SUCCESS)
}

/// `simulate --input LOG`: the log's torque held over each of its samples (as the rig's
/// DAC holds it), from the log's first angles (or --theta0/--theta1) and --omega0/--omega1,
/// written on the log's time grid.
fn replay(a: &SimulateArgs, p: &Parameters, path: &Path) -> Result<ExitCode> {
    if let Some(out) = a.output.as_deref().filter(|o| *o != Path::new("-")) {
        crate::output::check_writable(out, "--output")?;
        crate::output::check_not_input(&[(out, "--output")], &[path])?;
    }
    let tol = Tolerances::uniform(a.tolerance).map_err(|e| anyhow::anyhow!("--tolerance: {e}"))?;
    let log = super::input_table::read_log_or_table(path)?;
    let theta0 = a.theta0.unwrap_or(log.theta0[0]);
    let theta1 = a.theta1.unwrap_or(log.theta1[0]);
    let mut x = [theta0, a.omega0, theta1, a.omega1];
    eprintln!(
        "replaying the torque of {} ({} samples, {} s); initial state θ0 = {theta0} rad{}, θ1 = {theta1} rad{}, \
         θ̇0 = {} rad/s, θ̇1 = {} rad/s",
        path.display(),
        log.len(),
        log.duration(),
        if a.theta0.is_some() { " (--theta0)" } else { " (the log's first row)" },
        if a.theta1.is_some() { " (--theta1)" } else { " (the log's first row)" },
        a.omega0,
        a.omega1
    );
    let mut dp = DormandPrince::new(tol);
    let mut tr = Trajectory { t: log.t.clone(), tau: log.tau.clone(), x: Vec::with_capacity(log.len()) };
    for k in 0..log.len() {
        tr.x.push(x);
        if k + 1 < log.len() {
            advance(&mut dp, p, &mut x, log.t[k], log.t[k + 1], log.tau[k], false)
                .with_context(|| format!("simulating {} from t = {} s", path.display(), log.t[k]))?;
        }
    }
    let csv = super::trajectory_csv(&tr);
    write_or_stdout(a.output.as_deref(), csv.as_bytes())?;
    Ok(ExitCode::SUCCESS)
}
