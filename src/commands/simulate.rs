//! `furuta simulate`: the paper's open-loop experiment (or another pulse) as CSV, the
//! torque of a rig log replayed on the log's time grid, or the rig under a controller
//! (`--controller lqr|swing-up`). A parameter file with a drive makes
//! the pulse the drive's command (a current command [A] or a voltage [V]); a drive whose motor
//! current is a state (a current loop of bandwidth wc > 0, a motor with inductance Lm > 0) runs
//! on the model's five-state path and its output gains the column `current` [A].

use crate::cli::SimulateArgs;
use crate::output::write_or_stdout;
use anyhow::{Context, Result, bail};
use furuta_ident::inputs::Inputs;
use furuta_model::control::{MAX_CONTROL_SAMPLES, wrap_angle};
use furuta_model::state::THETA1;
use furuta_model::{
    Balance, ClosedLoopRun, Controller, DormandPrince, Drive, DriveKind, Excitation, LOOP_INITIAL_CURRENT, Lqr,
    LqrWeights, ParameterFile, Parameters, Pulse, StateWithCurrent, SwingUp, SwingUpSettings, ThroughCurrentLoop,
    Tolerances, Trajectory, advance_state_with_current, advance_with_drive, simulate_closed_loop_with_drive,
    simulate_with_current, simulate_with_drive,
};
use std::path::Path;
use std::process::ExitCode;

/// The stop time of the pulse and of `--controller lqr` [s] when --stop is not given.
const PULSE_STOP: f64 = 3.0;
/// The stop time of `--controller swing-up` [s] when --stop is not given (and of the demo's swing-up).
pub(crate) const SWING_UP_STOP: f64 = 10.0;
/// The initial pendulum angle of `--controller lqr` [rad] when --theta1 is not given.
const LQR_THETA1: f64 = 0.1;
/// Half-width of the band around upright that the summary counts as upright [rad].
const UPRIGHT_BAND: f64 = 0.1;

/// Checks the output step `step` [s] and the stop time `stop` [s] (--step, --stop).
fn check_grid(step: f64, stop: f64) -> Result<()> {
    if !(step.is_finite() && step > 0.0) {
        bail!("--step must be a positive number of seconds, not {step}");
    }
    if !(stop.is_finite() && stop >= 0.0) {
        bail!("--stop must be a time >= 0 s, not {stop}");
    }
    if stop / step >= furuta_model::MAX_SAMPLES as f64 {
        bail!(
            "--stop {stop:e} s with --step {step:e} s would be {:.3e} rows; one run writes at most {} (raise --step)",
            stop / step,
            furuta_model::MAX_SAMPLES
        );
    }
    Ok(())
}

/// Runs `furuta simulate`.
pub fn run(a: &SimulateArgs) -> Result<ExitCode> {
    let mut inputs = Inputs::new();
    let file = super::params::load_parameter_file(a.params.as_deref(), &mut inputs)?;
    let (p, drive) = (file.parameters, file.drive);
    for (name, v) in [("--theta0", a.theta0), ("--theta1", a.theta1)] {
        if let Some(v) = v.filter(|v| !v.is_finite()) {
            bail!("{name} must be a finite number, not {v}");
        }
    }
    if let Some(log) = &a.input {
        return replay(a, &p, &drive, file.delays, log, inputs);
    }
    if let Some(controller) = a.controller.as_deref() {
        return closed_loop(a, controller, &file, &inputs);
    }
    for (name, v) in [("--amplitude", a.amplitude), ("--duration", a.duration)] {
        if !v.is_finite() {
            bail!("{name} must be a finite number, not {v}");
        }
    }
    if a.duration < 0.0 {
        bail!("--duration must be >= 0 s, not {}", a.duration);
    }
    let stop = a.stop.unwrap_or(PULSE_STOP);
    check_grid(a.step, stop)?;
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
    let csv = if drive.has_current_state() {
        let x0 = furuta_model::state::join(&x0, LOOP_INITIAL_CURRENT);
        let (tr, current) =
            simulate_with_current(&p, &drive, x0, &input, stop, a.step, tol).map_err(|e| anyhow::anyhow!("{e}"))?;
        super::trajectory::trajectory_csv_with_input(&tr, drive.kind.input_name(), Some(&current))
    } else {
        let tr = simulate_with_drive(&p, &drive, x0, &input, stop, a.step, tol).map_err(|e| anyhow::anyhow!("{e}"))?;
        super::trajectory::trajectory_csv_with_input(&tr, drive.kind.input_name(), None)
    };
    write_or_stdout(a.output.as_deref(), csv.as_bytes(), &inputs)?;
    Ok(ExitCode::SUCCESS)
}

/// `simulate --input LOG`: the log's input held over each of its samples (as the rig's
/// DAC holds it), from the log's first angles (or --theta0/--theta1) and --omega0/--omega1,
/// written on the log's time grid. The input is the torque τ [N·m] of a torque log, or the
/// voltage [V] / current command [A] of a drive log, which needs a parameter file of that
/// drive (`drive`): a log's volts are never read as newton-metres. A drive whose motor current
/// is a state (wc > 0, Lm > 0) starts from the log's first logged current, or from rest
/// ([`LOOP_INITIAL_CURRENT`]) where the log has none, and the output gains the column `current`.
/// A drive log's command acts `delays.input` samples after the row that logs it (the rig
/// file's `input_delay`, the logger's delay `identify` estimated); the output's command column
/// holds the command as it acted. An input table (`furuta design`'s) is played as written.
/// `inputs` are the files read so far (the parameter file); the log joins them.
fn replay(
    a: &SimulateArgs,
    p: &Parameters,
    drive: &Drive,
    delays: furuta_model::SampleDelays,
    path: &Path,
    mut inputs: Inputs,
) -> Result<ExitCode> {
    if let Some(out) = a.output.as_deref().filter(|o| *o != Path::new("-")) {
        crate::output::check_writable(out, "--output")?;
        crate::output::check_not_input(&[(out, "--output")], &[path])?;
    }
    let tol = Tolerances::uniform(a.tolerance).map_err(|e| anyhow::anyhow!("--tolerance: {e}"))?;
    let (mut log, is_table) = super::input_table::read_log_or_table(path, &mut inputs)?;
    if let Some(d) = delays.input.filter(|&d| d > 0 && !is_table && log.drive != DriveKind::Torque) {
        log =
            furuta_ident::drive_fit::undelayed(&log, furuta_ident::drive_fit::Delays { input: d as usize, current: 0 });
        eprintln!(
            "the {} acts {d} sample(s) after the row that logs it (input_delay = {d} of {}): zero before t = {} s",
            log.drive.input_name().replace('_', " "),
            a.params.as_deref().map_or_else(String::new, |p| p.display().to_string()),
            log.t[(d as usize).min(log.len() - 1)]
        );
    }
    let start = if is_table { " (an input table has no angles: hanging at rest)" } else { " (the log's first row)" };
    if log.drive != drive.kind {
        let file = a.params.as_deref().map_or_else(|| "Table I (no --params)".to_string(), |f| f.display().to_string());
        let example = match log.drive {
            DriveKind::Voltage => " such as resources/rigs/qube-servo-2.toml",
            DriveKind::Torque => " such as resources/rigs/table1.toml",
            DriveKind::Current => "",
        };
        bail!(
            "--input {}: the log's column `{}` holds the input [{}] of a {} drive, but {file} describes a rig with \
             a {} drive: give --params a parameter file with `drive = \"{}\"`{example}, not `drive = \"{}\"`",
            path.display(),
            log.drive.input_name(),
            log.drive.input_unit(),
            log.drive,
            drive.kind,
            log.drive,
            drive.kind
        );
    }
    let theta0 = a.theta0.unwrap_or(log.theta0[0]);
    let theta1 = a.theta1.unwrap_or(log.theta1[0]);
    let mut x = [theta0, a.omega0, theta1, a.omega1];
    eprintln!(
        "replaying the {} of {}{} ({} samples, {} s); initial state θ0 = {theta0} rad{}, θ1 = {theta1} rad{}, \
         θ̇0 = {} rad/s, θ̇1 = {} rad/s",
        log.drive.input_name().replace('_', " "),
        path.display(),
        if is_table { ", an input table" } else { "" },
        log.len(),
        log.duration(),
        if a.theta0.is_some() { " (--theta0)" } else { start },
        if a.theta1.is_some() { " (--theta1)" } else { start },
        a.omega0,
        a.omega1
    );
    let mut dp = DormandPrince::new(tol);
    let mut tr = Trajectory { t: log.t.clone(), tau: log.tau.clone(), x: Vec::with_capacity(log.len()) };
    let current = if drive.has_current_state() {
        p.validate().and_then(|()| drive.validate_with_current()).map_err(|e| anyhow::anyhow!("{e}"))?;
        let i0 = log.current.as_ref().map_or(LOOP_INITIAL_CURRENT, |c| c[0]);
        let mut shown = String::new();
        furuta_ident::csv_out::number(i0, &mut shown);
        eprintln!(
            "the motor current is a state of this drive ({}): it starts at {shown} A ({})",
            if drive.kind == DriveKind::Current { "wc > 0" } else { "Lm > 0" },
            if log.current.is_some() { "the log's first current" } else { "at rest: the log has no current" }
        );
        let mut y: StateWithCurrent = furuta_model::state::join(&x, i0);
        let mut current = Vec::with_capacity(log.len());
        for k in 0..log.len() {
            tr.x.push(core::array::from_fn(|j| y[j]));
            current.push(y[furuta_model::CURRENT]);
            if k + 1 < log.len() {
                let hold = furuta_model::Hold { t0: log.t[k], t1: log.t[k + 1], u: log.tau[k] };
                advance_state_with_current(&mut dp, p, drive, &mut y, hold)
                    .with_context(|| format!("simulating {} from t = {} s", path.display(), log.t[k]))?;
            }
        }
        Some(current)
    } else {
        for k in 0..log.len() {
            tr.x.push(x);
            if k + 1 < log.len() {
                let hold = furuta_model::Hold { t0: log.t[k], t1: log.t[k + 1], u: log.tau[k] };
                advance_with_drive(&mut dp, p, drive, &mut x, hold, false)
                    .with_context(|| format!("simulating {} from t = {} s", path.display(), log.t[k]))?;
            }
        }
        None
    };
    let csv = super::trajectory::trajectory_csv_with_input(&tr, log.drive.input_name(), current.as_deref());
    write_or_stdout(a.output.as_deref(), csv.as_bytes(), &inputs)?;
    Ok(ExitCode::SUCCESS)
}

/// `simulate --controller lqr|swing-up`: the closed loop, the controller sampled at
/// --controller-rate with its input held between samples, written as CSV on the --step grid,
/// and a summary on standard error; `inputs` are the files read (the parameter file).
///
/// On a drive rig the controller's input is the drive's command: the LQR is designed on the
/// command (through the quasi-static drive, with R scaled by (∂τ/∂u)²), the swing-up's torque,
/// limited to --max-torque, is turned into the command that makes it, and every command is
/// limited to the drive's i_max or v_max; the model integrates the full drive (the motor
/// current as a fifth state where wc > 0 or Lm > 0). The CSV then has the command column
/// (`voltage` or `current_command`), the `current` where it is a state, and the torque `tau`.
fn closed_loop(a: &SimulateArgs, controller: &str, file: &ParameterFile, inputs: &Inputs) -> Result<ExitCode> {
    let (p, drive) = (&file.parameters, &file.drive);
    if let Some(out) = a.output.as_deref().filter(|o| *o != Path::new("-")) {
        crate::output::check_writable(out, "--output")?;
        crate::output::check_not_input(&[(out, "--output")], a.params.as_deref().as_slice())?;
    }
    if !(a.max_torque.is_finite() && a.max_torque > 0.0) {
        bail!("--max-torque must be a positive torque in N.m, not {}", a.max_torque);
    }
    if !(a.controller_rate.is_finite() && a.controller_rate > 0.0) {
        bail!("--controller-rate must be a positive rate in Hz, not {}", a.controller_rate);
    }
    let swing_up = controller == "swing-up";
    let stop = a.stop.unwrap_or(if swing_up { SWING_UP_STOP } else { PULSE_STOP });
    check_grid(a.step, stop)?;
    if stop * a.controller_rate >= MAX_CONTROL_SAMPLES {
        bail!(
            "--stop {stop} s at --controller-rate {} Hz would be {:.3e} controller samples; one run takes at most \
             {MAX_CONTROL_SAMPLES:e} (lower --controller-rate)",
            a.controller_rate,
            stop * a.controller_rate
        );
    }
    let tol = Tolerances::uniform(a.tolerance).map_err(|e| anyhow::anyhow!("--tolerance: {e}"))?;
    let theta1 = a.theta1.unwrap_or(if swing_up { std::f64::consts::PI } else { LQR_THETA1 });
    let x0 = [a.theta0.unwrap_or(0.0), a.omega0, theta1, a.omega1];
    let period = 1.0 / a.controller_rate;
    let weights = LqrWeights::default();
    let lqr = Lqr::design_through(p, drive, &weights, period).map_err(|e| {
        anyhow::anyhow!(
            "--controller {controller}: no LQR for a sample period of {period} s (--controller-rate {} Hz) with \
             these parameters: {e} (a faster --controller-rate samples the unstable pendulum often enough)",
            a.controller_rate
        )
    })?;
    let (input, unit) = (drive.kind.input_name(), drive.kind.input_unit());
    let fmt = |v: &[f64]| v.iter().map(|x| format!("{x}")).collect::<Vec<_>>().join(", ");
    let torque_rig = drive.kind == DriveKind::Torque;
    let limit = drive.command_limit();
    eprintln!(
        "controller: {} at {} Hz, {}",
        if swing_up { "energy swing-up (Astrom and Furuta) handing over to the LQR" } else { "LQR" },
        a.controller_rate,
        if torque_rig {
            format!("|tau| <= {} N.m", a.max_torque)
        } else {
            format!(
                "through drive = \"{}\": the {} [{unit}] limited to +-{limit} {unit} (the drive's {}){}",
                drive.kind,
                input.replace('_', " "),
                if drive.kind == DriveKind::Voltage { "v_max" } else { "i_max" },
                if swing_up {
                    format!(", the swing-up's torque to +-{} N.m (--max-torque) before the drive", a.max_torque)
                } else {
                    " (--max-torque limits the swing-up's torque only)".to_string()
                }
            )
        }
    );
    eprintln!(
        "LQR: discrete-time, h = {period} s, Q = diag({}), R = {}{}, on the linearisation at upright without the \
         Coulomb slope{}; {input} = -K x with K = [{}] (x = theta0, omega0, theta1, omega1, angles wrapped)",
        fmt(&weights.q),
        weights.r,
        if torque_rig {
            String::new()
        } else {
            format!(
                " per (N.m)^2, scaled by (dtau/du)^2 to R_u = {:e} per {unit}^2 (the same torque weight)",
                lqr.input_weight
            )
        },
        if torque_rig {
            String::new()
        } else if drive.has_current_state() {
            format!(
                " through the quasi-static drive ({} = 0: 4 states; the simulation integrates the motor current \
                 as a fifth state)",
                if drive.kind == DriveKind::Voltage { "Lm" } else { "wc" }
            )
        } else {
            " through the drive".to_string()
        },
        fmt(&lqr.k)
    );
    let settings = SwingUpSettings::for_rig(p, a.max_torque);
    if !swing_up && wrap_angle(theta1).abs() > settings.release_angle {
        eprintln!(
            "note: --theta1 {theta1} rad is {:.3} rad from upright; the LQR balances near upright (the swing-up \
             hands over to it within {} rad): --controller swing-up swings the pendulum up from farther off",
            wrap_angle(theta1).abs(),
            settings.catch_angle
        );
    }
    let run = if swing_up {
        eprintln!(
            "swing-up: a_max = {:.4} rad/s2, k = {:.4} rad/(s2.J), arm term {} theta0 + {} omega0; LQR within {} rad \
             of upright, swinging again beyond {} rad",
            settings.max_acceleration,
            settings.energy_gain,
            settings.arm_position_gain,
            settings.arm_rate_gain,
            settings.catch_angle,
            settings.release_angle
        );
        let c = SwingUp::new(p, settings, lqr).map_err(|e| anyhow::anyhow!("--controller swing-up: {e}"))?;
        through_drive(p, drive, c, x0, stop, a.step, period, tol)
    } else {
        let c = Balance { lqr, limit: if torque_rig { a.max_torque } else { limit } };
        through_drive(p, drive, c, x0, stop, a.step, period, tol)
    }
    .map_err(|e| anyhow::anyhow!("--controller {controller}: {e}"))?;
    let csv = if torque_rig {
        super::trajectory::trajectory_csv(&run.trajectory)
    } else {
        super::trajectory::trajectory_csv_with_torque(&run.trajectory, input, run.current.as_deref(), &run.torque)
    };
    write_or_stdout(a.output.as_deref(), csv.as_bytes(), inputs)?;
    eprint!("{}", summary(&run, stop, drive));
    Ok(ExitCode::SUCCESS)
}

/// The closed loop of `controller` on the rig `p`, `drive` (see [`closed_loop`]): in front of a
/// current loop of finite bandwidth the controller's current goes through [`ThroughCurrentLoop`].
#[allow(clippy::too_many_arguments)]
fn through_drive<C: Controller>(
    p: &Parameters,
    drive: &Drive,
    controller: C,
    x0: furuta_model::State,
    stop: f64,
    step: f64,
    period: f64,
    tol: Tolerances,
) -> Result<ClosedLoopRun, furuta_model::ModelError> {
    if drive.has_current_loop() {
        eprintln!(
            "current loop: wc = {} rad/s; each sample's command brings the loop's predicted current to the one the \
             controller asks for by the next sample (the loop's closed form inverted over h), within +-i_max",
            drive.parameters.wc
        );
        let mut c = ThroughCurrentLoop::new(controller, *drive, period);
        simulate_closed_loop_with_drive(p, drive, &mut c, x0, stop, step, period, tol)
    } else {
        let mut c = controller;
        simulate_closed_loop_with_drive(p, drive, &mut c, x0, stop, step, period, tol)
    }
}

/// The closed loop's figures: when the LQR caught the pendulum, how long it was upright
/// (within [`UPRIGHT_BAND`]), the peak torque and the final angle.
fn summary(run: &ClosedLoopRun, stop: f64, drive: &Drive) -> String {
    let tr = &run.trajectory;
    let n = tr.t.len();
    let off = |k: usize| wrap_angle(tr.x[k][THETA1]).abs();
    let mut s = String::new();
    let lqr_from = run.balancing.iter().rposition(|b| !b).map_or(Some(0), |k| (k + 1 < n).then_some(k + 1));
    match lqr_from {
        Some(k) if off(n - 1) <= UPRIGHT_BAND => {
            s.push_str(&format!("caught: the LQR acts from t = {} s to the end\n", tr.t[k]))
        }
        Some(k) => s.push_str(&format!(
            "not caught: the pendulum is not upright at the end (the LQR acts from t = {} s)\n",
            tr.t[k]
        )),
        None => s.push_str("not caught: the LQR is not acting at the end\n"),
    }
    // Each output interval [t_k, t_k+1) counts as upright when its start is.
    let upright =
        (0..n.saturating_sub(1)).filter(|&k| off(k) <= UPRIGHT_BAND).fold(0.0, |sum, k| sum + tr.t[k + 1] - tr.t[k]);
    match (0..n).rposition(|k| off(k) > UPRIGHT_BAND).map_or(Some(0), |k| (k + 1 < n).then_some(k + 1)) {
        Some(k) => s.push_str(&format!(
            "upright (|theta1| <= {UPRIGHT_BAND} rad) from t = {} s to the end ({:.3} s of {stop} s); {:.3} s upright in all\n",
            tr.t[k],
            stop - tr.t[k],
            upright
        )),
        None => s.push_str(&format!(
            "not upright at the end (|theta1| > {UPRIGHT_BAND} rad); {upright:.3} s upright in all\n"
        )),
    }
    let peak = run.torque.iter().fold(0.0f64, |m, t| m.max(t.abs()));
    s.push_str(&format!("peak |tau| = {peak} N.m; final |theta1| = {:e} rad\n", off(n - 1)));
    let at_limit = 100.0 * run.samples_at_limit as f64 / run.controller_samples.max(1) as f64;
    if drive.kind == DriveKind::Torque {
        s.push_str(&format!("at the torque limit: {at_limit:.2} % of {} controller samples\n", run.controller_samples));
    } else {
        let (input, unit) = (drive.kind.input_name(), drive.kind.input_unit());
        s.push_str(&format!(
            "peak |{input}| = {} {unit}; at the command limit +-{} {unit}: {at_limit:.2} % of {} controller samples\n",
            run.peak_input,
            drive.command_limit(),
            run.controller_samples
        ));
    }
    s
}
