//! The pipeline of torque logs with the arm free, one stage after the other, each taking the
//! previous one's result and returning its own: reading ([`Read`]) → the torque delays
//! ([`Delayed`], and per trial delay the aligned logs, [`Aligned`]) → stage 1, least squares
//! ([`Stage1`]) → stage 2, consistent least squares ([`Regressed`]) → its checks ([`Started`])
//! → stage 3, output error ([`OutputErrored`]) → quality and verdict (the [`Fit`]). Logs that
//! are all arm-locked leave after reading for [`arm_locked`](super::arm_locked).

use std::borrow::Cow;
use std::ops::ControlFlow;

use furuta_model::{DriveKind, ParameterId, State};

use super::arm_locked::identify_locked;
use super::sampling::{
    FIT_SAMPLES_PER_PERIOD, Sampling, combine_offsets, delayed_torque, estimate_initial, fmt_rate, shift_theta1,
    start_offsets, torque_delays, with_resolutions,
};
use super::settings::IdentifySettings;
use super::verdict::{auto_noise, finish, input_rms, judge_disturbance, poor_prediction, unphysical, weak_torque};
use crate::consistent::{self, ConsistentSettings};
use crate::fit::TauDelay;
use crate::lsq::{self, LsqSettings};
use crate::oe;
use crate::quality::with_free_run;
use crate::regressor::Regression;
use crate::stage::StageResult;
use crate::{Fit, FitQuality, FitStatus, IdentError, Method, RigLog, Theta1Offset, Theta1OffsetMode};

/// Reading: the torque logs (checked) with the angle resolutions of those that give none
/// inferred, and the notes so far.
struct Read<'a> {
    /// The logs, borrowed where nothing was inferred.
    logs: Cow<'a, [RigLog]>,
    /// The notes on the logs as read.
    notes: Vec<String>,
}

/// Delays and units: the logs as read and the torque delays [samples] to fit on them.
struct Delayed<'a> {
    /// The logs as read.
    logs: Cow<'a, [RigLog]>,
    /// The notes so far, with the delays' own.
    notes: Vec<String>,
    /// The delays to fit, in order ([`torque_delays`]).
    candidates: Vec<i32>,
    /// Whether they were estimated (otherwise given, or no torque to align).
    estimated: bool,
}

/// The logs of one trial torque delay, each one's θ1 less its starting pendulum zero offset.
struct Aligned {
    /// The logs, the torque delayed and θ1 shifted.
    logs: Vec<RigLog>,
    /// Each log's starting offset (given, or stage 1's estimate) [rad].
    start: Vec<Theta1Offset>,
    /// The notes so far, with the offsets' own.
    notes: Vec<String>,
}

/// Stage 1's least squares that passed its checks: what stage 2 starts from.
struct LeastSquared {
    /// The regression of stage 1.
    reg: Regression,
    /// Its least-squares solution.
    ls: lsq::LeastSquares,
    /// Its fitted values that are not physical ([`lsq::LeastSquares::unphysical`]) [SI units].
    unphysical: Vec<(ParameterId, f64)>,
    /// The notes of stage 1 so far.
    notes: Vec<String>,
}

/// Stage 1's outcome: passed on to stage 2, or stopped by a failed check.
enum Stage1 {
    /// The checks passed.
    Passed(Box<LeastSquared>),
    /// A check failed: the result says why, and no later stage runs.
    Stopped(Box<Regressed>),
}

/// What stages 1 and 2 end in: the last stage's result, whether stage 1's plausibility check
/// failed (its status then says why, and no later stage runs), and stage 1's unphysical values.
struct Regressed {
    /// The result of the last stage run.
    result: StageResult,
    /// Stage 1's base parameters failed [`lsq::LeastSquares::plausibility`].
    failed_check: bool,
    /// Stage 1's fitted values that are not physical ([`lsq::LeastSquares::unphysical`]) [SI units].
    unphysical: Vec<(ParameterId, f64)>,
}

/// Stages 1 and 2 checked: the parameter set that starts the output-error stage, and the notes.
struct Started {
    /// The result of stage 2 (stage 1's for `--method ls`), physically valid.
    result: StageResult,
    /// The pipeline's notes so far.
    notes: Vec<String>,
}

/// Stage 3's result, before its quality and verdict.
struct OutputErrored {
    /// The output-error stage's result.
    result: StageResult,
    /// The pipeline's notes so far.
    notes: Vec<String>,
    /// The logs' sampling against the pendulum's frequency.
    rate: Sampling,
}

/// The identification of torque logs (checked: one sample rate, valid): the stages in order,
/// each on the previous one's result; arm-locked logs only through
/// [`identify_locked`]. Errors as of `pipeline::identify`.
pub(super) fn identify_torque(
    logs: &[RigLog],
    settings: &IdentifySettings,
    on_stage: &mut dyn FnMut(&str),
) -> Result<Fit, IdentError> {
    let read = read(logs, settings);
    if read.logs.iter().all(|l| l.arm_locked) {
        return identify_locked(&read.logs, settings, on_stage, read.notes);
    }
    // The torque's alignment with the angles: given, or the best of the arm equation's fits.
    let delayed = delays(read, settings);
    let mut settings = settings.clone();
    settings.output_error.estimate_theta1_offset &= settings.theta1_offset == Theta1OffsetMode::Estimated;
    // Stage 1's best delay, and the logged alignment where that is another: the output-error fit
    // decides between them (a torque out of step is a disturbance it has to explain).
    let tried = delayed.candidates.len();
    let mut best: Option<Fit> = None;
    let mut failed: Option<IdentError> = None;
    for &d in &delayed.candidates {
        let Aligned { logs, start, notes } = align(&delayed, d, &settings);
        let mut fit = match identify_from(&logs, &settings, on_stage, notes) {
            Ok(f) => f,
            // A trial delay whose fit fails is not the logs' delay, if another one fits.
            Err(e) if tried > 1 && d != 0 => {
                failed = Some(e);
                continue;
            }
            Err(e) => return Err(e),
        };
        fit.theta1_offsets = combine_offsets(&start, &fit.theta1_offsets);
        fit.tau_delay = Some(TauDelay { samples: d, estimated: delayed.estimated });
        best = match best {
            Some(b) if !aligns_better(&fit, &b) => Some(b),
            _ => Some(fit),
        };
    }
    let mut fit = match (best, failed) {
        (Some(f), _) => f,
        (None, Some(e)) => return Err(e),
        (None, None) => {
            return Err(IdentError::InvalidOption { name: "delay".into(), message: "no delay to fit".into() });
        }
    };
    if tried > 1 {
        let d = fit.tau_delay.map_or(0, |t| t.samples);
        fit.notes.push(format!(
            "the output-error fit took the torque delay {d}: of the delays stage 1 found best and 0, the one whose \
             fit needs the smaller disturbance torque (then the better prediction)"
        ));
    }
    Ok(fit)
}

/// Reading: a note when the parameters' drive is not the logs', the angle resolutions inferred
/// (angles recorded in radians from encoder counts keep their resolution) and a note on each,
/// and a note on each log whose arm never moves while the pendulum swings (a drop test).
fn read<'a>(logs: &'a [RigLog], settings: &IdentifySettings) -> Read<'a> {
    let mut notes = Vec::new();
    if settings.drive.kind != DriveKind::Torque {
        notes.push(format!(
            "the {} drive of the parameters given is not used: every log is a log of the torque on the arm",
            settings.drive.kind
        ));
    }
    // Angles recorded in radians from encoder counts keep their resolution.
    let logs = with_resolutions(logs, &mut notes);
    // An arm that never moves (within an encoder step) while the pendulum swings is a drop test.
    for l in logs.iter().filter(|l| !l.arm_locked) {
        let span = |y: &[f64]| {
            y.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b)) - y.iter().fold(f64::INFINITY, |a, &b| a.min(b))
        };
        let step = l.resolution0.unwrap_or(0.0);
        let torque = l.tau.iter().any(|&t| t != 0.0);
        if span(&l.theta0) <= step && span(&l.theta1) > 0.0 && !torque {
            notes.push(format!(
                "{}: the arm angle θ0 never moves and no torque is logged: if the arm was held (a drop \
                 test), give --arm-locked to fit the pendulum alone",
                l.source
            ));
        }
    }
    Read { logs, notes }
}

/// Delays and units: the torque's alignment with the angles, given or the best of the arm
/// equation's fits ([`torque_delays`]).
fn delays<'a>(read: Read<'a>, settings: &IdentifySettings) -> Delayed<'a> {
    let Read { logs, mut notes } = read;
    let (candidates, estimated) = torque_delays(&logs, settings, &mut notes);
    Delayed { logs, notes, candidates, estimated }
}

/// The logs of `delayed` with the torque delay `d` applied ([`delayed_torque`]) and each log's
/// pendulum zero offset (given, or stage 1's estimate, refined by output error:
/// [`start_offsets`]) taken from θ1.
fn align(delayed: &Delayed, d: i32, settings: &IdentifySettings) -> Aligned {
    let aligned: Vec<RigLog> = delayed.logs.iter().map(|l| delayed_torque(l, d)).collect();
    let mut notes = delayed.notes.clone();
    // Each log's pendulum zero offset: given, or stage 1's estimate, refined by output error.
    let start = start_offsets(&aligned, settings, &mut notes);
    let logs = shift_theta1(&aligned, &start);
    Aligned { logs, start, notes }
}

/// Whether fit `a` of one torque alignment explains the logs better than fit `b` of another: a
/// fit that stands over one that does not, then the smaller disturbance torque (by more than
/// 10 %), then the smaller short-horizon prediction error.
fn aligns_better(a: &Fit, b: &Fit) -> bool {
    let stands = |f: &Fit| matches!(f.status, FitStatus::Converged | FitStatus::NotIdentifiable { .. });
    if stands(a) != stands(b) {
        return stands(a);
    }
    let sigma = |f: &Fit| f.noise.map_or(f64::INFINITY, |n| n.process_torque_std);
    let (sa, sb) = (sigma(a), sigma(b));
    if (sa - sb).abs() > 0.1 * sa.max(sb) {
        return sa < sb;
    }
    let prediction = |f: &Fit| {
        let q = f.quality;
        let v = q.nrmse_theta0_prediction.max(0.0) + q.nrmse_theta1_prediction.max(0.0);
        if v.is_finite() { v } else { f64::INFINITY }
    };
    prediction(a) < prediction(b)
}

/// The stages on torque logs, not all arm-locked, whose θ1 is shifted by the offsets of
/// stage 1 (or the given ones), each on the previous one's result. The fit's offsets are those
/// the output-error stage adds to them (none for the least-squares methods).
fn identify_from(
    logs: &[RigLog],
    settings: &IdentifySettings,
    on_stage: &mut dyn FnMut(&str),
    notes: Vec<String>,
) -> Result<Fit, IdentError> {
    // Stages 1 and 2.
    on_stage("least squares");
    let regressed = regression_stages(logs, settings, on_stage).map_err(|e| match e {
        IdentError::Model(m) => unphysical(m),
        other => other,
    })?;
    let started = match checked(regressed, logs, settings, notes)? {
        ControlFlow::Break(fit) => return Ok(fit),
        ControlFlow::Continue(s) => s,
    };
    let fitted = match output_error(started, logs, settings, on_stage)? {
        ControlFlow::Break(fit) => return Ok(fit),
        ControlFlow::Continue(f) => f,
    };
    verdict(fitted, logs, settings)
}

/// Stages 1 and 2: builds the regression from `logs` with `settings.regression`, runs
/// least squares and, unless `settings.method` is [`Method::LeastSquares`], consistent
/// least squares (announcing it to `on_stage`), whose result it returns. The notes
/// are those of both stages.
///
/// # Errors
/// Those of [`least_squares`] and [`consistent_stage`].
fn regression_stages(
    logs: &[RigLog],
    settings: &IdentifySettings,
    on_stage: &mut dyn FnMut(&str),
) -> Result<Regressed, IdentError> {
    match least_squares(logs, settings)? {
        Stage1::Stopped(r) => Ok(*r),
        Stage1::Passed(s) => consistent_stage(*s, settings, on_stage),
    }
}

/// Stage 1: the regression of `logs` and its least squares, and the checks that decide before
/// stage 2 ([`lsq::LeastSquares::plausibility`]): a failed check ends the stages with a
/// [`FitStatus::PoorFit`] naming the likely slips. A wrong sign always does; disagreeing l1
/// estimates or no gravity torque do unless the logs are sampled too coarsely for the regression
/// ([`Sampling::regression_biased`]) and the output-error stage, which needs no derivatives, is
/// to follow: it decides then, and a note says why. Logs too short for one swing stop too.
///
/// # Errors
/// Errors of [`Regression::from_logs`] and [`lsq::solve_with`].
fn least_squares(logs: &[RigLog], settings: &IdentifySettings) -> Result<Stage1, IdentError> {
    let known = &settings.known;
    let reg = Regression::from_logs(logs, known.eps, &settings.regression)?;
    let (fixed, mut notes) = lsq::fixed_base_parameters(&settings.mask, known);
    let mut ls = lsq::solve_with(&reg, &fixed, &LsqSettings::default())?;
    ls.weak_input = weak_torque(&reg, known);
    let unphysical = ls.unphysical(known, &settings.mask);
    let rate = Sampling::of(logs, known);
    let undetermined = matches!(ls.status(&settings.mask), FitStatus::NotIdentifiable { .. });
    // Rows spanning less than one swing tell the inertias from gravity by chance: any sign, which
    // the plausibility check would take for a slip in reading the log.
    let dt = logs.first().map_or(f64::NAN, |l| l.dt);
    let span = (ls.rows / 2) as f64 * dt;
    let swing = 0.5 / rate.f1;
    if span < swing {
        let status = FitStatus::PoorFit {
            reason: format!(
                "the logs are too short for stage 1: after the filter's edges its regression covers {span:.3} s ({} \
                 samples), less than one swing of the pendulum (half the period of its linearised frequency {:.2} \
                 Hz, {swing:.3} s), which does not tell the inertias from gravity; log longer (at least {:.2} s more)",
                ls.rows / 2,
                rate.f1,
                swing - span
            ),
        };
        let mut result = ls.result_with(known, &settings.mask, status);
        notes.append(&mut result.notes);
        result.notes = notes;
        return Ok(Stage1::Stopped(Box::new(Regressed { result, failed_check: true, unphysical })));
    }
    if let Some(bad) = ls.plausibility(known).filter(|_| !undetermined) {
        let deferred = bad.rate_may_explain && rate.regression_biased() && settings.method == Method::OutputError;
        if deferred {
            notes.push(format!(
                "least squares: {}; {}: the output-error stage, which needs no derivatives, decides",
                bad.finding,
                rate.regression_cause()
            ));
        } else {
            // A regression that explains next to nothing of the torque says so first; an input too
            // small for the encoders is the whole reason (what the numbers fail follows from it).
            let reason = match (ls.status(&settings.mask), &ls.weak_input) {
                (FitStatus::PoorFit { .. }, Some(weak)) => weak.clone(),
                (status, _) => {
                    let mut reason = match status {
                        FitStatus::PoorFit { reason } => format!("{reason}; and not plausible: {}", bad.finding),
                        _ => format!("not plausible: {}", bad.finding),
                    };
                    if bad.rate_may_explain && rate.regression_biased() {
                        reason.push_str(&format!(
                            "; the likely cause: {} (the output-error stage, --method oe, needs no derivatives)",
                            rate.regression_cause()
                        ));
                    }
                    let check = if reason.contains("the likely cause") { "otherwise check" } else { "check" };
                    reason.push_str(&format!("; {check}: {}", bad.causes.join("; or ")));
                    reason
                }
            };
            let status = FitStatus::PoorFit { reason };
            let mut result = ls.result_with(known, &settings.mask, status);
            notes.append(&mut result.notes);
            result.notes = notes;
            return Ok(Stage1::Stopped(Box::new(Regressed { result, failed_check: true, unphysical })));
        }
    }
    Ok(Stage1::Passed(Box::new(LeastSquared { reg, ls, unphysical, notes })))
}

/// Stage 2 on stage 1's result: consistent least squares, announced to `on_stage` (stage 1's
/// result alone for [`Method::LeastSquares`]), with the notes of both stages.
///
/// # Errors
/// Errors of [`consistent::solve`].
fn consistent_stage(
    stage1: LeastSquared,
    settings: &IdentifySettings,
    on_stage: &mut dyn FnMut(&str),
) -> Result<Regressed, IdentError> {
    let LeastSquared { reg, ls, unphysical, mut notes } = stage1;
    let known = &settings.known;
    let mut result = if settings.method == Method::LeastSquares {
        ls.result(known, &settings.mask)
    } else {
        notes.extend(ls.notes(known));
        on_stage("consistent least squares");
        let mut cls = consistent::solve(&reg, &ls, known, &settings.mask, &ConsistentSettings::default())?.result();
        // The constrained solution explains no more of the torque than the free one.
        if let (FitStatus::PoorFit { .. }, FitStatus::Converged) = (ls.status(&settings.mask), &cls.status) {
            cls.status = ls.status(&settings.mask);
        }
        cls
    };
    notes.append(&mut result.notes);
    result.notes = notes;
    Ok(Regressed { result, failed_check: false, unphysical })
}

/// The checks of stages 1 and 2's result `regressed` on `logs`, with the pipeline's `notes`:
/// numbers that fail the plausibility check, that the logs do not determine or (`--method ls`)
/// that are not physical end in their fit; for the least-squares methods, the fit with its
/// free-run quality; otherwise the start of the output-error stage.
///
/// # Errors
/// [`IdentError::Solver`] for a parameter set that is not physical; integration failures of
/// the free run.
fn checked(
    regressed: Regressed,
    logs: &[RigLog],
    settings: &IdentifySettings,
    mut notes: Vec<String>,
) -> Result<ControlFlow<Fit, Started>, IdentError> {
    let Regressed { mut result, failed_check, unphysical: unfitted } = regressed;
    notes.append(&mut result.notes);
    if failed_check || matches!(result.status, FitStatus::NotIdentifiable { .. }) {
        // Numbers that fail the plausibility check, or that the logs do not determine, start nothing.
        result.parameters = settings.known;
        result.quality = FitQuality::not_computed();
        return Ok(ControlFlow::Break(finish(result, notes, logs, &settings.mask, settings.method)));
    }
    if settings.method == Method::LeastSquares && !matches!(result.status, FitStatus::PoorFit { .. }) {
        if let Some(reason) = not_physical(&unfitted, &Sampling::of(logs, &settings.known)) {
            result.status = FitStatus::PoorFit { reason };
            result.parameters = settings.known;
            result.quality = FitQuality::not_computed();
            return Ok(ControlFlow::Break(finish(result, notes, logs, &settings.mask, settings.method)));
        }
    }
    result.parameters.validate().map_err(unphysical)?;
    if matches!(settings.method, Method::LeastSquares | Method::Consistent) {
        notes.push(
            "the least-squares standard errors take the filtered derivatives as exact; encoder noise in them biases \
             the estimates (errors in variables) beyond those errors: the output-error stage (--method oe, the \
             default) gives the honest uncertainty"
                .into(),
        );
    }
    if settings.method != Method::OutputError {
        let x0s: Vec<State> = logs.iter().map(estimate_initial).collect();
        let not_predicted = FitQuality { prediction_horizon: 0.0, ..FitQuality::not_computed() };
        result.quality = with_free_run(logs, &result.parameters, &x0s, not_predicted)?;
        result.initial_states = x0s;
        let mut fit = finish(result, notes, logs, &settings.mask, settings.method);
        // Stage 1's unphysical friction is not a value of the fit: the parameter set keeps the given one.
        for e in fit.estimates.iter_mut().filter(|e| unfitted.iter().any(|(id, _)| id.name() == e.name)) {
            e.value = None;
            e.stderr = None;
        }
        return Ok(ControlFlow::Break(fit));
    }
    Ok(ControlFlow::Continue(Started { result, notes }))
}

/// Stage 3 from stage 2's result: the output-error fit of `logs`, announced to `on_stage`. A fit
/// that fails on logs sampled too coarsely for the pendulum ends in its poor fit, naming that.
///
/// # Errors
/// Those of [`oe::stage`].
fn output_error(
    started: Started,
    logs: &[RigLog],
    settings: &IdentifySettings,
    on_stage: &mut dyn FnMut(&str),
) -> Result<ControlFlow<Fit, OutputErrored>, IdentError> {
    let Started { mut result, notes } = started;
    let rate = Sampling::of(logs, &settings.known);
    on_stage("output error");
    let result = match oe::stage(logs, &result.parameters, &settings.mask, &settings.output_error) {
        Ok(r) => r,
        // A fit that fails on a log sampled too coarsely for the pendulum fails for that reason.
        Err(IdentError::Solver { message, .. }) if rate.too_coarse() => {
            // Its own advice on units and signs would point away from the cause.
            let failure = message.split(" (check").next().unwrap_or(&message);
            result.status =
                FitStatus::PoorFit { reason: format!("{}; the output-error fit failed: {failure}", rate.cause()) };
            result.parameters = settings.known;
            result.quality = FitQuality::not_computed();
            return Ok(ControlFlow::Break(finish(result, notes, logs, &settings.mask, settings.method)));
        }
        Err(e) => return Err(e),
    };
    Ok(ControlFlow::Continue(OutputErrored { result, notes, rate }))
}

/// Quality and verdict of stage 3's result on `logs`: the free-run quality of the logs shifted
/// by the fitted offsets, the prediction and disturbance rules ([`poor_prediction`],
/// [`judge_disturbance`]), a note on a coarse sampling, and the [`Fit`].
///
/// # Errors
/// Integration failures of the free run.
fn verdict(fitted: OutputErrored, logs: &[RigLog], settings: &IdentifySettings) -> Result<Fit, IdentError> {
    let OutputErrored { mut result, mut notes, rate } = fitted;
    let refined = shift_theta1(logs, &result.theta1_offsets);
    result.quality = with_free_run(&refined, &result.parameters, &result.initial_states, result.quality)?;
    notes.append(&mut result.notes);
    let input = input_rms(logs);
    if let Some(reason) = poor_prediction(&result.quality, Some(&rate)) {
        result.status = FitStatus::PoorFit { reason };
    } else if let Some(reason) = judge_disturbance(&result, auto_noise(settings), input, None, "torque", &mut notes) {
        // Too coarse a sampling is the likelier cause of a model that does not explain the logs.
        let reason = if rate.too_coarse() { format!("{}; {reason}", rate.cause()) } else { reason };
        result.status = FitStatus::PoorFit { reason };
    } else if rate.too_coarse() {
        notes.push(format!(
            "this fit converged, but {} Hz gives {:.1} samples per period of the pendulum's linearised frequency \
             {:.2} Hz, fewer than the {FIT_SAMPLES_PER_PERIOD} a fit needs to be reliable (at least {:.1} Hz): check it \
             against a log sampled faster (furuta validate)",
            fmt_rate(rate.rate),
            rate.per_period(),
            rate.f1,
            FIT_SAMPLES_PER_PERIOD * rate.f1
        ));
    }
    Ok(finish(result, notes, logs, &settings.mask, Method::OutputError))
}

/// The poor-fit reason of a least-squares fit (`--method ls`) whose `unphysical` values include an
/// inertia or l1 ≤ 0 (a friction < 0 within the noise is only not reported); `None` otherwise.
/// The sampling `rate` is named first when it biases the regression.
fn not_physical(unphysical: &[(ParameterId, f64)], rate: &Sampling) -> Option<String> {
    use ParameterId::*;
    let bad: Vec<String> = unphysical
        .iter()
        .filter(|(id, _)| [I0, L1, J1].contains(id))
        .map(|(id, v)| format!("{id} = {v:.4e} {} ≤ 0", id.info().unit))
        .collect();
    let sampling = if rate.regression_biased() {
        format!(
            "; the likely cause: {} (the output-error stage, --method oe, needs no derivatives); otherwise",
            rate.regression_cause()
        )
    } else {
        String::new()
    };
    (!bad.is_empty()).then(|| {
        format!(
            "not physical: {}{sampling}; no pendulum has such values: either the log is not read as recorded \
             (check --degrees, the encoder resolution --lines0/--lines1 or --counts0/--counts1, --tau-scale, the \
             columns and the angle directions --reverse-theta0/1, --theta1-zero-hanging), or its torque excites the \
             rig too little for least squares (the output-error stage, --method oe, or a larger torque)",
            bad.join(", ")
        )
    })
}
