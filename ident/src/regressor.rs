//! The regression of stage 1: the model is linear in the nine base parameters
//! p = (I0+m1L0², m1l1², m1L0l1, J1+m1l1², m1gl1, b0, fc0, b1, fc1):
//!
//! ```text
//! arm:      τ = p1·θ̈0 + p2(sin²θ1·θ̈0 + sin2θ1·θ̇0θ̇1) + p3(cosθ1·θ̈1 − sinθ1·θ̇1²) + p6·θ̇0 + p7·tanh(θ̇0/eps)
//! pendulum: 0 = p3·cosθ1·θ̈0 + p4·θ̈1 − p2·½sin2θ1·θ̇0² − p5·sinθ1 + p8·θ̇1 + p9·tanh(θ̇1/eps)
//! ```
//!
//! Each sample of a log gives one row per equation, φᵀp = y. The angles and the
//! torque go through the same zero-phase filter ([`crate::filter`]) before the
//! angles are differentiated, so both sides of each equation see the same
//! filter; the filter's edge samples are dropped. Arm-locked logs give only the
//! pendulum equation (θ̇0 = θ̈0 = 0).
//!
//! # Row weights
//! Both equations are torque balances in N·m (the arm's about the motor axis,
//! the pendulum's about its pivot), so their rows are commensurable as they
//! stand, and the default weights are 1. The pendulum equation has no input:
//! it fixes ratios only, and the torque of the arm equation sets the scale.
//! Their errors differ (torque noise in one, acceleration noise times an
//! inertia in both), so [`crate::lsq`] can re-weight each equation by the
//! inverse of its residual RMS after a first solve (feasible generalised least
//! squares); [`Regression::weighted`] applies such weights.

use furuta_model::state::N_JOINTS;
use furuta_model::{ParameterId, Parameters};
use nalgebra::{DMatrix, DVector};

use crate::filter::{FilterSettings, LowPass, derivative, second_derivative};
use crate::{IdentError, RigLog};

/// Number of base parameters: p1…p9 of the paper's model with friction, and the arm spring
/// k0 and bias torque τ_b of the optional terms (p10, p11), which are linear in the arm
/// equation too. A fit without those terms holds p10, p11 at their given values (0).
pub const BASE_COUNT: usize = 11;

/// The base parameters of the paper's model with friction, p1…p9: the first columns.
pub const CORE_BASE_COUNT: usize = 9;

/// Names of the base parameters p1…p11, in the order of the regressor's columns.
pub const BASE_NAMES: [&str; BASE_COUNT] =
    ["I0+m1*L0^2", "m1*l1^2", "m1*L0*l1", "J1+m1*l1^2", "m1*g*l1", "b0", "fc0", "b1", "fc1", "k0", "tau_bias"];

/// Positions of the base parameters in p and in the regressor's columns.
pub mod base {
    /// p1 = I0 + m1·L0² [kg·m²], the arm's inertia about the motor axis.
    pub const ARM_INERTIA: usize = 0;
    /// p2 = m1·l1² [kg·m²].
    pub const MASS_MOMENT: usize = 1;
    /// p3 = m1·L0·l1 [kg·m²], the coupling of the two joints.
    pub const COUPLING: usize = 2;
    /// p4 = J1 + m1·l1² [kg·m²], the pendulum's inertia about its pivot.
    pub const PENDULUM_INERTIA: usize = 3;
    /// p5 = m1·g·l1 [N·m], the gravity torque's amplitude.
    pub const GRAVITY: usize = 4;
    /// p6 = b0 [N·m·s/rad].
    pub const B0: usize = 5;
    /// p7 = fc0 [N·m].
    pub const FC0: usize = 6;
    /// p8 = b1 [N·m·s/rad].
    pub const B1: usize = 7;
    /// p9 = fc1 [N·m].
    pub const FC1: usize = 8;
    /// p10 = k0 [N·m/rad], the arm spring (column θ0 in the arm rows).
    pub const K0: usize = 9;
    /// p11 = τ_b [N·m], the bias torque on the arm (column −1 in the arm rows).
    pub const TAU_BIAS: usize = 10;
}

/// The friction coefficients, which are base parameters p6…p9 themselves and must not be negative.
pub const FRICTION: [ParameterId; 4] = [ParameterId::B0, ParameterId::Fc0, ParameterId::B1, ParameterId::Fc1];

/// The optional terms that are base parameters themselves (p10, p11), of either sign.
pub const LINEAR_TERMS: [ParameterId; 2] = [ParameterId::K0, ParameterId::TauBias];

/// The physical parameters that are base parameters themselves: [`FRICTION`] and [`LINEAR_TERMS`].
pub const DIRECT: [ParameterId; 6] =
    [ParameterId::B0, ParameterId::Fc0, ParameterId::B1, ParameterId::Fc1, ParameterId::K0, ParameterId::TauBias];

/// The base parameter that is the physical parameter `id` itself, if `id` is one of [`DIRECT`].
pub fn friction_column(id: ParameterId) -> Option<usize> {
    use ParameterId::*;
    match id {
        B0 => Some(base::B0),
        Fc0 => Some(base::FC0),
        B1 => Some(base::B1),
        Fc1 => Some(base::FC1),
        K0 => Some(base::K0),
        TauBias => Some(base::TAU_BIAS),
        I0 | L0 | M1 | L1 | J1 | G | Eps | Fs0 | Fs1 | Vs0 | Vs1 => None,
    }
}

/// The base parameters p of a physical parameter set.
pub fn base_parameters(p: &Parameters) -> [f64; BASE_COUNT] {
    let ml2 = p.m1 * p.l1 * p.l1;
    [
        p.i0 + p.m1 * p.l0 * p.l0,
        ml2,
        p.m1 * p.l0 * p.l1,
        p.j1 + ml2,
        p.m1 * p.g * p.l1,
        p.b0,
        p.fc0,
        p.b1,
        p.fc1,
        p.k0,
        p.tau_bias,
    ]
}

/// Which equation of motion a row belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Equation {
    /// The arm's torque balance about the motor axis; y = τ.
    Arm,
    /// The pendulum's torque balance about its pivot; y = 0.
    Pendulum,
}

/// The kinematic quantities at one sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sample {
    /// Arm angle θ0 [rad] (the spring's column).
    pub theta0: f64,
    /// Pendulum angle θ1 [rad].
    pub theta1: f64,
    /// Arm rate θ̇0 [rad/s].
    pub omega0: f64,
    /// Pendulum rate θ̇1 [rad/s].
    pub omega1: f64,
    /// Arm acceleration θ̈0 [rad/s²].
    pub alpha0: f64,
    /// Pendulum acceleration θ̈1 [rad/s²].
    pub alpha1: f64,
    /// Motor torque τ [N·m].
    pub tau: f64,
}

/// The arm equation's regressor row φ, with φᵀp = τ; `eps` [rad/s] is the Coulomb law's velocity scale.
pub fn arm_row(s: &Sample, eps: f64) -> [f64; BASE_COUNT] {
    let (sn, cs) = s.theta1.sin_cos();
    [
        s.alpha0,
        sn * sn * s.alpha0 + 2.0 * sn * cs * s.omega0 * s.omega1,
        cs * s.alpha1 - sn * s.omega1 * s.omega1,
        0.0,
        0.0,
        s.omega0,
        (s.omega0 / eps).tanh(),
        0.0,
        0.0,
        s.theta0,
        -1.0,
    ]
}

/// The pendulum equation's regressor row φ, with φᵀp = 0.
pub fn pendulum_row(s: &Sample, eps: f64) -> [f64; BASE_COUNT] {
    let (sn, cs) = s.theta1.sin_cos();
    [
        0.0,
        -sn * cs * s.omega0 * s.omega0,
        cs * s.alpha0,
        s.alpha1,
        -sn,
        0.0,
        0.0,
        s.omega1,
        (s.omega1 / eps).tanh(),
        0.0,
        0.0,
    ]
}

/// How logs are turned into a regression.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RegressionSettings {
    /// The zero-phase filter applied to τ and to the angles. Default [`FilterSettings::default`] (4th order, 20 Hz).
    pub filter: FilterSettings,
    /// Use every `decimate`-th sample (after filtering) as a row. Default 1 (all).
    pub decimate: usize,
}

impl Default for RegressionSettings {
    fn default() -> Self {
        Self { filter: FilterSettings::default(), decimate: 1 }
    }
}

/// A stacked linear regression Φ p ≈ y over one or more logs.
#[derive(Debug, Clone, PartialEq)]
pub struct Regression {
    /// The regressor Φ (rows × 11), rows already multiplied by their weight.
    pub phi: DMatrix<f64>,
    /// The right-hand side y [N·m] (τ for arm rows, 0 for pendulum rows), weighted like `phi`.
    pub y: DVector<f64>,
    /// The equation of each row.
    pub equation: Vec<Equation>,
    /// The log (index into `logs`) each row comes from.
    pub log_index: Vec<usize>,
    /// Weights applied to the (arm, pendulum) rows [1]. Default (1, 1).
    pub weights: [f64; 2],
    /// Velocity scale of the Coulomb law used in the rows, eps [rad/s].
    pub eps: f64,
    /// Sample period of the logs h [s].
    pub dt: f64,
    /// The logs' sources.
    pub logs: Vec<String>,
    /// Whether every log is arm-locked (only pendulum rows: no torque sets the scale).
    pub arm_locked_only: bool,
    /// Expected Gram matrix of the regressor's errors from encoder quantisation,
    /// E[ΔΦᵀΔΦ] over the (arm, pendulum) rows, unweighted (11 × 11 each); zero
    /// where the resolution is unknown. See [`Regression::from_logs`].
    pub noise: [DMatrix<f64>; 2],
}

impl Regression {
    /// Builds the regression from logs: filters τ, θ0 and θ1 with the same
    /// zero-phase filter, differentiates the angles, drops the filter's edge
    /// samples and stacks one arm row (unless arm-locked) and one pendulum row
    /// per remaining sample. `eps` [rad/s] is the known Coulomb velocity scale.
    ///
    /// The logged torque acts on [t_k, t_k+1) while the central differences at
    /// t_k average the motion over [t_k−1, t_k+1], so τ is first replaced by
    /// the mean of consecutive samples, ½(τ_k−1 + τ_k): the zero-order hold's
    /// half-sample delay, removed.
    ///
    /// The errors that quantisation puts into the rows are estimated too
    /// ([`Regression::noise`]): a ×4 encoder's rounding error is close to white
    /// with variance q²/12 while the angle moves by more than a step per
    /// sample, so each derivative of the filtered angle carries white noise of
    /// variance q²/12·Σ c_k², with c the impulse response of filter and
    /// difference together; propagated to each row to first order (the
    /// Coulomb columns are left out: tanh saturates). Least squares subtracts
    /// it from ΦᵀΦ (bias-compensated least squares, Söderström, "Errors-in-
    /// variables methods in system identification", Automatica 43, 2007, §5).
    ///
    /// # Errors
    /// [`IdentError::InvalidOption`] for no logs, a bad filter or `eps`;
    /// [`IdentError::LogFile`] for a log that fails validation, whose sample
    /// rate differs from the first log's, or that is too short to keep any
    /// samples after dropping the filter's edges.
    pub fn from_logs(logs: &[RigLog], eps: f64, settings: &RegressionSettings) -> Result<Self, IdentError> {
        let Some(first) = logs.first() else {
            return Err(IdentError::InvalidOption { name: "log".into(), message: "no logs to fit".into() });
        };
        check_eps(eps)?;
        let dt = first.dt;
        let filter = LowPass::new(&settings.filter, dt)?;
        let edge = filter.edge_samples();
        let step = settings.decimate.max(1);
        // The rows are written straight into the regression matrix (for a 30-minute log at
        // 1 kHz a list of rows beside the matrix would take another 345 MB).
        let m: usize = logs
            .iter()
            .map(|l| (edge..l.len().saturating_sub(edge)).step_by(step).len() * if l.arm_locked { 1 } else { 2 })
            .sum();
        let mut rows = Rows::with_capacity(m);
        let mut noise = [DMatrix::zeros(BASE_COUNT, BASE_COUNT), DMatrix::zeros(BASE_COUNT, BASE_COUNT)];
        let gain = derivative_noise_gain(&filter, dt);
        for (li, log) in logs.iter().enumerate() {
            log.validate()?;
            if ((log.dt - dt) / dt).abs() > 1e-9 {
                return Err(IdentError::LogFile {
                    file: log.source.clone(),
                    message: format!(
                        "sample period {} s differs from {} s of {}: logs in one fit need one sample rate",
                        log.dt, dt, first.source
                    ),
                });
            }
            let n = log.len();
            if n < 2 * edge + 3 {
                return Err(IdentError::LogFile {
                    file: log.source.clone(),
                    message: format!(
                        "{n} samples are too few: the filter's edges take {edge} samples at each end; \
                         the log needs at least {} samples",
                        2 * edge + 3
                    ),
                });
            }
            let th1 = filter.filtfilt(&log.theta1);
            let w1 = derivative(&th1, dt);
            let a1 = second_derivative(&th1, dt);
            let (th0, w0, a0, tau) = if log.arm_locked {
                (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n])
            } else {
                let th0 = filter.filtfilt(&log.theta0);
                let mut tau_mid = Vec::with_capacity(n);
                tau_mid.push(log.tau[0]);
                tau_mid.extend(log.tau.windows(2).map(|w| 0.5 * (w[0] + w[1])));
                let (w0, a0) = (derivative(&th0, dt), second_derivative(&th0, dt));
                (th0, w0, a0, filter.filtfilt(&tau_mid))
            };
            // Variances of (θ̈0, θ̈1, θ̇0, θ̇1) from quantisation.
            let var = |q: Option<f64>, g: f64| q.map_or(0.0, |q| q * q / 12.0 * g);
            let (q0, q1) = (if log.arm_locked { None } else { log.resolution0 }, log.resolution1);
            let sigma = [var(q0, gain.1), var(q1, gain.1), var(q0, gain.0), var(q1, gain.0)];
            for k in (edge..n - edge).step_by(step) {
                let s = Sample {
                    theta0: th0[k],
                    theta1: th1[k],
                    omega0: w0[k],
                    omega1: w1[k],
                    alpha0: a0[k],
                    alpha1: a1[k],
                    tau: tau[k],
                };
                let (arm_g, pend_g) = row_sensitivities(&s);
                if !log.arm_locked {
                    rows.push(arm_row(&s, eps), s.tau, Equation::Arm, li);
                    add_noise(&mut noise[0], &arm_g, &sigma);
                }
                rows.push(pendulum_row(&s, eps), 0.0, Equation::Pendulum, li);
                add_noise(&mut noise[1], &pend_g, &sigma);
            }
        }
        let sources = logs.iter().map(|l| l.source.clone()).collect();
        let arm_locked_only = logs.iter().all(|l| l.arm_locked);
        let mut reg = Self::assemble(rows, eps, dt, sources, arm_locked_only);
        reg.noise = noise;
        Ok(reg)
    }

    /// Builds the regression from given kinematics (for tests and for callers
    /// with their own derivatives): one arm row (unless `arm_locked`) and one
    /// pendulum row per sample, all from one source named `source`.
    ///
    /// # Errors
    /// [`IdentError::InvalidOption`] for no samples, a non-finite sample or a bad `eps`.
    pub fn from_samples(
        samples: &[Sample],
        arm_locked: bool,
        eps: f64,
        dt: f64,
        source: &str,
    ) -> Result<Self, IdentError> {
        check_eps(eps)?;
        if samples.is_empty() {
            return Err(IdentError::InvalidOption { name: "samples".into(), message: "no samples".into() });
        }
        let mut rows = Rows::with_capacity((if arm_locked { 1 } else { 2 }) * samples.len());
        for (k, s) in samples.iter().enumerate() {
            if ![s.theta0, s.theta1, s.omega0, s.omega1, s.alpha0, s.alpha1, s.tau].iter().all(|v| v.is_finite()) {
                return Err(IdentError::InvalidOption {
                    name: "samples".into(),
                    message: format!("sample {k} is not finite"),
                });
            }
            if !arm_locked {
                rows.push(arm_row(s, eps), s.tau, Equation::Arm, 0);
            }
            rows.push(pendulum_row(s, eps), 0.0, Equation::Pendulum, 0);
        }
        Ok(Self::assemble(rows, eps, dt, vec![source.to_string()], arm_locked))
    }

    fn assemble(rows: Rows, eps: f64, dt: f64, logs: Vec<String>, arm_locked_only: bool) -> Self {
        let m = rows.y.len();
        let phi = if m == rows.m {
            DMatrix::from_vec(m, BASE_COUNT, rows.phi)
        } else {
            // Fewer rows than counted (not expected): the filled part of each column.
            DMatrix::from_fn(m, BASE_COUNT, |i, j| rows.phi[j * rows.m + i])
        };
        Self {
            phi,
            y: DVector::from_vec(rows.y),
            equation: rows.equation,
            log_index: rows.log_index,
            weights: [1.0, 1.0],
            eps,
            dt,
            logs,
            arm_locked_only,
            noise: [DMatrix::zeros(BASE_COUNT, BASE_COUNT), DMatrix::zeros(BASE_COUNT, BASE_COUNT)],
        }
    }

    /// The expected error Gram matrix E[ΔΦᵀΔΦ] of the weighted rows.
    pub fn weighted_noise(&self) -> DMatrix<f64> {
        &self.noise[0] * self.weights[0].powi(2) + &self.noise[1] * self.weights[1].powi(2)
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.phi.nrows()
    }

    /// Number of arm-equation rows.
    pub fn arm_rows(&self) -> usize {
        self.equation.iter().filter(|e| **e == Equation::Arm).count()
    }

    /// The same regression with the (arm, pendulum) rows weighted by `weights`
    /// (replacing the weights applied so far).
    ///
    /// # Errors
    /// [`IdentError::InvalidOption`] unless both weights are positive and finite.
    pub fn weighted(&self, weights: [f64; 2]) -> Result<Self, IdentError> {
        if !weights.iter().all(|w| w.is_finite() && *w > 0.0) {
            return Err(IdentError::InvalidOption {
                name: "weights".into(),
                message: format!("row weights {weights:?} must be positive"),
            });
        }
        let mut out = self.clone();
        for (i, e) in self.equation.iter().enumerate() {
            let k = match e {
                Equation::Arm => 0,
                Equation::Pendulum => 1,
            };
            let f = weights[k] / self.weights[k];
            out.phi.row_mut(i).scale_mut(f);
            out.y[i] *= f;
        }
        out.weights = weights;
        Ok(out)
    }

    /// Root-mean-square of the residual Φp − y over the rows of each equation,
    /// (arm, pendulum) [N·m], in the unweighted scale; 0 for an equation with no rows.
    pub fn residual_rms(&self, p: &DVector<f64>) -> [f64; 2] {
        let r = &self.phi * p - &self.y;
        let mut sum = [0.0; 2];
        let mut count = [0usize; 2];
        for (i, e) in self.equation.iter().enumerate() {
            let k = usize::from(*e == Equation::Pendulum);
            sum[k] += (r[i] / self.weights[k]).powi(2);
            count[k] += 1;
        }
        [0, 1].map(|k| if count[k] == 0 { 0.0 } else { (sum[k] / count[k] as f64).sqrt() })
    }
}

/// Σ c_k² of the impulse responses of filter + first difference and filter +
/// second difference: the variance gains of white noise into θ̇ and θ̈ [1/s², 1/s⁴].
fn derivative_noise_gain(filter: &LowPass, dt: f64) -> (f64, f64) {
    let half = 4 * filter.edge_samples() + 8;
    let mut x = vec![0.0; 2 * half + 1];
    x[half] = 1.0;
    let y = filter.filtfilt(&x);
    let sum_sq = |v: Vec<f64>| v[2..v.len() - 2].iter().map(|c| c * c).sum::<f64>();
    (sum_sq(derivative(&y, dt)), sum_sq(second_derivative(&y, dt)))
}

/// The noisy kinematic quantities of a row, (θ̈0, θ̈1, θ̇0, θ̇1): an acceleration and a rate per joint.
const NOISY: usize = 2 * N_JOINTS;

/// Derivatives of the arm and pendulum rows with respect to (θ̈0, θ̈1, θ̇0, θ̇1),
/// without the Coulomb columns.
fn row_sensitivities(s: &Sample) -> ([[f64; NOISY]; BASE_COUNT], [[f64; NOISY]; BASE_COUNT]) {
    let (sn, cs) = s.theta1.sin_cos();
    let (w0, w1) = (s.omega0, s.omega1);
    let mut arm = [[0.0; NOISY]; BASE_COUNT];
    arm[0] = [1.0, 0.0, 0.0, 0.0];
    arm[1] = [sn * sn, 0.0, 2.0 * sn * cs * w1, 2.0 * sn * cs * w0];
    arm[2] = [0.0, cs, 0.0, -2.0 * sn * w1];
    arm[5] = [0.0, 0.0, 1.0, 0.0];
    let mut pend = [[0.0; NOISY]; BASE_COUNT];
    pend[1] = [0.0, 0.0, -2.0 * sn * cs * w0, 0.0];
    pend[2] = [cs, 0.0, 0.0, 0.0];
    pend[3] = [0.0, 1.0, 0.0, 0.0];
    pend[7] = [0.0, 0.0, 0.0, 1.0];
    (arm, pend)
}

/// n += G diag(σ²) Gᵀ.
fn add_noise(n: &mut DMatrix<f64>, g: &[[f64; NOISY]; BASE_COUNT], sigma: &[f64; NOISY]) {
    for i in 0..BASE_COUNT {
        for j in 0..BASE_COUNT {
            n[(i, j)] += (0..NOISY).map(|k| g[i][k] * g[j][k] * sigma[k]).sum::<f64>();
        }
    }
}

fn check_eps(eps: f64) -> Result<(), IdentError> {
    if eps.is_finite() && eps > 0.0 {
        Ok(())
    } else {
        Err(IdentError::InvalidOption {
            name: "eps".into(),
            message: format!("{eps} rad/s is not a positive velocity"),
        })
    }
}

/// Rows of a regression as they are built, the matrix column-major in its final layout.
struct Rows {
    /// Column-major m × BASE_COUNT, filled column by column once `m` rows are pushed.
    phi: Vec<f64>,
    y: Vec<f64>,
    equation: Vec<Equation>,
    log_index: Vec<usize>,
    /// Rows expected.
    m: usize,
}

impl Rows {
    /// Room for exactly `m` rows.
    fn with_capacity(m: usize) -> Self {
        Self {
            phi: vec![0.0; m * BASE_COUNT],
            y: Vec::with_capacity(m),
            equation: Vec::with_capacity(m),
            log_index: Vec::with_capacity(m),
            m,
        }
    }

    /// Appends one row: regressor, right-hand side [N·m], equation and log.
    fn push(&mut self, row: [f64; BASE_COUNT], y: f64, equation: Equation, log: usize) {
        let i = self.y.len();
        debug_assert!(i < self.m, "more rows than counted");
        for (j, v) in row.into_iter().enumerate() {
            self.phi[j * self.m + i] = v;
        }
        self.y.push(y);
        self.equation.push(equation);
        self.log_index.push(log);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::{SynthSettings, synthesize};
    use furuta_model::{Excitation, accelerations};

    use crate::synth::example_rig as rig;

    #[test]
    fn rows_times_true_p_reproduce_the_model() {
        let p = rig();
        let base = base_parameters(&p);
        let dot = |r: [f64; BASE_COUNT]| r.iter().zip(base).map(|(a, b)| a * b).sum::<f64>();
        for (i, &(th1, w0, w1, tau)) in
            [(0.3, 1.0, -2.0, 0.0), (3.0, -20.0, 9.0, 0.17), (5.11, 16.0, 8.45, -0.3), (1.2, 0.005, -0.002, 0.05)]
                .iter()
                .enumerate()
        {
            let (a0, a1) = accelerations(&p, th1, w0, w1, tau);
            let s = Sample { theta0: 0.0, theta1: th1, omega0: w0, omega1: w1, alpha0: a0, alpha1: a1, tau };
            assert!((dot(arm_row(&s, p.eps)) - tau).abs() < 1e-12, "case {i}: arm {}", dot(arm_row(&s, p.eps)));
            assert!(dot(pendulum_row(&s, p.eps)).abs() < 1e-12, "case {i}: pendulum {}", dot(pendulum_row(&s, p.eps)));
        }
    }

    #[test]
    fn logs_stack_with_edges_dropped_and_arm_locked_gives_pendulum_rows_only() {
        let a = synthesize(&SynthSettings {
            excitation: Excitation::PulseTrain { amplitude: 0.05, period: 1.0, width: 0.1 },
            duration: 1.0,
            ..SynthSettings::default()
        })
        .unwrap();
        let b = synthesize(&SynthSettings {
            arm_locked: true,
            initial_state: [0.0, 0.0, 4.0, 0.0],
            duration: 1.0,
            ..SynthSettings::default()
        })
        .unwrap();
        let reg = Regression::from_logs(&[a, b], 0.01, &RegressionSettings::default()).unwrap();
        let kept = 1001 - 2 * 100;
        assert_eq!(reg.rows(), 3 * kept);
        assert_eq!(reg.arm_rows(), kept);
        assert!(!reg.arm_locked_only);
        assert_eq!(reg.log_index.iter().filter(|&&i| i == 1).count(), kept);
        // arm-locked rows have no arm terms
        for i in 0..reg.rows() {
            if reg.log_index[i] == 1 {
                assert_eq!(reg.phi[(i, 1)], 0.0);
                assert_eq!(reg.phi[(i, 2)], 0.0);
            }
        }
    }

    #[test]
    fn different_sample_rates_and_short_logs_are_rejected() {
        let a = synthesize(&SynthSettings { duration: 1.0, ..SynthSettings::default() }).unwrap();
        let b = synthesize(&SynthSettings { duration: 1.0, sample_rate: 500.0, ..SynthSettings::default() }).unwrap();
        let e = Regression::from_logs(&[a.clone(), b], 0.01, &RegressionSettings::default()).unwrap_err();
        assert!(matches!(e, IdentError::LogFile { ref message, .. } if message.contains("sample rate")), "{e}");
        let c = synthesize(&SynthSettings { duration: 0.1, ..SynthSettings::default() }).unwrap();
        let e = Regression::from_logs(&[c], 0.01, &RegressionSettings::default()).unwrap_err();
        assert!(matches!(e, IdentError::LogFile { ref message, .. } if message.contains("too few")), "{e}");
    }

    #[test]
    fn weighting_scales_rows_and_residuals_come_back_unweighted() {
        let s = Sample { theta0: 0.4, theta1: 2.0, omega0: 1.0, omega1: -1.0, alpha0: 3.0, alpha1: -2.0, tau: 0.1 };
        let reg = Regression::from_samples(&[s, s], false, 0.01, 1e-3, "t").unwrap();
        let w = reg.weighted([1.0, 4.0]).unwrap();
        assert_eq!(w.phi[(1, 3)], 4.0 * reg.phi[(1, 3)]);
        let p = DVector::from_element(BASE_COUNT, 1e-3);
        let (r0, r1) = (reg.residual_rms(&p), w.residual_rms(&p));
        assert!((r0[0] - r1[0]).abs() < 1e-15 && (r0[1] - r1[1]).abs() < 1e-15);
        assert!(reg.weighted([0.0, 1.0]).is_err());
    }
}
