//! The Levenberg–Marquardt iteration of one shooting horizon ([`Marquardt`]): the unknowns are the
//! free parameters and the segment states, each step is the structured solve of
//! [`structured`], the defects are weighted by the covariance the disturbance torque and
//! the state noise give them, and the disturbance level is estimated by maximising the Laplace
//! approximation of its likelihood ([`ProcessNoise::Auto`]).

use super::settings::{OutputErrorSettings, ProcessNoise, TORQUE_STD_MAX};
use super::shooting::{SegmentLin, Shooting};
use super::structured::{self, SegmentModel};
use crate::{FitStatus, IdentError};
use argmin::core::{CostFunction, Executor, State as _};
use argmin::solver::brent::BrentOpt;
use furuta_model::{N_STATES, State};
use nalgebra::{DMatrix, DVector};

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
pub(super) const TORQUE_STD_RANGE: (f64, f64) = (1e-7, TORQUE_STD_MAX);

/// How one horizon's solve ended.
pub(super) struct Outcome {
    pub(super) status: FitStatus,
    pub(super) iterations: u64,
}

/// The Levenberg–Marquardt iteration of one horizon over the free parameters and the
/// segment states, with the structured step of [`structured`].
pub(super) struct Marquardt<'a, 'b> {
    pub(super) problem: &'b Shooting<'a>,
    settings: &'b OutputErrorSettings,
    /// Free parameter values [their units].
    pub(super) pv: Vec<f64>,
    /// Initial state of every segment.
    pub(super) xs: Vec<State>,
    /// Scale of the parameter unknowns [their units]: 1/√(Gauss–Newton diagonal) at the start.
    pub(super) scale: Vec<f64>,
    /// Disturbance torque standard deviation [N·m]; NaN until estimated (Auto).
    pub(super) sigma_tau: f64,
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
    pub(super) merit: f64,
    /// Number of residuals of the merit.
    pub(super) residuals: usize,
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
    pub(super) fn new(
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
    pub(super) fn conclude(&mut self) {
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

    pub(super) fn step(&self, lambda: f64, want_step: bool) -> Option<structured::Step> {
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
    pub(super) fn run(&mut self) -> Result<Outcome, IdentError> {
        let mut lambda = 1e-3;
        let mut iterations = 0;
        let auto = self.settings.process_noise == ProcessNoise::Auto;
        let mut settled = false;
        // The accepted step's largest parameter change in units of 1/√H_ii, H the measurements'
        // Gauss–Newton matrix in the scaled parameters (the merit is ½ χ², so H is their Fisher
        // information): the parameter's standard error with the others and the states held, for
        // correlated parameters well below the marginal one the report gives. And how many
        // accepted steps in a row stayed below STALL_SIGMAS.
        let mut step_sigmas = f64::INFINITY;
        let mut small_steps = 0;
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
                        step_sigmas =
                            (0..step.dp.len()).map(|i| step.dp[i].abs() * self.p_damping[i].sqrt()).fold(0.0, f64::max);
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
            // The defect covariances follow the linearisation, so the merit an accepted step
            // lowered is re-weighed at the new point: near the minimum the iterates can circle
            // at a few hundredths of a standard error without the predicted decrease reaching
            // rtol. Steps that move no parameter by STALL_SIGMAS of its standard error,
            // STALL_STEPS times in a row once the noise level is settled, are that minimum.
            small_steps =
                if !tightened && (!auto || settled) && step_sigmas < STALL_SIGMAS { small_steps + 1 } else { 0 };
            if !tightened && (predicted <= self.settings.rtol * self.merit.max(1.0) || small_steps >= STALL_STEPS) {
                return Ok(Outcome { status: FitStatus::Converged, iterations });
            }
        }
    }
}

/// The largest parameter step, in standard errors given the other parameters, that still
/// counts as standing at the minimum (see [`Marquardt::run`]).
const STALL_SIGMAS: f64 = 0.05;

/// Accepted steps in a row below [`STALL_SIGMAS`] that end the iteration as converged.
const STALL_STEPS: usize = 5;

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
