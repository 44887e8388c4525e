//! The multiple-shooting segments: simulation of one segment from its initial
//! state, its measurement residuals, and its linearisation.
//!
//! Unknowns: the free model parameters (shared by all logs), the free drive parameters,
//! each log's pendulum zero offset c1 [rad] (θ1 as logged = θ1 + c1, where estimated), then
//! one initial state per segment (θ0, θ̇0, θ1, θ̇1, or (θ1, θ̇1) for an arm-locked log).
//!
//! The offset is a measurement offset: the dynamics see the physical angle θ1, whose gravity
//! torque m1·g·l1·sin θ1 vanishes at the hanging rest, and the log holds θ1 + c1. An
//! incremental encoder counts from wherever it was powered up or zeroed, so its count edges sit
//! at an unknown phase to the rest and a zero set by hand is off by a fraction of a degree; Δ1/2
//! of hanging-angle error is a gravity torque of the order of the pendulum's Coulomb friction.
//! The arm needs no offset: θ0 enters neither the mass matrix nor any torque, so a constant
//! added to it is absorbed by the initial states.
//! Each segment is simulated from its own initial state with RK4 at the log's
//! sample period (or a fraction of it), the torque held over each sample, and
//! compared with the measured angles at every sample, weighted by 1/σ (and less where
//! the sample is one of a long run of equal encoder counts, see [`RUN_SAMPLES`]). A segment
//! followed by another of the same log is also simulated one sample further, to
//! the next segment's first sample: the difference between the next segment's
//! initial state and this end state is the continuity defect.

use super::substeps::{BAND_STEP, sample_substeps};
use crate::RigLog;
use furuta_model::Dual;
use furuta_model::state::{N_JOINTS, OMEGA0, OMEGA1, THETA0, THETA1};
use furuta_model::{
    Drive, DriveKind, DriveParameterId, DriveParameters, N_PARAMETERS, N_STATES, ParameterId, Parameters, Real, State,
    arm_locked_derivative, loop_rk4_step, mass_matrix, rk4_step, state_derivative,
};

/// Directions carried by the dual numbers: as many free parameters (of the model and of the
/// drive together) as the model has parameters, and every initial state.
pub(crate) const DIRS: usize = N_PARAMETERS + N_STATES;

/// Most free parameters (model and drive together) one fit can carry in its dual numbers.
pub(crate) const MAX_FREE: usize = N_PARAMETERS;

/// The initial-state unknowns of an arm-locked segment: the pendulum's angle and rate (the arm
/// stays at its logged angle, at rest).
const LOCKED_STATES: [usize; 2] = [THETA1, OMEGA1];
/// Every state component, in state order.
const ALL_STATES: [usize; N_STATES] = {
    let mut a = [0; N_STATES];
    let mut i = 0;
    while i < N_STATES {
        a[i] = i;
        i += 1;
    }
    a
};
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
    /// Another segment of the same log follows, starting at sample `start + len`.
    pub linked: bool,
}

impl Segment {
    /// Number of initial-state unknowns: the whole state, or the pendulum's two when arm-locked.
    pub fn nx(&self) -> usize {
        self.state_indices().len()
    }

    /// The state component of each initial-state unknown, in unknown order.
    pub fn state_indices(&self) -> &'static [usize] {
        if self.locked { &LOCKED_STATES } else { &ALL_STATES }
    }
}

/// Per-log constants of the problem.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LogWeights {
    /// Residual scale of θ0 [rad].
    pub sigma0: f64,
    /// Residual scale of θ1 [rad].
    pub sigma1: f64,
    /// Residual scale of the logged motor current [A] (used where a log has one).
    pub sigma_current: f64,
    /// RK4 steps per sample.
    pub substeps: usize,
}

/// One segment linearised at its initial state and the parameters: the local
/// Gauss–Newton model of its measurement residuals over the free parameters and
/// its initial state, and the end state with its Jacobian.
#[derive(Debug, Clone)]
pub(crate) struct SegmentLin {
    /// ½ Σ r² of the segment's measurements [1].
    pub cost: f64,
    /// Jᵀr over the local directions (free parameters, then the initial-state unknowns).
    pub g: Vec<f64>,
    /// JᵀJ over the local directions, row-major, `n × n` with n = np + nx.
    pub h: Vec<f64>,
    /// Number of measurement residuals.
    pub residuals: usize,
    /// For a linked segment: the end state's unknown components (those of the next
    /// segment), their Jacobian rows over the local directions, and the covariance per
    /// (N·m)² of disturbance torque that the segment's samples add to them.
    pub end: Option<SegmentEnd>,
}

/// The end of a linked segment.
#[derive(Debug, Clone)]
pub(crate) struct SegmentEnd {
    /// The end state's components that are the next segment's unknowns.
    pub value: Vec<f64>,
    /// ∂value/∂(local directions), row-major, `nx × n`.
    pub jacobian: Vec<f64>,
    /// Covariance of `value` per unit variance [(N·m)²] of a white disturbance torque on the
    /// arm, held over each sample: Σ_k Φ(end, k+1) G_k G_kᵀ Φ(end, k+1)ᵀ (linearised), `nx × nx`.
    pub torque_covariance: Vec<f64>,
}

/// The logs, their weights and the free parameters: what every segment needs.
pub(crate) struct Shooting<'a> {
    pub logs: &'a [RigLog],
    pub weights: Vec<LogWeights>,
    /// The parameters not fitted, and the starting point of the fitted ones.
    pub base: Parameters,
    /// The free parameters, in unknown order.
    pub free: Vec<ParameterId>,
    /// The drive parameters not fitted, and the starting point of the fitted ones.
    pub drive: DriveParameters,
    /// The free drive parameters, in unknown order after `free`.
    pub drive_free: Vec<DriveParameterId>,
    pub segments: Vec<Segment>,
    threads: usize,
    /// Per log, the index of its θ1 offset among the offset unknowns (after the free model
    /// and drive parameters), or `None` where the offset is not estimated (held at 0).
    pub offset_of: Vec<Option<usize>>,
    /// Number of θ1 offset unknowns [1].
    pub n_offsets: usize,
    /// Per log, the factor of each sample's θ0 and θ1 residual: 1/√(m/[`RUN_SAMPLES`]) where the
    /// sample is one of a run of m > `RUN_SAMPLES` equal encoder counts (see [`run_weights`]);
    /// empty where every factor is 1 (read through [`Shooting::run_factor`]).
    pub runs: Vec<[Vec<f64>; N_JOINTS]>,
}

/// Most samples a run of equal encoder counts weighs as [1].
///
/// Over a run the quantisation error is one error held, not a new one per sample. A short run
/// is mostly an encoder crossing its cell, whose error ramps across ±Δ/2 as the white model's
/// errors spread; a long one is an encoder at rest (the arm held by its friction, the pendulum
/// still), whose one error the white model would count hundreds of times. Measured with
/// `cargo run --release -p furuta-ident --example accuracy -- --seeds 20`: weighing every run as
/// one sample raised RMS error / Cramér–Rao bound by up to 0.1 on the five standard logs (the
/// multisine's fc1 from 1.47 to 1.56); at 30 samples they stay within 0.08 of their figures with
/// every sample counted, and a noise-free designed log of table1-friction.toml fits b1 and fc1
/// −0.21 % and +0.16 % from the truth (+1.70 % and −1.68 % counting every sample).
pub const RUN_SAMPLES: f64 = 30.0;

/// The residual factors of the samples of `angle` [rad]: 1/√(m/[`RUN_SAMPLES`]) for a sample
/// of a run of m > `RUN_SAMPLES` equal values (equal encoder counts), so that the run weighs
/// as `RUN_SAMPLES` samples, and 1 for shorter runs. Empty for an angle that is not quantised
/// (`quantised` false).
pub(crate) fn run_weights(angle: &[f64], quantised: bool) -> Vec<f64> {
    if !quantised {
        return Vec::new();
    }
    let mut w = vec![1.0; angle.len()];
    let mut start = 0;
    for k in 1..=angle.len() {
        if k == angle.len() || angle[k] != angle[start] {
            let f = 1.0 / ((k - start) as f64 / RUN_SAMPLES).max(1.0).sqrt();
            w[start..k].iter_mut().for_each(|v| *v = f);
            start = k;
        }
    }
    w
}

/// The model's and the drive's parameters at one point of the fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Point<T = f64> {
    /// The model's parameters.
    pub p: Parameters<T>,
    /// The drive's parameters (those of each log's drive act on its input).
    pub d: DriveParameters<T>,
}

/// The parameters of a shooting problem: the model's and the drive's, and which of them are
/// fitted.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct FreeParameters {
    /// The model's parameters not fitted, and the starting point of the fitted ones.
    pub base: Parameters,
    /// The free model parameters, in unknown order.
    pub free: Vec<ParameterId>,
    /// The drive parameters not fitted, and the starting point of the fitted ones.
    pub drive: DriveParameters,
    /// The free drive parameters, in unknown order after `free`.
    pub drive_free: Vec<DriveParameterId>,
}

/// One sample interval of a segment's simulation: from sample `k`, `substeps` RK4 steps of `h`
/// [s], the input held.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Interval {
    /// The sample the interval starts at.
    k: usize,
    /// The RK4 step [s].
    h: f64,
    /// Number of RK4 steps.
    substeps: usize,
}

impl<'a> Shooting<'a> {
    /// The problem of the `segments` of `logs` weighted by `weights` over the parameters
    /// `parameters`, its segments simulated on `threads` worker threads (at least one).
    pub fn new(
        logs: &'a [RigLog],
        weights: Vec<LogWeights>,
        parameters: FreeParameters,
        segments: Vec<Segment>,
        threads: usize,
    ) -> Self {
        let FreeParameters { base, free, drive, drive_free } = parameters;
        let runs = logs
            .iter()
            .map(|l| [run_weights(&l.theta0, l.resolution0.is_some()), run_weights(&l.theta1, l.resolution1.is_some())])
            .collect();
        let offset_of = vec![None; logs.len()];
        Self {
            logs,
            weights,
            base,
            free,
            drive,
            drive_free,
            segments,
            threads: threads.max(1),
            runs,
            offset_of,
            n_offsets: 0,
        }
    }

    /// The problem with every log's θ1 offset an unknown (`estimate`), or none.
    pub fn with_offsets(mut self, estimate: bool) -> Self {
        self.n_offsets = if estimate { self.logs.len() } else { 0 };
        self.offset_of = (0..self.logs.len()).map(|i| estimate.then_some(i)).collect();
        self
    }

    /// The θ1 offset [rad] of log `log` at the unknowns `pv` (0 where not estimated).
    #[inline]
    pub fn offset(&self, log: usize, pv: &[f64]) -> f64 {
        self.offset_of[log].map_or(0.0, |o| pv[self.np_dual() + o])
    }

    /// Number of free model and drive parameters: the directions the dual numbers carry.
    pub fn np_dual(&self) -> usize {
        self.free.len() + self.drive_free.len()
    }

    /// The weight [1/rad] of the residual of joint `joint` (0: θ0, 1: θ1) of log `log` at sample
    /// `k` in the merit: its run factor over its σ.
    pub fn residual_weight(&self, log: usize, joint: usize, k: usize) -> f64 {
        let w = self.weights[log];
        self.run_factor(log, joint, k) / if joint == 0 { w.sigma0 } else { w.sigma1 }
    }

    /// The factor of the residual of joint `joint` (0: θ0, 1: θ1) of log `log` at sample `k`
    /// ([`Shooting::runs`]): below 1 in a long run of equal encoder counts.
    #[inline]
    fn run_factor(&self, log: usize, joint: usize, k: usize) -> f64 {
        self.runs[log][joint].get(k).copied().unwrap_or(1.0)
    }

    /// Number of parameter unknowns: the model's free ones, the drive's, then the θ1 offsets.
    pub fn np(&self) -> usize {
        self.np_dual() + self.n_offsets
    }

    /// The model's and the drive's parameters for the free parameters' values `p` (the
    /// model's free ones first, then the drive's).
    pub fn parameters(&self, p: &[f64]) -> Point {
        let mut out = self.base;
        for (j, &id) in self.free.iter().enumerate() {
            out[id] = p[j];
        }
        let mut d = self.drive;
        for (j, &id) in self.drive_free.iter().enumerate() {
            d[id] = p[self.free.len() + j];
        }
        Point { p: out, d }
    }

    /// Simulates segment `s` from `x0`, calling `visit(k, &x)` with the state at every
    /// sample k; returns the state one sample past the segment when it is linked.
    fn run_segment<T: Real>(
        &self,
        s: &Segment,
        p: &Point<T>,
        x0: State<T>,
        mut visit: impl FnMut(usize, &State<T>, T),
    ) -> Option<State<T>> {
        let log = &self.logs[s.log];
        let w = self.weights[s.log];
        let h = log.dt / w.substeps as f64;
        let mut x = x0;
        let mut i = self.loop_current_at(s.log, p, s.start);
        for j in 0..s.len {
            let k = s.start + j;
            visit(k, &x, i);
            if j + 1 == s.len && !s.linked {
                return None;
            }
            x = self.step(s, p, &x, &mut i, Interval { k, h, substeps: w.substeps });
        }
        Some(x)
    }

    /// The current [A] of the current loop of log `log` (wc > 0) at sample `k`: the exact
    /// recursion i_{j+1} = [`Drive::loop_current`](i_j, u_j, T) from the loop at rest at the
    /// log's start; 0 for a log without a current loop.
    pub(crate) fn loop_current_at<T: Real>(&self, log: usize, p: &Point<T>, k: usize) -> T {
        let l = &self.logs[log];
        let drive = Drive { kind: l.drive, parameters: p.d };
        let mut i = T::cst(furuta_model::LOOP_INITIAL_CURRENT);
        if l.arm_locked || !drive.has_current_loop() {
            return i;
        }
        for &u in &l.tau[..k] {
            i = drive.loop_current(i, T::cst(u), l.dt);
        }
        i
    }

    /// One sample interval `interval` (from sample k: `substeps` RK4 steps of h [s], the input
    /// held), or more steps where a joint rate passes through the Coulomb band over the sample
    /// ([`band_substeps`](super::substeps::band_substeps)); a current loop's current `i` [A]
    /// (wc > 0) is carried in closed form ([`loop_rk4_step`]).
    fn step<T: Real>(&self, s: &Segment, p: &Point<T>, x: &State<T>, i: &mut T, interval: Interval) -> State<T> {
        let Interval { k, h, substeps } = interval;
        let i0 = *i;
        let end = self.step_fixed(s, p, x, i, interval);
        let dt = h * substeps as f64;
        let rate = |joint: usize| (x[joint].re(), end[joint].re());
        let fc = [p.p.fc0.re(), p.p.fc1.re()];
        let need = sample_substeps(p.p.eps.re(), fc, [rate(OMEGA0), rate(OMEGA1)], dt, substeps, BAND_STEP, s.locked);
        if need <= substeps {
            return end;
        }
        *i = i0;
        self.step_fixed(s, p, x, i, Interval { k, h: dt / need as f64, substeps: need })
    }

    /// One sample interval `interval` (from sample k in `substeps` RK4 steps of h [s]), the input
    /// held; a current loop's current `i` [A] (wc > 0) is carried in closed form
    /// ([`loop_rk4_step`]).
    fn step_fixed<T: Real>(&self, s: &Segment, p: &Point<T>, x: &State<T>, i: &mut T, interval: Interval) -> State<T> {
        let Interval { k, h, substeps } = interval;
        let mut x = *x;
        let log = &self.logs[s.log];
        let (q, u) = (&p.p, T::cst(log.tau[k]));
        if s.locked {
            for _ in 0..substeps {
                x = rk4_step(|x| arm_locked_derivative(q, x), &x, h);
            }
        } else if log.drive == DriveKind::Torque {
            // The model's own right-hand side, without the drive's dispatch in each evaluation.
            for _ in 0..substeps {
                x = rk4_step(|x| state_derivative(q, x, u), &x, h);
            }
        } else {
            let drive = Drive { kind: log.drive, parameters: p.d };
            if drive.has_current_loop() {
                for _ in 0..substeps {
                    (x, *i) = loop_rk4_step(q, &drive, &x, *i, u, h);
                }
            } else {
                for _ in 0..substeps {
                    x = rk4_step(|x| state_derivative(q, x, drive.torque(u, x[OMEGA0])), &x, h);
                }
            }
        }
        x
    }

    /// The motor current [A] the drive of log `log` gives at sample `k` in state `x` (the
    /// carried current `i` [A] of a current loop of finite bandwidth), if the log has a logged
    /// current to compare it with and its drive determines it: a voltage drive, or a current
    /// loop with wc > 0.
    #[inline]
    pub(crate) fn current<T: Real>(&self, log: usize, p: &Point<T>, x: &State<T>, i: T, k: usize) -> Option<(T, f64)> {
        let l = &self.logs[log];
        let measured = l.current.as_ref()?[k];
        let drive = Drive { kind: l.drive, parameters: p.d };
        match l.drive {
            DriveKind::Voltage => Some((drive.current(T::cst(l.tau[k]), x[OMEGA0])?, measured)),
            DriveKind::Current if drive.has_current_loop() => Some((i, measured)),
            _ => None,
        }
    }

    /// ½ Σ r² of segment `s` from `x0` and, when linked, its end state (all in f64); `c1` is
    /// the log's θ1 offset [rad].
    pub fn segment_cost(&self, s: &Segment, p: &Point, c1: f64, x0: &State) -> (f64, Option<State>) {
        let log = &self.logs[s.log];
        let w = self.weights[s.log];
        let mut sum = 0.0;
        let end = self.run_segment(s, p, *x0, |k, x, i| {
            let r1 = (x[THETA1] + c1 - log.theta1[k]) / w.sigma1 * self.run_factor(s.log, 1, k);
            sum += r1 * r1;
            if !s.locked {
                let r0 = (x[THETA0] - log.theta0[k]) / w.sigma0 * self.run_factor(s.log, 0, k);
                sum += r0 * r0;
                if let Some((i, measured)) = self.current(s.log, p, x, i, k) {
                    let ri = (i - measured) / w.sigma_current;
                    sum += ri * ri;
                }
            }
        });
        (0.5 * sum, end)
    }

    /// The simulated states of segment `s` from `x0` at its samples, in f64.
    pub fn segment_states(&self, s: &Segment, p: &Point, x0: &State) -> Vec<State> {
        let mut out = Vec::with_capacity(s.len);
        self.run_segment(s, p, *x0, |_, x, _| out.push(*x));
        out
    }

    /// The linearisation of segment `s` at the free parameters `pv` and initial state `x0`.
    ///
    /// The dual numbers carry the free model and drive parameters and the initial state; the
    /// log's θ1 offset enters the θ1 residuals alone, with the constant derivative 1/σ1, and is
    /// added to the local model here. The local directions are all parameter unknowns
    /// ([`Shooting::np`]), then the segment's initial-state unknowns.
    pub fn linearise(&self, s: &Segment, pv: &[f64], x0: &State) -> SegmentLin {
        let np = self.np_dual();
        let nx = s.nx();
        let n = np + nx;
        let c1 = self.offset(s.log, pv);
        // The offset's column: its gradient, its own Gauss–Newton entry and its products with the
        // dual directions.
        let (mut gc, mut hcc, mut hc) = (0.0, 0.0, [0.0; DIRS]);
        let point = self.parameters(pv);
        let pf = point.p;
        let mut p: Point<D> = Point { p: pf.map(D::constant), d: point.d.map(D::constant) };
        for (j, &id) in self.free.iter().enumerate() {
            p.p[id] = D::variable(pf[id], j);
        }
        for (j, &id) in self.drive_free.iter().enumerate() {
            p.d[id] = D::variable(point.d[id], self.free.len() + j);
        }
        let mut xd = x0.map(D::constant);
        for (j, &i) in s.state_indices().iter().enumerate() {
            xd[i] = D::variable(x0[i], np + j);
        }
        let log = &self.logs[s.log];
        let w = self.weights[s.log];
        let mut cost = 0.0;
        let mut g = [0.0; DIRS];
        let mut hm = [[0.0; DIRS]; DIRS];
        let mut m = 0;
        let mut add = |r: f64, e: &[f64; DIRS]| {
            cost += 0.5 * r * r;
            for a in 0..n {
                g[a] += e[a] * r;
                for b in 0..=a {
                    hm[a][b] += e[a] * e[b];
                }
            }
        };
        // Φ(k+1, 0)⁻¹ G_k over the sample intervals (full state), for the disturbance-torque
        // covariance of the end state, Σ_k w_k w_kᵀ with w_k = Φ(end, 0) Φ(k+1, 0)⁻¹ G_k.
        let mut pulled: Vec<nalgebra::Vector4<f64>> = Vec::with_capacity(if s.linked { s.len } else { 0 });
        let idx = s.state_indices();
        let h = log.dt / w.substeps as f64;
        let mut x = xd;
        let mut loop_i = self.loop_current_at(s.log, &p, s.start);
        for j in 0..s.len {
            let k = s.start + j;
            let inv1 = self.run_factor(s.log, 1, k) / w.sigma1;
            let r1 = (x[THETA1].re + c1 - log.theta1[k]) * inv1;
            let e1 = x[THETA1].du.map(|d| d * inv1);
            add(r1, &e1);
            gc += inv1 * r1;
            hcc += inv1 * inv1;
            for a in 0..n {
                hc[a] += inv1 * e1[a];
            }
            m += 1;
            if !s.locked {
                let inv0 = self.run_factor(s.log, 0, k) / w.sigma0;
                add((x[THETA0].re - log.theta0[k]) * inv0, &x[THETA0].du.map(|d| d * inv0));
                m += 1;
                if let Some((i, measured)) = self.current(s.log, &p, &x, loop_i, k) {
                    let inv = 1.0 / w.sigma_current;
                    add((i.re - measured) * inv, &i.du.map(|d| d * inv));
                    m += 1;
                }
            }
            if j + 1 == s.len && !s.linked {
                break;
            }
            let theta1 = x[THETA1].re;
            x = self.step(s, &p, &x, &mut loop_i, Interval { k, h, substeps: w.substeps });
            // G_k = ∂x_{k+1}/∂τ_k to second order in the sample period T: the accelerations of a
            // unit torque, a = M⁻¹(1, 0) (τ enters linearly), give rates T·a and angles T²/2·a.
            // The disturbance acts on the arm; on the pendulum when the arm is held (a drop
            // test), a = (0, 1/M22).
            let t = log.dt;
            let m = mass_matrix(&pf, theta1);
            let (a0, a1) = if s.locked { (0.0, 1.0 / m.m22) } else { m.solve(1.0, 0.0) };
            let mut gk = nalgebra::Vector4::zeros();
            (gk[THETA0], gk[OMEGA0], gk[THETA1], gk[OMEGA1]) = (0.5 * t * t * a0, t * a0, 0.5 * t * t * a1, t * a1);
            if let Some(inv) = transition(&x, idx, np).try_inverse() {
                pulled.push(inv * gk);
            }
        }
        for a in 0..n {
            for b in 0..a {
                hm[b][a] = hm[a][b];
            }
        }
        // From the dual directions to the local ones: the parameters, the offsets, the states.
        let offsets = self.n_offsets;
        let nl = n + offsets;
        let at = |a: usize| if a < np { a } else { a + offsets };
        let end = s.linked.then(|| {
            let value: Vec<f64> = idx.iter().map(|&i| x[i].re).collect();
            let mut jacobian = vec![0.0; nx * nl];
            for (r, &i) in idx.iter().enumerate() {
                for c in 0..n {
                    jacobian[r * nl + at(c)] = x[i].du[c];
                }
            }
            let mut torque_covariance = vec![0.0; nx * nx];
            // A sum of outer products, so positive semi-definite to round-off in every direction.
            // The congruence Φ (Σ v vᵀ) Φᵀ of the sum is not: where the segment's transition
            // contracts strongly (the arm held by its Coulomb friction, |θ̇0| < ε, contracts
            // θ̇0 by e⁻¹⁵ over 0.03 s on the example rig), its cancellations leave negative
            // eigenvalues larger than the state noise, and the defect's covariance had no
            // Cholesky factor.
            let phi = transition(&x, idx, np);
            let mut q = nalgebra::Matrix4::<f64>::zeros();
            for v in &pulled {
                let w = phi * v;
                q += w * w.transpose();
            }
            for (r, &i) in idx.iter().enumerate() {
                for (c, &j) in idx.iter().enumerate() {
                    torque_covariance[r * nx + c] = q[(i, j)];
                }
            }
            SegmentEnd { value, jacobian, torque_covariance }
        });
        let mut hv = vec![0.0; nl * nl];
        let mut gv = vec![0.0; nl];
        for a in 0..n {
            gv[at(a)] = g[a];
            for b in 0..n {
                hv[at(a) * nl + at(b)] = hm[a][b];
            }
        }
        if let Some(o) = self.offset_of[s.log] {
            let c = np + o;
            gv[c] = gc;
            hv[c * nl + c] = hcc;
            for a in 0..n {
                hv[c * nl + at(a)] = hc[a];
                hv[at(a) * nl + c] = hc[a];
            }
        }
        SegmentLin { cost, g: gv, h: hv, residuals: m, end }
    }

    /// Runs `f` over the segments (with their index) on the worker threads and collects the results in order.
    pub fn map_segments<R: Send>(&self, f: impl Fn(usize, &Segment) -> R + Sync) -> Vec<R> {
        let n = self.segments.len();
        let threads = self.threads.min(n).max(1);
        if threads == 1 {
            return self.segments.iter().enumerate().map(|(i, s)| f(i, s)).collect();
        }
        let chunk = n.div_ceil(threads);
        std::thread::scope(|scope| {
            let handles: Vec<_> = self
                .segments
                .chunks(chunk)
                .enumerate()
                .map(|(c, segs)| {
                    let f = &f;
                    scope.spawn(move || segs.iter().enumerate().map(|(i, s)| f(c * chunk + i, s)).collect::<Vec<R>>())
                })
                .collect();
            handles.into_iter().flat_map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e))).collect()
        })
    }
}

/// The state transition matrix Φ = ∂x/∂x_0 of the unknown components `idx` (state
/// directions from `np` on), the identity in the others (held at their logged values).
fn transition(x: &State<D>, idx: &[usize], np: usize) -> nalgebra::Matrix4<f64> {
    let mut phi = nalgebra::Matrix4::identity();
    for &r in idx {
        for (c, &j) in idx.iter().enumerate() {
            phi[(r, j)] = x[r].du[np + c];
        }
    }
    phi
}

#[cfg(test)]
mod tests {
    use super::run_weights;

    #[test]
    fn a_long_run_of_equal_counts_weighs_as_run_samples_samples() {
        // A run of 120 equal counts, one of 30 and single samples.
        let mut angle = vec![0.0; 120];
        angle.extend([0.1; 30]);
        angle.extend([0.2, 0.1]);
        let w = run_weights(&angle, true);
        assert_eq!(w.len(), angle.len());
        assert!(w[..120].iter().all(|&v| (v - 0.5).abs() < 1e-15), "{:?}", &w[..3]);
        assert!(w[120..].iter().all(|&v| v == 1.0));
        // The long run's squared weights sum to RUN_SAMPLES: that many samples' worth.
        assert!((w[..120].iter().map(|v| v * v).sum::<f64>() - super::RUN_SAMPLES).abs() < 1e-12);
        // An angle that is not quantised keeps the weight 1 at every sample (none stored).
        assert!(run_weights(&angle, false).is_empty());
        assert!(run_weights(&[], true).is_empty());
        assert_eq!(run_weights(&[3.0], true), [1.0]);
    }
}
