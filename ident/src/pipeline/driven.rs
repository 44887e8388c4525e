//! The pipeline of drive logs (a current or voltage drive, torque logs beside them), one stage
//! after the other, each taking the previous one's result and returning its own: reading (the
//! drive checked, the resolutions inferred) → delays and units ([`DriveStart`]: the delays
//! removed, the drive's start from a logged current) → stages 1 and 2 on the torque the starting
//! drive gives ([`Regressed`], through the torque pipeline) → output error with the drive's
//! parameters ([`OutputErrored`]) → quality and verdict, the drive's estimates and hints worded
//! for the logs' inputs ([`InputHints`]).

use std::borrow::Cow;
use std::ops::ControlFlow;

use furuta_model::{Drive, DriveKind, DriveParameterId, DriveParameters, ParameterId};

use super::free::identify_torque;
use super::sampling::{Sampling, check_logs, combine_offsets, drive_delays, shift_theta1, with_resolutions};
use super::settings::IdentifySettings;
use super::verdict::{auto_noise, finish, input_rms, judge_disturbance, poor_prediction, torque_limit};
use crate::drive_fit::{self, CurrentFit, Delays, LoopFit};
use crate::oe;
use crate::quality::with_free_run_driven;
use crate::stage::{StageDrive, StageResult};
use crate::{DriveReport, Estimate, Fit, FitStatus, IdentError, Method, RigLog, Theta1OffsetMode};

/// Delays and units of drive logs: the logs with their delays removed, the drive's parameters
/// that start the fit, and what the current told on the way.
struct DriveStart {
    /// The logs' drive.
    kind: DriveKind,
    /// The logs as read, their channels' delays removed ([`drive_fit::undelayed`]).
    logs: Vec<RigLog>,
    /// The drive's starting parameters: the parameter file's, km and Rm from the current
    /// equation, wc from the loop's recursion where not known.
    drive: DriveParameters,
    /// The channels' delays removed.
    delays: Delays,
    /// Whether they were estimated.
    estimated: bool,
    /// Whether a voltage log has a current.
    with_current: bool,
    /// The current equation's least squares of voltage logs with a current.
    current_fit: Option<CurrentFit>,
    /// The recursion's fit of a current loop of finite bandwidth.
    loop_fit: Option<LoopFit>,
    /// The current's noise level from the loop run from the commands [A].
    loop_sigma: Option<f64>,
    /// The drive parameters the output-error stage fits.
    drive_free: Vec<DriveParameterId>,
    /// The notes so far.
    notes: Vec<String>,
}

impl DriveStart {
    /// The fit's report on the drive with the drive's `parameters` and the current's residual
    /// `current_rms` [A].
    fn report(&self, parameters: DriveParameters, current_rms: f64) -> DriveReport {
        DriveReport {
            kind: self.kind,
            parameters,
            delays: self.delays,
            delays_estimated: self.estimated,
            current_logged: self.with_current || self.loop_fit.is_some(),
            current_rms,
        }
    }
}

/// Stages 1 and 2 on the torque equivalents of the drive logs, passed on to output error.
struct Regressed {
    /// The drive logs' start.
    start: DriveStart,
    /// The fit of stages 1 and 2 on the torque of the starting drive.
    first: Fit,
}

/// Stage 3's result on the drive logs, before its quality and verdict.
struct OutputErrored {
    /// The drive logs' start.
    start: DriveStart,
    /// The logs fitted: the delays removed, θ1 less the offsets of stage 1 (or the given ones).
    logs: Vec<RigLog>,
    /// Those offsets [rad].
    start_offsets: Vec<crate::Theta1Offset>,
    /// The output-error stage's result.
    result: StageResult,
}

/// The identification of logs (checked: one sample rate, valid) of which some are of a current or voltage drive (all of the drive of
/// `settings.drive`; torque logs may join them, sharing the mechanical parameters).
///
/// The delays (given, or estimated from the current equation of voltage logs with a current,
/// [`drive_fit::estimate_delays`]) are removed first. Stages 1 and 2 regress on the torque the
/// starting drive gives ([`drive_fit::torque_equivalent`]); the start of km and Rm is the
/// current equation's least squares where a voltage log has a current
/// ([`drive_fit::fit_current`]), else the parameter file's. The output-error stage then fits
/// the drive's parameters with the mechanical ones on the logs themselves, each input through
/// its drive, the logged current a third measured output:
/// - voltage drive with a logged current: km and Rm;
/// - voltage drive without: Rm with km held at its given value, since the log determines only
///   km/Rm (the torque per volt) and b0 + km²/Rm (the arm's damping with the back-EMF): these
///   two are reported, and Rm and b0 are not presented as fitted;
/// - current drive (ideal loop): km.
///
/// # Errors
/// [`IdentError::LogFile`] for a drive log of another drive than `settings.drive` (a parameter
/// file of that drive is needed); those of the identification (`pipeline::identify`).
pub(super) fn identify_driven(
    logs: &[RigLog],
    settings: &IdentifySettings,
    on_stage: &mut dyn FnMut(&str),
) -> Result<Fit, IdentError> {
    // The stages' hints on the logs' units name the torque's option: on drive logs, the drive's.
    let hints = InputHints::of(logs);
    match identify_driven_logs(logs, settings, on_stage) {
        Ok(mut fit) => {
            // A given inductance, held at 0 by the quasi-static fit, stays the rig's in the result
            // (and the parameter file written from it), as given.
            if let Some(d) = fit.drive.as_mut().filter(|_| settings.drive.parameters.lm > 0.0) {
                d.parameters.lm = settings.drive.parameters.lm;
            }
            if let FitStatus::PoorFit { reason } | FitStatus::NotIdentifiable { reason, .. } = &mut fit.status {
                *reason = hints.rewrite(reason);
            }
            if let FitStatus::PoorFit { reason } = &mut fit.status {
                if let Some(weak) = super::verdict::weak_excitation(logs, &settings.drive) {
                    *reason = weak;
                }
            }
            for note in &mut fit.notes {
                *note = hints.rewrite(note);
            }
            Ok(fit)
        }
        Err(IdentError::Solver { stage, message }) => {
            Err(IdentError::Solver { stage, message: hints.rewrite(&message) })
        }
        Err(IdentError::LogFile { file, message }) => {
            Err(IdentError::LogFile { file, message: hints.rewrite(&message) })
        }
        Err(e) => Err(e),
    }
}

/// The options that scale the input of the logs of one fit, for the hints of a fit that went
/// wrong: the stages word them for a torque log (`--tau-scale`), and a drive log's input is a
/// voltage (`--voltage-scale`) or a current command, its current scaled by `--current-scale`.
struct InputHints {
    /// Whether some logs are torque logs.
    torque: bool,
    /// The drive of the drive logs, if any.
    drive: Option<DriveKind>,
    /// Whether a drive log has a current.
    current: bool,
}

impl InputHints {
    fn of(logs: &[RigLog]) -> Self {
        InputHints {
            torque: logs.iter().any(|l| l.drive == DriveKind::Torque),
            drive: logs.iter().map(|l| l.drive).find(|&d| d != DriveKind::Torque),
            current: logs.iter().any(|l| l.drive != DriveKind::Torque && l.current.is_some()),
        }
    }

    /// `text` with its hints on the torque's scale and sign worded for these logs' inputs.
    fn rewrite(&self, text: &str) -> String {
        let Some(drive) = self.drive else { return text.to_string() };
        let torque = if self.torque { "--tau-scale of a torque log, " } else { "" };
        let current = if self.current { ", --current-scale the amperes per unit of the logged current" } else { "" };
        let (noun, sign, scale) = match drive {
            DriveKind::Voltage => (
                "voltage",
                "give --voltage-scale -1, or the negative of the scale given".to_string(),
                format!("{torque}--voltage-scale: the volts per logged unit{current}"),
            ),
            _ => (
                "current command",
                "negate the log's current_command column: no option scales it".to_string(),
                format!("{torque}the current command in A as logged{current}"),
            ),
        };
        let unit = if drive == DriveKind::Voltage { "V" } else { "A" };
        let (opposite, units) = if self.torque {
            (
                format!("the torque or the {noun} has the opposite sign"),
                format!("a torque in other units than N·m or a {noun} in other units than {unit}"),
            )
        } else {
            (format!("the {noun} has the opposite sign"), format!("a {noun} in other units than {unit}"))
        };
        // The output-error stage's own advice on a drive parameter driven through zero.
        let check = match drive {
            DriveKind::Voltage => "check --voltage-scale, the input's sign,".to_string(),
            _ => format!(
                "check that the current command is in A (no option scales it) and of the arm's sign, that \
                 --current-column names the motor current{}{},",
                if self.current { " and --current-scale its amperes per unit" } else { "" },
                if self.torque { ", --tau-scale of a torque log" } else { "" }
            ),
        };
        let repair_sign = format!("the {noun}'s sign ({})", sign.trim_start_matches("give "));
        text.replace("the torque has the opposite sign", &opposite)
            .replace("the torque's sign (--tau-scale -1)", &repair_sign)
            .replace("give --tau-scale -1, or the negative of the scale given", &sign)
            .replace(
                "a torque in other units than N·m (give --tau-scale: the N·m per logged unit)",
                &format!("{units} ({scale})"),
            )
            .replace("--tau-scale", &scale)
            .replace("check --voltage-scale, the input's sign,", &check)
    }
}

/// [`identify_driven`] before its hints are worded for the logs' inputs: the stages in order,
/// each on the previous one's result.
fn identify_driven_logs(
    logs: &[RigLog],
    settings: &IdentifySettings,
    on_stage: &mut dyn FnMut(&str),
) -> Result<Fit, IdentError> {
    // The fit's motor is quasi-static: a given inductance (Lm > 0) is held at 0 (see the note).
    let given_lm = settings.drive.parameters.lm;
    let held;
    let settings = if given_lm > 0.0 {
        let mut s = settings.clone();
        s.drive.parameters.lm = 0.0;
        held = s;
        &held
    } else {
        settings
    };
    let logs = read(logs, settings)?;
    let start = delays_and_units(&logs, settings, given_lm);
    let regressed = match regression_stages(start, settings, on_stage)? {
        ControlFlow::Break(fit) => return Ok(fit),
        ControlFlow::Continue(r) => r,
    };
    let fitted = output_error(regressed, settings, on_stage)?;
    verdict(fitted, settings)
}

/// Reading: the logs' drive checked against `settings.drive` ([`drive_fit::check_drive`]), its
/// loop validated, and the angle resolutions inferred (angles recorded in radians from encoder
/// counts keep their resolution; the notes on it come from the stages' own run on the torque
/// logs).
///
/// # Errors
/// Those of [`drive_fit::check_drive`] and [`Drive::validate_with_loop`].
fn read<'a>(logs: &'a [RigLog], settings: &IdentifySettings) -> Result<Cow<'a, [RigLog]>, IdentError> {
    drive_fit::check_drive(logs, &settings.drive)?;
    settings.drive.validate_with_loop()?;
    Ok(with_resolutions(logs, &mut Vec::new()))
}

/// Delays and units: the channels' delays ([`drive_delays`]) removed from `logs`, and the start
/// of the drive's parameters: km and Rm from the current equation where a voltage log has a
/// current ([`drive_fit::fit_current`]), wc from the loop's recursion ([`drive_fit::fit_loop`]),
/// the parameter file's otherwise and where known, with a note on each and on the inductance
/// held at 0 (`given_lm` [H] the given one).
fn delays_and_units(logs: &[RigLog], settings: &IdentifySettings, given_lm: f64) -> DriveStart {
    let kind = settings.drive.kind;
    let mut notes = Vec::new();
    let start = settings.drive.parameters;
    let current_logged = logs.iter().any(|l| l.drive == kind && l.current.is_some());
    let with_current = kind == DriveKind::Voltage && current_logged;
    // The delays: the current equation tells their sum d_u + d_i sharply (the voltage steps
    // show in the current at once), and hardly how it splits (only through the slow back-EMF);
    // the arm's equation of stage 1 tells the input delay d_u (the torque steps with the voltage).
    let (delays, estimated) = drive_delays(logs, settings, kind, start, current_logged, &mut notes);
    let logs: Vec<RigLog> = logs.iter().map(|l| drive_fit::undelayed(l, delays)).collect();
    // The start of the drive's parameters.
    let mut drive = start;
    let known = |id: DriveParameterId| settings.drive_known.contains(&id);
    let current_fit = if with_current { drive_fit::fit_current(&logs, start.v_max, Delays::default()) } else { None };
    if let Some(c) = current_fit {
        if !known(DriveParameterId::Km) {
            drive.km = c.km;
        }
        if !known(DriveParameterId::Rm) {
            drive.rm = c.rm;
        }
        let held: Vec<String> =
            [(DriveParameterId::Km, "km", start.km, "N·m/A"), (DriveParameterId::Rm, "Rm", start.rm, "Ohm")]
                .into_iter()
                .filter(|(id, ..)| known(*id))
                .map(|(_, name, v, unit)| format!("{name} at the given {v:e} {unit}"))
                .collect();
        let verb = if held.is_empty() {
            "starts the fit at".to_string()
        } else {
            format!("gives (the fit holds {})", held.join(" and "))
        };
        notes.push(format!(
            "the current equation's least squares over {} samples {verb} km = {:.5e} N·m/A, Rm = {:.5e} Ohm; its \
             residual {:.3e} A weighs the current in the output-error fit",
            c.samples, c.km, c.rm, c.rms
        ));
    }
    // A current loop of finite bandwidth (the file's wc > 0): wc joins km, started from the
    // logged current's recursion where there is one; the file's ideal loop (wc = 0) stays ideal.
    let has_loop = kind == DriveKind::Current && start.wc > 0.0;
    let loop_fit = if has_loop { drive_fit::fit_loop(&logs, start.i_max, Delays::default()) } else { None };
    // The current's noise level: the residual of the loop's current run from the commands at the
    // starting wc (its regressor carries no noise, unlike the recursion's, whose residual is
    // √(1 + a²) times the noise).
    let mut loop_sigma = None;
    if let Some(f) = loop_fit {
        if !known(DriveParameterId::Wc) {
            drive.wc = f.wc;
        }
        let start_wc = if known(DriveParameterId::Wc) {
            format!("gives wc = {:.5e} rad/s (the fit holds the given {:e} rad/s)", f.wc, start.wc)
        } else {
            format!("starts the fit at wc = {:.5e} rad/s", f.wc)
        };
        loop_sigma = drive_fit::loop_residual(&logs, start.i_max, drive.wc, Delays::default()).map(|r| r.0);
        let weight = match loop_sigma {
            Some(sigma) => format!(
                "; the loop's current run from the commands at that wc leaves {sigma:.3e} A of the logged current, \
                 which weighs the current in the output-error fit"
            ),
            None => String::new(),
        };
        notes.push(format!(
            "the current loop's recursion i_(k+1) = a·i_k + (1 − a)·u_k over {} samples {start_wc}{weight}",
            f.samples
        ));
    }
    let drive_free: Vec<DriveParameterId> =
        drive_fit::default_free(kind, with_current, has_loop).into_iter().filter(|&id| !known(id)).collect();
    if kind == DriveKind::Voltage {
        let h = logs.iter().map(|l| l.dt).fold(f64::INFINITY, f64::min);
        notes.push(if given_lm > 0.0 {
            format!(
                "Lm is held at 0 (the quasi-static motor), not at the given {given_lm:e} H: its time constant Lm/Rm = \
                 {:.3e} s is {:.1} % of the sample period {h:e} s, so the current settles within a sample and the logs \
                 do not resolve Lm; a current sampled at t_k is then that of the voltage held before t_k, which the \
                 quasi-static model counts as one sample of current delay",
                given_lm / drive.rm,
                100.0 * given_lm / drive.rm / h
            )
        } else {
            "Lm is held at 0 (the quasi-static motor): at millisecond sampling Lm/Rm, a fraction of a millisecond, is \
             not resolved by the logs"
                .into()
        });
    }
    DriveStart {
        kind,
        logs,
        drive,
        delays,
        estimated,
        with_current,
        current_fit,
        loop_fit,
        loop_sigma,
        drive_free,
        notes,
    }
}

/// Stages 1 and 2 on the torque of the starting drive ([`drive_fit::torque_equivalent`]),
/// through the torque pipeline without a torque delay; a fit they stop, or the fit of a
/// least-squares method, ends there with its note and the drive's report.
///
/// # Errors
/// Those of [`drive_fit::torque_equivalent`] and of the torque pipeline.
fn regression_stages(
    mut start: DriveStart,
    settings: &IdentifySettings,
    on_stage: &mut dyn FnMut(&str),
) -> Result<ControlFlow<Fit, Regressed>, IdentError> {
    // Stages 1 and 2 on the torque of the starting drive.
    let torque_logs: Vec<RigLog> =
        start.logs.iter().map(|l| drive_fit::torque_equivalent(l, &start.drive)).collect::<Result<_, _>>()?;
    let regression_method = if settings.method == Method::OutputError { Method::Consistent } else { settings.method };
    // The drive logs' input delay is the drive path's own (above): no torque delay on top.
    let pre =
        IdentifySettings { method: regression_method, drive: Drive::TORQUE, tau_delay: Some(0), ..settings.clone() };
    check_logs(&torque_logs, &pre)?;
    let mut first = identify_torque(&torque_logs, &pre, on_stage)?;
    first.tau_delay = None;
    let stopped = matches!(first.status, FitStatus::NotIdentifiable { .. } | FitStatus::PoorFit { .. });
    if settings.method != Method::OutputError || stopped {
        let kind = start.kind;
        let mut notes = std::mem::take(&mut start.notes);
        notes.push(format!(
            "stages 1 and 2 regress on the torque of the {kind} drive at its starting parameters; the drive's own \
             parameters are fitted by the output-error stage (--method oe, the default) only"
        ));
        notes.append(&mut first.notes);
        first.notes = notes;
        first.drive = Some(start.report(start.drive, start.current_fit.map_or(f64::NAN, |c| c.rms)));
        return Ok(ControlFlow::Break(first));
    }
    Ok(ControlFlow::Continue(Regressed { start, first }))
}

/// Stage 3 from stages 1 and 2's fit: the output-error fit of the drive logs with the drive's
/// parameters, started at the drive's start and stage 1's pendulum zero offsets, the current
/// weighted by its noise level; announced to `on_stage`.
///
/// # Errors
/// Those of [`oe::stage`].
fn output_error(
    regressed: Regressed,
    settings: &IdentifySettings,
    on_stage: &mut dyn FnMut(&str),
) -> Result<OutputErrored, IdentError> {
    let Regressed { mut start, mut first } = regressed;
    // The pendulum zero offsets of stage 1 (or the given ones), refined by output error.
    let start_offsets = first.theta1_offsets.clone();
    let logs = shift_theta1(&start.logs, &start_offsets);
    let mut oe_settings = settings.output_error.clone();
    oe_settings.estimate_theta1_offset &= settings.theta1_offset == Theta1OffsetMode::Estimated;
    oe_settings.drive = start.drive;
    oe_settings.drive_free = std::mem::take(&mut start.drive_free);
    let current_rms = start.current_fit.map(|c| c.rms).or(start.loop_sigma);
    oe_settings.current_sigma = logs.iter().map(|_| current_rms.unwrap_or(f64::NAN)).collect();
    start.notes.append(&mut first.notes);
    on_stage("output error");
    let result = oe::stage(&logs, &first.parameters, &settings.mask, &oe_settings)?;
    Ok(OutputErrored { start, logs, start_offsets, result })
}

/// Quality and verdict of stage 3's result on the drive logs: the free-run quality through the
/// fitted drive, the offsets combined, the prediction, disturbance and given-motor rules, the
/// [`Fit`] with the drive's estimates and report.
///
/// # Errors
/// Integration failures of the free run.
fn verdict(fitted: OutputErrored, settings: &IdentifySettings) -> Result<Fit, IdentError> {
    let OutputErrored { mut start, logs, start_offsets, mut result } = fitted;
    let (kind, drive, with_current, current_fit) = (start.kind, start.drive, start.with_current, start.current_fit);
    let mut notes = std::mem::take(&mut start.notes);
    let fitted_drive = result.drive.as_ref().map_or(drive, |d| d.parameters);
    let refined = shift_theta1(&logs, &result.theta1_offsets);
    result.quality =
        with_free_run_driven(&refined, &result.parameters, &fitted_drive, &result.initial_states, result.quality)?;
    result.theta1_offsets = combine_offsets(&start_offsets, &result.theta1_offsets);
    notes.append(&mut result.notes);
    let rate = Sampling::of(&logs, &settings.known);
    let fitted = Drive { kind, parameters: fitted_drive };
    let input = logs
        .iter()
        .map(|l| drive_fit::torque_equivalent(l, &fitted.parameters))
        .collect::<Result<Vec<_>, _>>()
        .map_or(f64::NAN, |t| input_rms(&t));
    if let Some(reason) = poor_prediction(&result.quality, Some(&rate)) {
        result.status = FitStatus::PoorFit { reason };
    } else if let Some(reason) =
        judge_disturbance(&result, auto_noise(settings), input, torque_limit(&fitted), "drive's torque", &mut notes)
    {
        result.status = FitStatus::PoorFit { reason };
    }
    if let (Some(c), Some(sd)) = (current_fit, result.drive.as_ref()) {
        if let Some(reason) = given_motor_disagrees(&c, sd, &settings.drive_known) {
            result.status = FitStatus::PoorFit { reason };
        }
    }
    let stage_drive = result.drive.clone();
    let correlation = result.correlation.clone();
    let free = result.free.clone();
    let poor = matches!(result.status, FitStatus::PoorFit { .. });
    let undetermined: Vec<String> = match &result.status {
        FitStatus::NotIdentifiable { parameters, .. } => parameters.clone(),
        _ => Vec::new(),
    };
    let mut fit = finish(result, notes, &logs, &settings.mask, Method::OutputError);
    let Some(sd) = stage_drive else {
        fit.drive = Some(start.report(drive, f64::NAN));
        return Ok(fit);
    };
    push_drive_estimates(
        &mut fit,
        DriveEstimates {
            sd: &sd,
            kind,
            with_current,
            free: &free,
            b0_asked: settings.mask.is_free(ParameterId::B0),
            correlation: correlation.as_ref(),
            poor,
            undetermined: &undetermined,
        },
    );
    fit.drive = Some(start.report(sd.parameters, sd.current_rms));
    Ok(fit)
}

/// How much larger than the free current equation's residual [A] the fit's current residual may
/// be before a motor constant held at its given value counts as disagreeing with the logged
/// current: the output-error fit meets the free equation's residual to a few per cent when the
/// given km and Rm are right (tests/cli/drive_ident.rs), and a km 19 % off leaves 5.6 times it.
const GIVEN_MOTOR_RESIDUAL_RATIO: f64 = 2.0;

/// Why the fit of a voltage log with a current is poor when km or Rm is held at a given value
/// (`--known`, `--fix`; `known`) that the logged current contradicts: the fit's current
/// residual `sd.current_rms` [A] is more than [`GIVEN_MOTOR_RESIDUAL_RATIO`] times that of the
/// current equation fitted freely (`free`), whose km and Rm the message names. `None` when
/// nothing is held or the residuals agree.
fn given_motor_disagrees(free: &drive_fit::CurrentFit, sd: &StageDrive, known: &[DriveParameterId]) -> Option<String> {
    let held: Vec<String> = [DriveParameterId::Km, DriveParameterId::Rm]
        .into_iter()
        .filter(|id| known.contains(id))
        .map(|id| format!("{} = {:.5e} {}", id.name(), sd.parameters[id], id.info().unit))
        .collect();
    let ratio = sd.current_rms / free.rms;
    if held.is_empty() || !(free.rms > 0.0) || !(ratio > GIVEN_MOTOR_RESIDUAL_RATIO) {
        return None;
    }
    Some(format!(
        "the logged current contradicts the given {}: with it the current's residual is {:.3e} A, {ratio:.1} times \
         the {:.3e} A of the current equation fitted freely (km = {:.5e} N.m/A, Rm = {:.5e} Ohm); check the \
         motor's values in the parameter file or --known, or let the log fit them",
        held.join(", "),
        sd.current_rms,
        free.rms,
        free.km,
        free.rm
    ))
}

/// The name of a voltage fit's estimate km/Rm [N·m/V], which a voltage log without a current
/// determines where Rm alone rests on the given km.
pub const VOLTAGE_GAIN: &str = "km/Rm";

/// The name of a voltage fit's estimate b0 + km²/Rm [N·m·s/rad], the arm's damping a voltage log
/// without a current determines (viscous friction and back-EMF together).
pub const ARM_DAMPING: &str = "b0+km2/Rm";

/// What [`push_drive_estimates`] reads of a fit of drive logs.
struct DriveEstimates<'a> {
    /// The drive's part of the output-error stage's result.
    sd: &'a StageDrive,
    /// The logs' drive.
    kind: DriveKind,
    /// Whether a voltage log has a logged current.
    with_current: bool,
    /// The fitted model parameters, in the order of `correlation`.
    free: &'a [ParameterId],
    /// Whether b0 was to be fitted (the mask's b0).
    b0_asked: bool,
    /// The correlation of the fitted model parameters and the drive's [1].
    correlation: Option<&'a nalgebra::DMatrix<f64>>,
    /// Whether the fit is poor (no value is reported).
    poor: bool,
    /// The parameters the logs do not determine.
    undetermined: &'a [String],
}

/// The drive's estimates of a fit of drive logs, after the model's: km, Rm (voltage) or km
/// (current) with their standard errors from `sd`; for a voltage drive without a logged
/// current, km as given, Rm and b0 without a number, and the combinations the logs determine:
/// `km/Rm` [N·m/V] and `b0+km2/Rm` [N·m·s/rad], their standard errors from the `correlation`
/// of the fitted `free` model parameters and the drive's. `b0_asked`: whether b0 was to be
/// fitted (the mask's b0, even where the fit then held it at its bound 0 and `free` lacks it):
/// then b0 alone is not what the log determines, and the combination is presented as fitted.
fn push_drive_estimates(fit: &mut Fit, estimates: DriveEstimates) {
    let DriveEstimates { sd, kind, with_current, free, b0_asked, correlation, poor, undetermined } = estimates;
    let d = &sd.parameters;
    let se =
        |id: DriveParameterId| sd.free.iter().position(|&f| f == id).map(|i| sd.stderr[i]).filter(|s| s.is_finite());
    let ids: &[DriveParameterId] = match kind {
        DriveKind::Voltage => &[DriveParameterId::Km, DriveParameterId::Rm],
        DriveKind::Current if d.wc > 0.0 => &[DriveParameterId::Km, DriveParameterId::Wc],
        _ => &[DriveParameterId::Km],
    };
    let combined = kind == DriveKind::Voltage && !with_current;
    for &id in ids {
        let info = id.info();
        let fitted = sd.free.contains(&id);
        let known = !(poor || undetermined.iter().any(|u| u == info.name) || (combined && fitted));
        fit.estimates.push(Estimate {
            name: info.name.into(),
            unit: info.unit.into(),
            value: known.then_some(d[id]),
            stderr: if known && fitted { se(id) } else { None },
            fixed: !fitted,
            kept: false,
        });
    }
    if !combined {
        return;
    }
    // What a voltage log without a current determines.
    let b0 = fit.parameters.b0;
    let (km, rm) = (d.km, d.rm);
    let gain = km / rm;
    let damping = b0 + km * km / rm;
    let se_rm = se(DriveParameterId::Rm);
    let b0_index = free.iter().position(|&f| f == ParameterId::B0);
    let se_b0 = fit.estimates.iter().find(|e| e.name == "b0").and_then(|e| e.stderr);
    let rm_index = free.len() + sd.free.iter().position(|&f| f == DriveParameterId::Rm).unwrap_or(0);
    let rho = match (correlation, b0_index) {
        (Some(c), Some(i)) if rm_index < c.nrows() => c[(i, rm_index)],
        _ => 0.0,
    };
    let gain_se = se_rm.map(|s| gain / rm * s);
    let damping_se = se_rm.map(|s| {
        let a = km * km / (rm * rm) * s;
        let b = se_b0.unwrap_or(0.0);
        (a * a + b * b - 2.0 * rho * a * b).max(0.0).sqrt()
    });
    let b0_free = b0_asked;
    for e in fit.estimates.iter_mut().filter(|e| e.name == "b0" && b0_free) {
        e.value = None;
        e.stderr = None;
    }
    let value = |v: f64| (!poor).then_some(v);
    fit.estimates.push(Estimate {
        name: VOLTAGE_GAIN.into(),
        unit: "N.m/V".into(),
        value: value(gain),
        stderr: gain_se,
        fixed: false,
        kept: false,
    });
    fit.estimates.push(Estimate {
        name: ARM_DAMPING.into(),
        unit: "N.m.s/rad".into(),
        value: value(damping).filter(|_| b0_free),
        stderr: damping_se.filter(|_| b0_free),
        fixed: !b0_free,
        kept: false,
    });
    fit.notes.push(format!(
        "without a logged current a voltage log determines the torque per volt km/Rm and the arm's damping with the \
         back-EMF b0 + km²/Rm, not km, Rm and b0 apart: km is held at its given {km:.5e} N·m/A, and Rm and b0 (which \
         follow from it) are not presented as fitted; log the current (a `current` column) for km and Rm"
    ));
}
