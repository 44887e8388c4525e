//! The output-error fit ([`fit`]): the logs' encoder cells centred and weighted, then for each
//! shooting horizon, shortest first, the logs cut into segments, their states started from the
//! previous horizon's (or from the measured angles), and one Levenberg–Marquardt solve.

use super::initial;
use super::marquardt::Marquardt;
use super::settings::{DEFAULT_CURRENT_SIGMA, DEFAULT_HORIZON, MIN_SEGMENT_SAMPLES, OutputErrorSettings, ProcessNoise};
use super::shooting::{FreeParameters, LogWeights, MAX_FREE, Point, Segment, Shooting};
use super::summary::{OutputErrorFit, summarise};
use crate::{IdentError, ParameterMask, RigLog};
use furuta_model::state::{OMEGA0, OMEGA1, THETA0, THETA1};
use furuta_model::{N_STATES, Parameters, State};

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
        let parameters =
            FreeParameters { base: *init, free: free.clone(), drive: settings.drive, drive_free: drive_free.clone() };
        let problem = Shooting::new(logs, weights.clone(), parameters, segments.clone(), threads)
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
