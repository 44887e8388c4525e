//! The multiple-shooting least-squares problem: residuals, gradient and
//! Gauss–Newton Hessian of simulated against measured angles.
//!
//! Unknowns: the free model parameters (shared by all logs), then one initial
//! state per segment (θ0, θ̇0, θ1, θ̇1, or (θ1, θ̇1) for an arm-locked log).
//! Each segment is simulated from its own initial state with RK4 at the log's
//! sample period (or a fraction of it), the torque held over each sample, and
//! compared with the measured angles at every sample, weighted by 1/σ.

use crate::RigLog;
use furuta_model::Dual;
use furuta_model::state::{OMEGA1, THETA0, THETA1};
use furuta_model::{
    N_PARAMETERS, N_STATES, ParameterId, Parameters, Real, State, arm_locked_derivative, rk4_step, state_derivative,
};
use nalgebra::{DMatrix, DVector};
use std::sync::Mutex;

/// Directions carried by the dual numbers: up to every model parameter and every initial state.
pub(crate) const DIRS: usize = N_PARAMETERS + N_STATES;

/// The initial-state unknowns of an arm-locked segment: the pendulum's angle and rate (the arm
/// stays at its logged angle, at rest).
const LOCKED_STATES: [usize; 2] = [THETA1, OMEGA1];
type D = Dual<DIRS>;

/// One shooting segment: samples `start .. start + len` of log `log`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Segment {
    /// Index of the log.
    pub log: usize,
    /// First sample.
    pub start: usize,
    /// Number of samples (≥ 2).
    pub len: usize,
    /// Arm-locked dynamics (only θ1, θ̇1 are unknown and only θ1 is compared).
    pub locked: bool,
    /// Offset of this segment's initial state in the unknown vector.
    pub offset: usize,
}

impl Segment {
    /// Number of initial-state unknowns: the whole state, or the pendulum's two when arm-locked.
    pub fn nx(&self) -> usize {
        if self.locked { LOCKED_STATES.len() } else { N_STATES }
    }

    /// The state component of each initial-state unknown, in unknown order.
    pub fn state_indices(&self) -> &'static [usize] {
        const ALL: [usize; N_STATES] = {
            let mut a = [0; N_STATES];
            let mut i = 0;
            while i < N_STATES {
                a[i] = i;
                i += 1;
            }
            a
        };
        if self.locked { &LOCKED_STATES } else { &ALL }
    }
}

/// Per-log constants of the problem.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LogWeights {
    /// Residual scale of θ0 [rad].
    pub sigma0: f64,
    /// Residual scale of θ1 [rad].
    pub sigma1: f64,
    /// RK4 steps per sample.
    pub substeps: usize,
}

/// Everything cached from one evaluation with derivatives.
#[derive(Debug, Clone)]
pub(crate) struct Derivatives {
    /// ½‖r‖².
    pub cost: f64,
    /// Jᵀr.
    pub gradient: DVector<f64>,
    /// JᵀJ.
    pub hessian: DMatrix<f64>,
    /// Number of residuals.
    pub residuals: usize,
    /// Σ over segments of g_s g_sᵀ, g_s the segment's own Jᵀr: the "meat" of the
    /// cluster-robust (sandwich) covariance H⁻¹ B H⁻¹. Only assembled when asked
    /// for (once, for the uncertainty), not on every iteration.
    pub clusters: Option<DMatrix<f64>>,
}

/// The problem as argmin sees it: unknowns scaled so the Jacobian's columns have unit norm.
pub(crate) struct Shooting<'a> {
    pub logs: &'a [RigLog],
    pub weights: Vec<LogWeights>,
    /// The parameters not fitted, and the starting point of the fitted ones.
    pub base: Parameters,
    /// The free parameters, in unknown order.
    pub free: Vec<ParameterId>,
    pub segments: Vec<Segment>,
    /// Unscaled unknown = scaled unknown ⊙ scale.
    pub scale: DVector<f64>,
    cache: Mutex<Option<(DVector<f64>, Derivatives)>>,
    threads: usize,
}

impl<'a> Shooting<'a> {
    pub fn new(
        logs: &'a [RigLog],
        weights: Vec<LogWeights>,
        base: Parameters,
        free: Vec<ParameterId>,
        segments: Vec<Segment>,
        threads: usize,
    ) -> Self {
        let n = free.len() + segments.iter().map(Segment::nx).sum::<usize>();
        Self {
            logs,
            weights,
            base,
            free,
            segments,
            scale: DVector::from_element(n, 1.0),
            cache: Mutex::new(None),
            threads: threads.max(1),
        }
    }

    /// Number of unknowns.
    pub fn len(&self) -> usize {
        self.scale.len()
    }

    /// The model parameters for the unscaled unknowns `u`.
    pub fn parameters(&self, u: &DVector<f64>) -> Parameters {
        let mut p = self.base;
        for (j, &id) in self.free.iter().enumerate() {
            p[id] = u[j];
        }
        p
    }

    /// Initial state of segment `s` for the unscaled unknowns `u`.
    pub fn initial_state(&self, s: &Segment, u: &DVector<f64>) -> State {
        let mut x = [0.0; N_STATES];
        if s.locked {
            x[THETA0] = self.logs[s.log].theta0[s.start];
        }
        for (j, &i) in s.state_indices().iter().enumerate() {
            x[i] = u[s.offset + j];
        }
        x
    }

    /// Simulates segment `s`, calling `visit(k, &x)` with the state at every sample k.
    fn run_segment<T: Real>(
        &self,
        s: &Segment,
        p: &Parameters<T>,
        x0: State<T>,
        mut visit: impl FnMut(usize, &State<T>),
    ) {
        let log = &self.logs[s.log];
        let w = self.weights[s.log];
        let h = log.dt / w.substeps as f64;
        let mut x = x0;
        for j in 0..s.len {
            let k = s.start + j;
            visit(k, &x);
            if j + 1 == s.len {
                break;
            }
            if s.locked {
                for _ in 0..w.substeps {
                    x = rk4_step(|x| arm_locked_derivative(p, x), &x, h);
                }
            } else {
                let tau = T::cst(log.tau[k]);
                for _ in 0..w.substeps {
                    x = rk4_step(|x| state_derivative(p, x, tau), &x, h);
                }
            }
        }
    }

    /// ½ Σ r² of one segment, in f64.
    fn segment_cost(&self, s: &Segment, p: &Parameters, u: &DVector<f64>) -> f64 {
        let log = &self.logs[s.log];
        let w = self.weights[s.log];
        let mut sum = 0.0;
        self.run_segment(s, p, self.initial_state(s, u), |k, x| {
            let r1 = (x[THETA1] - log.theta1[k]) / w.sigma1;
            sum += r1 * r1;
            if !s.locked {
                let r0 = (x[THETA0] - log.theta0[k]) / w.sigma0;
                sum += r0 * r0;
            }
        });
        0.5 * sum
    }

    /// The simulated states of segment `s` at its samples, in f64.
    pub fn segment_states(&self, s: &Segment, u: &DVector<f64>) -> Vec<State> {
        let p = self.parameters(u);
        let mut out = Vec::with_capacity(s.len);
        self.run_segment(s, &p, self.initial_state(s, u), |_, x| out.push(*x));
        out
    }

    /// Local gradient and Gauss–Newton Hessian of one segment over its DIRS directions:
    /// the free parameters first, then the segment's initial state.
    fn segment_derivatives(&self, s: &Segment, u: &DVector<f64>) -> (f64, [f64; DIRS], [[f64; DIRS]; DIRS], usize) {
        let np = self.free.len();
        let pf = self.parameters(u);
        let mut p: Parameters<D> = pf.map(D::constant);
        for (j, &id) in self.free.iter().enumerate() {
            p[id] = D::variable(pf[id], j);
        }
        let x0f = self.initial_state(s, u);
        let mut x0 = x0f.map(D::constant);
        for (j, &i) in s.state_indices().iter().enumerate() {
            x0[i] = D::variable(x0f[i], np + j);
        }
        let n = np + s.nx();
        let log = &self.logs[s.log];
        let w = self.weights[s.log];
        let mut cost = 0.0;
        let mut g = [0.0; DIRS];
        let mut h = [[0.0; DIRS]; DIRS];
        let mut m = 0;
        let mut add = |r: f64, e: &[f64; DIRS]| {
            cost += 0.5 * r * r;
            for a in 0..n {
                g[a] += e[a] * r;
                for b in 0..=a {
                    h[a][b] += e[a] * e[b];
                }
            }
        };
        self.run_segment(s, &p, x0, |k, x| {
            let inv1 = 1.0 / w.sigma1;
            add((x[THETA1].re - log.theta1[k]) * inv1, &x[THETA1].du.map(|d| d * inv1));
            m += 1;
            if !s.locked {
                let inv0 = 1.0 / w.sigma0;
                add((x[THETA0].re - log.theta0[k]) * inv0, &x[THETA0].du.map(|d| d * inv0));
                m += 1;
            }
        });
        for a in 0..n {
            for b in 0..a {
                h[b][a] = h[a][b];
            }
        }
        (cost, g, h, m)
    }

    /// Runs `f` over the segments on `threads` threads and collects the results in order.
    fn map_segments<R: Send>(&self, f: impl Fn(&Segment) -> R + Sync) -> Vec<R> {
        let n = self.segments.len();
        let threads = self.threads.min(n).max(1);
        if threads == 1 {
            return self.segments.iter().map(f).collect();
        }
        let chunk = n.div_ceil(threads);
        std::thread::scope(|scope| {
            let handles: Vec<_> = self
                .segments
                .chunks(chunk)
                .map(|c| {
                    let f = &f;
                    scope.spawn(move || c.iter().map(f).collect::<Vec<R>>())
                })
                .collect();
            handles.into_iter().flat_map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e))).collect()
        })
    }

    /// ½‖r‖² at the unscaled unknowns `u`; +∞ where the simulation is not finite.
    pub fn cost_unscaled(&self, u: &DVector<f64>) -> f64 {
        let p = self.parameters(u);
        let c: f64 = self.map_segments(|s| self.segment_cost(s, &p, u)).into_iter().sum();
        if c.is_finite() { c } else { f64::INFINITY }
    }

    /// Cost, gradient and Hessian at the unscaled unknowns `u` (in the unscaled
    /// unknowns), with the cluster outer products when `clusters` is set.
    pub fn derivatives_unscaled(&self, u: &DVector<f64>, clusters: bool) -> Derivatives {
        let np = self.free.len();
        let n = self.len();
        let parts = self.map_segments(|s| self.segment_derivatives(s, u));
        let mut gradient = DVector::zeros(n);
        let mut hessian = DMatrix::zeros(n, n);
        let mut outer = clusters.then(|| DMatrix::zeros(n, n));
        let mut cost = 0.0;
        let mut residuals = 0;
        for (s, (c, g, h, m)) in self.segments.iter().zip(parts) {
            cost += c;
            residuals += m;
            // local index → global index
            let global = |a: usize| if a < np { a } else { s.offset + a - np };
            let nl = np + s.nx();
            for a in 0..nl {
                gradient[global(a)] += g[a];
                for b in 0..nl {
                    hessian[(global(a), global(b))] += h[a][b];
                }
                if let Some(o) = outer.as_mut() {
                    for b in 0..nl {
                        o[(global(a), global(b))] += g[a] * g[b];
                    }
                }
            }
        }
        if !cost.is_finite() {
            cost = f64::INFINITY;
        }
        Derivatives { cost, gradient, hessian, residuals, clusters: outer }
    }

    /// Sets the scaling so that the Jacobian columns at `u` have unit norm.
    pub fn rescale(&mut self, u: &DVector<f64>) {
        let d = self.derivatives_unscaled(u, false);
        for i in 0..self.len() {
            let c = d.hessian[(i, i)].sqrt();
            self.scale[i] = if c.is_finite() && c > 0.0 { 1.0 / c } else { 1.0 };
        }
        self.clear_cache();
    }

    pub fn clear_cache(&self) {
        if let Ok(mut c) = self.cache.lock() {
            *c = None;
        }
    }

    pub fn unscale(&self, z: &DVector<f64>) -> DVector<f64> {
        z.component_mul(&self.scale)
    }

    pub fn to_scaled(&self, u: &DVector<f64>) -> DVector<f64> {
        u.component_div(&self.scale)
    }

    /// The same derivatives in the scaled unknowns (z = u / scale): J·diag(scale).
    pub fn scale_derivatives(&self, d: &mut Derivatives) {
        d.gradient.component_mul_assign(&self.scale);
        self.scale_matrix(&mut d.hessian);
        if let Some(c) = d.clusters.as_mut() {
            self.scale_matrix(c);
        }
    }

    /// diag(scale) · m · diag(scale).
    fn scale_matrix(&self, m: &mut DMatrix<f64>) {
        for j in 0..self.len() {
            for i in 0..self.len() {
                m[(i, j)] *= self.scale[i] * self.scale[j];
            }
        }
    }

    /// Applies `f` to the derivatives at the scaled unknowns `z`, computing them
    /// only when `z` is not the point cached last (argmin asks for the gradient and
    /// then the Hessian at the same point).
    fn with_scaled<R>(&self, z: &DVector<f64>, f: impl FnOnce(&Derivatives) -> R) -> R {
        if let Ok(c) = self.cache.lock() {
            if let Some((zc, d)) = c.as_ref() {
                if zc == z {
                    return f(d);
                }
            }
        }
        let mut d = self.derivatives_unscaled(&self.unscale(z), false);
        self.scale_derivatives(&mut d);
        let out = f(&d);
        if let Ok(mut c) = self.cache.lock() {
            *c = Some((z.clone(), d));
        }
        out
    }

    /// The cost at `z` if it is the cached point.
    fn cached_cost(&self, z: &DVector<f64>) -> Option<f64> {
        let c = self.cache.lock().ok()?;
        c.as_ref().filter(|(zc, _)| zc == z).map(|(_, d)| d.cost)
    }
}

impl argmin::core::CostFunction for Shooting<'_> {
    type Param = DVector<f64>;
    type Output = f64;
    fn cost(&self, z: &Self::Param) -> Result<f64, argmin::core::Error> {
        Ok(self.cached_cost(z).unwrap_or_else(|| self.cost_unscaled(&self.unscale(z))))
    }
}

impl argmin::core::Gradient for Shooting<'_> {
    type Param = DVector<f64>;
    type Gradient = DVector<f64>;
    fn gradient(&self, z: &Self::Param) -> Result<DVector<f64>, argmin::core::Error> {
        Ok(self.with_scaled(z, |d| d.gradient.clone()))
    }
}

impl argmin::core::Hessian for Shooting<'_> {
    type Param = DVector<f64>;
    type Hessian = DMatrix<f64>;
    fn hessian(&self, z: &Self::Param) -> Result<DMatrix<f64>, argmin::core::Error> {
        Ok(self.with_scaled(z, |d| d.hessian.clone()))
    }
}
