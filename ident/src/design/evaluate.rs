//! The evaluator of a design: a candidate signal's noise-free response, its scaling to the
//! largest amplitude within the limits, its Cramér–Rao bound and criterion ([`Evaluator`]), and
//! a signal's [`Prediction`].

use super::limits::{HELD_SPEED, LIMIT_MARGIN, Reached};
use super::settings::{Criterion, DesignSettings};
use crate::IdentError;
use crate::crb::{CramerRao, DriveBound, bound_with_drive};
use crate::synth::Truth;
use core::f64::consts::PI;
use furuta_model::{Excitation, Tolerances, simulate_with_drive};

/// Weight of the held-arm limit's penalty in the criterion [1 per unit of relative excess]:
/// a candidate held at 10 % more samples than `max_held` scores as if its targets' covariance
/// volume were e^1 larger, so the optimiser leaves a start that breaks the limit.
const HELD_PENALTY: f64 = 10.0;

/// Integrator tolerance of the responses a design simulates (relative and absolute).
pub const RESPONSE_TOLERANCE: f64 = 1e-9;

/// A scale within this factor of the largest that keeps the limits is taken [1].
const SCALE_ROOM: f64 = 1.05;

/// Most simulations spent on scaling one candidate to the limits [1].
const SCALE_STEPS: usize = 6;

/// One signal's predicted accuracy at the design point.
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    /// What the signal is, in words.
    pub name: String,
    /// The signal.
    pub excitation: Excitation,
    /// The extremes of its noise-free response.
    pub reached: Reached,
    /// The Cramér–Rao bound of the free parameters ([`DesignSettings::free`] order) [their
    /// units], or why the log does not determine them.
    pub std: Result<Vec<f64>, String>,
    /// The criterion's value (lower is better), when the bound exists.
    pub criterion: Option<f64>,
}

/// A candidate evaluated: its samples, response, bound and criterion.
pub(super) struct Candidate {
    pub(super) u: Vec<f64>,
    pub(super) reached: Reached,
    pub(super) bound: Result<CramerRao, IdentError>,
    pub(super) criterion: f64,
    /// The criterion with the held-arm limit's penalty: what the optimiser minimises.
    pub(super) score: f64,
}

/// The design's machinery bound to its settings.
pub(super) struct Evaluator<'a> {
    pub(super) s: &'a DesignSettings,
    /// The drive of the bound ([`DesignSettings::drive_bound`]).
    pub(super) drive: DriveBound,
    pub(super) simulations: core::cell::Cell<usize>,
    pub(super) times: Vec<f64>,
    pub(super) targets: Vec<usize>,
}

impl Evaluator<'_> {
    pub(super) fn table(&self, u: &[f64]) -> Result<Excitation, IdentError> {
        Excitation::from_table(self.times.clone(), u.to_vec())
            .map_err(|e| IdentError::InvalidOption { name: "signal".into(), message: e.to_string() })
    }

    /// The noise-free response of the design point to `excitation`, from rest hanging, on the
    /// log's sample grid (integrated at tolerance [`RESPONSE_TOLERANCE`]).
    pub(super) fn respond(&self, excitation: &Excitation) -> Result<(Reached, Truth), IdentError> {
        self.simulations.set(self.simulations.get() + 1);
        let n = self.times.len();
        let h = 1.0 / self.s.sample_rate;
        let tol = Tolerances::uniform(RESPONSE_TOLERANCE)?;
        let p = &self.s.point.parameters;
        let tr =
            simulate_with_drive(p, &self.s.point.drive, [0.0, 0.0, PI, 0.0], excitation, (n - 1) as f64 * h, h, tol)?;
        if tr.x.len() != n {
            return Err(IdentError::Solver {
                stage: "design",
                message: format!("the response has {} samples, the log {n}", tr.x.len()),
            });
        }
        let tau = tr.tau[..n - 1].to_vec();
        let held_speed = HELD_SPEED * self.s.point.parameters.eps;
        Ok((Reached::of(&tr.x, &tau, held_speed), Truth { x: tr.x, tau }))
    }

    /// The bound and criterion of a response to `excitation`.
    fn predict(&self, excitation: &Excitation, truth: &Truth) -> (Result<CramerRao, IdentError>, f64) {
        let settings = self.s.synth(excitation.clone(), 1);
        let bound = bound_with_drive(&[(&settings, truth)], &self.s.free, &self.drive);
        let c = bound.as_ref().map_or(f64::INFINITY, |b| self.criterion(b));
        (bound, c)
    }

    /// The criterion of a bound (lower is better; +∞ where it cannot be evaluated).
    fn criterion(&self, b: &CramerRao) -> f64 {
        let p = &self.s.point.parameters;
        let scale = |i: usize| {
            let v = p[self.s.free[i]].abs();
            if v > 0.0 { v } else { 1.0 }
        };
        let t = &self.targets;
        let value = match self.s.criterion {
            Criterion::A => t.iter().map(|&i| b.covariance[(i, i)] / scale(i).powi(2)).sum(),
            Criterion::D => {
                let block = nalgebra::DMatrix::from_fn(t.len(), t.len(), |a, c| {
                    b.covariance[(t[a], t[c])] / (scale(t[a]) * scale(t[c]))
                });
                match block.cholesky() {
                    Some(ch) => 2.0 * ch.l().diagonal().iter().map(|d| d.ln()).sum::<f64>(),
                    None => f64::INFINITY,
                }
            }
        };
        if value.is_finite() { value } else { f64::INFINITY }
    }

    /// The unit shape `shape` scaled to the largest amplitude within the limits (first tried
    /// at `guess` [N·m RMS], at most the peak input allowed), and its bound.
    pub(super) fn fit_to_limits(&self, shape: &[f64], guess: f64) -> Result<Option<(f64, Candidate)>, IdentError> {
        let Some((s, reached, truth)) = self.scale_to_limits(shape, guess)? else { return Ok(None) };
        let u: Vec<f64> = shape.iter().map(|v| v * s).collect();
        let (bound, criterion) = self.predict(&self.table(&u)?, &truth);
        let score = criterion + self.held_penalty(&reached);
        Ok(Some((s, Candidate { u, reached, bound, criterion, score })))
    }

    /// The largest scale of the unit shape `shape` found to keep the limits (first tried at
    /// `guess` [N·m RMS], at most the peak input allowed), with its response; none when no
    /// scale tried keeps them.
    pub(super) fn scale_to_limits(
        &self,
        shape: &[f64],
        guess: f64,
    ) -> Result<Option<(f64, Reached, Truth)>, IdentError> {
        let peak = shape[..shape.len() - 1].iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        if peak == 0.0 {
            return Ok(None);
        }
        let s_max = self.s.limits.max_input / peak;
        let mut s = guess.min(s_max);
        let mut good: Option<(f64, Reached, Truth)> = None;
        let mut bad: Option<f64> = None;
        // The response grows about in proportion to the scale: proportional steps, then
        // bisection between the largest scale that keeps the limits and the smallest that
        // does not, to within SCALE_ROOM.
        for _ in 0..SCALE_STEPS {
            let u: Vec<f64> = shape.iter().map(|v| v * s).collect();
            let (reached, truth) = self.respond(&self.table(&u)?)?;
            let room = reached.room(&self.s.limits, LIMIT_MARGIN);
            if room >= 1.0 {
                let at_peak = s >= s_max * (1.0 - 1e-9);
                good = Some((s, reached, truth));
                if at_peak || room < SCALE_ROOM || bad.is_some_and(|b| b < s * SCALE_ROOM) {
                    break;
                }
            } else {
                bad = Some(s);
                if good.as_ref().is_some_and(|g| s < g.0 * SCALE_ROOM) {
                    break;
                }
            }
            let proportional = s * room / SCALE_ROOM.sqrt();
            s = match (good.as_ref().map(|g| g.0), bad) {
                (Some(lo), Some(hi)) => (lo * hi).sqrt(),
                _ => proportional.min(s_max),
            };
        }
        Ok(good)
    }

    /// The prediction of `excitation`, whose response is `reached` and `truth`.
    pub(super) fn prediction(
        &self,
        name: String,
        excitation: Excitation,
        reached: Reached,
        truth: &Truth,
    ) -> Prediction {
        let (bound, c) = self.predict(&excitation, truth);
        Prediction { name, excitation, reached, std: std_of(&bound), criterion: bound.is_ok().then_some(c) }
    }

    /// The held-arm limit's penalty of a response [criterion units]: 0 within the limit.
    fn held_penalty(&self, r: &Reached) -> f64 {
        match self.s.max_held {
            Some(m) if r.held > m => HELD_PENALTY * (r.held - m) / m.max(1e-3),
            _ => 0.0,
        }
    }
}

/// The bound's standard errors [their units], or why it does not exist.
pub(super) fn std_of(b: &Result<CramerRao, IdentError>) -> Result<Vec<f64>, String> {
    b.as_ref().map(|b| b.std.clone()).map_err(|e| e.to_string())
}
