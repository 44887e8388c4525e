//! The whole identification: the stages composed in order, fit quality, the [`Fit`].
//!
//! Each stage ends in a [`StageResult`]; the result of one starts the next
//! (stage 1's regression and solution feed stage 2, stage 2's parameter set
//! starts stage 3), and the last one, with its fit quality completed by a
//! free-run simulation, becomes the [`Fit`] ([`StageResult::into_fit`]).

use crate::consistent::{self, ConsistentSettings};
use crate::drive_fit::{self, Delays};
use crate::lsq::{self, LsqSettings};
use crate::oe::{self, OutputErrorSettings};
use crate::quality::with_free_run;
use crate::regressor::Regression;
use crate::stage::StageDrive;
use crate::stage::StageResult;
use crate::{DriveReport, quality::with_free_run_driven};
use crate::{Estimate, Fit, FitQuality, FitStatus, IdentError, Method, ParameterMask, RigLog};
use crate::{Theta1Offset, Theta1OffsetMode};
use furuta_model::state::{OMEGA0, OMEGA1, THETA0, THETA1};
use furuta_model::{Drive, DriveKind, DriveParameterId, N_STATES, ParameterId, Parameters, State};

pub use crate::quality::free_run;

/// What to identify and how.
#[derive(Debug, Clone, PartialEq)]
pub struct IdentifySettings {
    /// The stages to run. Default [`Method::OutputError`] (all three).
    pub method: Method,
    /// Known values (m1, L0, g, eps measured on the rig) and the values of fixed
    /// parameters; also the fallback starting point. Default Table I.
    pub known: Parameters,
    /// Which parameters are fitted. Default I0, J1, l1, b0, fc0, b1, fc1.
    pub mask: ParameterMask,
    /// Settings of stage 3.
    pub output_error: OutputErrorSettings,
    /// Settings of the regression of stages 1 and 2.
    pub regression: crate::regressor::RegressionSettings,
    /// The drive of the logs of a current or voltage drive (from the parameter file): its
    /// kind must be theirs; its parameters are the starting point of the fitted ones and the
    /// values of the others (the limits i_max, v_max). Default [`Drive::TORQUE`].
    pub drive: Drive,
    /// Drive parameters given as known: they are not fitted. Default none.
    pub drive_known: Vec<DriveParameterId>,
    /// The channels' sample delays of drive logs; `None` (the default) estimates them.
    pub delays: Option<Delays>,
    /// Each log's pendulum zero offset c1 [rad] (θ1 as logged = θ1 + c1): estimated in every
    /// stage (the default), or given. See [`crate::Theta1Offset`].
    pub theta1_offset: Theta1OffsetMode,
    /// The torque logs' delay [samples]: the torque logged at row k acts from t_(k+d) on (−1:
    /// the row's torque acted on [t_(k−1), t_k), as FMPy's result files record an input); `None`
    /// (the default) estimates it over [`TAU_DELAYS`].
    pub tau_delay: Option<i32>,
}

impl Default for IdentifySettings {
    fn default() -> Self {
        Self {
            method: Method::OutputError,
            known: Parameters::default(),
            mask: ParameterMask::default(),
            output_error: OutputErrorSettings::default(),
            regression: crate::regressor::RegressionSettings::default(),
            drive: Drive::TORQUE,
            drive_known: Vec::new(),
            delays: None,
            theta1_offset: Theta1OffsetMode::Estimated,
            tau_delay: None,
        }
    }
}

/// Parameters an arm-locked log can inform: J1 (given l1), b1 and fc1.
const LOCKED_FREE: [ParameterId; 3] = [ParameterId::J1, ParameterId::B1, ParameterId::Fc1];

/// Identifies the parameters from `logs`; `on_stage` is told the name of each
/// stage as it starts (for a progress display).
///
/// # Errors
/// [`IdentError::InvalidOption`] for no logs or unusable settings,
/// [`IdentError::LogFile`] for logs with different sample rates; errors of the stages. Data that do not
/// determine the parameters give `Ok` with [`FitStatus::NotIdentifiable`]; a fit whose numbers
/// are not the rig's (stage 1's plausibility check fails, the model does not follow the logs, or
/// the fit of a too coarsely sampled log fails) `Ok` with [`FitStatus::PoorFit`], naming the likely
/// causes, and no fitted value.
pub fn identify(
    logs: &[RigLog],
    settings: &IdentifySettings,
    on_stage: &mut dyn FnMut(&str),
) -> Result<Fit, IdentError> {
    let first = logs.first().ok_or_else(|| IdentError::InvalidOption {
        name: "logs".into(),
        message: "no log given: pass at least one rig log".into(),
    })?;
    for l in logs {
        l.validate()?;
        if (l.dt - first.dt).abs() > 1e-9 * first.dt {
            return Err(IdentError::LogFile {
                file: l.source.clone(),
                message: format!(
                    "sampled every {} s, but {} every {} s: logs fitted together must share one sample rate",
                    l.dt, first.source, first.dt
                ),
            });
        }
    }
    settings.known.validate()?;
    if logs.iter().any(|l| l.drive != DriveKind::Torque) {
        return identify_driven(logs, settings, on_stage);
    }
    let mut notes = Vec::new();
    if settings.drive.kind != DriveKind::Torque {
        notes.push(format!(
            "the {} drive of the parameters given is not used: every log is a log of the torque on the arm",
            settings.drive.kind
        ));
    }
    // Angles recorded in radians from encoder counts keep their resolution.
    let inferred = with_resolutions(logs, &mut notes);
    let logs = &inferred[..];
    let all_locked = logs.iter().all(|l| l.arm_locked);
    if all_locked {
        // No stage 1 on a drop test: its offset is the output-error stage's alone.
        let start: Vec<Theta1Offset> = match settings.theta1_offset {
            Theta1OffsetMode::Given(v) => vec![Theta1Offset::given(v); logs.len()],
            Theta1OffsetMode::Estimated => {
                vec![Theta1Offset::unknown(); logs.len()]
            }
        };
        let shifted = shift_theta1(logs, &start);
        let mut s = settings.clone();
        s.output_error.estimate_theta1_offset &= s.theta1_offset == Theta1OffsetMode::Estimated;
        let mut fit = identify_arm_locked(&shifted, &s, on_stage, notes)?;
        fit.theta1_offsets = combine_offsets(&start, &fit.theta1_offsets);
        return Ok(fit);
    }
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
    // The torque's alignment with the angles: given, or the best of the arm equation's fits.
    let (candidates, estimated) = torque_delays(logs, settings, &mut notes);
    let mut settings = settings.clone();
    settings.output_error.estimate_theta1_offset &= settings.theta1_offset == Theta1OffsetMode::Estimated;
    // Stage 1's best delay, and the logged alignment where that is another: the output-error fit
    // decides between them (a torque out of step is a disturbance it has to explain).
    let mut best: Option<Fit> = None;
    let mut failed: Option<IdentError> = None;
    let tried = candidates.len();
    for d in candidates {
        let aligned: Vec<RigLog> = logs.iter().map(|l| delayed_torque(l, d)).collect();
        let mut notes = notes.clone();
        // Each log's pendulum zero offset: given, or stage 1's estimate, refined by output error.
        let start = start_offsets(&aligned, &settings, &mut notes);
        let shifted = shift_theta1(&aligned, &start);
        let mut fit = match identify_from(&shifted, &settings, on_stage, notes) {
            Ok(f) => f,
            // A trial delay whose fit fails is not the logs' delay, if another one fits.
            Err(e) if tried > 1 && d != 0 => {
                failed = Some(e);
                continue;
            }
            Err(e) => return Err(e),
        };
        fit.theta1_offsets = combine_offsets(&start, &fit.theta1_offsets);
        fit.tau_delay = Some(TauDelay { samples: d, estimated });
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

/// [`identify`] of torque logs, not all arm-locked, whose θ1 is shifted by the offsets of
/// stage 1 (or the given ones): the stages in order. The fit's offsets are those the
/// output-error stage adds to them (none for the least-squares methods).
fn identify_from(
    logs: &[RigLog],
    settings: &IdentifySettings,
    on_stage: &mut dyn FnMut(&str),
    mut notes: Vec<String>,
) -> Result<Fit, IdentError> {
    // Stages 1 and 2.
    on_stage("least squares");
    let Regressed { mut result, failed_check, unphysical: unfitted } = regression_stages(logs, settings, on_stage)
        .map_err(|e| match e {
            IdentError::Model(m) => unphysical(m),
            other => other,
        })?;
    notes.append(&mut result.notes);
    if failed_check || matches!(result.status, FitStatus::NotIdentifiable { .. }) {
        // Numbers that fail the plausibility check, or that the logs do not determine, start nothing.
        result.parameters = settings.known;
        result.quality = FitQuality::not_computed();
        return Ok(finish(result, notes, logs, &settings.mask, settings.method));
    }
    if settings.method == Method::LeastSquares && !matches!(result.status, FitStatus::PoorFit { .. }) {
        if let Some(reason) = not_physical(&unfitted, &Sampling::of(logs, &settings.known)) {
            result.status = FitStatus::PoorFit { reason };
            result.parameters = settings.known;
            result.quality = FitQuality::not_computed();
            return Ok(finish(result, notes, logs, &settings.mask, settings.method));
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
        return Ok(fit);
    }
    let rate = Sampling::of(logs, &settings.known);
    on_stage("output error");
    let mut result = match oe::stage(logs, &result.parameters, &settings.mask, &settings.output_error) {
        Ok(r) => r,
        // A fit that fails on a log sampled too coarsely for the pendulum fails for that reason.
        Err(IdentError::Solver { message, .. }) if rate.too_coarse() => {
            // Its own advice on units and signs would point away from the cause.
            let failure = message.split(" (check").next().unwrap_or(&message);
            result.status =
                FitStatus::PoorFit { reason: format!("{}; the output-error fit failed: {failure}", rate.cause()) };
            result.parameters = settings.known;
            result.quality = FitQuality::not_computed();
            return Ok(finish(result, notes, logs, &settings.mask, settings.method));
        }
        Err(e) => return Err(e),
    };
    let refined = shift_theta1(logs, &result.theta1_offsets);
    result.quality = with_free_run(&refined, &result.parameters, &result.initial_states, result.quality)?;
    notes.append(&mut result.notes);
    let input = input_rms(logs);
    if let Some(reason) = poor_prediction(&result.quality, Some(&rate)) {
        result.status = FitStatus::PoorFit { reason };
    } else if let Some(reason) = judge_disturbance(&result, auto_noise(settings), input, None, "torque", &mut notes) {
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

/// Stages 1 and 2: builds the regression from `logs` with `settings.regression`, runs
/// least squares and, unless `settings.method` is [`Method::LeastSquares`], consistent
/// least squares (announcing it to `on_stage`), whose result it returns. The notes
/// are those of both stages.
///
/// Stage 1's plausibility check ([`lsq::LeastSquares::plausibility`]) decides before stage 2:
/// a failed check ends the stages with a [`FitStatus::PoorFit`] naming the likely slips. A wrong
/// sign always does; disagreeing l1 estimates or no gravity torque do unless the logs are sampled
/// too coarsely for the regression ([`Sampling::regression_biased`]) and the output-error stage,
/// which needs no derivatives, is to follow: it decides then, and a note says why.
///
/// # Errors
/// Errors of [`Regression::from_logs`], [`lsq::solve_with`] and [`consistent::solve`].
fn regression_stages(
    logs: &[RigLog],
    settings: &IdentifySettings,
    on_stage: &mut dyn FnMut(&str),
) -> Result<Regressed, IdentError> {
    let known = &settings.known;
    let reg = Regression::from_logs(logs, known.eps, &settings.regression)?;
    let (fixed, mut notes) = lsq::fixed_base_parameters(&settings.mask, known);
    let ls = lsq::solve_with(&reg, &fixed, &LsqSettings::default())?;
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
        return Ok(Regressed { result, failed_check: true, unphysical });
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
            // A regression that explains next to nothing of the torque says so first.
            let mut reason = match ls.status(&settings.mask) {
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
            let status = FitStatus::PoorFit { reason };
            let mut result = ls.result_with(known, &settings.mask, status);
            notes.append(&mut result.notes);
            result.notes = notes;
            return Ok(Regressed { result, failed_check: true, unphysical });
        }
    }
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

/// The sample rate of the logs against the pendulum's linearised frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Sampling {
    /// The logs' sample rate [Hz].
    rate: f64,
    /// The pendulum's frequency linearised about hanging with the arm free, of the given
    /// parameters: f1 = √(m1·g·l1 / (M22 − M12²/M11)) / 2π with M at θ1 = π [Hz].
    f1: f64,
}

/// Samples per period of the pendulum's linearised frequency below which the regression of
/// stages 1 and 2 is biased by the sampling [1]. Its derivatives come through a low-pass at a
/// fifth of the sample rate ([`crate::filter::MAX_CUTOFF_FRACTION`]), and a swinging pendulum
/// carries harmonics of f1 well above it. Measured (`furuta synth`, seeds 1–6, the rig of the tests
/// and Table I, f1 = 1.55 Hz): at 100 Hz and above the three l1 estimates of stage 1 agree within
/// 13 %, at 50 Hz (32 samples a period) within a factor 1.53, at 20 Hz (13) they differ by factors
/// of 1.5 to 11 and the output-error stage still converges from them.
const REGRESSION_SAMPLES_PER_PERIOD: f64 = 30.0;

/// Samples per period of the pendulum's linearised frequency below which the output-error fit
/// is unreliable [1]: the sampling theorem asks for more than 2; the fit integrates the model
/// between samples and compares the angles, which a swinging pendulum moves by more than a radian a
/// sample at 10 Hz. Measured (`furuta synth --duration 30`): at 10 Hz (6.5 samples a period) two of
/// three Table I logs fail and one converges; at 20 Hz (13) the logs of the tests converge to 0.5 %.
const FIT_SAMPLES_PER_PERIOD: f64 = 10.0;

impl Sampling {
    /// The sampling of `logs` (one rate: [`identify`] checks it) for the pendulum of `known`.
    fn of(logs: &[RigLog], known: &Parameters) -> Self {
        let rate = logs.first().map_or(f64::INFINITY, |l| 1.0 / l.dt);
        let (m1, l0, l1) = (known.m1, known.l0, known.l1);
        let m11 = known.i0 + m1 * l0 * l0;
        let m12 = m1 * l0 * l1;
        let m22 = known.j1 + m1 * l1 * l1;
        let f1 = (m1 * known.g * l1 / (m22 - m12 * m12 / m11)).sqrt() / (2.0 * std::f64::consts::PI);
        Self { rate, f1 }
    }

    /// Samples per period of f1 [1].
    fn per_period(&self) -> f64 {
        self.rate / self.f1
    }

    /// Whether the regression's derivatives are biased by the sampling ([`REGRESSION_SAMPLES_PER_PERIOD`]).
    fn regression_biased(&self) -> bool {
        self.per_period() < REGRESSION_SAMPLES_PER_PERIOD
    }

    /// Whether the logs are sampled too coarsely for any fit ([`FIT_SAMPLES_PER_PERIOD`]).
    fn too_coarse(&self) -> bool {
        self.per_period() < FIT_SAMPLES_PER_PERIOD
    }

    /// Why the regression is biased, in words with the numbers.
    fn regression_cause(&self) -> String {
        format!(
            "at {} Hz the log has {:.1} samples per period of the pendulum's linearised frequency {:.2} Hz, too few \
             for the regression's derivatives (it needs {REGRESSION_SAMPLES_PER_PERIOD}: at least {:.0} Hz)",
            fmt_rate(self.rate),
            self.per_period(),
            self.f1,
            (REGRESSION_SAMPLES_PER_PERIOD * self.f1).ceil()
        )
    }

    /// Why no fit can be trusted, in words with the numbers.
    fn cause(&self) -> String {
        format!(
            "{} Hz is too coarse for a pendulum of linearised frequency {:.2} Hz: {:.1} samples per period, and the \
             fit needs {FIT_SAMPLES_PER_PERIOD} (at least {:.1} Hz); log faster",
            fmt_rate(self.rate),
            self.f1,
            self.per_period(),
            FIT_SAMPLES_PER_PERIOD * self.f1
        )
    }
}

/// A sample rate [Hz] as a user writes it: `10`, `12.5`.
fn fmt_rate(rate: f64) -> String {
    let r = (rate * 1e3).round() / 1e3;
    format!("{r}")
}

/// The identification's [`Fit`] from the last stage's result, with the pipeline's `notes`
/// first. Only the output-error stage's correlation is reported: the least-squares ones
/// take the filtered derivatives as exact.
fn finish(
    mut result: StageResult,
    mut notes: Vec<String>,
    logs: &[RigLog],
    mask: &ParameterMask,
    method: Method,
) -> Fit {
    notes.append(&mut result.notes);
    result.notes = notes;
    if result.method != Method::OutputError {
        result.correlation = None;
    }
    result.into_fit(logs.iter().map(|l| l.source.clone()).collect(), mask, method)
}

/// Arm-locked logs only: the pendulum equation alone, fitted by output error.
///
/// A locked arm leaves θ̈1 = (m1·g·l1·sin θ1 − b1·θ̇1 − fc1·tanh(θ̇1/eps)) / M with M = J1 + m1·l1²:
/// the log determines ω² = m1·g·l1/M, b1/M and fc1/M, and J1 = M − m1·l1² = m1·l1·(g/ω² − l1)
/// follows for the given l1 only when l1 ≤ g/ω². So the fit runs in an equivalent surrogate
/// pendulum ([`Surrogate`]) whose J1 stays positive for any frequency the samples resolve, and
/// its result is mapped back to the given l1; it starts at the frequency a regression of the
/// log's second differences gives ([`omega_sq_estimate`]), not at the given J1's. When the given l1 is too long for the measured
/// frequency (J1 would be ≤ 0), J1 and the absolute friction b1, fc1 (which scale with M, and
/// so with the l1 that is wrong) are reported without a value; a note gives the reason, the
/// bound l1 ≤ g/ω² and the friction's upper bounds, and ω², b1_rel, fc1_rel, l1_max and the
/// fit quality are reported as always. The parameter set keeps the given J1, b1, fc1 then.
fn identify_arm_locked(
    logs: &[RigLog],
    settings: &IdentifySettings,
    on_stage: &mut dyn FnMut(&str),
    mut notes: Vec<String>,
) -> Result<Fit, IdentError> {
    let mut mask = ParameterMask::none();
    for id in LOCKED_FREE {
        mask.set(id, settings.mask.is_free(id));
    }
    let dropped: Vec<&str> =
        settings.mask.free_ids().into_iter().filter(|id| !LOCKED_FREE.contains(id)).map(ParameterId::name).collect();
    if !dropped.is_empty() {
        notes.push(format!(
            "arm-locked logs carry no information on {}: kept at their given values. The pendulum \
             alone determines ω² = m1·g·l1/(J1 + m1·l1²) and its friction relative to J1 + m1·l1²; \
             J1 is fitted for l1 = {} m (give the measured l1 with --known l1=…)",
            dropped.join(", "),
            settings.known.l1
        ));
    }
    if mask.free_names().is_empty() {
        return Err(IdentError::InvalidOption {
            name: "free".into(),
            message: "an arm-locked log can fit only J1, b1 and fc1, and none of them is free".into(),
        });
    }
    // A log that cannot be a pendulum's as read is not fitted: the fit would fail or mislead.
    if let Some(reason) = locked_swing_check(logs) {
        let free = mask.free_ids();
        let result = StageResult {
            method: Method::OutputError,
            parameters: settings.known,
            stderr: vec![f64::NAN; free.len()],
            free,
            correlation: None,
            quality: FitQuality::not_computed(),
            status: FitStatus::PoorFit { reason },
            notes: Vec::new(),
            initial_states: Vec::new(),
            noise: None,
            drive: None,
            theta1_offsets: Vec::new(),
        };
        let mut out = finish(result, notes, logs, &mask, Method::OutputError);
        for e in out.estimates.iter_mut().filter(|e| dropped.contains(&e.name.as_str())) {
            e.kept = true;
        }
        return Ok(out);
    }
    on_stage("output error (arm locked)");
    // The continuity defects make the default segments fit a drop test as one simulation: no
    // longer horizons are needed.
    let oe_settings = settings.output_error.clone();
    let known = settings.known;
    let dt = logs.iter().map(|l| l.dt).fold(f64::INFINITY, f64::min);
    let w2_start = mask.is_free(ParameterId::J1).then(|| omega_sq_estimate(logs)).flatten();
    let surrogate = Surrogate::new(&known, dt, w2_start)?;
    let mut result = oe::stage(logs, &surrogate.start, &mask, &oe_settings)?;
    // The surrogate simulates exactly the fitted pendulum: the fit quality comes from it.
    let refined = shift_theta1(logs, &result.theta1_offsets);
    result.quality = with_free_run(&refined, &result.parameters, &result.initial_states, result.quality)?;
    notes.append(&mut result.notes);
    if let Some(reason) = poor_prediction(&result.quality, None) {
        result.status = FitStatus::PoorFit { reason };
    }
    let ps = result.parameters;
    let se = |id: ParameterId| result.stderr_of(id).filter(|s| s.is_finite());
    let (se_j1, se_b1, se_fc1) = (se(ParameterId::J1), se(ParameterId::B1), se(ParameterId::Fc1));
    let rho = |a: ParameterId, b: ParameterId| {
        let (i, j) = (result.free.iter().position(|&f| f == a)?, result.free.iter().position(|&f| f == b)?);
        result.correlation.as_ref().map(|c| c[(i, j)]).filter(|r| r.is_finite())
    };
    let (rho_b1, rho_fc1) = (rho(ParameterId::J1, ParameterId::B1), rho(ParameterId::J1, ParameterId::Fc1));
    // What the log determines, in the surrogate (M_s = J1_s + m1·l1_s²).
    let ms = ps.j1 + ps.m1 * ps.l1 * ps.l1;
    let w2 = ps.m1 * ps.g * ps.l1 / ms;
    let (b1_rel, fc1_rel) = (ps.b1 / ms, ps.fc1 / ms);
    // δ(f/M_s) = δf/M_s − (f/M_s)·δJ1_s/M_s, with the fit's correlation of f and J1_s.
    let rel_se = |ratio: f64, se_f: Option<f64>, rho: Option<f64>| {
        let sf = se_f? / ms;
        let sj = se_j1.map_or(0.0, |s| ratio * s / ms);
        Some((sf * sf + sj * sj - 2.0 * rho.unwrap_or(0.0) * sf * sj).max(0.0).sqrt())
    };
    let w2_se = se_j1.map(|s| w2 * s / ms);
    // Back to the given l1: every fitted parameter is a linear map of the surrogate's.
    let given = surrogate.to_given(&ps);
    let consistent = given.j1 > 0.0;
    let mut stderr = result.stderr.clone();
    for (s, id) in stderr.iter_mut().zip(&result.free) {
        *s = surrogate.stderr_to_given(*id, *s);
    }
    result.stderr = stderr;
    result.parameters = if consistent { given } else { known };
    if !consistent {
        result.correlation = None;
    }
    let poor = matches!(result.status, FitStatus::PoorFit { .. });
    let mut out = finish(result, notes, logs, &mask, Method::OutputError);
    // Asked for, but not in an arm-locked log: the given values are kept, not identified.
    for e in out.estimates.iter_mut().filter(|e| dropped.contains(&e.name.as_str())) {
        e.kept = true;
    }
    if !consistent {
        let undetermined = [ParameterId::J1, ParameterId::B1, ParameterId::Fc1];
        for e in out.estimates.iter_mut().filter(|e| undetermined.iter().any(|id| id.name() == e.name)) {
            e.value = None;
            e.stderr = None;
        }
        let l1_max = known.g / w2;
        let m_max = known.m1 * known.g * l1_max / w2;
        out.notes.push(format!(
            "J1 not determined: for the given l1 = {} m it would be m1·l1·(g/ω² − l1) = {:.4e} kg·m² ≤ 0, \
             but the pendulum swings at ω² = {w2:.4} rad²/s², which needs l1 ≤ g/ω² = {l1_max:.4} m (l1_max). The \
             given l1 is too long for this pendulum: give its measured l1 with --known l1=… for J1, b1 and fc1. \
             b1 and fc1 scale with J1 + m1·l1² = m1·g·l1/ω² and so with l1: they are not given either; what \
             the log determines is b1_rel = b1/(J1 + m1·l1²) and fc1_rel = fc1/(J1 + m1·l1²), and for any \
             l1 ≤ l1_max, b1 ≤ {:.4e} N·m·s/rad and fc1 ≤ {:.4e} N·m",
            known.l1,
            given.j1,
            b1_rel * m_max,
            fc1_rel * m_max
        ));
    }
    let l1_max = known.g / w2;
    // The combinations an arm-locked log determines whatever l1 is: (name, unit, value, stderr, fixed).
    let combinations = [
        ("omega1_sq", "rad2/s2", w2, w2_se, false),
        ("b1_rel", "1/s", b1_rel, rel_se(b1_rel, se_b1, rho_b1), !mask.is_free(ParameterId::B1)),
        ("fc1_rel", "rad/s2", fc1_rel, rel_se(fc1_rel, se_fc1, rho_fc1), !mask.is_free(ParameterId::Fc1)),
        ("l1_max", "m", l1_max, w2_se.map(|s| l1_max * s / w2), false),
    ];
    for (name, unit, value, stderr, fixed) in combinations {
        let (value, stderr) = if poor { (None, None) } else { (Some(value), stderr) };
        out.estimates.push(Estimate { name: name.into(), unit: unit.into(), value, stderr, fixed, kept: false });
    }
    Ok(out)
}

/// Standard errors by which the ω² of [`locked_swing_check`] must lie from zero to count [1].
/// On logs read right it lies 40–280 standard errors above zero (the real drop test 260; `furuta
/// synth --arm-locked` at 100 Hz and 1 kHz, released at 1.6 and 3 rad, 43–280), and the same
/// below zero with θ1 zero hanging read as upright; degrees read as radians give −0.7 to 6.5.
const LOCKED_SWING_SIGMAS: f64 = 3.0;

/// The poor-fit reason when arm-locked `logs` cannot be a pendulum's as read; `None` when they
/// can (or the check cannot tell). The least-squares fit of θ̈1 = ω²·sin θ1 (friction neglected;
/// θ̈1 from second differences over ±h samples, h·Δt ≈ 20 ms so that the encoder steps do not
/// drown the acceleration, and its standard error counting one independent residual per h
/// samples) must give an ω² at least [`LOCKED_SWING_SIGMAS`] standard errors above zero: a
/// pendulum falls towards hanging. Significantly below zero, it swings about what the model takes
/// as upright (θ1 measured from hanging); within the noise while θ1 moves by more than 0.1 rad,
/// its acceleration does not follow sin θ1 at all (degrees read as radians, a wrong resolution
/// or column).
fn locked_swing_check(logs: &[RigLog]) -> Option<String> {
    let (mut num, mut den, mut yy, mut n, mut h_max) = (0.0, 0.0, 0.0, 0usize, 1usize);
    let mut span = 0.0f64;
    for l in logs.iter().filter(|l| l.arm_locked) {
        let y = &l.theta1;
        let h = ((0.02 / l.dt).round() as usize).max(2);
        h_max = h_max.max(h);
        let dt2 = (h as f64 * l.dt).powi(2);
        for k in h..y.len().saturating_sub(h) {
            let a = (y[k + h] - 2.0 * y[k] + y[k - h]) / dt2;
            let s = y[k].sin();
            num += a * s;
            den += s * s;
            yy += a * a;
            n += 1;
        }
        let (lo, hi) = y.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)));
        span = span.max(hi - lo);
    }
    if n < 2 || !(den > 0.0) {
        return None;
    }
    let w2 = num / den;
    let residual = ((yy - 2.0 * w2 * num + w2 * w2 * den) / (n - 1) as f64).max(0.0);
    let se = (residual / den * h_max as f64).sqrt();
    if !(se > 0.0 && se.is_finite() && w2.is_finite()) {
        return None;
    }
    let sigmas = w2 / se;
    if sigmas < -LOCKED_SWING_SIGMAS {
        Some(format!(
            "not plausible: the pendulum swings about θ1 = 0, which the model takes as upright (θ̈1 = ω²·sin θ1 \
             gives ω² = {w2:.4} ± {se:.1e} rad²/s², below zero: a pendulum falls towards hanging); check: θ1 is \
             measured from the hanging position (give --theta1-zero-hanging)"
        ))
    } else if sigmas.abs() < LOCKED_SWING_SIGMAS && span > 0.1 {
        Some(format!(
            "not plausible: the pendulum's acceleration does not follow sin θ1 (θ̈1 = ω²·sin θ1 gives ω² = {w2:.4} ± \
             {se:.1e} rad²/s², within the noise of zero, while θ1 moves over {span:.3} rad); check: angles in \
             degrees read as radians (give --degrees); or a wrong encoder resolution (--lines1 counts lines, \
             --counts1 counts per revolution); or a θ1 column that is not the pendulum's angle (--theta1-column)"
        ))
    } else {
        None
    }
}

/// A starting value of ω² = m1·g·l1/(J1 + m1·l1²) [rad²/s²] from arm-locked `logs`: the least-squares
/// fit of θ̈1 = ω²·sin θ1 (friction neglected) with θ̈1 from second differences over ±2 samples;
/// `None` when the logs do not give a positive, finite one.
fn omega_sq_estimate(logs: &[RigLog]) -> Option<f64> {
    let (mut num, mut den) = (0.0, 0.0);
    for l in logs.iter().filter(|l| l.arm_locked) {
        let y = &l.theta1;
        for k in 2..y.len().saturating_sub(2) {
            let a = (y[k + 2] - 2.0 * y[k] + y[k - 2]) / (4.0 * l.dt * l.dt);
            let s = y[k].sin();
            num += a * s;
            den += s * s;
        }
    }
    let w2 = num / den;
    (w2.is_finite() && w2 > 0.0).then_some(w2)
}

/// `logs` with the angle resolution of every log that gives none inferred from its values
/// (angles recorded in radians from encoder counts keep their steps), and a note in `notes`
/// for each resolution found. Logs that give both resolutions are borrowed, not copied.
pub(crate) fn with_resolutions<'a>(logs: &'a [RigLog], notes: &mut Vec<String>) -> std::borrow::Cow<'a, [RigLog]> {
    if logs.iter().all(|l| l.resolution0.is_some() && l.resolution1.is_some()) {
        return std::borrow::Cow::Borrowed(logs);
    }
    logs.iter()
        .map(|l| {
            let mut l = l.clone();
            if l.resolution0.is_none() && !l.arm_locked {
                l.resolution0 = crate::quantisation::infer_resolution(&l.theta0);
            }
            if l.resolution1.is_none() {
                l.resolution1 = crate::quantisation::infer_resolution(&l.theta1);
            }
            for (name, r) in [("θ0", l.resolution0), ("θ1", l.resolution1)] {
                if let Some(q) = r {
                    notes.push(format!(
                        "{}: {name} is quantised in steps of {:.6e} rad (×4 decoding of a {:.0}-line encoder)",
                        l.source,
                        q,
                        crate::quantisation::encoder_lines(q)
                    ));
                }
            }
            l
        })
        .collect::<Vec<_>>()
        .into()
}

/// An arm-locked pendulum equivalent to the given one, in which the fit cannot drive J1 through
/// zero: l1_s = κ·l1, J1_s + m1·l1_s² = κ·(J1 + m1·l1²), b1_s = κ·b1, fc1_s = κ·fc1 [κ: 1] give
/// the same θ̈1 for every state, and J1_s = M_s − m1·l1_s² > 0 for every ω² = m1·g·l1_s/M_s below
/// g/l1_s = 2·(π/Δt)², twice the square of the Nyquist frequency of the samples (Δt [s]): any
/// pendulum frequency the log resolves. Every fitted value maps back linearly ([`Surrogate::to_given`]).
struct Surrogate {
    /// κ = l1_s / l1 [1], at most 1.
    kappa: f64,
    /// The given parameters [SI units].
    given: Parameters,
    /// The given parameters as the surrogate: the starting point of the fit [SI units].
    start: Parameters,
}

impl Surrogate {
    /// The surrogate of `given` for logs sampled every `dt` [s], starting at the pendulum
    /// frequency `w2_start` [rad²/s²] when one is given (J1 is then the surrogate's that gives it)
    /// and at the given J1 otherwise.
    ///
    /// # Errors
    /// [`IdentError::Model`] if the surrogate is not a valid parameter set (a non-positive sample period).
    fn new(given: &Parameters, dt: f64, w2_start: Option<f64>) -> Result<Self, IdentError> {
        let l1_s = (0.5 * given.g * (dt / std::f64::consts::PI).powi(2)).min(given.l1);
        let kappa = l1_s / given.l1;
        let mut start = *given;
        start.set_id(ParameterId::L1, l1_s)?;
        let j1_s = match w2_start {
            // M_s = m1·g·l1_s/ω²; J1_s = M_s − m1·l1_s² > 0 below the frequency bound (else the given J1).
            Some(w2) if given.g / w2 > 2.0 * l1_s => given.m1 * l1_s * (given.g / w2 - l1_s),
            _ => kappa * (given.j1 + given.m1 * given.l1 * given.l1 * (1.0 - kappa)),
        };
        start.set_id(ParameterId::J1, j1_s)?;
        start.set_id(ParameterId::B1, kappa * given.b1)?;
        start.set_id(ParameterId::Fc1, kappa * given.fc1)?;
        Ok(Self { kappa, given: *given, start })
    }

    /// The parameters at the given l1 of the surrogate's `s`: J1 = M_s/κ − m1·l1², b1 = b1_s/κ,
    /// fc1 = fc1_s/κ. J1 may come out ≤ 0 (the given l1 is too long): the result is not validated.
    fn to_given(&self, s: &Parameters) -> Parameters {
        let g = self.given;
        let ms = s.j1 + s.m1 * s.l1 * s.l1;
        Parameters { j1: ms / self.kappa - g.m1 * g.l1 * g.l1, b1: s.b1 / self.kappa, fc1: s.fc1 / self.kappa, ..g }
    }

    /// The standard error `se` of the surrogate's `id` as one of the given parameter set [its unit].
    fn stderr_to_given(&self, id: ParameterId, se: f64) -> f64 {
        match id {
            ParameterId::J1 | ParameterId::B1 | ParameterId::Fc1 => se / self.kappa,
            _ => se,
        }
    }
}

/// The error for a regression whose result is not physical.
fn unphysical(e: furuta_model::ModelError) -> IdentError {
    IdentError::Solver {
        stage: "least squares",
        message: format!(
            "{e}: the regression gives no physical starting point, which usually means the logs are not in the \
             units or layout given (check --degrees, the encoder resolution --lines0/--lines1, --tau-scale, the columns and the angle directions)"
        ),
    }
}

/// Short-horizon prediction error above which the model is said not to fit the logs [1].
const POOR_PREDICTION: f64 = 0.02;

/// The poor-fit reason when even the short-horizon prediction misses the logs: the model cannot
/// follow them, which usually means a wrong unit, column, sign or torque scale, or (`rate`, when
/// the logs are sampled too coarsely) the sample rate; `None` for a fit that follows them.
fn poor_prediction(q: &FitQuality, rate: Option<&Sampling>) -> Option<String> {
    let worst = [q.nrmse_theta0_prediction, q.nrmse_theta1_prediction]
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max);
    (worst > POOR_PREDICTION).then(|| {
        let cause = match rate.filter(|r| r.too_coarse()) {
            Some(r) => format!("the likely cause: {}", r.cause()),
            None => "check the log's units (--degrees, the encoder resolution --lines0/--lines1, --tau-scale), its \
                     columns, the angle directions (--reverse-theta0/1) and the torque's sign (--tau-scale -1), and \
                     that θ1 is 0 upright (--theta1-zero-hanging otherwise)"
                .to_string(),
        };
        format!(
            "over {} s the model misses the angles by {:.1} % of their range (above {} %): its numbers are not the \
             rig's; {cause}",
            q.prediction_horizon,
            100.0 * worst,
            100.0 * POOR_PREDICTION
        )
    })
}

/// State at the first sample from the measured angles (for the stages without output error):
/// the angles as logged, the rates by a difference over five samples (the arm at rest when locked).
fn estimate_initial(log: &RigLog) -> State {
    let d = |y: &[f64]| if y.len() > 5 { (y[5] - y[0]) / (5.0 * log.dt) } else { 0.0 };
    let mut x = [0.0; N_STATES];
    x[THETA0] = log.theta0[0];
    x[THETA1] = log.theta1[0];
    x[OMEGA1] = d(&log.theta1);
    if !log.arm_locked {
        x[OMEGA0] = d(&log.theta0);
    }
    x
}

/// [`identify`] of logs of which some are of a current or voltage drive (all of the drive of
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
/// file of that drive is needed); those of [`identify`].
fn identify_driven(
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

/// [`identify_driven`] before its hints are worded for the logs' inputs.
fn identify_driven_logs(
    logs: &[RigLog],
    settings: &IdentifySettings,
    on_stage: &mut dyn FnMut(&str),
) -> Result<Fit, IdentError> {
    let kind = settings.drive.kind;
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
    drive_fit::check_drive(logs, &settings.drive)?;
    settings.drive.validate_with_loop()?;
    let mut notes = Vec::new();
    // Angles recorded in radians from encoder counts keep their resolution (the notes on it
    // come from the stages' own run on the torque logs below).
    let logs = &with_resolutions(logs, &mut Vec::new())[..];
    let start = settings.drive.parameters;
    let current_logged = logs.iter().any(|l| l.drive == kind && l.current.is_some());
    let with_current = kind == DriveKind::Voltage && current_logged;
    // The delays: the current equation tells their sum d_u + d_i sharply (the voltage steps
    // show in the current at once), and hardly how it splits (only through the slow back-EMF);
    // the arm's equation of stage 1 tells the input delay d_u (the torque steps with the voltage).
    let (delays, estimated) = match settings.delays {
        Some(d) => (d, false),
        None => {
            // A current drive's logged current: its loop's recursion (or the ideal loop's
            // i = clamp(u)) tells the sum as the current equation does for a voltage drive.
            let total = match kind {
                DriveKind::Voltage if current_logged => drive_fit::estimate_delays(logs, start.v_max),
                DriveKind::Current if current_logged => drive_fit::estimate_loop_delays(logs, start.i_max, start.wc),
                _ => None,
            };
            let candidates: Vec<Delays> = match total {
                Some((d, _, _)) => {
                    let sum = d.input + d.current;
                    (0..=sum.min(drive_fit::MAX_DELAY))
                        .filter(|i| sum - i <= drive_fit::MAX_DELAY)
                        .map(|input| Delays { input, current: sum - input })
                        .collect()
                }
                None => (0..=drive_fit::MAX_DELAY).map(|input| Delays { input, current: 0 }).collect(),
            };
            let mut scored: Vec<(Delays, f64)> = candidates
                .into_iter()
                .filter_map(|d| {
                    let shifted: Vec<RigLog> = logs.iter().map(|l| drive_fit::undelayed(l, d)).collect();
                    let mut p = start;
                    if let Some(c) = drive_fit::fit_current(&shifted, start.v_max, Delays::default()) {
                        (p.km, p.rm) = (c.km, c.rm);
                    }
                    // A current loop's torque lags by 1/wc: the candidate's own bandwidth, so that
                    // the start's wc is not taken for an input delay.
                    if kind == DriveKind::Current && start.wc > 0.0 && current_logged {
                        if let Some((_, _, wc)) =
                            drive_fit::loop_residual_best(&shifted, start.i_max, start.wc, Delays::default())
                        {
                            p.wc = wc;
                        }
                    }
                    arm_residual(&shifted, &p, settings).map(|r| (d, r))
                })
                .collect();
            scored.sort_by(|a, b| a.1.total_cmp(&b.1));
            match scored.first() {
                Some(&(d, r)) => {
                    let by_current = match total {
                        Some((_, rms, next)) => format!(
                            "their sum {} from {} (residual {rms:.3e} A; the next best {next:.3e} A), ",
                            d.input + d.current,
                            match kind {
                                DriveKind::Voltage => "the current equation i = (v − km·θ̇0)/Rm",
                                _ if start.wc > 0.0 => {
                                    "the current loop's recursion i_(k+1) = a·i_k + (1 − a)·u_k run from the commands"
                                }
                                _ => "the ideal current loop's i = clamp(u, ±i_max)",
                            }
                        ),
                        None if logs.iter().any(|l| l.current.is_some()) => String::new(),
                        None => "without a logged current, ".to_string(),
                    };
                    let next = scored
                        .get(1)
                        .map_or(String::new(), |(n, rn)| format!("; input delay {} leaves {rn:.3e} N·m", n.input));
                    notes.push(format!(
                        "delays estimated over 0–{} samples: input {}, current {} ({by_current}the input delay from \
                         the arm equation of stage 1, residual {r:.3e} N·m{next})",
                        drive_fit::MAX_DELAY,
                        d.input,
                        d.current
                    ));
                    (d, true)
                }
                None => (Delays::default(), false),
            }
        }
    };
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
    // Stages 1 and 2 on the torque of the starting drive.
    let torque_logs: Vec<RigLog> =
        logs.iter().map(|l| drive_fit::torque_equivalent(l, &drive)).collect::<Result<_, _>>()?;
    let regression_method = if settings.method == Method::OutputError { Method::Consistent } else { settings.method };
    // The drive logs' input delay is the drive path's own (above): no torque delay on top.
    let pre =
        IdentifySettings { method: regression_method, drive: Drive::TORQUE, tau_delay: Some(0), ..settings.clone() };
    let mut first = identify(&torque_logs, &pre, on_stage)?;
    first.tau_delay = None;
    let report = |parameters, current_rms| DriveReport {
        kind,
        parameters,
        delays,
        delays_estimated: estimated,
        current_logged: with_current || loop_fit.is_some(),
        current_rms,
    };
    let stopped = matches!(first.status, FitStatus::NotIdentifiable { .. } | FitStatus::PoorFit { .. });
    if settings.method != Method::OutputError || stopped {
        notes.push(format!(
            "stages 1 and 2 regress on the torque of the {kind} drive at its starting parameters; the drive's own \
             parameters are fitted by the output-error stage (--method oe, the default) only"
        ));
        notes.append(&mut first.notes);
        first.notes = notes;
        first.drive = Some(report(drive, current_fit.map_or(f64::NAN, |c| c.rms)));
        return Ok(first);
    }
    // The pendulum zero offsets of stage 1 (or the given ones), refined by output error.
    let start_offsets = first.theta1_offsets.clone();
    let logs = shift_theta1(&logs, &start_offsets);
    let mut oe_settings = settings.output_error.clone();
    oe_settings.estimate_theta1_offset &= settings.theta1_offset == Theta1OffsetMode::Estimated;
    oe_settings.drive = drive;
    oe_settings.drive_free = drive_free;
    let current_rms = current_fit.map(|c| c.rms).or(loop_sigma);
    oe_settings.current_sigma = logs.iter().map(|_| current_rms.unwrap_or(f64::NAN)).collect();
    notes.append(&mut first.notes);
    on_stage("output error");
    let mut result = oe::stage(&logs, &first.parameters, &settings.mask, &oe_settings)?;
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
        fit.drive = Some(report(drive, f64::NAN));
        return Ok(fit);
    };
    push_drive_estimates(
        &mut fit,
        &sd,
        kind,
        with_current,
        (&free, settings.mask.is_free(ParameterId::B0)),
        correlation.as_ref(),
        poor,
        &undetermined,
    );
    fit.drive = Some(report(sd.parameters, sd.current_rms));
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

/// The drive's estimates of a fit of drive logs, after the model's: km, Rm (voltage) or km
/// (current) with their standard errors from `sd`; for a voltage drive without a logged
/// current, km as given, Rm and b0 without a number, and the combinations the logs determine:
/// `km/Rm` [N·m/V] and `b0+km2/Rm` [N·m·s/rad], their standard errors from the `correlation`
/// of the fitted `free` model parameters and the drive's. `b0_asked`: whether b0 was to be
/// fitted (the mask's b0, even where the fit then held it at its bound 0 and `free` lacks it):
/// then b0 alone is not what the log determines, and the combination is presented as fitted.
#[allow(clippy::too_many_arguments)]
fn push_drive_estimates(
    fit: &mut Fit,
    sd: &StageDrive,
    kind: DriveKind,
    with_current: bool,
    (free, b0_asked): (&[ParameterId], bool),
    correlation: Option<&nalgebra::DMatrix<f64>>,
    poor: bool,
    undetermined: &[String],
) {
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

/// RMS residual of the arm equation [N·m] of stage 1's least squares on the torque that the
/// drive of parameters `drive` gives on `logs` ([`drive_fit::torque_equivalent`]); `None` if
/// the regression cannot be built or solved.
fn arm_residual(logs: &[RigLog], drive: &furuta_model::DriveParameters, settings: &IdentifySettings) -> Option<f64> {
    let torque: Vec<RigLog> =
        logs.iter().map(|l| drive_fit::torque_equivalent(l, drive)).collect::<Result<_, _>>().ok()?;
    let reg = Regression::from_logs(&torque, settings.known.eps, &settings.regression).ok()?;
    let (fixed, _) = lsq::fixed_base_parameters(&settings.mask, &settings.known);
    let ls = lsq::solve_with(&reg, &fixed, &LsqSettings::default()).ok()?;
    Some(ls.residual_rms[0]).filter(|r| r.is_finite())
}

/// Largest pendulum zero offset stage 1 applies [rad]: a quarter turn. Beyond it the log's θ1
/// zero is nearer the hanging rest than upright, which is a log read with the wrong zero (θ1
/// measured from hanging: `--theta1-zero-hanging`), not an encoder's phase or a zero set by
/// hand; that log is left to the checks that say so.
pub const MAX_START_OFFSET: f64 = std::f64::consts::FRAC_PI_2;

/// Largest standard error [rad] of stage 1's pendulum zero offset for it to start the later
/// stages: measured, 1.1e-3 rad on a 50 mN·m multisine of the example rig, 0.17 rad on the
/// paper's pulse (0.2 s of torque in 6 s), whose estimate, 0.46 rad, then started the
/// regression so far off that it failed.
const START_OFFSET_STDERR: f64 = 0.01;

/// Each log's starting pendulum zero offset: the given one, or stage 1's estimate
/// ([`lsq::theta1_offsets`]) where it can be had and is within [`MAX_START_OFFSET`]; 0 (still
/// to be estimated) otherwise, with a note in `notes` saying why.
fn start_offsets(logs: &[RigLog], settings: &IdentifySettings, notes: &mut Vec<String>) -> Vec<Theta1Offset> {
    if let Theta1OffsetMode::Given(v) = settings.theta1_offset {
        return vec![Theta1Offset::given(v); logs.len()];
    }
    // A start for the output-error stage: a long log's rows decimated (as the delays' search).
    match lsq::refined_theta1_offsets(logs, settings.known.eps, &decimated(settings, logs).regression) {
        Ok(found) => found
            .iter()
            .zip(logs)
            .map(|(o, l)| {
                if !(o.stderr <= START_OFFSET_STDERR) {
                    // Stage 1 hardly sees it (a short pulse, then free motion): the output-error
                    // stage, which sees it in the whole model, estimates it from 0.
                    Theta1Offset::unknown()
                } else if o.value.is_finite() && o.value.abs() <= MAX_START_OFFSET {
                    Theta1Offset { value: o.value, stderr: Some(o.stderr).filter(|s| s.is_finite()), estimated: true }
                } else {
                    notes.push(format!(
                        "{}: least squares puts the pendulum's zero {:.3} rad from the model's (θ1 = 0 upright): \
                         not applied as an offset (more than a quarter turn: is θ1 measured from hanging? give \
                         --theta1-zero-hanging)",
                        l.source, o.value
                    ));
                    Theta1Offset::unknown()
                }
            })
            .collect(),
        Err(_) => vec![Theta1Offset::unknown(); logs.len()],
    }
}

/// `settings` with the regression of stage 1 decimated to at most [`DELAY_ROWS`] rows over
/// `logs`: for the searches that only compare or start (the torque delays, the offsets' start).
fn decimated(settings: &IdentifySettings, logs: &[RigLog]) -> IdentifySettings {
    let samples: usize = logs.iter().map(RigLog::len).sum();
    let mut out = settings.clone();
    out.regression.decimate = settings.regression.decimate.max(samples.div_ceil(DELAY_ROWS));
    out
}

/// `logs` with each one's θ1 less its offset `offsets[i].value` [rad] (the physical angle as
/// the model takes it); the logs as they are where `offsets` is empty.
pub fn shift_theta1(logs: &[RigLog], offsets: &[Theta1Offset]) -> Vec<RigLog> {
    logs.iter()
        .enumerate()
        .map(|(i, l)| {
            let mut l = l.clone();
            if let Some(c) = offsets.get(i).map(|o| o.value).filter(|&c| c != 0.0) {
                l.theta1.iter_mut().for_each(|v| *v -= c);
            }
            l
        })
        .collect()
}

/// The offsets of a stage started from `start`, which added `refined` (empty: none): their
/// sums, with the later stage's standard error.
fn combine_offsets(start: &[Theta1Offset], refined: &[Theta1Offset]) -> Vec<Theta1Offset> {
    if refined.is_empty() {
        return start.to_vec();
    }
    start
        .iter()
        .zip(refined)
        .map(|(a, b)| Theta1Offset {
            value: a.value + b.value,
            stderr: if b.estimated { b.stderr } else { a.stderr },
            estimated: a.estimated || b.estimated,
        })
        .collect()
}

/// The torque delays [samples] the identification of torque logs tries: −1 (the row's torque
/// acted before it, as FMPy's result files record an input) to 3.
pub const TAU_DELAYS: std::ops::RangeInclusive<i32> = -1..=3;

/// How much smaller [1] than the aligned log's arm-equation residual another delay's must be
/// to be taken: a log that hardly tells the delays apart keeps the zero-order hold as logged.
/// Measured on a 12 s multisine of the example rig (no torque noise): the residuals by delay were
/// 2.904e-3 (−1), 2.794e-3 (0), 2.836e-3 N·m (1), a 1.5 % step from the true delay to the next.
const TAU_DELAY_GAIN: f64 = 0.002;

/// Most rows of the regressions that compare the torque delays and start the pendulum zero
/// offsets: a longer log is decimated.
const DELAY_ROWS: usize = 6_000;

/// `log` with its torque moved `d` samples later (the torque logged at row k acts from row
/// k + d on; 0 before the first), or one earlier for d = −1 (the last row's torque held).
pub fn delayed_torque(log: &RigLog, d: i32) -> RigLog {
    let mut out = log.clone();
    let n = log.tau.len();
    out.tau = (0..n)
        .map(|k| {
            let j = k as i64 - i64::from(d);
            if j < 0 { 0.0 } else { log.tau[(j as usize).min(n - 1)] }
        })
        .collect();
    out
}

/// What the identification of torque logs did with their torque's timing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TauDelay {
    /// The delay [samples]: the torque logged at row k acted from t_(k+d) on.
    pub samples: i32,
    /// Whether it was estimated (otherwise given, or no torque to align).
    pub estimated: bool,
}

/// The torque delays to fit, and whether they are estimated: the given one; or the delay of
/// [`TAU_DELAYS`] whose stage-1 fit of the arm equation leaves the least residual and, where
/// that is not 0 and the method runs the output-error stage, 0 too (that stage decides: the
/// arm equation's residual, through the filter of stage 1, tells a pulse's delays apart by a
/// few per cent only, and took −1 for 0 on one of ten seeds of the paper's pulse). A log
/// without torque has none to align. A note in `notes` gives the residuals.
fn torque_delays(logs: &[RigLog], settings: &IdentifySettings, notes: &mut Vec<String>) -> (Vec<i32>, bool) {
    if let Some(d) = settings.tau_delay {
        return (vec![d], false);
    }
    let torque = logs.iter().any(|l| !l.arm_locked && l.tau.iter().any(|&t| t != 0.0));
    if !torque {
        return (vec![0], false);
    }
    let coarse = decimated(settings, logs);
    let scored: Vec<(i32, f64)> = TAU_DELAYS
        .filter_map(|d| {
            let shifted: Vec<RigLog> = logs.iter().map(|l| delayed_torque(l, d)).collect();
            arm_residual(&shifted, &coarse.drive.parameters, &coarse).map(|r| (d, r))
        })
        .collect();
    let Some(&(zero, r0)) = scored.iter().find(|(d, _)| *d == 0) else {
        return (vec![0], false);
    };
    let &(best, rb) = scored.iter().min_by(|a, b| a.1.total_cmp(&b.1)).unwrap_or(&(zero, r0));
    let d = if rb < (1.0 - TAU_DELAY_GAIN) * r0 { best } else { 0 };
    let others: Vec<String> = scored.iter().map(|(d, r)| format!("{d}: {r:.3e}")).collect();
    notes.push(format!(
        "torque delay of stage 1 over {}…{} samples: {d} (the arm equation's residual of stage 1 in N·m by delay: {}; \
         a delay other than 0 is taken when it leaves {} % less); --delay tau=N gives it",
        TAU_DELAYS.start(),
        TAU_DELAYS.end(),
        others.join(", "),
        100.0 * TAU_DELAY_GAIN
    ));
    let candidates = if d != 0 && settings.method == Method::OutputError { vec![d, 0] } else { vec![d] };
    (candidates, true)
}

/// RMS of the input torque [N·m] over the samples of the logs that are not arm-locked (NaN without any).
fn input_rms(logs: &[RigLog]) -> f64 {
    let (mut ss, mut n) = (0.0, 0usize);
    for l in logs.iter().filter(|l| !l.arm_locked) {
        ss += l.tau.iter().map(|t| t * t).sum::<f64>();
        n += l.tau.len();
    }
    if n == 0 { f64::NAN } else { (ss / n as f64).sqrt() }
}

/// The largest torque [N·m] the drive `d` can put on the arm at rest: km·i_max (current) or
/// km·v_max/Rm (voltage); `None` for the torque drive or an unbounded drive.
fn torque_limit(d: &Drive) -> Option<f64> {
    let p = &d.parameters;
    let limit = match d.kind {
        DriveKind::Current => p.km * p.i_max,
        DriveKind::Voltage => p.km * p.v_max / p.rm,
        DriveKind::Torque => return None,
    };
    (limit.is_finite() && limit > 0.0).then_some(limit)
}

/// Fraction of the logged input's RMS torque above which the disturbance torque a fit needs
/// makes it a poor fit [1]: the model then explains the motion no better than a random torque
/// of the input's size.
pub const DISTURBANCE_POOR: f64 = 0.5;

/// Fraction of the logged input's RMS torque above which the disturbance torque gets a note [1].
pub const DISTURBANCE_NOTE: f64 = 0.1;

/// Whether the unlogged disturbance torque the output-error fit `result` needed is physical
/// against the logs' input torque RMS `input` [N·m] (the `what` it is, for the message) and
/// the drive's torque limit [N·m]: the reason of a poor fit when it is above
/// [`DISTURBANCE_POOR`] of the input, above the drive's limit, or at the search's end; a note
/// in `notes` above [`DISTURBANCE_NOTE`]; and a note when the fit stopped at its iteration limit.
fn judge_disturbance(
    result: &StageResult,
    estimated_noise: bool,
    input: f64,
    limit: Option<f64>,
    what: &str,
    notes: &mut Vec<String>,
) -> Option<String> {
    if result.status == FitStatus::IterationLimit {
        notes.push(
            "the output-error fit stopped at its iteration limit before converging: its numbers are the last \
             iterate, not a result (no parameter file is written); check the pendulum's zero (--theta1-offset auto), \
             the torque's timing (--delay tau=N), the log's units, or fit a longer first horizon (--horizons 0.03,0.3)"
                .into(),
        );
    }
    let sigma = result.noise.map(|n| n.process_torque_std)?;
    // A level the user gave (--process-noise) is not the fit's finding.
    if !(sigma > 0.0) || !estimated_noise {
        return None;
    }
    let checks = "check the pendulum's zero (--theta1-offset, estimated by default), an input delay (--delay tau=N), \
                  the friction law, and the torque's scale (--tau-scale)";
    if sigma >= oe::TORQUE_STD_MAX * 0.99 {
        return Some(format!(
            "the fit needs an unlogged disturbance torque of {sigma:.3e} N·m per sample, the end of its search \
             range ({} N·m): the model does not explain the logs; {checks}",
            oe::TORQUE_STD_MAX
        ));
    }
    if let Some(l) = limit.filter(|&l| sigma > l) {
        return Some(format!(
            "the fit needs an unlogged disturbance torque of {sigma:.3e} N·m per sample, more than the drive can put \
             on the arm ({l:.3e} N·m): the model does not explain the logs; {checks}"
        ));
    }
    if !(input > 0.0 && input.is_finite()) {
        return None;
    }
    let ratio = sigma / input;
    if ratio > DISTURBANCE_POOR {
        return Some(format!(
            "the fit needs an unlogged disturbance torque of {sigma:.3e} N·m per sample, {:.0} % of the logged \
             {what}'s RMS {input:.3e} N·m (above {:.0} %): the model does not explain the logs; {checks}",
            100.0 * ratio,
            100.0 * DISTURBANCE_POOR
        ));
    }
    if ratio > DISTURBANCE_NOTE {
        notes.push(format!(
            "the fit leaves an unlogged disturbance torque of {sigma:.3e} N·m per sample, {:.0} % of the logged \
             {what}'s RMS {input:.3e} N·m: that much of the motion the model does not explain (a real rig's cable or \
             friction law can need a few mN·m; otherwise {checks})",
            100.0 * ratio
        ));
    }
    None
}

/// Whether the output-error stage estimates the disturbance torque's level ([`oe::ProcessNoise::Auto`]).
fn auto_noise(settings: &IdentifySettings) -> bool {
    settings.output_error.process_noise == oe::ProcessNoise::Auto
}

/// `logs` as `fit` fitted them: a drive log's delays removed, a torque log's torque delay
/// applied, and each log's θ1 less its pendulum zero offset (the physical angle the fit's
/// initial states and simulations are in). For plots, profiles and replays of a fit.
pub fn as_fitted(logs: &[RigLog], fit: &Fit) -> Vec<RigLog> {
    let aligned: Vec<RigLog> = logs
        .iter()
        .map(|l| match (&fit.drive, fit.tau_delay) {
            (Some(d), _) if l.drive != DriveKind::Torque => drive_fit::undelayed(l, d.delays),
            (_, Some(t)) if l.drive == DriveKind::Torque && t.samples != 0 => delayed_torque(l, t.samples),
            _ => l.clone(),
        })
        .collect();
    shift_theta1(&aligned, &fit.theta1_offsets)
}
