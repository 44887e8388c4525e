//! The outcome of an output-error fit ([`OutputErrorFit`]) from the concluded last horizon:
//! the parameters' covariance, the variance factor, the residuals' correlation time, the
//! residual RMS and the short-horizon predictions.

use super::marquardt::{Marquardt, TORQUE_STD_RANGE};
use super::settings::PREDICTION_HORIZON;
use super::shooting::Segment;
use crate::{FitStatus, IdentError, NoiseEstimate};
use furuta_model::state::{N_JOINTS, THETA0, THETA1};
use furuta_model::{DriveParameterId, DriveParameters, N_STATES, ParameterId, Parameters, State};
use nalgebra::DMatrix;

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

/// The fit's outcome from the concluded last horizon `lm`: the covariance of the free
/// parameters `free`, the residual RMS, the predictions and the noise found.
pub(super) fn summarise(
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
    let mut weighted: Vec<[Vec<f64>; N_JOINTS]> = logs.iter().map(|_| [Vec::new(), Vec::new()]).collect();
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
            objective: crate::fit::Objective { cost, residuals, unknowns, torque_std: sigma_tau },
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

/// Largest lag [samples] of [`integrated_autocorrelation`].
const MAX_CORRELATION_LAG: usize = 100;

/// The integrated autocorrelation time [samples] of residual series (per log, θ0 and θ1),
/// 1 + 2 Σ_k (1 − k/(K+1))·ρ(k) over lags 1…K (Bartlett's window, K = [`MAX_CORRELATION_LAG`]
/// or a tenth of the shortest series), ρ pooled over the series; the larger of θ0's and θ1's.
/// 1 for white residuals.
fn integrated_autocorrelation(series: &[[Vec<f64>; N_JOINTS]]) -> f64 {
    let mut worst = 1.0f64;
    for joint in 0..N_JOINTS {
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
