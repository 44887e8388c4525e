//! The logs' sampling and alignment, shared by the pipelines: the checks of the logs as read,
//! the sample rate against the pendulum's frequency ([`Sampling`]), the angle resolutions
//! inferred, the pendulum zero offsets applied and combined, the torque delays of torque logs
//! and the channels' delays of drive logs, the decimated regression that scores them, and the
//! logs as a fit fitted them ([`as_fitted`]).

use furuta_model::state::{OMEGA0, OMEGA1, THETA0, THETA1};
use furuta_model::{DriveKind, DriveParameters, N_STATES, Parameters, State};

use super::settings::{IdentifySettings, TAU_DELAYS};
use crate::drive_fit::{self, Delays};
use crate::lsq::{self, LsqSettings};
use crate::regressor::Regression;
use crate::{Fit, IdentError, Method, RigLog, Theta1Offset, Theta1OffsetMode};

/// The reading's checks of `logs` before any stage: there is a log, each one is valid
/// ([`RigLog::validate`]), all share the first one's sample rate, and the known parameters
/// of `settings` are valid.
///
/// # Errors
/// [`IdentError::InvalidOption`] for no logs, [`IdentError::LogFile`] for logs with different
/// sample rates; those of [`RigLog::validate`] and [`Parameters::validate`].
pub(super) fn check_logs(logs: &[RigLog], settings: &IdentifySettings) -> Result<(), IdentError> {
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
    Ok(())
}

/// The sample rate of the logs against the pendulum's linearised frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Sampling {
    /// The logs' sample rate [Hz].
    pub(super) rate: f64,
    /// The pendulum's frequency linearised about hanging with the arm free, of the given
    /// parameters: f1 = √(m1·g·l1 / (M22 − M12²/M11)) / 2π with M at θ1 = π [Hz].
    pub(super) f1: f64,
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
pub(super) const FIT_SAMPLES_PER_PERIOD: f64 = 10.0;

impl Sampling {
    /// The sampling of `logs` (one rate: [`check_logs`] checks it) for the pendulum of `known`.
    pub(super) fn of(logs: &[RigLog], known: &Parameters) -> Self {
        let rate = logs.first().map_or(f64::INFINITY, |l| 1.0 / l.dt);
        let (m1, l0, l1) = (known.m1, known.l0, known.l1);
        let m11 = known.i0 + m1 * l0 * l0;
        let m12 = m1 * l0 * l1;
        let m22 = known.j1 + m1 * l1 * l1;
        let f1 = (m1 * known.g * l1 / (m22 - m12 * m12 / m11)).sqrt() / (2.0 * std::f64::consts::PI);
        Self { rate, f1 }
    }

    /// Samples per period of f1 [1].
    pub(super) fn per_period(&self) -> f64 {
        self.rate / self.f1
    }

    /// Whether the regression's derivatives are biased by the sampling ([`REGRESSION_SAMPLES_PER_PERIOD`]).
    pub(super) fn regression_biased(&self) -> bool {
        self.per_period() < REGRESSION_SAMPLES_PER_PERIOD
    }

    /// Whether the logs are sampled too coarsely for any fit ([`FIT_SAMPLES_PER_PERIOD`]).
    pub(super) fn too_coarse(&self) -> bool {
        self.per_period() < FIT_SAMPLES_PER_PERIOD
    }

    /// Why the regression is biased, in words with the numbers.
    pub(super) fn regression_cause(&self) -> String {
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
    pub(super) fn cause(&self) -> String {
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
pub(super) fn fmt_rate(rate: f64) -> String {
    let r = (rate * 1e3).round() / 1e3;
    format!("{r}")
}

/// State at the first sample from the measured angles (for the stages without output error):
/// the angles as logged, the rates by a difference over five samples (the arm at rest when locked).
pub(super) fn estimate_initial(log: &RigLog) -> State {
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
pub(super) fn start_offsets(
    logs: &[RigLog],
    settings: &IdentifySettings,
    notes: &mut Vec<String>,
) -> Vec<Theta1Offset> {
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
pub(super) fn decimated(settings: &IdentifySettings, logs: &[RigLog]) -> IdentifySettings {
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
pub(super) fn combine_offsets(start: &[Theta1Offset], refined: &[Theta1Offset]) -> Vec<Theta1Offset> {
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

/// The torque delays to fit, and whether they are estimated: the given one; or the delay of
/// [`TAU_DELAYS`] whose stage-1 fit of the arm equation leaves the least residual and, where
/// that is not 0 and the method runs the output-error stage, 0 too (that stage decides: the
/// arm equation's residual, through the filter of stage 1, tells a pulse's delays apart by a
/// few per cent only, and took −1 for 0 on one of ten seeds of the paper's pulse). A log
/// without torque has none to align. A note in `notes` gives the residuals.
pub(super) fn torque_delays(logs: &[RigLog], settings: &IdentifySettings, notes: &mut Vec<String>) -> (Vec<i32>, bool) {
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

/// RMS residual of the arm equation [N·m] of stage 1's least squares on the torque that the
/// drive of parameters `drive` gives on `logs` ([`drive_fit::torque_equivalent`]); `None` if
/// the regression cannot be built or solved.
pub(super) fn arm_residual(
    logs: &[RigLog],
    drive: &furuta_model::DriveParameters,
    settings: &IdentifySettings,
) -> Option<f64> {
    let torque: Vec<RigLog> =
        logs.iter().map(|l| drive_fit::torque_equivalent(l, drive)).collect::<Result<_, _>>().ok()?;
    let reg = Regression::from_logs(&torque, settings.known.eps, &settings.regression).ok()?;
    let (fixed, _) = lsq::fixed_base_parameters(&settings.mask, &settings.known);
    let ls = lsq::solve_with(&reg, &fixed, &LsqSettings::default()).ok()?;
    Some(ls.residual_rms[0]).filter(|r| r.is_finite())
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

/// The channels' delays of drive `logs` of `kind` (their resolutions inferred), and whether they
/// were estimated: the given ones; or, where a current is logged (`current_logged`), their sum
/// from the current equation of a voltage drive ([`drive_fit::estimate_delays`]) or the
/// recursion of a current drive's loop ([`drive_fit::estimate_loop_delays`]), and its split
/// (or, without one, the input delay alone) from the arm equation of stage 1 on the torque the
/// starting drive `start` gives ([`arm_residual`]); a note in `notes` gives the residuals.
pub(super) fn drive_delays(
    logs: &[RigLog],
    settings: &IdentifySettings,
    kind: DriveKind,
    start: DriveParameters,
    current_logged: bool,
    notes: &mut Vec<String>,
) -> (Delays, bool) {
    match settings.delays {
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
    }
}
