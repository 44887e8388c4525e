//! The Cramér–Rao bound of the free parameters for a synthetic log: the smallest
//! standard deviation any unbiased estimator can reach on that log, from the
//! Fisher information at the true parameters with the true noise. It is computed
//! from the simulation's truth alone, independently of the estimator ([`crate::oe`]),
//! so that the estimator's accuracy can be measured against it.
//!
//! # Model
//! The linearised Gaussian state-space model along the true state trajectory x̄_k
//! that the synthetic rig followed (its torque noise included, see
//! [`crate::synth::synthesize_with_truth`]):
//!
//! - x_{k+1} = F(x_k, θ, τ_k + w_k): the sample map of the model with the torque held
//!   over the sample, w_k ~ N(0, σ_τ²) the torque noise the log does not hold, entering
//!   through the input (none for a drop test, whose state is (θ1, θ̇1));
//! - y_k = (θ0, θ1)(x_k) + v_k (θ1 alone for a drop test), v_k ~ N(0, diag(Δ0², Δ1²)/12),
//!   the encoder quantisation of step Δ = 2π/(4·lines) treated as white noise.
//!
//! The initial state is an unknown nuisance parameter: it is estimated with θ and
//! eliminated (the Schur complement of its block, which is the parameter block of
//! the inverse of the whole information).
//!
//! # Fisher information
//! The mean of the outputs depends on θ (and x0) through the noise-free sensitivities
//! S_k = ∂x_k/∂(θ, x0) of the sample map along x̄_k, S_{k+1} = A_k S_k + ∂F/∂θ, computed
//! with forward-mode dual numbers ([`furuta_model::Dual`]) through RK4 steps from each
//! true state. Their covariance is that of the linearised model with process noise
//! Q_k = σ_τ² (∂F/∂τ)(∂F/∂τ)ᵀ. A Kalman filter of the linearised error model, run on the
//! output sensitivities C S_k as its measurements (from a known state: P_0 = 0), whitens
//! them: its innovations ε_k and innovation covariances S_k give
//! I = Σ_k ε_kᵀ S_k⁻¹ ε_k (Gupta & Mehra 1974, "Computational aspects of maximum
//! likelihood estimation and reduction in sensitivity function calculations"; Cavanaugh
//! & Shumway 1996, "On computing the expected Fisher information matrix for state-space
//! model parameters"). This is the part of the exact Gaussian Fisher information
//! through the mean; the part through the dependence of the output covariance on θ
//! (½ tr(Σ⁻¹ ∂Σ/∂θ_i Σ⁻¹ ∂Σ/∂θ_j)) is neglected, so the bound is a slight overstatement
//! where process noise is present and exact for the linearised model without it. With
//! σ_τ = 0 the filter's gain is zero and I reduces to JᵀR⁻¹J of single shooting over
//! the whole log.
//!
//! The RK4 steps of the linearisation are at most 1 ms, and fine enough within a
//! sample where a joint rate crosses the band |θ̇| ≲ eps of the smooth Coulomb law.
//!
//! # Drive logs
//! A rig with a current or voltage drive ([`bound_with_drive`]): the log's input is the drive's
//! command u (the truth's `tau`), the torque on the arm is the drive's torque at u and the arm
//! rate plus the unlogged torque noise w_k, as [`crate::synth::synthesize_drive`] simulates it.
//! A current loop of finite bandwidth (wc > 0) adds its current to the linearised state, known
//! at the log's start ([`LOOP_INITIAL_CURRENT`]); the drive's parameters fitted with the
//! model's are nuisance, eliminated like the initial state.

use crate::IdentError;
use crate::oe::sample_substeps;
use crate::quantisation::encoder_resolution;
use crate::synth::{SynthSettings, Truth, synthesize_with_truth};
use furuta_model::state::{OMEGA0, OMEGA1, THETA0, THETA1};
use furuta_model::{
    Drive, DriveKind, DriveParameterId, Dual, LOOP_INITIAL_CURRENT, N_DRIVE_PARAMETERS, N_PARAMETERS, N_STATES,
    ParameterId, Parameters, State, arm_locked_derivative, disturbed_loop_rk4_step, rk4_step, state_derivative,
};
use nalgebra::DMatrix;

/// Directions of the dual numbers: the four states, every model parameter, the torque.
const DIRS: usize = N_STATES + N_PARAMETERS + 1;
/// Direction of the torque.
const TAU: usize = N_STATES + N_PARAMETERS;
type D = Dual<DIRS>;
/// Directions of the dual numbers of a drive log: the four states and the loop's current, every
/// model parameter, every drive parameter, the torque noise.
const DRIVE_DIRS: usize = N_STATES + 1 + N_PARAMETERS + N_DRIVE_PARAMETERS + 1;
/// Direction of a drive log's torque noise.
const NOISE: usize = DRIVE_DIRS - 1;
type DD = Dual<DRIVE_DIRS>;

/// Largest RK4 step of the linearised sample map [s].
const MAX_STEP: f64 = 1e-3;
/// Largest change of a joint rate per RK4 step of the linearisation inside the Coulomb band, in
/// units of eps [1].
const BAND_STEP: f64 = 0.25;
/// Smallest eigenvalue of the scaled parameter information, relative to the largest,
/// for the parameters to count as determined [1].
const SINGULAR: f64 = 1e-13;

/// The Cramér–Rao bound of the free parameters of one or more logs.
#[derive(Debug, Clone, PartialEq)]
pub struct CramerRao {
    /// The free parameters, in the order of the rows and columns below.
    pub free: Vec<ParameterId>,
    /// Fisher information of the free parameters with the logs' initial states
    /// eliminated [1/(unit_i·unit_j)].
    pub information: DMatrix<f64>,
    /// Its inverse, the bound on the covariance of an unbiased estimator [unit_i·unit_j].
    pub covariance: DMatrix<f64>,
    /// The bound on the standard deviation of each free parameter [its unit].
    pub std: Vec<f64>,
}

/// The Cramér–Rao bound σ of each parameter in `free` for the log `settings` describes
/// (simulated with its seed), in the parameter's unit.
///
/// # Errors
/// Those of [`bound`].
pub fn cramer_rao(settings: &SynthSettings, free: &[ParameterId]) -> Result<Vec<f64>, IdentError> {
    Ok(bound(std::slice::from_ref(settings), free)?.std)
}

/// The Cramér–Rao bound of the parameters in `free` for the logs `settings` describe,
/// fitted together (shared parameters, one initial state per log).
///
/// # Errors
/// Those of [`crate::synth::synthesize`], and those of [`bound_from_truth`].
pub fn bound(settings: &[SynthSettings], free: &[ParameterId]) -> Result<CramerRao, IdentError> {
    let truths = settings.iter().map(|s| synthesize_with_truth(s).map(|(_, t)| t)).collect::<Result<Vec<_>, _>>()?;
    let logs: Vec<(&SynthSettings, &Truth)> = settings.iter().zip(&truths).collect();
    bound_from_truth(&logs, free)
}

/// The Cramér–Rao bound of the parameters in `free` for logs given by their settings
/// and the truth of their simulation ([`crate::synth::synthesize_with_truth`]).
///
/// # Errors
/// [`IdentError::InvalidOption`] for no log or no free parameter, a parameter named
/// twice, a log without encoder quantisation (exact angles carry unbounded information)
/// or a truth that does not match its settings; [`IdentError::Solver`] (stage
/// `Cramér–Rao bound`) when the logs do not determine the free parameters (their
/// information is singular) or the linearisation is not finite.
pub fn bound_from_truth(logs: &[(&SynthSettings, &Truth)], free: &[ParameterId]) -> Result<CramerRao, IdentError> {
    bound_of(logs, free, None)
}

/// The drive of a drive log's bound ([`bound_with_drive`]): the drive, and its parameters
/// fitted with the model's (nuisance, like the log's initial state).
#[derive(Debug, Clone, PartialEq)]
pub struct DriveBound {
    /// The rig's drive; its command is the log's input. A motor's inductance must be 0 (the
    /// estimator's quasi-static motor).
    pub drive: Drive,
    /// The drive parameters fitted too, each estimated per log and eliminated.
    pub free: Vec<DriveParameterId>,
}

/// [`bound_from_truth`] for logs of a rig with the drive `drive`: each truth's `tau` is the
/// drive's command [A or V] held over the sample, and the free drive parameters are estimated
/// with each log and eliminated (per log: for several logs sharing one drive this understates
/// their joint information on the model's parameters a little). The torque drive with no free
/// drive parameter is [`bound_from_truth`] exactly.
///
/// # Errors
/// Those of [`bound_from_truth`]; [`IdentError::InvalidOption`] (`drive`) for a drop test, a
/// motor with inductance or a drive parameter named twice.
pub fn bound_with_drive(
    logs: &[(&SynthSettings, &Truth)],
    free: &[ParameterId],
    drive: &DriveBound,
) -> Result<CramerRao, IdentError> {
    if drive.drive.kind == DriveKind::Torque && drive.free.is_empty() {
        return bound_from_truth(logs, free);
    }
    let bad = |message: String| Err(IdentError::InvalidOption { name: "drive".into(), message });
    if drive.drive.kind == DriveKind::Torque {
        return bad("the torque drive has no drive parameters to fit".into());
    }
    if drive.drive.has_current_state() && !drive.drive.has_current_loop() {
        return bad("the bound takes the quasi-static motor (Lm = 0), as the estimator fits it".into());
    }
    for (i, id) in drive.free.iter().enumerate() {
        if drive.free[..i].contains(id) {
            return bad(format!("{} is named twice", id.name()));
        }
    }
    if logs.iter().any(|(s, _)| s.arm_locked) {
        return bad("a drop test has no drive input".into());
    }
    bound_of(logs, free, Some(drive))
}

/// [`bound_from_truth`], of drive logs when `drive` is given.
fn bound_of(
    logs: &[(&SynthSettings, &Truth)],
    free: &[ParameterId],
    drive: Option<&DriveBound>,
) -> Result<CramerRao, IdentError> {
    let bad = |name: &str, message: String| IdentError::InvalidOption { name: name.into(), message };
    if logs.is_empty() {
        return Err(bad("logs", "the Cramér–Rao bound needs at least one log".into()));
    }
    if free.is_empty() {
        return Err(bad("free", "the Cramér–Rao bound needs at least one free parameter".into()));
    }
    for (i, id) in free.iter().enumerate() {
        if free[..i].contains(id) {
            return Err(bad("free", format!("{id} is named twice")));
        }
    }
    let p = free.len();
    let mut total = DMatrix::zeros(p, p);
    for (s, truth) in logs {
        let info = log_information(s, truth, free, drive)?;
        let nuisance: Vec<&str> = drive.map_or(&[][..], |d| &d.free[..]).iter().map(|id| id.name()).collect();
        total += eliminate_states(&info, p, free, &nuisance)?;
    }
    let (covariance, std) = invert(&total, free)?;
    Ok(CramerRao { free: free.to_vec(), information: total, covariance, std })
}

/// The information of one log in the free parameters, then the free drive parameters of
/// `drive`, then its initial-state unknowns (all four states, or (θ1, θ̇1) for a drop test).
fn log_information(
    s: &SynthSettings,
    truth: &Truth,
    free: &[ParameterId],
    drive: Option<&DriveBound>,
) -> Result<DMatrix<f64>, IdentError> {
    let bad = |name: &str, message: String| IdentError::InvalidOption { name: name.into(), message };
    let n = truth.x.len();
    if n < 2 || truth.tau.len() + 1 != n {
        return Err(bad(
            "truth",
            format!("{} states and {} torques do not describe one simulated log", n, truth.tau.len()),
        ));
    }
    let locked = s.arm_locked;
    let states: &[usize] = if locked { &[THETA1, OMEGA1] } else { &[THETA0, OMEGA0, THETA1, OMEGA1] };
    // Outputs: (state index among `states`, measurement variance Δ²/12 [rad²]).
    let variance = |cpr: Option<u32>, name: &str| {
        cpr.filter(|&c| c > 0).map(|c| encoder_resolution(f64::from(c)).powi(2) / 12.0).ok_or_else(|| {
            bad(
                name,
                "the Cramér–Rao bound needs the encoder's quantisation as measurement noise; exact angles \
                 carry unbounded information"
                    .into(),
            )
        })
    };
    let mut outputs: Vec<(usize, f64)> = Vec::new();
    if !locked {
        outputs.push((0, variance(s.cpr0, "cpr0")?));
    }
    outputs.push((if locked { 0 } else { 2 }, variance(s.cpr1, "cpr1")?));
    // The filter's state: the joints', and a current loop's current after them; the initial
    // state's unknowns are the joints' (the loop starts at rest).
    let with_loop = drive.is_some_and(|d| d.drive.has_current_loop());
    let n0 = states.len();
    let nx = n0 + usize::from(with_loop);
    let ny = outputs.len();
    let p = free.len();
    let q = drive.map_or(0, |d| d.free.len());
    let m = p + q + n0;
    let sigma_tau2 = if locked { 0.0 } else { s.torque_noise * s.torque_noise };
    let dt = 1.0 / s.sample_rate;
    let c = DMatrix::from_fn(ny, nx, |i, j| if outputs[i].0 == j { 1.0 } else { 0.0 });
    let r = DMatrix::from_fn(ny, ny, |i, j| if i == j { outputs[i].1 } else { 0.0 });
    // ψ: sensitivity of the filter's predicted state to (θ, drive, x0); P: its error covariance.
    let mut psi = DMatrix::<f64>::zeros(nx, m);
    for j in 0..n0 {
        psi[(j, p + q + j)] = 1.0;
    }
    let mut cov = DMatrix::<f64>::zeros(nx, nx);
    let mut info = DMatrix::<f64>::zeros(m, m);
    let not_finite = |k: usize| IdentError::Solver {
        stage: "Cramér–Rao bound",
        message: format!("the linearised model is not finite at sample {k}"),
    };
    // The loop's current at the sample (its true value: it follows the commands alone).
    let mut current = LOOP_INITIAL_CURRENT;
    for k in 0..n {
        let eps = &c * &psi;
        let innovation = &c * &cov * c.transpose() + &r;
        let sinv = innovation.clone().try_inverse().ok_or_else(|| not_finite(k))?;
        info += eps.transpose() * &sinv * &eps;
        if k + 1 == n {
            break;
        }
        let gain = &cov * c.transpose() * &sinv;
        let psi_upd = &psi - &gain * &eps;
        let ikc = DMatrix::identity(nx, nx) - &gain * &c;
        let cov_upd = &ikc * &cov * ikc.transpose() + &gain * &r * gain.transpose();
        let sample = (&truth.x[k], &truth.x[k + 1], truth.tau[k], dt);
        let (a, fp, g) = match drive {
            None => linearise(&s.parameters, sample, locked, states, free),
            Some(d) => {
                let lin = linearise_drive(&s.parameters, d, sample, current, free);
                current = d.drive.loop_current(current, truth.tau[k], dt);
                lin
            }
        };
        let mut next = &a * psi_upd;
        for i in 0..nx {
            for j in 0..p + q {
                next[(i, j)] += fp[(i, j)];
            }
        }
        psi = next;
        cov = &a * cov_upd * a.transpose();
        if sigma_tau2 > 0.0 {
            cov += &g * g.transpose() * sigma_tau2;
        }
        if !(psi.iter().all(|v| v.is_finite()) && cov.iter().all(|v| v.is_finite())) {
            return Err(not_finite(k));
        }
    }
    Ok(info)
}

/// RK4 steps of `dt` [s] from `x0` to `x1`: at most [`MAX_STEP`] each, and refined where a
/// joint rate passes through the Coulomb band between the two (the arm's but for a drop test).
fn substeps(p: &Parameters, x0: &State, x1: &State, dt: f64, locked: bool) -> usize {
    let at_most = (dt / MAX_STEP).ceil().max(1.0) as usize;
    let rates = [(x0[OMEGA0], x1[OMEGA0]), (x0[OMEGA1], x1[OMEGA1])];
    sample_substeps(p.eps, [p.fc0, p.fc1], rates, dt, at_most, BAND_STEP, locked)
}

/// The Jacobians of a drive log's sample map from the true state `x0` over one sample of `dt`
/// [s] with the command `u` held and the loop's current at `current` [A] (a loop of finite
/// bandwidth only): ∂F/∂x (over the joints' states and the loop's current), ∂F/∂(θ, drive) (over
/// `free` and the drive's free parameters), ∂F/∂w of the torque noise w [N·m] on the arm.
fn linearise_drive(
    p: &Parameters,
    drive: &DriveBound,
    (x0, x1, u, dt): (&State, &State, f64, f64),
    current: f64,
    free: &[ParameterId],
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let steps = substeps(p, x0, x1, dt, false);
    let h = dt / steps as f64;
    let mut pd: Parameters<DD> = p.map(DD::constant);
    for id in ParameterId::ALL {
        pd[id] = DD::variable(p[id], N_STATES + 1 + id.index());
    }
    let mut dd = Drive { kind: drive.drive.kind, parameters: drive.drive.parameters.map(DD::constant) };
    for (k, id) in DriveParameterId::ALL.into_iter().enumerate() {
        dd.parameters[id] = DD::variable(drive.drive.parameters[id], N_STATES + 1 + N_PARAMETERS + k);
    }
    let mut x: State<DD> = core::array::from_fn(|i| DD::variable(x0[i], i));
    let mut i = DD::variable(current, N_STATES);
    let (u, w) = (DD::constant(u), DD::variable(0.0, NOISE));
    let with_loop = drive.drive.has_current_loop();
    for _ in 0..steps {
        if with_loop {
            (x, i) = disturbed_loop_rk4_step(&pd, &dd, &x, i, u, w, h);
        } else {
            x = rk4_step(|x| state_derivative(&pd, x, dd.torque(u, x[OMEGA0]) + w), &x, h);
        }
    }
    let nx = N_STATES + usize::from(with_loop);
    let value = |r: usize| if r < N_STATES { x[r] } else { i };
    let a = DMatrix::from_fn(nx, nx, |r, c| value(r).du[c]);
    let columns: Vec<usize> = free
        .iter()
        .map(|id| N_STATES + 1 + id.index())
        .chain(drive.free.iter().map(|id| N_STATES + 1 + N_PARAMETERS + *id as usize))
        .collect();
    let fp = DMatrix::from_fn(nx, columns.len(), |r, c| value(r).du[columns[c]]);
    let g = DMatrix::from_fn(nx, 1, |r, _| value(r).du[NOISE]);
    (a, fp, g)
}

/// The Jacobians of the sample map from the true state `x0` over one sample of `dt` [s]
/// with the torque `tau` [N·m] held: ∂F/∂x (over `states`), ∂F/∂θ (over `free`), ∂F/∂τ.
/// `x1` is the true state at the end of the sample; the RK4 steps are refined where a
/// joint rate passes through the Coulomb band between the two.
fn linearise(
    p: &Parameters,
    (x0, x1, tau, dt): (&State, &State, f64, f64),
    locked: bool,
    states: &[usize],
    free: &[ParameterId],
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let substeps = substeps(p, x0, x1, dt, locked);
    let h = dt / substeps as f64;
    let mut pd: Parameters<D> = p.map(D::constant);
    for id in ParameterId::ALL {
        pd[id] = D::variable(p[id], N_STATES + id.index());
    }
    let mut x: State<D> = [D::constant(0.0); N_STATES];
    for i in 0..N_STATES {
        x[i] = D::variable(x0[i], i);
    }
    let u = D::variable(tau, TAU);
    for _ in 0..substeps {
        x = if locked {
            rk4_step(|x| arm_locked_derivative(&pd, x), &x, h)
        } else {
            rk4_step(|x| state_derivative(&pd, x, u), &x, h)
        };
    }
    let nx = states.len();
    let a = DMatrix::from_fn(nx, nx, |i, j| x[states[i]].du[states[j]]);
    let fp = DMatrix::from_fn(nx, free.len(), |i, j| x[states[i]].du[N_STATES + free[j].index()]);
    let g = DMatrix::from_fn(nx, 1, |i, _| x[states[i]].du[TAU]);
    (a, fp, g)
}

/// Diagonal scaling 1/√I_ii of an information matrix, or the error naming the first
/// of `names` whose information is zero.
fn scaling(info: &DMatrix<f64>, name: impl Fn(usize) -> String) -> Result<Vec<f64>, IdentError> {
    (0..info.nrows())
        .map(|i| {
            let d = info[(i, i)];
            if d.is_finite() && d > 0.0 {
                Ok(1.0 / d.sqrt())
            } else {
                Err(IdentError::Solver {
                    stage: "Cramér–Rao bound",
                    message: format!("the log carries no information on {}", name(i)),
                })
            }
        })
        .collect()
}

/// The information on the first `p` unknowns with the others (the drive parameters named
/// `nuisance`, then a log's initial state) eliminated: the Schur complement
/// I_pp − I_px I_xx⁻¹ I_xp, computed in the scaling that gives the whole matrix a unit diagonal.
fn eliminate_states(
    info: &DMatrix<f64>,
    p: usize,
    free: &[ParameterId],
    nuisance: &[&str],
) -> Result<DMatrix<f64>, IdentError> {
    let m = info.nrows();
    let name = |i: usize| match i.checked_sub(p) {
        None => free[i].name().to_string(),
        Some(j) if j < nuisance.len() => format!("the drive's {}", nuisance[j]),
        Some(_) => "the initial state".into(),
    };
    let d = scaling(info, name)?;
    let scaled = DMatrix::from_fn(m, m, |i, j| info[(i, j)] * d[i] * d[j]);
    let spp = scaled.view((0, 0), (p, p)).into_owned();
    let spx = scaled.view((0, p), (p, m - p)).into_owned();
    let sxx = scaled.view((p, p), (m - p, m - p)).into_owned();
    let schur = match sxx.cholesky() {
        Some(ch) => spp - &spx * ch.solve(&spx.transpose()),
        None => {
            return Err(IdentError::Solver {
                stage: "Cramér–Rao bound",
                message: if nuisance.is_empty() {
                    "the log does not determine its own initial state".into()
                } else {
                    format!("the log does not determine its own initial state and the drive's {}", nuisance.join(", "))
                },
            });
        }
    };
    Ok(DMatrix::from_fn(p, p, |i, j| schur[(i, j)] / (d[i] * d[j])))
}

/// The inverse of the parameter information and the square roots of its diagonal, or
/// the error naming the parameters of its near-null directions.
fn invert(info: &DMatrix<f64>, free: &[ParameterId]) -> Result<(DMatrix<f64>, Vec<f64>), IdentError> {
    let p = info.nrows();
    let d = scaling(info, |i| free[i].name().to_string())?;
    let scaled = DMatrix::from_fn(p, p, |i, j| info[(i, j)] * d[i] * d[j]);
    let eig = scaled.clone().symmetric_eigen();
    let max = eig.eigenvalues.iter().copied().fold(0.0, f64::max);
    let mut undetermined: Vec<&str> = Vec::new();
    for (k, &ev) in eig.eigenvalues.iter().enumerate() {
        if !(ev > SINGULAR * max) {
            for j in 0..p {
                if eig.eigenvectors[(j, k)].abs() > 0.3 && !undetermined.contains(&free[j].name()) {
                    undetermined.push(free[j].name());
                }
            }
        }
    }
    let inverse = match (undetermined.is_empty(), scaled.cholesky()) {
        (true, Some(ch)) => ch.inverse(),
        _ => {
            return Err(IdentError::Solver {
                stage: "Cramér–Rao bound",
                message: format!(
                    "the logs do not determine {}: their Fisher information is singular",
                    if undetermined.is_empty() { "the free parameters".to_string() } else { undetermined.join(", ") }
                ),
            });
        }
    };
    let covariance = DMatrix::from_fn(p, p, |i, j| inverse[(i, j)] * d[i] * d[j]);
    let std = (0..p).map(|i| covariance[(i, i)].sqrt()).collect();
    Ok((covariance, std))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::synthesize;
    use ParameterId::*;
    use core::f64::consts::PI;
    use furuta_model::{Excitation, Pulse};

    /// Table I with the friction of the paper's kind of experiment.
    fn rig() -> Parameters {
        Parameters { b0: 3.5e-4, fc0: 1.5e-3, b1: 1.2e-5, fc1: 7e-5, ..Parameters::default() }
    }

    fn pulse(duration: f64, torque_noise: f64) -> SynthSettings {
        SynthSettings {
            parameters: rig(),
            excitation: Excitation::Pulse(Pulse::PAPER),
            duration,
            torque_noise,
            ..SynthSettings::default()
        }
    }

    /// JᵀR⁻¹J of single shooting with J by central differences of the synthetic rig's
    /// own (Dormand–Prince) simulation, without quantisation or noise, the initial state
    /// eliminated: the bound without process noise, computed another way.
    fn direct_bound(s: &SynthSettings, free: &[ParameterId]) -> Vec<f64> {
        let locked = s.arm_locked;
        let exact = SynthSettings { cpr0: None, cpr1: None, torque_noise: 0.0, ..s.clone() };
        let states: &[usize] = if locked { &[THETA1, OMEGA1] } else { &[THETA0, OMEGA0, THETA1, OMEGA1] };
        let outputs = |settings: &SynthSettings| -> Vec<f64> {
            let log = synthesize(settings).unwrap();
            let w0 = 1.0 / (encoder_resolution(f64::from(s.cpr0.unwrap())) / 12f64.sqrt());
            let w1 = 1.0 / (encoder_resolution(f64::from(s.cpr1.unwrap())) / 12f64.sqrt());
            let mut y = Vec::new();
            for k in 0..log.len() {
                if !locked {
                    y.push(log.theta0[k] * w0);
                }
                y.push(log.theta1[k] * w1);
            }
            y
        };
        let mut columns = Vec::new();
        for &id in free {
            let delta = 1e-4 * s.parameters[id];
            let (mut a, mut b) = (exact.clone(), exact.clone());
            a.parameters[id] += delta;
            b.parameters[id] -= delta;
            columns.push((outputs(&a), outputs(&b), 2.0 * delta));
        }
        for &i in states {
            let delta = 1e-6;
            let (mut a, mut b) = (exact.clone(), exact.clone());
            a.initial_state[i] += delta;
            b.initial_state[i] -= delta;
            columns.push((outputs(&a), outputs(&b), 2.0 * delta));
        }
        let rows = columns[0].0.len();
        let j = DMatrix::from_fn(rows, columns.len(), |r, c| (columns[c].0[r] - columns[c].1[r]) / columns[c].2);
        let info = j.transpose() * &j;
        let schur = eliminate_states(&info, free.len(), free, &[]).unwrap();
        invert(&schur, free).unwrap().1
    }

    fn close(a: &[f64], b: &[f64], rtol: f64) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() <= rtol * y.abs())
    }

    #[test]
    fn without_process_noise_it_is_single_shootings_information() {
        let free = [I0, J1, L1, B0, Fc0, B1, Fc1];
        let s = pulse(1.0, 0.0);
        let kf = cramer_rao(&s, &free).unwrap();
        let direct = direct_bound(&s, &free);
        assert!(close(&kf, &direct, 5e-4), "filter {kf:?}\ndirect {direct:?}");
        // A drop test: the state is the pendulum's alone.
        let drop = SynthSettings {
            parameters: rig(),
            arm_locked: true,
            initial_state: [0.0, 0.0, PI + 1.0, 0.0],
            duration: 2.0,
            ..SynthSettings::default()
        };
        let free = [J1, B1, Fc1];
        let kf = cramer_rao(&drop, &free).unwrap();
        let direct = direct_bound(&drop, &free);
        assert!(close(&kf, &direct, 5e-4), "filter {kf:?}\ndirect {direct:?}");
    }

    #[test]
    fn the_bound_shrinks_as_one_over_the_root_of_the_log_length() {
        // A periodic excitation (5 s period) with torque noise: four independent logs of it hold four
        // times the information of one.
        let free = [I0, J1, L1, B0, Fc0];
        let s = |duration: f64, seed: u64| SynthSettings {
            parameters: rig(),
            excitation: Excitation::Multisine { rms: 0.05, f_min: 0.2, f_max: 4.0, count: 20 },
            duration,
            torque_noise: 5e-4,
            seed,
            ..SynthSettings::default()
        };
        let one = bound(&[s(5.0, 1)], &free).unwrap().std;
        let four = bound(&[s(5.0, 1), s(5.0, 2), s(5.0, 3), s(5.0, 4)], &free).unwrap().std;
        let long = bound(&[s(20.0, 1)], &free).unwrap().std;
        for i in 0..free.len() {
            let repeated = one[i] / four[i];
            let longer = one[i] / long[i];
            assert!((1.6..2.5).contains(&repeated), "{}: σ(1 log)/σ(4 logs) = {repeated}", free[i]);
            // One log four times as long: the same order (not exactly 2: the swing of the lightly damped
            // pendulum is not stationary over 20 s, and one initial state is eliminated instead of four).
            assert!((1.5..4.0).contains(&longer), "{}: σ(5 s)/σ(20 s) = {longer}", free[i]);
        }
        // The same log twice is exactly twice the information.
        let twice = bound(&[s(5.0, 1), s(5.0, 1)], &free).unwrap().std;
        assert!(close(&twice, &one.iter().map(|v| v / 2f64.sqrt()).collect::<Vec<_>>(), 1e-9));
    }

    #[test]
    fn the_bound_grows_with_the_torque_noise() {
        let free = [I0, J1, L1, B0, Fc0, B1, Fc1];
        let sigmas: Vec<Vec<f64>> =
            [0.0, 1e-4, 1e-3].iter().map(|&noise| cramer_rao(&pulse(3.0, noise), &free).unwrap()).collect();
        for (i, id) in free.iter().enumerate() {
            assert!(
                sigmas[1][i] > sigmas[0][i] && sigmas[2][i] > sigmas[1][i],
                "{id}: {:?}",
                [sigmas[0][i], sigmas[1][i], sigmas[2][i]]
            );
        }
        // Much more so for the friction, which shows over long stretches of free motion.
        assert!(sigmas[2][6] / sigmas[0][6] > 2.0, "fc1: {} → {}", sigmas[0][6], sigmas[2][6]);
    }

    /// The noise-free response of `p` to the torque `tau` [N·m] held over each sample, as a
    /// truth, from rest hanging; and the log's settings (1 kHz, 3 s).
    fn response(p: &Parameters, tau: impl Fn(f64) -> f64) -> (SynthSettings, Truth) {
        let n = 3001;
        let t: Vec<f64> = (0..n).map(|k| k as f64 * 1e-3).collect();
        let u: Vec<f64> = t.iter().map(|&t| tau(t)).collect();
        let ex = Excitation::from_table(t, u).unwrap();
        let tol = furuta_model::Tolerances::uniform(1e-10).unwrap();
        let tr = furuta_model::simulate(p, [0.0, 0.0, PI, 0.0], &ex, 3.0, 1e-3, tol).unwrap();
        let s = SynthSettings { parameters: *p, duration: 3.0, torque_noise: 1e-3, ..SynthSettings::default() };
        (s, Truth { tau: tr.tau[..n - 1].to_vec(), x: tr.x })
    }

    #[test]
    fn a_drive_log_is_bounded_as_the_torque_log_of_the_same_motion() {
        let free = [I0, J1, L1, B0, Fc0, B1, Fc1];
        let torque = |t: f64| 0.03 * (2.0 * PI * 0.7 * t).sin() + 0.02 * (2.0 * PI * 2.3 * t).sin();
        let (s, truth) = response(&rig(), torque);
        let reference = bound_from_truth(&[(&s, &truth)], &free).unwrap().std;
        // An ideal current loop (τ = km·u) whose commands give the same torques.
        let km = 0.05;
        let current = Truth { tau: truth.tau.iter().map(|t| t / km).collect(), x: truth.x.clone() };
        let drive = DriveBound { drive: Drive::current_drive(km, f64::INFINITY), free: vec![] };
        let got = bound_with_drive(&[(&s, &current)], &free, &drive).unwrap().std;
        assert!(close(&got, &reference, 1e-9), "current drive {got:?}\ntorque {reference:?}");
        // km fitted too: never more information on the model's parameters.
        let with_km = DriveBound { free: vec![DriveParameterId::Km], ..drive };
        let got = bound_with_drive(&[(&s, &current)], &free, &with_km).unwrap().std;
        assert!(got.iter().zip(&reference).all(|(a, b)| *a >= b * (1.0 - 1e-9)), "{got:?}\n{reference:?}");
        assert!(got.iter().zip(&reference).any(|(a, b)| *a > b * 1.01), "km adds no uncertainty: {got:?}");
        // A quasi-static voltage drive, τ = (km/Rm)·v − (km²/Rm)·θ̇0: the torque rig whose arm damping
        // is b0 + km²/Rm, driven by (km/Rm)·v, moves alike, with the same sensitivities.
        let rm = 8.4;
        let back_emf = Parameters { b0: rig().b0 + km * km / rm, ..rig() };
        let (sv, truth_v) = response(&back_emf, torque);
        let reference = bound_from_truth(&[(&sv, &truth_v)], &free).unwrap().std;
        let volts = Truth { tau: truth_v.tau.iter().map(|t| t * rm / km).collect(), x: truth_v.x.clone() };
        let drive = DriveBound { drive: Drive::voltage_drive(km, rm, f64::INFINITY), free: vec![] };
        let s_rig = SynthSettings { parameters: rig(), ..sv.clone() };
        let got = bound_with_drive(&[(&s_rig, &volts)], &free, &drive).unwrap().std;
        assert!(close(&got, &reference, 1e-7), "voltage drive {got:?}\ntorque {reference:?}");
        // A current loop of a bandwidth far above the motion's is the ideal loop.
        let fast = Drive {
            parameters: furuta_model::DriveParameters { wc: 1e5, ..Drive::current_drive(km, f64::INFINITY).parameters },
            ..Drive::current_drive(km, f64::INFINITY)
        };
        let drive = DriveBound { drive: fast, free: vec![] };
        let reference = bound_from_truth(&[(&s, &truth)], &free).unwrap().std;
        let got = bound_with_drive(&[(&s, &current)], &free, &drive).unwrap().std;
        assert!(close(&got, &reference, 1e-3), "fast loop {got:?}\nideal {reference:?}");
        // What a drive bound refuses.
        let drop = SynthSettings { arm_locked: true, ..s.clone() };
        let e = bound_with_drive(&[(&drop, &current)], &free, &with_km).unwrap_err();
        assert!(e.to_string().contains("drop test"), "{e}");
        let twice = DriveBound { free: vec![DriveParameterId::Km, DriveParameterId::Km], ..with_km.clone() };
        assert!(bound_with_drive(&[(&s, &current)], &free, &twice).unwrap_err().to_string().contains("twice"));
        let inductive = Drive {
            parameters: furuta_model::DriveParameters { lm: 1e-3, ..Drive::voltage_drive(km, rm, 10.0).parameters },
            ..Drive::voltage_drive(km, rm, 10.0)
        };
        let e = bound_with_drive(&[(&s, &volts)], &free, &DriveBound { drive: inductive, free: vec![] }).unwrap_err();
        assert!(e.to_string().contains("Lm = 0"), "{e}");
    }

    #[test]
    fn undetermined_and_unusable_cases_are_errors_naming_the_cause() {
        let drop = SynthSettings {
            arm_locked: true,
            initial_state: [0.0, 0.0, PI + 1.0, 0.0],
            duration: 1.0,
            ..pulse(1.0, 0.0)
        };
        let e = cramer_rao(&drop, &[I0, J1]).unwrap_err();
        assert!(e.to_string().contains("no information on I0"), "{e}");
        let e = cramer_rao(&drop, &[J1, L1, B1, Fc1]).unwrap_err();
        assert!(e.to_string().contains("do not determine") && e.to_string().contains("J1"), "{e}");
        let e = cramer_rao(&SynthSettings { cpr1: None, ..pulse(1.0, 0.0) }, &[I0]).unwrap_err();
        assert!(e.to_string().contains("cpr1"), "{e}");
        assert!(cramer_rao(&pulse(1.0, 0.0), &[]).is_err());
        assert!(cramer_rao(&pulse(1.0, 0.0), &[I0, I0]).is_err());
    }
}
