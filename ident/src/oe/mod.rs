//! Stage 3: output-error identification with multiple shooting.
//!
//! The parameters are fitted by nonlinear least squares on simulated against
//! measured angles. The log is cut into short segments, each simulated from its
//! own estimated initial state, so that the nearly chaotic free motion of a long
//! open-loop log does not trap the fit in a local minimum (Bock & Plitt 1984;
//! Bock, "Recent advances in parameter identification techniques for ODE",
//! 1983). The horizons then grow (the fitted states of the short segments start
//! the longer ones), which resolves the small pendulum friction.
//!
//! The Jacobian is exact: the RK4 map is run in dual numbers ([`dual`]), giving
//! the forward sensitivities of the discrete simulation. argmin's trust-region
//! method is fed with the gradient Jᵀr and the Gauss–Newton Hessian JᵀJ.

mod bounds;
mod dequantise;
mod initial;
mod shooting;
mod solver;

pub use bounds::stage;

use crate::{FitStatus, IdentError, NoiseEstimate, ParameterMask, RigLog};
use argmin::core::{Executor, State as _, TerminationReason, TerminationStatus};
use furuta_model::state::{OMEGA0, OMEGA1, THETA0, THETA1};
use furuta_model::{N_STATES, ParameterId, Parameters, State};
use nalgebra::{DMatrix, DVector};
use shooting::{LogWeights, Segment, Shooting};

/// Most unknowns (free parameters plus segment states) one solve takes. The
/// Gauss–Newton Hessian is dense, so memory grows with the square and the time
/// of a solve with the cube of this number: 1500 unknowns are 18 MB and a few
/// seconds (a 100 s log at 0.3 s horizons took 5.7 s); a 300 s log took 3 min
/// and 1 GB, a 2000 s log ran out of memory.
pub const MAX_UNKNOWNS: usize = 1500;

/// Settings of the output-error stage.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputErrorSettings {
    /// Shooting horizons [s], shortest first; each is rounded to a whole multiple
    /// of the previous one. Default [0.3]: on 1 kHz logs with 1 mN·m of torque
    /// noise, longer horizons let the unmodelled input noise drift the state and
    /// bias the fit more than they add information (measured: the pendulum
    /// friction moves from within 12 % to 20–25 % off with [0.5, 2, 4]).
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
}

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

impl Default for OutputErrorSettings {
    fn default() -> Self {
        Self {
            horizons: vec![0.3],
            max_step: 1e-3,
            max_iterations: 100,
            rtol: 1e-7,
            threads: 0,
            default_sigma: 1e-3,
            process_noise: ProcessNoise::Auto,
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
    /// Standard errors of the fitted parameters [their units]: the larger of the
    /// classical σ²(JᵀJ)⁻¹ and the segment-clustered sandwich H⁻¹BH⁻¹, which stays
    /// honest when residuals are correlated within a segment (quantisation, input noise).
    pub stderr: Vec<f64>,
    /// Correlation matrix of the fitted parameters.
    pub correlation: DMatrix<f64>,
    /// How the last horizon's solve ended.
    pub status: FitStatus,
    /// Trust-region iterations over all horizons.
    pub iterations: u64,
    /// RMS of the θ0 and θ1 residuals of the last horizon [rad].
    pub rms: (f64, f64),
    /// The last horizon [s].
    pub horizon: f64,
    /// Estimated state (θ0, θ̇0, θ1, θ̇1) at the first sample of each log.
    pub initial_states: Vec<State>,
    /// Short-horizon prediction of every log: simulated (θ0, θ1) at every sample,
    /// segment by segment from the estimated segment states.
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
    if settings.horizons.is_empty() || settings.horizons.iter().any(|h| !(h.is_finite() && *h > 0.0)) {
        return Err(IdentError::InvalidOption {
            name: "horizons".into(),
            message: format!("shooting horizons must be positive, not {:?}", settings.horizons),
        });
    }
    if settings.horizons.windows(2).any(|w| w[1] < w[0]) {
        return Err(IdentError::InvalidOption {
            name: "horizons".into(),
            message: format!("shooting horizons go shortest first, not {:?}", settings.horizons),
        });
    }
    let longest = logs.iter().map(RigLog::duration).fold(0.0, f64::max);
    let finest = logs.iter().map(|l| l.dt).fold(0.0, f64::max);
    for &h in &settings.horizons {
        if h < 10.0 * finest {
            return Err(IdentError::InvalidOption {
                name: "horizons".into(),
                message: format!("a shooting horizon of {h} s spans fewer than 10 samples of {finest} s"),
            });
        }
        if h > longest * (1.0 + 1e-9) + finest {
            return Err(IdentError::InvalidOption {
                name: "horizons".into(),
                message: format!("a shooting horizon of {h} s is longer than the longest log ({longest} s)"),
            });
        }
    }
    if !(settings.max_step.is_finite() && settings.max_step > 0.0) {
        return Err(IdentError::InvalidOption { name: "max-step".into(), message: "must be > 0".into() });
    }
    // Encoder readings become smooth angles (see `dequantise`); the residual
    // scale stays Δ/√12, an upper bound of the reconstruction's error.
    let logs: Vec<RigLog> = logs
        .iter()
        .map(|l| {
            let mut l = l.clone();
            if let Some(d) = l.resolution0.filter(|_| !l.arm_locked) {
                l.theta0 = dequantise::dequantise(&l.theta0, d);
            }
            if let Some(d) = l.resolution1 {
                l.theta1 = dequantise::dequantise(&l.theta1, d);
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
            substeps: (l.dt / settings.max_step).ceil().max(1.0) as usize,
        })
        .collect();
    let threads = if settings.threads == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        settings.threads
    };

    let mut params = *init;
    let mut iterations = 0;
    // Segment length in samples per log, growing by whole multiples.
    let mut prev: Option<(Vec<Segment>, DVector<f64>, Shooting)> = None;
    let mut lens: Vec<usize> = vec![0; logs.len()];
    let mut last_status = FitStatus::Converged;
    let mut last = None;
    for &horizon in &settings.horizons {
        for (i, l) in logs.iter().enumerate() {
            let want = ((horizon / l.dt).round() as usize).max(2);
            lens[i] = match want.checked_div(lens[i]) {
                Some(k) => k.max(1) * lens[i],
                None => want,
            };
        }
        let segments = make_segments(logs, &lens, free.len())?;
        let unknowns = free.len() + segments.iter().map(Segment::nx).sum::<usize>();
        if unknowns > MAX_UNKNOWNS {
            let seconds: f64 = logs.iter().map(RigLog::duration).sum();
            return Err(IdentError::InvalidOption {
                name: "horizons".into(),
                message: format!(
                    "{} shooting segments of {horizon} s over {seconds:.1} s of logs make {unknowns} unknowns; the \
                     output-error stage solves at most {MAX_UNKNOWNS} (about {:.0} s of log at 0.3 s horizons). \
                     Fit a shorter stretch of the log, or several shorter logs, or give longer --horizons",
                    segments.len(),
                    0.3 * (MAX_UNKNOWNS - free.len()) as f64 / N_STATES as f64
                ),
            });
        }
        let mut u = DVector::zeros(free.len() + segments.iter().map(Segment::nx).sum::<usize>());
        for (j, &id) in free.iter().enumerate() {
            u[j] = params[id];
        }
        for s in &segments {
            let x = match &prev {
                Some((old, ou, op)) => state_at(op, old, ou, s),
                None => estimate_state(&logs[s.log], s.start),
            };
            for (j, &i) in s.state_indices().iter().enumerate() {
                u[s.offset + j] = x[i];
            }
        }
        let mut problem = Shooting::new(logs, weights.clone(), params, free.clone(), segments.clone(), threads);
        problem.rescale(&u);
        let z0 = problem.to_scaled(&u);
        let radius = 0.1 * z0.norm().max(1.0);
        let solver = solver::GaussNewtonTrustRegion::new(problem.len(), radius, settings.rtol)
            .map_err(|e| IdentError::Solver { stage: "output error", message: e.to_string() })?;
        let res = Executor::new(problem, solver)
            .configure(|s| s.param(z0).max_iters(settings.max_iterations))
            .run()
            .map_err(|e| IdentError::Solver { stage: "output error", message: e.to_string() })?;
        let state = res.state();
        iterations += state.get_iter();
        last_status = run_status(state.get_termination_status(), state.get_best_cost())?;
        let z = state.get_best_param().cloned().ok_or_else(|| IdentError::Solver {
            stage: "output error",
            message: "the optimiser returned no parameters".into(),
        })?;
        let problem = res.problem.problem.ok_or_else(|| IdentError::Solver {
            stage: "output error",
            message: "the optimiser kept the problem".into(),
        })?;
        let u = problem.unscale(&z);
        params = problem.parameters(&u);
        last = Some(horizon);
        prev = Some((segments, u, problem));
    }
    let (segments, u, problem) =
        prev.ok_or_else(|| IdentError::Solver { stage: "output error", message: "no horizon was run".into() })?;
    let np = free.len();
    let n = problem.len();
    // Scaled unknowns for conditioning: the parameter block of the inverse is unscaled below.
    let mut d = problem.derivatives_unscaled(&u, true);
    problem.scale_derivatives(&mut d);
    let dof = d.residuals.saturating_sub(n).max(1) as f64;
    let sigma2 = 2.0 * d.cost / dof;
    let hs = &d.hessian;
    let (cov, undetermined) = parameter_covariance(hs, np);
    let mut stderr = vec![f64::NAN; np];
    let mut correlation = DMatrix::from_element(np, np, f64::NAN);
    let robust = d.clusters.as_ref().and_then(|b| sandwich(hs, b, np));
    if let Some(c) = &cov {
        let c = robust.as_ref().unwrap_or(c);
        for i in 0..np {
            let classical = cov.as_ref().map_or(0.0, |cc| (sigma2 * cc[(i, i)]).sqrt());
            stderr[i] = c[(i, i)].sqrt().max(classical) * problem.scale[i];
        }
        for i in 0..np {
            for j in 0..np {
                correlation[(i, j)] = c[(i, j)] / (c[(i, i)] * c[(j, j)]).sqrt();
            }
        }
    }
    if !undetermined.is_empty() {
        last_status = FitStatus::NotIdentifiable {
            parameters: undetermined.iter().map(|&j| free[j].name().to_string()).collect(),
            reason: "the output-error Hessian is singular in these parameters: the logs do not excite them".into(),
        };
    }
    // Residual RMS and the short-horizon prediction, segment by segment.
    let mut predictions: Vec<Vec<(f64, f64)>> = logs.iter().map(|l| Vec::with_capacity(l.t.len())).collect();
    let (mut s0, mut s1, mut m0, mut m1) = (0.0, 0.0, 0usize, 0usize);
    let mut initial_states = vec![[0.0; N_STATES]; logs.len()];
    for s in &segments {
        let xs = problem.segment_states(s, &u);
        if s.start == 0 {
            initial_states[s.log] = xs[0];
        }
        let l = &logs[s.log];
        for (j, x) in xs.iter().enumerate() {
            let k = s.start + j;
            predictions[s.log].push((x[THETA0], x[THETA1]));
            s1 += (x[THETA1] - l.theta1[k]).powi(2);
            m1 += 1;
            if !s.locked {
                s0 += (x[THETA0] - l.theta0[k]).powi(2);
                m0 += 1;
            }
        }
    }
    let rms = ((s0 / m0.max(1) as f64).sqrt(), (s1 / m1.max(1) as f64).sqrt());
    Ok(OutputErrorFit {
        cost: d.cost,
        residuals: d.residuals,
        unknowns: n,
        noise: NoiseEstimate {
            process_torque_std: 0.0,
            theta0: if m0 == 0 { f64::NAN } else { rms.0 },
            theta1: rms.1,
        },
        parameters: params,
        free,
        stderr,
        correlation,
        status: last_status,
        iterations,
        rms,
        horizon: last.unwrap_or(0.0),
        initial_states,
        predictions,
    })
}

/// How one horizon's argmin run ended, as a fit status: the iteration limit, or
/// converged (the Gauss–Newton test met, or the trust region collapsed at a minimum).
///
/// # Errors
/// [`IdentError::Solver`] when the run ended on a non-finite cost (`best_cost`
/// NaN or ∞: the simulation diverged from every point tried), which is a failure, not convergence.
fn run_status(status: &TerminationStatus, best_cost: f64) -> Result<FitStatus, IdentError> {
    if !best_cost.is_finite() {
        let why = match status {
            TerminationStatus::Terminated(TerminationReason::SolverExit(why)) => format!(" ({why})"),
            _ => String::new(),
        };
        return Err(IdentError::Solver {
            stage: "output error",
            // The value itself (NaN or ∞) is not printed: messages carry only finite numbers.
            message: format!(
                "the optimiser ended on a non-finite cost{why}: the simulation diverges from the starting point \
                 (check the starting parameters, --known and the log's units)"
            ),
        });
    }
    Ok(match status {
        TerminationStatus::Terminated(TerminationReason::MaxItersReached) => FitStatus::IterationLimit,
        _ => FitStatus::Converged,
    })
}

/// Cuts every log into segments of `lens[log]` samples; a short remainder joins the last segment.
fn make_segments(logs: &[RigLog], lens: &[usize], np: usize) -> Result<Vec<Segment>, IdentError> {
    let mut out = Vec::new();
    let mut offset = np;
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
        while start < n - 1 {
            let mut this = len.min(n - start);
            if n - (start + this) < len / 2 {
                this = n - start;
            }
            let s = Segment { log: i, start, len: this, locked: l.arm_locked, offset };
            offset += s.nx();
            out.push(s);
            start += this;
        }
    }
    Ok(out)
}

/// State at the start of `s` from the previous horizon's fitted segments.
fn state_at(problem: &Shooting, old: &[Segment], u: &DVector<f64>, s: &Segment) -> State {
    for o in old.iter().filter(|o| o.log == s.log) {
        if o.start == s.start {
            return problem.initial_state(o, u);
        }
        if s.start > o.start && s.start < o.start + o.len {
            return problem.segment_states(o, u)[s.start - o.start];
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

/// The parameter block of the cluster-robust covariance H⁻¹ B H⁻¹ (White 1980;
/// Liang & Zeger 1986), B = Σ_s g_s g_sᵀ over segments; all in the scaled unknowns.
fn sandwich(hs: &DMatrix<f64>, b: &DMatrix<f64>, np: usize) -> Option<DMatrix<f64>> {
    let hinv = hs.clone().cholesky()?.inverse();
    let c = &hinv * b * &hinv;
    Some(c.view((0, 0), (np, np)).into_owned())
}

/// The parameter block of H⁻¹ (states eliminated), and the parameters that the
/// Hessian does not determine (components of its near-null directions).
fn parameter_covariance(h: &DMatrix<f64>, np: usize) -> (Option<DMatrix<f64>>, Vec<usize>) {
    let n = h.nrows();
    // Schur complement S = Hpp − Hpx Hxx⁻¹ Hxp: the information on the parameters.
    let hpp = h.view((0, 0), (np, np)).into_owned();
    let s = if n > np {
        let hpx = h.view((0, np), (np, n - np)).into_owned();
        let hxx = h.view((np, np), (n - np, n - np)).into_owned();
        match hxx.cholesky() {
            Some(ch) => hpp - &hpx * ch.solve(&hpx.transpose()),
            None => return (None, (0..np).collect()),
        }
    } else {
        hpp
    };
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
    (s.cholesky().map(|c| c.inverse()), undetermined)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_ending_on_a_non_finite_cost_is_an_error_not_converged() {
        let exit = TerminationStatus::Terminated(TerminationReason::SolverExit("the cost is not finite".into()));
        for cost in [f64::NAN, f64::INFINITY] {
            let e = run_status(&exit, cost).unwrap_err();
            assert!(matches!(e, IdentError::Solver { stage: "output error", .. }), "{e:?}");
            assert!(e.to_string().contains("non-finite cost"), "{e}");
            assert!(!e.to_string().contains("inf ") && !e.to_string().contains("NaN"), "{e}");
        }
        // Even a run that reached its iteration limit is a failure when its cost is not finite.
        let limit = TerminationStatus::Terminated(TerminationReason::MaxItersReached);
        assert!(run_status(&limit, f64::NAN).is_err());
        assert_eq!(run_status(&limit, 1.0).unwrap(), FitStatus::IterationLimit);
        let converged = TerminationStatus::Terminated(TerminationReason::SolverConverged);
        assert_eq!(run_status(&converged, 1.0).unwrap(), FitStatus::Converged);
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
        assert!(e.to_string().contains("non-finite"), "{e}");
    }
}
