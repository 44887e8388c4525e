//! Stage 3: output-error identification by multiple shooting with continuity.
//!
//! The parameters are fitted by maximum likelihood on simulated against measured
//! angles. Each log is cut into short segments, each simulated from its own
//! estimated initial state, and each segment's end is tied to the next segment's
//! initial state by a continuity defect (Bock & Plitt 1984; Bock, "Recent advances
//! in parameter identification techniques for ODE", 1983): the states of the
//! segments are unknowns, so the nearly chaotic free motion of a long open-loop log
//! does not trap the fit in a local minimum, while the continuity makes the fit use
//! what the log says over its whole length (the slow decay of a swing).
//!
//! The torque a log does not record enters as a disturbance torque on the arm, white
//! with standard deviation σ_τ per sample; the defects are weighted by the covariance
//! it gives them (plus a state noise far below an encoder's resolution,
//! `STATE_NOISE`). This is the maximum-likelihood smoothing formulation: with
//! σ_τ = 0 the defects are equality constraints and the optimum is single shooting's
//! over the whole log; a large σ_τ frees the segments. σ_τ is estimated from the logs
//! by maximising the Laplace approximation of its likelihood ([`ProcessNoise::Auto`]).
//!
//! The Jacobian is exact: the RK4 map is run in dual numbers ([`furuta_model::Dual`]),
//! giving the forward sensitivities of the discrete simulation. Each iteration is a
//! Levenberg–Marquardt step solved by a Riccati recursion along each log
//! (`structured`): time and memory grow linearly with the length of the logs,
//! and there is no limit on the number of unknowns other than memory (about 4 kB
//! per segment).

mod bounds;
mod initial;
mod shooting;
mod structured;

pub use bounds::stage;
pub use shooting::RUN_SAMPLES;
pub(crate) use shooting::sample_substeps;

use crate::{FitStatus, IdentError, NoiseEstimate, ParameterMask, RigLog};
use argmin::core::{CostFunction, Executor, State as _};
use argmin::solver::brent::BrentOpt;
use furuta_model::state::{OMEGA0, OMEGA1, THETA0, THETA1};
use furuta_model::{DriveParameterId, DriveParameters, N_STATES, ParameterId, Parameters, State};
use nalgebra::{DMatrix, DVector};
use shooting::{LogWeights, MAX_FREE, Point, Segment, SegmentLin, Shooting};
use structured::SegmentModel;

/// Settings of the output-error stage.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputErrorSettings {
    /// Shooting horizons (segment lengths) [s], shortest first; each is rounded to a whole
    /// multiple of the previous one, and each solve starts from the previous one's states.
    /// Default empty: one horizon of [`DEFAULT_HORIZON`], or [`MIN_SEGMENT_SAMPLES`] samples of
    /// the most coarsely sampled log if that is longer. The continuity defects tie the segments together, so
    /// the length matters only for the disturbance torque inside a segment, which the fit
    /// does not model (its drift grows as σ_τ T²√(n/3)/I: 2e-4 rad over 0.05 s for 1 mN·m on
    /// the example rig). Measured with the accuracy example (20 seeds): at 0.3 s σ_τ comes out
    /// 2–3.5 × too large and fc1 up to 11 % off; at 0.05 s the RMS error of fc1 is 1.55 × the
    /// Cramér–Rao bound and its standard error 0.62 × its RMS error on the multisine logs; at
    /// 0.03 s 1.47 × and 0.65 ×; at 0.02 s 1.42 × and 0.69 ×, for 25 % more time than 0.03 s
    /// (the 12 s bench: 194, 217 and 269 ms).
    pub horizons: Vec<f64>,
    /// Largest RK4 step [s]; a log sampled more coarsely is integrated in substeps. Default 1e-3.
    pub max_step: f64,
    /// Iteration limit of each horizon's trust-region solve. Default 100.
    pub max_iterations: u64,
    /// Convergence tolerance on the Gauss–Newton decrement relative to the cost. Default 1e-7.
    pub rtol: f64,
    /// Worker threads for the segment simulations; 0 = one per core. Default 0.
    pub threads: usize,
    /// Residual scale of an angle whose encoder resolution is unknown [rad]. Default 1e-3.
    pub default_sigma: f64,
    /// The unlogged disturbance torque on the arm that the continuity between segments allows.
    /// Default [`ProcessNoise::Auto`].
    pub process_noise: ProcessNoise,
    /// The drive's parameters (the values of the fixed ones and the start of the free ones)
    /// and which of them are fitted, for logs of a current or voltage drive
    /// ([`RigLog::drive`]). Default: [`DriveParameters::DEFAULT`], none fitted.
    pub drive: DriveParameters,
    /// The drive parameters fitted, in unknown order after the model's. Default none.
    pub drive_free: Vec<DriveParameterId>,
    /// Residual scale of each log's logged motor current [A], in log order (NaN or absent:
    /// [`DEFAULT_CURRENT_SIGMA`]). Default empty.
    pub current_sigma: Vec<f64>,
    /// Estimate each log's pendulum zero offset c1 [rad] (θ1 as logged = θ1 + c1), a measurement
    /// offset started at 0 ([`crate::Theta1Offset`]); otherwise the logs' θ1 zero is taken as the
    /// physical one. Default true.
    pub estimate_theta1_offset: bool,
}

/// Residual scale of a logged motor current whose noise is not given [A].
pub const DEFAULT_CURRENT_SIGMA: f64 = 1e-2;

/// How the output-error stage treats the torque a log does not record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ProcessNoise {
    /// No process noise: each segment ends exactly where the next begins (one simulation per log).
    None,
    /// Estimated from the logs (maximum likelihood of the continuity defects).
    Auto,
    /// A disturbance torque of this standard deviation per sample [N·m].
    TorqueStd(f64),
}

impl std::str::FromStr for ProcessNoise {
    type Err = String;

    /// `none`, `auto`, or the disturbance torque's standard deviation per sample [N·m] (0 is
    /// `none`); the error says what was given and what is taken.
    fn from_str(text: &str) -> Result<Self, String> {
        match text.trim() {
            "none" => Ok(ProcessNoise::None),
            "auto" => Ok(ProcessNoise::Auto),
            v => match v.parse::<f64>() {
                Ok(x) if x.is_finite() && x > 0.0 => Ok(ProcessNoise::TorqueStd(x)),
                Ok(0.0) => Ok(ProcessNoise::None),
                _ => Err(format!("`{v}` is not `none`, `auto` or a positive standard deviation in N·m (e.g. 5e-4)")),
            },
        }
    }
}

impl Default for OutputErrorSettings {
    fn default() -> Self {
        Self {
            horizons: Vec::new(),
            max_step: 1e-3,
            max_iterations: 100,
            rtol: 1e-7,
            threads: 0,
            default_sigma: 1e-3,
            process_noise: ProcessNoise::Auto,
            drive: DriveParameters::DEFAULT,
            drive_free: Vec::new(),
            current_sigma: Vec::new(),
            estimate_theta1_offset: true,
        }
    }
}

/// The outcome of the output-error stage.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputErrorFit {
    /// All parameters: fitted where free, as given elsewhere.
    pub parameters: Parameters,
    /// The fitted parameters, in the order of `stderr` and `correlation`.
    pub free: Vec<ParameterId>,
    /// The drive's parameters: fitted where in `drive_free`, as given elsewhere.
    pub drive: DriveParameters,
    /// The fitted drive parameters, after `free` in the order of `stderr` and `correlation`.
    pub drive_free: Vec<DriveParameterId>,
    /// Each log's pendulum zero offset, estimated (with its standard error, the same variance
    /// factor as `stderr`) or 0 as given, in log order.
    pub theta1_offsets: Vec<crate::Theta1Offset>,
    /// Integrated autocorrelation time of the weighted angle residuals [samples]: 1 for white
    /// residuals; the standard errors are widened by its square root (see `summarise`).
    pub correlation_time: f64,
    /// RMS of the logged motor current's residuals [A] (NaN where no log has a current the fit compares).
    pub rms_current: f64,
    /// Standard errors of the fitted parameters (`free`, then `drive_free`) [their units]: √ of the diagonal of the
    /// inverse reduced Gauss–Newton matrix (the states eliminated), times the variance factor
    /// max(1, 2·cost/(residuals − unknowns)) when the residuals are larger than assumed.
    pub stderr: Vec<f64>,
    /// Correlation matrix of the fitted parameters.
    pub correlation: DMatrix<f64>,
    /// How the last horizon's solve ended.
    pub status: FitStatus,
    /// Levenberg–Marquardt iterations over all horizons.
    pub iterations: u64,
    /// RMS of the θ0 and θ1 residuals of the last horizon [rad].
    pub rms: (f64, f64),
    /// Horizon of `predictions` [s]: [`PREDICTION_HORIZON`], or the last shooting horizon if longer.
    pub horizon: f64,
    /// Estimated state (θ0, θ̇0, θ1, θ̇1) at the first sample of each log.
    pub initial_states: Vec<State>,
    /// Short-horizon prediction of every log: simulated (θ0, θ1) at every sample, each
    /// stretch of `horizon` from the fitted state at its start, with no disturbance; θ1 as the
    /// log holds it (with the log's offset c1 added).
    pub predictions: Vec<Vec<(f64, f64)>>,
    /// The minimised objective [1]: ½ Σ of the squared residuals, each divided by its
    /// assumed standard deviation (measurements and continuity defects), at the optimum.
    /// Differences of it between fits of the same logs are log-likelihood ratios.
    pub cost: f64,
    /// Number of residuals in `cost` (measurements, and continuity defects when penalised).
    pub residuals: usize,
    /// Number of unknowns estimated (free parameters and segment states).
    pub unknowns: usize,
    /// The noise found: the disturbance torque allowed and the measurement residuals' RMS.
    pub noise: NoiseEstimate,
}

/// Fits the free parameters of `mask`, starting from `init`, to the logs.
///
/// # Errors
/// [`IdentError::InvalidOption`] for unusable settings or no free parameter,
/// [`IdentError::LogFile`] for a log too short for one segment,
/// [`IdentError::Solver`] when argmin fails or ends on a non-finite cost.
pub fn fit(
    logs: &[RigLog],
    init: &Parameters,
    mask: &ParameterMask,
    settings: &OutputErrorSettings,
) -> Result<OutputErrorFit, IdentError> {
    init.validate()?;
    // An empty free set estimates the segment states only (to validate given parameters).
    let free = mask.free_ids();
    let drive_free = settings.drive_free.clone();
    if free.len() + drive_free.len() > MAX_FREE {
        return Err(IdentError::InvalidOption {
            name: "free".into(),
            message: format!(
                "{} parameters of the model and {} of the drive are free: one fit takes at most {MAX_FREE}; fix some                  (--fix or --known)",
                free.len(),
                drive_free.len()
            ),
        });
    }
    let longest = logs.iter().map(RigLog::duration).fold(0.0, f64::max);
    let coarsest = logs.iter().map(|l| l.dt).fold(0.0, f64::max);
    let shortest_segment = MIN_SEGMENT_SAMPLES * coarsest;
    let horizons = if settings.horizons.is_empty() {
        // No horizon given: the default, shortened to the longest log if that is shorter, so
        // that an error about the horizon always names a horizon the user gave.
        if longest < shortest_segment * (1.0 - 1e-9) {
            let log = logs.iter().max_by(|a, b| a.duration().total_cmp(&b.duration()));
            return Err(IdentError::LogFile {
                file: log.map_or_else(String::new, |l| l.source.clone()),
                message: format!(
                    "the log lasts {longest} s ({} samples): the output-error stage needs at least {} samples \
                     ({shortest_segment} s); record a longer experiment",
                    log.map_or(0, RigLog::len),
                    MIN_SEGMENT_SAMPLES as usize + 1
                ),
            });
        }
        vec![DEFAULT_HORIZON.max(shortest_segment).min(longest.max(shortest_segment))]
    } else {
        settings.horizons.clone()
    };
    if horizons.iter().any(|h| !(h.is_finite() && *h > 0.0)) {
        return Err(IdentError::InvalidOption {
            name: "horizons".into(),
            message: format!("shooting horizons must be positive, not {horizons:?}"),
        });
    }
    if horizons.windows(2).any(|w| w[1] < w[0]) {
        return Err(IdentError::InvalidOption {
            name: "horizons".into(),
            message: format!("shooting horizons go shortest first, not {horizons:?}"),
        });
    }
    for &h in &horizons {
        if h < MIN_SEGMENT_SAMPLES * coarsest * (1.0 - 1e-9) {
            return Err(IdentError::InvalidOption {
                name: "horizons".into(),
                message: format!(
                    "a shooting horizon of {h} s spans fewer than {MIN_SEGMENT_SAMPLES} samples of {coarsest} s"
                ),
            });
        }
        if h > longest * (1.0 + 1e-9) + coarsest {
            return Err(IdentError::InvalidOption {
                name: "horizons".into(),
                message: format!("a shooting horizon of {h} s is longer than the longest log ({longest} s)"),
            });
        }
    }
    if !(settings.max_step.is_finite() && settings.max_step > 0.0) {
        return Err(IdentError::InvalidOption { name: "max-step".into(), message: "must be > 0".into() });
    }
    // An encoder reading θ = floor(θ_true/Δ)·Δ becomes the centre of its cell, θ + Δ/2, and its
    // error is taken as white with σ = Δ/√12; but a long run of m equal counts (an encoder at
    // rest: the arm held by its friction, the pendulum still) holds one error, so it weighs as
    // `shooting::RUN_SAMPLES` samples, not m. Counting all m made a noise-free designed log of
    // table1-friction.toml (20 s at 1 kHz, 500 and 1024 lines) fit b1 +1.70 % and fc1 −1.68 %
    // from the truth, 1.9 and 2.8 times the bound of the noisy log; weighted so (and with the
    // RK4 steps refined in the Coulomb band, `shooting::band_substeps`), +0.12 % and −0.07 %.
    // A smoothing reconstruction from the edge times
    // (as earlier versions did) is biased where the motion is fast against the sample rate and
    // its errors are correlated, which the smoother here would trust: measured on 100 s
    // multisine logs with 1 mN·m, I0 came out +0.08 % (13 σ) at 1 kHz and +0.78 % at 200 Hz with
    // it, −0.001 % and −0.02 % with cell centres.
    let logs: Vec<RigLog> = logs
        .iter()
        .map(|l| {
            let mut l = l.clone();
            if let Some(d) = l.resolution0.filter(|_| !l.arm_locked) {
                l.theta0.iter_mut().for_each(|v| *v += 0.5 * d);
            }
            if let Some(d) = l.resolution1 {
                l.theta1.iter_mut().for_each(|v| *v += 0.5 * d);
            }
            l
        })
        .collect();
    let logs = &logs[..];
    let weights: Vec<LogWeights> = logs
        .iter()
        .map(|l| LogWeights {
            sigma0: l.resolution0.map_or(settings.default_sigma, |r| r / 12f64.sqrt()),
            sigma1: l.resolution1.map_or(settings.default_sigma, |r| r / 12f64.sqrt()),
            sigma_current: DEFAULT_CURRENT_SIGMA,
            substeps: (l.dt / settings.max_step).ceil().max(1.0) as usize,
        })
        .collect();
    let mut weights = weights;
    for (w, s) in weights.iter_mut().zip(&settings.current_sigma) {
        if s.is_finite() && *s > 0.0 {
            w.sigma_current = *s;
        }
    }
    let threads = if settings.threads == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        settings.threads
    };

    let offsets = if settings.estimate_theta1_offset { logs.len() } else { 0 };
    let mut pv: Vec<f64> = free
        .iter()
        .map(|&id| init[id])
        .chain(drive_free.iter().map(|&id| settings.drive[id]))
        .chain(std::iter::repeat_n(0.0, offsets))
        .collect();
    let mut iterations = 0;
    let mut lens: Vec<usize> = vec![0; logs.len()];
    let mut prev: Option<(Vec<Segment>, Vec<State>)> = None;
    let mut sigma_tau = match settings.process_noise {
        ProcessNoise::None => 0.0,
        ProcessNoise::TorqueStd(v) => v,
        ProcessNoise::Auto => f64::NAN,
    };
    for (k, &h) in horizons.iter().enumerate() {
        for (i, l) in logs.iter().enumerate() {
            let want = ((h / l.dt).round() as usize).max(2);
            lens[i] = match want.checked_div(lens[i]) {
                Some(k) => k.max(1) * lens[i],
                None => want,
            };
        }
        let segments = make_segments(logs, &lens)?;
        let problem = Shooting::new(
            logs,
            weights.clone(),
            *init,
            free.clone(),
            settings.drive,
            drive_free.clone(),
            segments.clone(),
            threads,
        )
        .with_offsets(settings.estimate_theta1_offset);
        let p = problem.parameters(&pv);
        let xs: Vec<State> = segments
            .iter()
            .map(|s| match &prev {
                Some((old, oxs)) => state_at(&problem, &p, old, oxs, s),
                None => estimate_state(&logs[s.log], s.start),
            })
            .collect();
        let mut lm = Marquardt::new(&problem, pv.clone(), xs, settings, sigma_tau)?;
        let outcome = lm.run()?;
        iterations += outcome.iterations;
        if k + 1 == horizons.len() {
            // The last horizon's linearisation is at the optimum: the uncertainty comes from it.
            lm.conclude();
            return summarise(&lm, free, outcome.status, iterations, h);
        }
        sigma_tau = lm.sigma_tau;
        pv = lm.pv.clone();
        prev = Some((segments, lm.xs.clone()));
    }
    Err(IdentError::Solver { stage: "output error", message: "no horizon was run".into() })
}

/// The fit's outcome from the concluded last horizon `lm`: the covariance of the free
/// parameters `free`, the residual RMS, the predictions and the noise found.
fn summarise(
    lm: &Marquardt<'_, '_>,
    free: Vec<ParameterId>,
    mut status: FitStatus,
    iterations: u64,
    horizon: f64,
) -> Result<OutputErrorFit, IdentError> {
    let problem = lm.problem;
    let logs = problem.logs;
    let segments = &problem.segments;
    let xs = &lm.xs;
    let np = problem.np();
    let sigma_tau = lm.sigma_tau;
    let point = problem.parameters(&lm.pv);
    let params = point.p;
    // The undamped matrix, or the least damping that makes it definite (round-off in
    // directions the logs hardly determine, which the covariance then shows).
    let final_step =
        [0.0, 1e-12, 1e-9, 1e-6].into_iter().find_map(|l| lm.step(l, false)).ok_or_else(|| IdentError::Solver {
            stage: "output error",
            message: "the fit ends where the logs do not determine the segment states: the model does not follow \
                      the logs as given (check --degrees, --lines0/--lines1, --tau-scale, the columns and the angle \
                      directions, --reverse-theta0/1)"
                .into(),
        })?;
    let cost = lm.merit;
    let residuals = lm.residuals;
    let unknowns = np + segments.iter().map(Segment::nx).sum::<usize>();
    // The variance factor: 1 when the assumed measurement and process noise are right; a
    // larger one (residuals or defects larger than assumed) widens the standard errors.
    let dof = residuals.saturating_sub(unknowns).max(1) as f64;
    let factor = (2.0 * cost / dof).max(1.0);
    let (cov, undetermined) = parameter_covariance(&final_step.reduced);
    let mut stderr = vec![f64::NAN; np];
    // The correlation of the model's and the drive's parameters: the offsets are nuisance
    // parameters, marginalised (the block of the inverse).
    let nd = problem.np_dual();
    let mut correlation = DMatrix::from_element(nd, nd, f64::NAN);
    if let Some(c) = &cov {
        for i in 0..np {
            stderr[i] = (factor * c[(i, i)]).sqrt() * lm.scale[i];
        }
        for i in 0..nd {
            for j in 0..nd {
                correlation[(i, j)] = c[(i, j)] / (c[(i, i)] * c[(j, j)]).sqrt();
            }
        }
    }
    let offset_values: Vec<f64> = (0..logs.len()).map(|i| problem.offset(i, &lm.pv)).collect();
    if !undetermined.is_empty() {
        status = FitStatus::NotIdentifiable {
            parameters: undetermined
                .iter()
                .map(|&j| match free.get(j) {
                    Some(id) => id.name().to_string(),
                    None if j < nd => problem.drive_free[j - free.len()].name().to_string(),
                    None => format!(
                        "theta1_offset of {}",
                        logs[problem.offset_of.iter().position(|o| *o == Some(j - nd)).unwrap_or(0)].source
                    ),
                })
                .collect(),
            reason: "the output-error Gauss–Newton matrix is singular in these parameters: the logs do not excite them"
                .into(),
        };
    }
    // Residual RMS of the smoothed states, segment by segment.
    let mut smoothed: Vec<Vec<State>> = logs.iter().map(|l| Vec::with_capacity(l.t.len())).collect();
    let (mut s0, mut s1, mut m0, mut m1) = (0.0, 0.0, 0usize, 0usize);
    let (mut si, mut mi) = (0.0, 0usize);
    let mut initial_states = vec![[0.0; N_STATES]; logs.len()];
    // The weighted measurement residuals of each log's θ0 and θ1, in sample order.
    let mut weighted: Vec<[Vec<f64>; 2]> = logs.iter().map(|_| [Vec::new(), Vec::new()]).collect();
    for (s, x0) in segments.iter().zip(xs) {
        let states = problem.segment_states(s, &point, x0);
        if s.start == 0 {
            initial_states[s.log] = *x0;
        }
        let l = &logs[s.log];
        let c1 = offset_values[s.log];
        let drive = furuta_model::Drive { kind: l.drive, parameters: point.d };
        let mut loop_i = problem.loop_current_at(s.log, &point, s.start);
        for (j, x) in states.iter().enumerate() {
            let k = s.start + j;
            if j > 0 {
                loop_i = drive.loop_current(loop_i, l.tau[k - 1], l.dt);
            }
            let r1 = x[THETA1] + c1 - l.theta1[k];
            s1 += r1 * r1;
            m1 += 1;
            weighted[s.log][1].push(r1 * problem.residual_weight(s.log, 1, k));
            if !s.locked {
                let r0 = x[THETA0] - l.theta0[k];
                s0 += r0 * r0;
                m0 += 1;
                weighted[s.log][0].push(r0 * problem.residual_weight(s.log, 0, k));
                if let Some((i, measured)) = problem.current(s.log, &point, x, loop_i, k) {
                    si += (i - measured).powi(2);
                    mi += 1;
                }
            }
            smoothed[s.log].push(*x);
        }
    }
    // Residuals correlated from sample to sample (an encoder's steps while it moves slowly, a
    // model error) carry less information than as many white ones: the covariance is widened by
    // their integrated autocorrelation time (Newey & West 1987).
    let correlation_time = integrated_autocorrelation(&weighted);
    let widen = correlation_time.max(1.0).sqrt();
    for v in &mut stderr {
        *v *= widen;
    }
    let theta1_offsets: Vec<crate::Theta1Offset> = (0..logs.len())
        .map(|i| match problem.offset_of[i] {
            Some(o) => crate::Theta1Offset {
                value: offset_values[i],
                stderr: Some(stderr[nd + o]).filter(|s| s.is_finite()),
                estimated: true,
            },
            None => crate::Theta1Offset::given(0.0),
        })
        .collect();
    stderr.truncate(nd);
    // The prediction: every PREDICTION_HORIZON, a simulation without any defect from the
    // smoothed state. Unlike the smoothed states (which the disturbance torque may bend
    // towards any log), it shows whether the model itself follows the log.
    let prediction_horizon = PREDICTION_HORIZON.max(horizon);
    let mut predictions: Vec<Vec<(f64, f64)>> = logs.iter().map(|l| Vec::with_capacity(l.t.len())).collect();
    for (i, l) in logs.iter().enumerate() {
        let len = ((prediction_horizon / l.dt).round() as usize).max(2);
        let mut start = 0;
        while start < l.t.len() {
            let this = len.min(l.t.len() - start);
            let seg = Segment { log: i, start, len: this, locked: l.arm_locked, linked: false };
            for x in problem.segment_states(&seg, &point, &smoothed[i][start]) {
                predictions[i].push((x[THETA0], x[THETA1] + offset_values[i]));
            }
            start += this;
        }
    }
    let rms = ((s0 / m0.max(1) as f64).sqrt(), (s1 / m1.max(1) as f64).sqrt());
    Ok(OutputErrorFit {
        cost,
        residuals,
        unknowns,
        noise: NoiseEstimate {
            // An estimate at the bottom of the search range: no disturbance the logs show.
            process_torque_std: if sigma_tau <= TORQUE_STD_RANGE.0 * 1.01 { 0.0 } else { sigma_tau },
            theta0: if m0 == 0 { f64::NAN } else { rms.0 },
            theta1: rms.1,
        },
        parameters: params,
        free,
        drive: point.d,
        drive_free: problem.drive_free.clone(),
        theta1_offsets,
        correlation_time,
        rms_current: if mi == 0 { f64::NAN } else { (si / mi as f64).sqrt() },
        stderr,
        correlation,
        status,
        iterations,
        rms,
        horizon: prediction_horizon,
        initial_states,
        predictions,
    })
}

/// Horizon of the reported prediction [s]: each stretch of this length is simulated from the
/// fitted state at its start, with no disturbance (the segments' own horizon when longer).
pub const PREDICTION_HORIZON: f64 = 0.3;

/// Fewest samples in a segment [1]. The continuity defects tie each segment's state to its
/// neighbours', so a segment need not determine its state alone; shorter segments leave less
/// of the disturbance torque unmodelled. Measured on 20 s multisine logs at 50 Hz (1 mN·m):
/// with 10 samples (0.2 s) b1 came out +18 % (5 σ) and fc1 −34 % (4 σ); with 3 samples
/// +6 % (2 σ) and −8 % (2 σ). The real 100 Hz drop test fits the same.
pub const MIN_SEGMENT_SAMPLES: f64 = 3.0;

/// Default segment length [s] (see [`OutputErrorSettings::horizons`]).
pub const DEFAULT_HORIZON: f64 = 0.03;

/// Standard deviation of the state noise on every continuity defect, besides the
/// disturbance torque: (θ0 [rad], θ̇0 [rad/s], θ1 [rad], θ̇1 [rad/s]). So small that the defects
/// are equality constraints for `ProcessNoise::None` as far as a log can tell (over 6 s of
/// 0.05 s segments it lets the state wander by about 1e-6 rad, a thousandth of an encoder
/// step; with it the segments reach single shooting's optimum to a tenth of a standard error,
/// where 1e-6 rad, 1e-4 rad/s moved I0 by 3.5 standard errors on a noise-free pulse log), and
/// large enough that a long, nearly chaotic log stays a well-posed problem: the information a
/// defect passes to the previous segment is bounded by 1/q, where an exact constraint lets it
/// grow exponentially along the log (1e-9 rad made the Riccati recursion lose all precision on
/// a 60 s multisine log).
const STATE_NOISE: [f64; N_STATES] = [1e-8, 1e-6, 1e-8, 1e-6];

/// Search range of the disturbance torque's standard deviation [N·m] for `ProcessNoise::Auto`; an
/// estimate at its lower end is reported as 0 (no disturbance the logs show).
const TORQUE_STD_RANGE: (f64, f64) = (1e-7, TORQUE_STD_MAX);

/// The upper end of the disturbance torque's search range [N·m]: a fit whose estimate ends
/// there has not found a disturbance the logs show, and the pipeline says so.
pub const TORQUE_STD_MAX: f64 = 1.0;

/// How one horizon's solve ended.
struct Outcome {
    status: FitStatus,
    iterations: u64,
}

/// The Levenberg–Marquardt iteration of one horizon over the free parameters and the
/// segment states, with the structured step of [`structured`].
struct Marquardt<'a, 'b> {
    problem: &'b Shooting<'a>,
    settings: &'b OutputErrorSettings,
    /// Free parameter values [their units].
    pv: Vec<f64>,
    /// Initial state of every segment.
    xs: Vec<State>,
    /// Scale of the parameter unknowns [their units]: 1/√(Gauss–Newton diagonal) at the start.
    scale: Vec<f64>,
    /// Disturbance torque standard deviation [N·m]; NaN until estimated (Auto).
    sigma_tau: f64,
    /// The linearisation at (pv, xs).
    lins: Vec<SegmentLin>,
    /// Cholesky factor of each linked segment's defect covariance (frozen over one iteration).
    chol: Vec<DMatrix<f64>>,
    /// Defects x_{s+1} − φ_s of each linked segment.
    defects: Vec<Vec<f64>>,
    /// Scaled local gradients and Gauss–Newton matrices.
    scaled: Vec<(Vec<f64>, Vec<f64>, Vec<f64>)>,
    /// Log ranges of the segments.
    ranges: Vec<std::ops::Range<usize>>,
    /// Merit (½ Σ measurement residuals² + ½ Σ dᵀQ⁻¹d) at (pv, xs).
    merit: f64,
    /// Number of residuals of the merit.
    residuals: usize,
    /// Marquardt damping of the parameters: their reduced Gauss–Newton diagonal.
    p_damping: DVector<f64>,
    /// Continuation factor κ ≥ 1 of the state noise: the iteration starts with the state
    /// noise κ·[`STATE_NOISE`], κ chosen so that the defects of the starting states weigh
    /// about as much as the measurements, and divides κ by 10 at every accepted step until it
    /// is 1. Without it a tiny state noise (σ_τ = 0, arm-locked logs) makes the merit function
    /// so steep across the continuity constraints that the steps stall.
    kappa: f64,
}

impl<'a, 'b> Marquardt<'a, 'b> {
    fn new(
        problem: &'b Shooting<'a>,
        pv: Vec<f64>,
        xs: Vec<State>,
        settings: &'b OutputErrorSettings,
        sigma_tau: f64,
    ) -> Result<Self, IdentError> {
        let segs = &problem.segments;
        let mut ranges = Vec::new();
        let mut start = 0;
        for i in 0..segs.len() {
            if !segs[i].linked {
                ranges.push(start..i + 1);
                start = i + 1;
            }
        }
        let mut m = Self {
            problem,
            settings,
            pv,
            xs,
            scale: Vec::new(),
            sigma_tau,
            lins: Vec::new(),
            chol: Vec::new(),
            defects: Vec::new(),
            scaled: Vec::new(),
            ranges,
            merit: f64::INFINITY,
            residuals: 0,
            p_damping: DVector::zeros(0),
            kappa: 1.0,
        };
        m.linearise()?;
        m.set_scale();
        m.rescale();
        if m.sigma_tau.is_nan() {
            // Only torque-driven segments followed by another tell the disturbance torque
            // (a drop test applies none, and a log fitted in one piece has no defect).
            let informative = m.problem.segments.iter().any(|s| s.linked && !s.locked);
            m.sigma_tau = if informative { m.search_noise(TORQUE_STD_RANGE.0, TORQUE_STD_RANGE.1) } else { 0.0 };
        }
        m.set_noise();
        let measurements: f64 = m.lins.iter().map(|l| l.cost).sum();
        let defects = m.merit - measurements;
        if defects > measurements.max(1.0) {
            m.kappa = (defects / measurements.max(1.0)).sqrt();
            m.set_noise();
        }
        Ok(m)
    }

    /// The parameter scale from the current linearisation: 1/√ of each free parameter's
    /// Gauss–Newton diagonal summed over the segments.
    fn set_scale(&mut self) {
        let np = self.problem.np();
        self.scale = (0..np)
            .map(|i| {
                let d: f64 = self.lins.iter().map(|l| l.h[i * l.g.len() + i]).sum();
                let c = d.sqrt();
                if c.is_finite() && c > 0.0 { 1.0 / c } else { 1.0 }
            })
            .collect();
    }

    /// Prepares the final linearisation for the uncertainty: the scale of the optimum and the
    /// state noise without continuation (κ = 1).
    fn conclude(&mut self) {
        self.set_scale();
        self.rescale();
        self.kappa = 1.0;
        self.set_noise();
    }

    /// Linearises every segment at (pv, xs) and the defects.
    fn linearise(&mut self) -> Result<(), IdentError> {
        let (pv, xs) = (&self.pv, &self.xs);
        let problem = self.problem;
        self.lins = problem.map_segments(|i, s| problem.linearise(s, pv, &xs[i]));
        if !self.lins.iter().all(|l| l.cost.is_finite() && l.g.iter().chain(&l.h).all(|v| v.is_finite())) {
            return Err(IdentError::Solver {
                stage: "output error",
                message: "the simulation is not finite from the starting point: it diverges (check the starting \
                          parameters, --known and the log's units)"
                    .into(),
            });
        }
        self.defects = (0..self.lins.len())
            .map(|i| match &self.lins[i].end {
                Some(e) => {
                    let idx = problem.segments[i + 1].state_indices();
                    idx.iter().zip(&e.value).map(|(&k, v)| self.xs[i + 1][k] - v).collect()
                }
                None => Vec::new(),
            })
            .collect();
        self.residuals =
            self.lins.iter().map(|l| l.residuals).sum::<usize>() + self.defects.iter().map(Vec::len).sum::<usize>();
        Ok(())
    }

    /// The local models in the scaled parameters.
    fn rescale(&mut self) {
        let np = self.problem.np();
        let sc = &self.scale;
        let f = |a: usize| if a < np { sc[a] } else { 1.0 };
        self.scaled = self
            .lins
            .iter()
            .map(|l| {
                let n = l.g.len();
                let g: Vec<f64> = (0..n).map(|a| l.g[a] * f(a)).collect();
                let h: Vec<f64> = (0..n * n).map(|k| l.h[k] * f(k / n) * f(k % n)).collect();
                let j = match &l.end {
                    Some(e) => (0..e.jacobian.len()).map(|k| e.jacobian[k] * f(k % n)).collect(),
                    None => Vec::new(),
                };
                (g, h, j)
            })
            .collect();
        let mut d = DVector::zeros(np);
        for (g, h, _) in &self.scaled {
            let n = g.len();
            for i in 0..np {
                d[i] += h[i * n + i];
            }
        }
        self.p_damping = d.map(|v: f64| v.max(1e-12));
    }

    /// The Cholesky factors of the defect covariances for `sigma` [N·m]. The disturbance
    /// torque of an estimated level acts only on torque-driven segments: a drop test applies
    /// no torque whose noise the log would miss. A level the user gives acts on the pendulum
    /// of an arm-locked segment.
    fn factors(&self, sigma: f64) -> Vec<DMatrix<f64>> {
        let segs = &self.problem.segments;
        let auto = self.settings.process_noise == ProcessNoise::Auto;
        self.lins
            .iter()
            .enumerate()
            .map(|(i, l)| match &l.end {
                Some(e) => {
                    let idx = segs[i + 1].state_indices();
                    let nx = idx.len();
                    let sigma = if auto && segs[i].locked { 0.0 } else { sigma };
                    let torque = DMatrix::from_row_slice(nx, nx, &e.torque_covariance) * (sigma * sigma);
                    let state = DVector::from_fn(nx, |r, _| (self.kappa * STATE_NOISE[idx[r]]).powi(2));
                    let q = 0.5 * (&torque + torque.transpose()) + DMatrix::from_diagonal(&state);
                    match q.cholesky() {
                        Some(c) => c.l(),
                        None => {
                            // Round-off left the torque part indefinite by more than the state
                            // noise: its nearest positive semi-definite matrix (negative
                            // eigenvalues at 0), not the state noise alone, which would take
                            // the defect for an equality constraint (one such defect made the
                            // variance factor of a whole log 390).
                            let e = (0.5 * (&torque + torque.transpose())).symmetric_eigen();
                            let clamped = DMatrix::from_diagonal(&e.eigenvalues.map(|v| v.max(0.0)));
                            let psd = &e.eigenvectors * clamped * e.eigenvectors.transpose();
                            let q = 0.5 * (&psd + psd.transpose()) + DMatrix::from_diagonal(&state);
                            q.cholesky().map_or_else(|| DMatrix::from_diagonal(&state.map(f64::sqrt)), |c| c.l())
                        }
                    }
                }
                None => DMatrix::zeros(0, 0),
            })
            .collect()
    }

    /// Freezes the defect covariances at the current noise level and computes the merit.
    fn set_noise(&mut self) {
        self.chol = self.factors(self.sigma_tau);

        self.merit = self.lins.iter().map(|l| l.cost).sum::<f64>() + defect_cost(&self.chol, &self.defects);
    }

    /// The structured step at damping `lambda`, with the defect factors `chol`.
    fn step_with(&self, chol: &[DMatrix<f64>], lambda: f64, want_step: bool) -> Option<structured::Step> {
        let models: Vec<SegmentModel<'_>> = self
            .lins
            .iter()
            .enumerate()
            .map(|(i, l)| SegmentModel {
                cost: l.cost,
                g: &self.scaled[i].0,
                h: &self.scaled[i].1,
                nx: self.problem.segments[i].nx(),
                damping: &[],
                link: l.end.as_ref().map(|_| (&self.defects[i][..], &self.scaled[i].2[..], &chol[i])),
            })
            .collect();
        structured::solve(self.problem.np(), &models, &self.ranges, lambda, &self.p_damping, want_step)
    }

    fn step(&self, lambda: f64, want_step: bool) -> Option<structured::Step> {
        self.step_with(&self.chol, lambda, want_step)
    }

    /// The disturbance torque standard deviation [N·m] in [lo, hi] that maximises the
    /// Laplace approximation of the likelihood at the current linearisation: the minimum of
    /// the quadratic model plus ½ log det of the states' Gauss–Newton matrix, normalised by
    /// the defect covariances (Brent's method in log σ, argmin).
    fn search_noise(&self, lo: f64, hi: f64) -> f64 {
        struct Objective<'m, 'a, 'b>(&'m Marquardt<'a, 'b>);
        impl CostFunction for Objective<'_, '_, '_> {
            type Param = f64;
            type Output = f64;
            fn cost(&self, ln_sigma: &f64) -> Result<f64, argmin::core::Error> {
                let chol = self.0.factors(ln_sigma.exp());
                Ok(match self.0.step_with(&chol, 0.0, false) {
                    Some(s) => s.model + 0.5 * s.logdet,
                    None => f64::INFINITY,
                })
            }
        }
        // A coarse grid first (every factor of about 3), so that Brent's method refines the
        // best bracket rather than any local minimum; then Brent within it.
        let objective = Objective(self);
        let (a, b) = (lo.ln(), hi.ln());
        let count = (((b - a) / 3f64.ln()).ceil() as usize).max(2);
        let grid: Vec<f64> = (0..=count).map(|i| a + (b - a) * i as f64 / count as f64).collect();
        let values: Vec<f64> = grid.iter().map(|u| objective.cost(u).unwrap_or(f64::INFINITY)).collect();
        let best = (0..grid.len()).min_by(|&i, &j| values[i].total_cmp(&values[j])).unwrap_or(0);
        if !values[best].is_finite() {
            return hi;
        }
        let (l, r) = (grid[best.saturating_sub(1)], grid[(best + 1).min(grid.len() - 1)]);
        let solver = BrentOpt::new(l, r).set_tolerance(1e-6, 5e-3);
        let found = match Executor::new(objective, solver).configure(|s| s.max_iters(40)).run() {
            Ok(r) => r.state().get_best_param().copied().filter(|v| v.is_finite()),
            Err(_) => None,
        };
        match found {
            Some(u) if Objective(self).cost(&u).unwrap_or(f64::INFINITY) <= values[best] => u.exp(),
            _ => grid[best].exp(),
        }
    }

    /// The merit at trial values, with the frozen defect covariances (+∞ if not finite), and the
    /// defects there.
    fn trial_merit(&self, pv: &[f64], xs: &[State]) -> (f64, Vec<Vec<f64>>) {
        let problem = self.problem;
        let p = problem.parameters(pv);
        let parts = problem.map_segments(|i, s| problem.segment_cost(s, &p, problem.offset(s.log, pv), &xs[i]));
        let mut total = 0.0;
        let mut defects = Vec::with_capacity(parts.len());
        for (i, (c, end)) in parts.iter().enumerate() {
            total += c;
            let d: Vec<f64> = match end {
                Some(e) => problem.segments[i + 1].state_indices().iter().map(|&k| xs[i + 1][k] - e[k]).collect(),
                None => Vec::new(),
            };
            defects.push(d);
        }
        total += defect_cost(&self.chol, &defects);
        (if total.is_finite() { total } else { f64::INFINITY }, defects)
    }

    /// The point `step` leads to from (pv, xs).
    fn apply(&self, pv: &[f64], xs: &[State], step: &structured::Step) -> (Vec<f64>, Vec<State>) {
        let pv = (0..pv.len()).map(|i| pv[i] + self.scale[i] * step.dp[i]).collect();
        let xs = xs
            .iter()
            .zip(&step.dx)
            .zip(&self.problem.segments)
            .map(|((x, d), s)| {
                let mut x = *x;
                for (j, &k) in s.state_indices().iter().enumerate() {
                    x[k] += d[j];
                }
                x
            })
            .collect();
        (pv, xs)
    }

    /// A second-order correction (Nocedal & Wright 2006, §15.6): the step, at the current
    /// linearisation and damping, that closes the `defects` left at a trial point to first
    /// order with the least change in the measurement model. It keeps a step along the curved
    /// continuity constraints from being rejected for their second-order residue (the Maratos
    /// effect), which would otherwise make the iteration crawl when the state noise is small.
    fn correction(&self, defects: &[Vec<f64>], lambda: f64) -> Option<structured::Step> {
        let zeros: Vec<Vec<f64>> = self.scaled.iter().map(|(g, _, _)| vec![0.0; g.len()]).collect();
        let models: Vec<SegmentModel<'_>> = self
            .lins
            .iter()
            .enumerate()
            .map(|(i, l)| SegmentModel {
                cost: 0.0,
                g: &zeros[i],
                h: &self.scaled[i].1,
                nx: self.problem.segments[i].nx(),
                damping: &[],
                link: l.end.as_ref().map(|_| (&defects[i][..], &self.scaled[i].2[..], &self.chol[i])),
            })
            .collect();
        structured::solve(self.problem.np(), &models, &self.ranges, lambda, &self.p_damping, true)
    }

    /// Iterates to convergence or the iteration limit.
    fn run(&mut self) -> Result<Outcome, IdentError> {
        let mut lambda = 1e-3;
        let mut iterations = 0;
        let auto = self.settings.process_noise == ProcessNoise::Auto;
        let mut settled = false;
        loop {
            if iterations >= self.settings.max_iterations {
                return Ok(Outcome { status: FitStatus::IterationLimit, iterations });
            }
            iterations += 1;
            let mut accepted = false;
            let mut predicted = 0.0;
            while lambda < 1e12 {
                let Some(step) = self.step(lambda, true) else {
                    lambda *= 10.0;
                    continue;
                };
                predicted = self.merit - step.model;
                let (mut pv, mut xs) = self.apply(&self.pv, &self.xs, &step);
                let (mut merit, defects) = self.trial_merit(&pv, &xs);
                if !(merit.is_finite() && self.merit - merit > 0.25 * predicted) {
                    if let Some(c) = self.correction(&defects, lambda) {
                        let (pc, xc) = self.apply(&pv, &xs, &c);
                        let (mc, _) = self.trial_merit(&pc, &xc);
                        if mc < merit || !merit.is_finite() {
                            (pv, xs, merit) = (pc, xc, mc);
                        }
                    }
                }
                let rho = (self.merit - merit) / predicted;
                if merit.is_finite() && predicted > 0.0 && rho > 1e-4 {
                    let old = (std::mem::replace(&mut self.pv, pv), std::mem::replace(&mut self.xs, xs));
                    if self.linearise().is_ok() {
                        lambda *= (1.0 - (2.0 * rho - 1.0).powi(3)).max(1.0 / 3.0);
                        accepted = true;
                        break;
                    }
                    // Finite in f64 but not in its sensitivities (they overflow): a step too far.
                    (self.pv, self.xs) = old;
                    self.linearise()?;
                }
                if !(predicted > 0.0) || predicted <= 1e-15 * self.merit.max(1.0) {
                    // The model predicts no decrease: the current point is a minimum.
                    break;
                }
                lambda *= 4.0;
            }
            if std::env::var_os("FURUTA_DEBUG_OE").is_some() {
                eprintln!(
                    "it {iterations} merit {:.6e} predicted {predicted:.3e} lambda {lambda:.1e} accepted {accepted} sigma {:.3e} kappa {:.1e}",
                    self.merit, self.sigma_tau, self.kappa
                );
            }
            if !accepted {
                if self.kappa > 1.0 {
                    // A minimum at this continuation level: tighten and go on.
                    self.kappa = (self.kappa / 10.0).max(1.0);
                    self.set_noise();
                    continue;
                }
                return Ok(Outcome { status: FitStatus::Converged, iterations });
            }
            self.rescale();
            if auto && self.sigma_tau > 0.0 && !settled {
                let s = self.sigma_tau;
                let (lo, hi) = (s / 3.0, s * 3.0);
                let found = self.search_noise(lo.max(TORQUE_STD_RANGE.0), hi.min(TORQUE_STD_RANGE.1));
                // An estimate at the edge of the narrowed range searches the whole range again.
                self.sigma_tau = if found <= lo * 1.01 || found >= hi * 0.99 {
                    self.search_noise(TORQUE_STD_RANGE.0, TORQUE_STD_RANGE.1)
                } else {
                    found
                };
                // Once the continuation is done and the level moves by less than 1 %, it is kept:
                // the remaining steps change the linearisation too little to move it further.
                settled = self.kappa <= 1.0 && (self.sigma_tau / s).ln().abs() < 0.01;
            }
            let tightened = self.kappa > 1.0;
            self.kappa = (self.kappa / 10.0).max(1.0);
            self.set_noise();
            if !tightened && predicted <= self.settings.rtol * self.merit.max(1.0) {
                return Ok(Outcome { status: FitStatus::Converged, iterations });
            }
        }
    }
}

/// ½ Σ ‖L⁻¹ d‖² over the defects.
fn defect_cost(chol: &[DMatrix<f64>], defects: &[Vec<f64>]) -> f64 {
    chol.iter()
        .zip(defects)
        .filter(|(_, d)| !d.is_empty())
        .map(|(l, d)| {
            let v = DVector::from_column_slice(d);
            match l.solve_lower_triangular(&v) {
                Some(w) => 0.5 * w.norm_squared(),
                None => f64::INFINITY,
            }
        })
        .sum()
}

/// Cuts every log into segments of `lens[log]` samples; a short remainder joins the last
/// segment. Consecutive segments of a log are linked by continuity.
fn make_segments(logs: &[RigLog], lens: &[usize]) -> Result<Vec<Segment>, IdentError> {
    let mut out = Vec::new();
    for (i, l) in logs.iter().enumerate() {
        let n = l.t.len();
        let len = lens[i].min(n);
        if n < 4 {
            return Err(IdentError::LogFile {
                file: l.source.clone(),
                message: format!("{n} samples are too few for an output-error fit"),
            });
        }
        let mut start = 0;
        while start < n {
            let mut this = len.min(n - start);
            if n - (start + this) < len / 2 {
                this = n - start;
            }
            out.push(Segment { log: i, start, len: this, locked: l.arm_locked, linked: start + this < n });
            start += this;
        }
    }
    Ok(out)
}

/// State at the start of `s` from the previous horizon's segments and their states.
fn state_at(problem: &Shooting, p: &Point, old: &[Segment], xs: &[State], s: &Segment) -> State {
    for (o, x0) in old.iter().zip(xs).filter(|(o, _)| o.log == s.log) {
        if o.start == s.start {
            return *x0;
        }
        if s.start > o.start && s.start < o.start + o.len {
            return problem.segment_states(o, p, x0)[s.start - o.start];
        }
    }
    estimate_state(&problem.logs[s.log], s.start)
}

/// State at sample `k` estimated from the measured angles (local quadratic fits over ±10 ms).
fn estimate_state(log: &RigLog, k: usize) -> State {
    let w = ((0.01 / log.dt).round() as usize).max(3);
    let mut x = [0.0; N_STATES];
    (x[THETA1], x[OMEGA1]) = initial::local_quadratic(&log.theta1, k, w, log.dt);
    if log.arm_locked {
        x[THETA0] = log.theta0[k];
    } else {
        (x[THETA0], x[OMEGA0]) = initial::local_quadratic(&log.theta0, k, w, log.dt);
    }
    x
}

/// The inverse of the reduced Gauss–Newton matrix of the (scaled) parameters, and the
/// parameters it does not determine (components of its near-null directions).
fn parameter_covariance(s: &DMatrix<f64>) -> (Option<DMatrix<f64>>, Vec<usize>) {
    let np = s.nrows();
    if np == 0 {
        // A states-only fit (validation): nothing to invert.
        return (Some(DMatrix::zeros(0, 0)), Vec::new());
    }
    let eig = s.clone().symmetric_eigen();
    let max = eig.eigenvalues.iter().cloned().fold(0.0, f64::max);
    let mut undetermined = Vec::new();
    for (k, &ev) in eig.eigenvalues.iter().enumerate() {
        if !(ev > 1e-10 * max) {
            for j in 0..np {
                if eig.eigenvectors[(j, k)].abs() > 0.3 && !undetermined.contains(&j) {
                    undetermined.push(j);
                }
            }
        }
    }
    undetermined.sort_unstable();
    if !undetermined.is_empty() {
        return (None, undetermined);
    }
    (s.clone().cholesky().map(|c| c.inverse()), undetermined)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_standard_errors_are_honest_on_a_log_whose_arm_starts_held_by_its_friction() {
        // A multisine faded in over the first second, as `furuta design` writes its signals: the
        // arm starts held by its Coulomb friction (|θ̇0| < ε), where a segment's transition
        // contracts θ̇0 by e⁻¹⁵. Its defects' covariances once came out indefinite, the state
        // noise alone stood in for them, and those defects made the variance factor 3e3–6e4 on
        // these logs: b1 reported 335 % against an RMS error of 3.5 %. Now the ratio RMS error /
        // RMS reported is 1.45 (b1) and 1.56 (fc1) over these 4 seeds.
        use crate::design::{DesignPoint, DesignSettings, Limits, design};
        use crate::pipeline::{IdentifySettings, identify};
        let truth = crate::synth::example_rig();
        let duration = 20.0;
        let point = DesignPoint::torque_rig(truth);
        let limits = Limits { max_input: 0.1, max_arm_speed: 20.0, arm_range: [-3.0, 3.0], keep_hanging: false };
        let mut s = DesignSettings::new(point, duration, 1000.0, limits);
        // One evaluation: the band's flat multisine, faded in and scaled to the limits.
        s.evaluations = 1;
        let d = design(&s).unwrap();
        let excitation = d.designed.excitation.clone();
        let targets = [ParameterId::B1, ParameterId::Fc1];
        let (mut errors, mut reported) = ([0.0; 2], [0.0; 2]);
        let seeds = 4;
        for seed in 1..=seeds {
            let log = crate::synth::synthesize(&s.synth(excitation.clone(), seed)).unwrap();
            let fit = identify(&[log], &IdentifySettings::default(), &mut |_| {}).unwrap();
            for (j, id) in targets.iter().enumerate() {
                let e = fit.estimates.iter().find(|e| e.name == id.name()).unwrap();
                errors[j] += ((e.value.unwrap() - truth[*id]) / truth[*id]).powi(2);
                reported[j] += (e.stderr.unwrap() / truth[*id]).powi(2);
            }
        }
        for (j, id) in targets.iter().enumerate() {
            let ratio = (errors[j] / reported[j]).sqrt();
            // Over 4 seeds the ratio of an honest standard error is within 0.35–1.7 (95 %).
            assert!(
                (1.0 / 3.0..=3.0).contains(&ratio),
                "{id}: RMS error {:.3} %, RMS reported {:.3} %",
                100.0 * (errors[j] / seeds as f64).sqrt(),
                100.0 * (reported[j] / seeds as f64).sqrt()
            );
        }
    }

    #[test]
    fn a_diverging_start_is_reported_as_an_error() {
        // A start whose simulation leaves the f64 range within the first segment: every cost is ∞.
        let p = Parameters { b0: 0.0, fc0: 0.0, b1: 0.0, fc1: 0.0, ..furuta_model::table1() };
        let log = crate::synth::synthesize(&crate::synth::SynthSettings {
            parameters: p,
            duration: 1.0,
            torque_noise: 0.0,
            excitation: furuta_model::Excitation::Multisine { rms: 0.05, f_min: 0.2, f_max: 4.0, count: 5 },
            ..Default::default()
        })
        .unwrap();
        let mut log = log;
        log.tau.iter_mut().for_each(|t| *t *= 1e300);
        let mask = ParameterMask::with_free(&[ParameterId::B1]);
        let settings = OutputErrorSettings { threads: 1, max_iterations: 5, ..Default::default() };
        let e = fit(&[log], &p, &mask, &settings).unwrap_err();
        assert!(e.to_string().contains("not finite"), "{e}");
    }
}

/// Largest lag [samples] of [`integrated_autocorrelation`].
const MAX_CORRELATION_LAG: usize = 100;

/// The integrated autocorrelation time [samples] of residual series (per log, θ0 and θ1),
/// 1 + 2 Σ_k (1 − k/(K+1))·ρ(k) over lags 1…K (Bartlett's window, K = [`MAX_CORRELATION_LAG`]
/// or a tenth of the shortest series), ρ pooled over the series; the larger of θ0's and θ1's.
/// 1 for white residuals.
fn integrated_autocorrelation(series: &[[Vec<f64>; 2]]) -> f64 {
    let mut worst = 1.0f64;
    for joint in 0..2 {
        let chosen: Vec<&Vec<f64>> = series.iter().map(|s| &s[joint]).filter(|v| v.len() >= 20).collect();
        let Some(shortest) = chosen.iter().map(|v| v.len()).min() else { continue };
        let lags = MAX_CORRELATION_LAG.min(shortest / 10).max(1);
        let (mut c0, mut n0) = (0.0, 0usize);
        let mut c = vec![0.0; lags + 1];
        for v in &chosen {
            let mean = v.iter().sum::<f64>() / v.len() as f64;
            let d: Vec<f64> = v.iter().map(|x| x - mean).collect();
            c0 += d.iter().map(|x| x * x).sum::<f64>();
            n0 += d.len();
            for k in 1..=lags {
                c[k] += d.windows(k + 1).map(|w| w[0] * w[k]).sum::<f64>();
            }
        }
        if !(c0 > 0.0) || n0 == 0 {
            continue;
        }
        let tau = 1.0 + 2.0 * (1..=lags).map(|k| (1.0 - k as f64 / (lags + 1) as f64) * c[k] / c0).sum::<f64>();
        if tau.is_finite() {
            worst = worst.max(tau);
        }
    }
    worst
}
