//! Controllers in the loop: an LQR that balances the pendulum upright, the energy-based
//! swing-up of Åström and Furuta that hands over to it, and a closed-loop simulation that
//! samples a controller at its own rate and holds its torque between samples.
//!
//! The LQR is designed in discrete time: the controller runs on a sampled rig (a DAC that
//! holds the torque between samples), so the plant it sees is the zero-order-hold
//! discretisation (Ad, Bd) of the model's linearisation at upright ([`Linearization`], of the
//! parameters without Coulomb friction: [`design_parameters`]), and
//! the discrete Riccati equation of (Ad, Bd, Q, R) gives the gain that is optimal for that
//! sampled plant at any rate, not only at rates fast enough for a continuous design to carry
//! over. The Riccati equation is solved by the structure-preserving doubling algorithm
//! (quadratic convergence, no inverse of Ad needed).
//!
//! The swing-up ("Swinging up a pendulum by energy control", Automatica 36, 2000) pumps the
//! pendulum's energy E = ½ (J1 + m1 l1²) θ̇1² + m1 g l1 (cos θ1 − 1), zero upright at rest,
//! towards E0 = 0 with an arm acceleration a = sat(k (E − E0) sign(θ̇1 cos θ1)); the model's
//! own dynamics turn the acceleration into the torque that makes it, and the torque is
//! saturated at ±τ_max. Near upright it hands over to the LQR.

use crate::dynamics::{accelerations, energy, mass_matrix};
use crate::integrate::{DormandPrince, Tolerances};
use crate::linearize::{Linearization, N_INPUTS};
use crate::params::Parameters;
use crate::simulate::{Hold, MAX_SAMPLES, Trajectory, advance};
use crate::state::{OMEGA0, OMEGA1, THETA0, THETA1};
use crate::{ModelError, N_STATES, State};
use nalgebra::{SMatrix, SVector};

/// A 4×4 matrix over the state.
pub type StateMatrix = SMatrix<f64, N_STATES, N_STATES>;
/// A 4×1 matrix: the input column of the state equation.
pub type InputMatrix = SMatrix<f64, N_STATES, N_INPUTS>;

/// Most controller samples one closed-loop simulation takes (10⁸).
pub const MAX_CONTROL_SAMPLES: f64 = 1e8;

/// The angle `theta` [rad] wrapped into (−π, π]: the distance from 0 the short way round.
pub fn wrap_angle(theta: f64) -> f64 {
    let tau = 2.0 * core::f64::consts::PI;
    let w = theta - tau * (theta / tau).round();
    if w <= -core::f64::consts::PI { w + tau } else { w }
}

/// The state's deviation from upright at rest: both angles wrapped into (−π, π] (the arm's
/// target is the nearest turn with θ0 ≡ 0), the rates as they are.
pub fn upright_error(x: &State) -> State {
    let mut e = *x;
    e[THETA0] = wrap_angle(x[THETA0]);
    e[THETA1] = wrap_angle(x[THETA1]);
    e
}

/// The weights of the LQR cost Σ x_kᵀ Q x_k + R τ_k².
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LqrWeights {
    /// The diagonal of Q, per state: θ0 [1/rad²], θ̇0 [s²/rad²], θ1 [1/rad²], θ̇1 [s²/rad²].
    pub q: [f64; N_STATES],
    /// R [1/(N·m)²].
    pub r: f64,
}

impl Default for LqrWeights {
    /// Q = diag(1, 0.001, 100, 0.01), R = 0.1: the pendulum angle weighted a hundred times
    /// the arm angle, the rates lightly; with Table I a 0.1 rad error upright asks for about
    /// 3 N·m, so a torque limit of 0.2 N·m saturates the first tens of milliseconds.
    fn default() -> Self {
        LqrWeights { q: [1.0, 0.001, 100.0, 0.01], r: 0.1 }
    }
}

/// A discrete-time LQR for the linearisation at upright: τ_k = −K x_k.
#[derive(Debug, Clone, PartialEq)]
pub struct Lqr {
    /// The weights it was designed with.
    pub weights: LqrWeights,
    /// The sample period h [s].
    pub period: f64,
    /// The zero-order-hold discretisation of A at `period`, Ad = e^{A h}.
    pub ad: StateMatrix,
    /// The zero-order-hold discretisation of B at `period`, Bd = ∫₀ʰ e^{A s} ds B [s/(kg·m²)].
    pub bd: InputMatrix,
    /// The stabilising solution P of the discrete Riccati equation
    /// P = Q + Adᵀ P Ad − Adᵀ P Bd (R + Bdᵀ P Bd)⁻¹ Bdᵀ P Ad.
    pub p: StateMatrix,
    /// The gain K = (R + Bdᵀ P Bd)⁻¹ Bdᵀ P Ad, per state: [N·m/rad, N·m·s/rad, N·m/rad, N·m·s/rad].
    pub k: [f64; N_STATES],
}

impl Lqr {
    /// Designs the LQR for the model with parameters `p` linearized at upright
    /// ([`Linearization::upright`] of [`design_parameters`]), sampled every `period` [s]
    /// with the torque held.
    ///
    /// # Errors
    /// [`ModelError::InvalidSetting`] for a period that is not positive and finite, a
    /// negative or non-finite Q entry, an R that is not positive and finite, or when the
    /// Riccati equation has no stabilising solution; [`ModelError::InvalidParameter`] for
    /// invalid parameters.
    pub fn design(p: &Parameters, weights: &LqrWeights, period: f64) -> Result<Lqr, ModelError> {
        p.validate()?;
        if !(period.is_finite() && period > 0.0) {
            return Err(ModelError::InvalidSetting { name: "period", value: period, reason: "must be > 0" });
        }
        if let Some(&q) = weights.q.iter().find(|q| !(q.is_finite() && **q >= 0.0)) {
            return Err(ModelError::InvalidSetting { name: "Q", value: q, reason: "entries must be >= 0" });
        }
        if !(weights.r.is_finite() && weights.r > 0.0) {
            return Err(ModelError::InvalidSetting { name: "R", value: weights.r, reason: "must be > 0" });
        }
        let (ad, bd) = Linearization::upright(&design_parameters(p)).discretize(period);
        let q = StateMatrix::from_diagonal(&SVector::from(weights.q));
        let r = SMatrix::<f64, N_INPUTS, N_INPUTS>::from_element(weights.r);
        let pm = dare(&ad, &bd, &q, &r)?;
        let gain = (r + bd.transpose() * pm * bd)
            .try_inverse()
            .map(|s| s * bd.transpose() * pm * ad)
            .ok_or(ModelError::InvalidSetting { name: "R", value: weights.r, reason: "R + Bdᵀ P Bd is singular" })?;
        let k = core::array::from_fn(|j| gain[(0, j)]);
        let lqr = Lqr { weights: *weights, period, ad, bd, p: pm, k };
        if lqr.closed_loop_spectral_radius() >= 1.0 {
            return Err(ModelError::InvalidSetting {
                name: "LQR",
                value: lqr.closed_loop_spectral_radius(),
                reason: "the Riccati solution does not stabilise the sampled plant (spectral radius of Ad − Bd K)",
            });
        }
        Ok(lqr)
    }

    /// The unsaturated torque −K e [N·m] for the state `x`, with e its deviation from
    /// upright ([`upright_error`]).
    pub fn torque(&self, x: &State) -> f64 {
        let e = upright_error(x);
        -self.k.iter().zip(e).map(|(k, e)| k * e).sum::<f64>()
    }

    /// The largest modulus of the eigenvalues of Ad − Bd K (below 1: the sampled loop is stable).
    pub fn closed_loop_spectral_radius(&self) -> f64 {
        let k = SMatrix::<f64, N_INPUTS, N_STATES>::from_row_slice(&self.k);
        (self.ad - self.bd * k).complex_eigenvalues().iter().fold(0.0, |m, z| m.max(z.norm()))
    }
}

/// The parameters the LQR is designed with: `p` without its Coulomb friction (fc0 = fc1 = 0),
/// the viscous friction (b0, b1 [N·m·s/rad]) kept.
///
/// The smooth Coulomb law fc·tanh(θ̇/eps) has the slope fc/eps at rest, so the linearisation
/// at upright with it sees a damping fc/eps [N·m·s/rad] (0.3 N·m·s/rad for fc0 = 3 mN·m,
/// eps = 0.01 rad/s, 750 times b0 = 4e-4) that holds only while |θ̇| < eps [rad/s]; eps is the
/// law's regularisation, not a property of the rig (Coulomb friction proper has no slope at
/// rest), so that damping is an artefact. Beyond eps the law is a bounded torque ±fc [N·m]
/// with no slope at all. A gain designed on the slope counts on damping that a moving arm
/// does not have and loses the pendulum it catches from a swing (the test
/// `a_gain_designed_on_the_coulomb_slope_loses_the_catch` shows it); designed without it,
/// the gain sees the Coulomb torque as a bounded disturbance that the loop rejects (at rest
/// it can hold the arm a little off θ0 = 0, where |K e| < fc0).
pub fn design_parameters(p: &Parameters) -> Parameters {
    Parameters { fc0: 0.0, fc1: 0.0, ..*p }
}

/// The stabilising solution P of the discrete algebraic Riccati equation
/// P = Q + Aᵀ P A − Aᵀ P B (R + Bᵀ P B)⁻¹ Bᵀ P A, by the structure-preserving doubling
/// algorithm: A₀ = A, G₀ = B R⁻¹ Bᵀ, H₀ = Q, and with W = (I + G H)⁻¹,
/// A' = A W A, G' = G + A W G Aᵀ, H' = H + Aᵀ H W A; H converges quadratically to P.
///
/// # Errors
/// [`ModelError::InvalidSetting`] when R or I + G H is singular or H does not converge
/// within 100 doublings (no stabilising solution).
pub fn dare(
    a: &StateMatrix,
    b: &InputMatrix,
    q: &StateMatrix,
    r: &SMatrix<f64, N_INPUTS, N_INPUTS>,
) -> Result<StateMatrix, ModelError> {
    let not_converged = |value: f64| ModelError::InvalidSetting {
        name: "LQR",
        value,
        reason: "the discrete Riccati equation has no stabilising solution (doubling did not converge)",
    };
    let r_inv =
        r.try_inverse().ok_or(ModelError::InvalidSetting { name: "R", value: r[(0, 0)], reason: "singular" })?;
    let (mut ak, mut gk, mut hk) = (*a, b * r_inv * b.transpose(), *q);
    for _ in 0..100 {
        let w = (StateMatrix::identity() + gk * hk).try_inverse().ok_or_else(|| not_converged(f64::NAN))?;
        let a_next = ak * w * ak;
        let g_next = gk + ak * w * gk * ak.transpose();
        let h_next = hk + ak.transpose() * hk * w * ak;
        let change = (h_next - hk).norm();
        (ak, gk, hk) = (a_next, g_next, h_next);
        if !change.is_finite() {
            return Err(not_converged(change));
        }
        if change <= 1e-13 * hk.norm() {
            return Ok((hk + hk.transpose()) * 0.5);
        }
    }
    Err(not_converged((ak).norm()))
}

/// A controller sampled in the loop: given the measured state, the torque to hold until its
/// next sample.
pub trait Controller {
    /// The torque τ [N·m] to hold from now until the next sample, for the state `x`
    /// (θ0 \[rad\], θ̇0 [rad/s], θ1 \[rad\], θ̇1 [rad/s]).
    fn torque(&mut self, x: &State) -> f64;
    /// Whether the controller is balancing the pendulum (the LQR acts) after its last sample.
    fn balancing(&self) -> bool;
}

/// The torque `tau` [N·m] clamped to ±`max` [N·m].
fn saturate(tau: f64, max: f64) -> f64 {
    tau.clamp(-max, max)
}

/// The LQR alone, its torque saturated at ±`max_torque`.
#[derive(Debug, Clone, PartialEq)]
pub struct Balance {
    /// The regulator.
    pub lqr: Lqr,
    /// The torque limit τ_max [N·m].
    pub max_torque: f64,
}

impl Controller for Balance {
    fn torque(&mut self, x: &State) -> f64 {
        saturate(self.lqr.torque(x), self.max_torque)
    }

    fn balancing(&self) -> bool {
        true
    }
}

/// The settings of the energy-based swing-up and its hand-over to the LQR.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwingUpSettings {
    /// The torque limit τ_max [N·m], on the swing-up and the LQR alike.
    pub max_torque: f64,
    /// The arm acceleration limit of the energy law, a_max [rad/s²] (Åström and Furuta's
    /// n·g at the pivot, divided by L0).
    pub max_acceleration: f64,
    /// The energy gain k [rad/(s²·J)]: a = sat(k (E − E0) sign(θ̇1 cos θ1)).
    pub energy_gain: f64,
    /// The energy target E0 [J] (0: upright at rest).
    pub target_energy: f64,
    /// The arm's position gain k_θ [1/s²] of the term −k_θ θ0 − k_ω θ̇0 that keeps the arm
    /// from drifting (θ0 wrapped to the nearest turn).
    pub arm_position_gain: f64,
    /// The arm's rate gain k_ω [1/s] of that term.
    pub arm_rate_gain: f64,
    /// The LQR takes over when |θ1| (wrapped) falls below this angle [rad].
    pub catch_angle: f64,
    /// The swing-up takes over again when |θ1| (wrapped) exceeds this angle [rad]
    /// (above `catch_angle`: the hysteresis).
    pub release_angle: f64,
}

impl SwingUpSettings {
    /// The defaults for the rig with parameters `p` and the torque limit `max_torque` [N·m]:
    /// a_max = 0.3 g / L0 (a few swings, the arm within half a turn), k such that the law
    /// saturates until the energy error is 10 % of the hanging pendulum's 2 m1 g l1, arm gains
    /// k_θ = 2 s⁻², k_ω = 2 s⁻¹, catch at 0.35 rad, release at 0.7 rad.
    pub fn for_rig(p: &Parameters, max_torque: f64) -> SwingUpSettings {
        let max_acceleration = 0.3 * p.g / p.l0;
        let depth = -energy(p, &[0.0, 0.0, core::f64::consts::PI, 0.0]);
        SwingUpSettings {
            max_torque,
            max_acceleration,
            energy_gain: max_acceleration / (0.1 * depth),
            target_energy: 0.0,
            arm_position_gain: 2.0,
            arm_rate_gain: 2.0,
            catch_angle: 0.35,
            release_angle: 0.7,
        }
    }

    fn validate(&self) -> Result<(), ModelError> {
        let positive = [
            ("max_torque", self.max_torque),
            ("max_acceleration", self.max_acceleration),
            ("energy_gain", self.energy_gain),
            ("catch_angle", self.catch_angle),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(ModelError::InvalidSetting { name, value: v, reason: "must be > 0" });
            }
        }
        for (name, v) in [("arm_position_gain", self.arm_position_gain), ("arm_rate_gain", self.arm_rate_gain)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ModelError::InvalidSetting { name, value: v, reason: "must be >= 0" });
            }
        }
        if !self.target_energy.is_finite() {
            return Err(ModelError::InvalidSetting {
                name: "target_energy",
                value: self.target_energy,
                reason: "must be finite",
            });
        }
        if !(self.release_angle.is_finite() && self.release_angle > self.catch_angle) {
            return Err(ModelError::InvalidSetting {
                name: "release_angle",
                value: self.release_angle,
                reason: "must be above catch_angle",
            });
        }
        Ok(())
    }
}

/// The pendulum's energy E = ½ (J1 + m1 l1²) θ̇1² + m1 g l1 (cos θ1 − 1) [J] in the state
/// `x`: the model's [`energy`] with the arm at rest (zero upright at rest, −2 m1 g l1 hanging).
pub fn pendulum_energy(p: &Parameters, x: &State) -> f64 {
    let mut pendulum = [0.0; N_STATES];
    pendulum[THETA1] = x[THETA1];
    pendulum[OMEGA1] = x[OMEGA1];
    energy(p, &pendulum)
}

/// The torque τ [N·m] that gives the arm the acceleration `a` [rad/s²] in the state `x`,
/// through the model's dynamics: its θ̈0 is affine in τ, θ̈0(τ) = θ̈0(0) + (M⁻¹)₀₀ τ, with
/// M the model's mass matrix (friction, Coriolis and the pendulum's reaction included).
pub fn arm_torque(p: &Parameters, x: &State, a: f64) -> f64 {
    let (free, _) = accelerations(p, x[THETA1], x[OMEGA0], x[OMEGA1], 0.0);
    let per_torque = mass_matrix(p, x[THETA1]).solve(1.0, 0.0).0;
    (a - free) / per_torque
}

/// Åström and Furuta's energy swing-up, handing over to an LQR near upright (with hysteresis).
#[derive(Debug, Clone, PartialEq)]
pub struct SwingUp {
    /// The model's parameters (energy, mass matrix, dynamics).
    pub params: Parameters,
    /// The swing-up's settings.
    pub settings: SwingUpSettings,
    /// The regulator that catches and balances the pendulum.
    pub lqr: Lqr,
    /// Whether the LQR acts (set when |θ1| < catch_angle, cleared when |θ1| > release_angle).
    balancing: bool,
}

impl SwingUp {
    /// A swing-up for the model with parameters `p` handing over to `lqr`, starting in the
    /// swing-up mode.
    ///
    /// # Errors
    /// [`ModelError::InvalidSetting`] for settings out of range (a limit, gain or angle
    /// not positive, the release angle not above the catch angle);
    /// [`ModelError::InvalidParameter`] for invalid parameters.
    pub fn new(p: &Parameters, settings: SwingUpSettings, lqr: Lqr) -> Result<SwingUp, ModelError> {
        p.validate()?;
        settings.validate()?;
        Ok(SwingUp { params: *p, settings, lqr, balancing: false })
    }

    /// The arm acceleration a [rad/s²] of the energy law with the arm term, in the state `x`:
    /// sat_{a_max}(k (E − E0) sign(θ̇1 cos θ1)) − k_θ θ0 − k_ω θ̇0. At exact rest the sign is
    /// taken as +1, so the law starts the pendulum itself (the kick) with a full push.
    pub fn arm_acceleration(&self, x: &State) -> f64 {
        let s = &self.settings;
        let e = pendulum_energy(&self.params, x) - s.target_energy;
        let sign = if x[OMEGA1] * x[THETA1].cos() >= 0.0 { 1.0 } else { -1.0 };
        let pump = (s.energy_gain * e * sign).clamp(-s.max_acceleration, s.max_acceleration);
        pump - s.arm_position_gain * wrap_angle(x[THETA0]) - s.arm_rate_gain * x[OMEGA0]
    }
}

impl Controller for SwingUp {
    fn torque(&mut self, x: &State) -> f64 {
        let off = wrap_angle(x[THETA1]).abs();
        if self.balancing && off > self.settings.release_angle {
            self.balancing = false;
        } else if !self.balancing && off < self.settings.catch_angle {
            self.balancing = true;
        }
        let tau =
            if self.balancing { self.lqr.torque(x) } else { arm_torque(&self.params, x, self.arm_acceleration(x)) };
        saturate(tau, self.settings.max_torque)
    }

    fn balancing(&self) -> bool {
        self.balancing
    }
}

/// A closed-loop run: the trajectory on the output grid and the controller's mode there.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ClosedLoopRun {
    /// Times [s], the torque [N·m] held from each output sample, and the states there.
    pub trajectory: Trajectory,
    /// Whether the LQR was acting at each output sample ([`Controller::balancing`] after the
    /// controller's latest sample).
    pub balancing: Vec<bool>,
}

/// Simulates the model with parameters `p` under `controller` from `x0` at t = 0 to `stop`
/// [s]: the controller is sampled every `period` [s] (from t = 0) and its torque held
/// between samples (zero-order hold), the model integrated by [`advance`] across every
/// sample; the output is sampled every `step` [s] and at `stop`.
///
/// # Errors
/// [`ModelError::InvalidSetting`] for a step or period not positive, a stop time not ≥ 0,
/// more than [`MAX_SAMPLES`] output samples or [`MAX_CONTROL_SAMPLES`] controller samples,
/// or a controller torque that is not finite; [`ModelError::InvalidParameter`] for invalid
/// parameters; any error of the integrator.
pub fn simulate_closed_loop(
    p: &Parameters,
    controller: &mut dyn Controller,
    x0: State,
    stop: f64,
    step: f64,
    period: f64,
    tol: Tolerances,
) -> Result<ClosedLoopRun, ModelError> {
    p.validate()?;
    for (name, v) in [("step", step), ("period", period)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(ModelError::InvalidSetting { name, value: v, reason: "must be > 0" });
        }
    }
    if !(stop.is_finite() && stop >= 0.0) {
        return Err(ModelError::InvalidSetting { name: "stop", value: stop, reason: "must be >= 0" });
    }
    if stop / step >= MAX_SAMPLES as f64 {
        return Err(ModelError::InvalidSetting {
            name: "stop / step",
            value: stop / step,
            reason: "more samples than one simulation returns (5 million)",
        });
    }
    if stop / period >= MAX_CONTROL_SAMPLES {
        return Err(ModelError::InvalidSetting {
            name: "stop / period",
            value: stop / period,
            reason: "more controller samples than one simulation takes (1e8)",
        });
    }
    if !x0.iter().all(|v| v.is_finite()) {
        return Err(ModelError::NonFiniteState { time: 0.0 });
    }
    let whole = (stop / step * (1.0 + 1e-12)).floor() as usize;
    let partial = stop - whole as f64 * step > 1e-9 * step;
    let n = whole + usize::from(partial);
    let out_time = |k: usize| if k > whole { stop } else { (k as f64 * step).min(stop) };
    // Two instants closer than this are one (an output sample that is also a controller sample).
    let same = 1e-9 * step.min(period);
    let sample = |controller: &mut dyn Controller, x: &State, t: f64| -> Result<f64, ModelError> {
        let tau = controller.torque(x);
        if tau.is_finite() {
            Ok(tau)
        } else {
            Err(ModelError::InvalidSetting {
                name: "controller torque",
                value: t,
                reason: "is not finite at this time",
            })
        }
    };
    let mut dp = DormandPrince::new(tol);
    let mut run = ClosedLoopRun::default();
    run.trajectory.t.reserve(n + 1);
    run.trajectory.tau.reserve(n + 1);
    run.trajectory.x.reserve(n + 1);
    run.balancing.reserve(n + 1);
    let mut x = x0;
    let mut tau = sample(controller, &x, 0.0)?;
    let mut t = 0.0;
    let mut j = 1usize; // the next controller sample, at j·period
    let push = |run: &mut ClosedLoopRun, t: f64, tau: f64, x: State, balancing: bool| {
        run.trajectory.t.push(t);
        run.trajectory.tau.push(tau);
        run.trajectory.x.push(x);
        run.balancing.push(balancing);
    };
    push(&mut run, 0.0, tau, x, controller.balancing());
    let mut k = 1usize;
    while k <= n {
        let t_out = out_time(k);
        let t_ctl = j as f64 * period;
        if t_ctl < t_out - same {
            advance(&mut dp, p, &mut x, Hold { t0: t, t1: t_ctl, u: tau }, false)?;
            t = t_ctl;
            tau = sample(controller, &x, t)?;
            j += 1;
        } else {
            advance(&mut dp, p, &mut x, Hold { t0: t, t1: t_out, u: tau }, false)?;
            t = t_out;
            if (t_ctl - t_out).abs() <= same {
                tau = sample(controller, &x, t)?;
                j += 1;
            }
            push(&mut run, t, tau, x, controller.balancing());
            k += 1;
        }
    }
    Ok(run)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::state_derivative;
    use crate::table1;

    /// Table I with the friction of a worn rig (the identification's example rig).
    fn with_friction() -> Parameters {
        Parameters { b0: 4e-4, fc0: 3e-3, b1: 2e-5, fc1: 1e-4, ..table1() }
    }

    #[test]
    fn wrapping_takes_the_short_way_round() {
        use core::f64::consts::PI;
        for (theta, w) in [(0.0, 0.0), (PI, PI), (-PI, PI), (2.0 * PI - 0.1, -0.1), (-7.0 * PI + 0.2, -PI + 0.2)] {
            assert!((wrap_angle(theta) - w).abs() < 1e-12, "{theta} -> {} not {w}", wrap_angle(theta));
        }
    }

    /// The Riccati solution satisfies its equation, and K is the optimal gain it gives,
    /// checked against a plain fixed-point iteration of the Riccati difference equation.
    #[test]
    fn riccati_solution_satisfies_the_equation_and_matches_the_iteration() {
        for p in [table1(), with_friction()] {
            let w = LqrWeights::default();
            let lqr = Lqr::design(&p, &w, 1e-3).unwrap();
            let (a, b, pm) = (lqr.ad, lqr.bd, lqr.p);
            let q = StateMatrix::from_diagonal(&SVector::from(w.q));
            let s = w.r + (b.transpose() * pm * b)[(0, 0)];
            let residual = q + a.transpose() * pm * a - a.transpose() * pm * b * (b.transpose() * pm * a) / s - pm;
            assert!(residual.norm() <= 1e-9 * pm.norm(), "residual {:e} of |P| {:e}", residual.norm(), pm.norm());
            // The Riccati difference equation from P = Q, iterated long enough to settle.
            let mut it = q;
            for _ in 0..200_000 {
                let s = w.r + (b.transpose() * it * b)[(0, 0)];
                it = q + a.transpose() * it * a - a.transpose() * it * b * (b.transpose() * it * a) / s;
            }
            assert!((it - pm).norm() <= 1e-6 * pm.norm(), "{:e}", (it - pm).norm() / pm.norm());
            assert!(lqr.closed_loop_spectral_radius() < 1.0);
        }
    }

    #[test]
    fn bad_weights_and_periods_are_refused() {
        let p = table1();
        for (w, h) in [
            (LqrWeights { r: 0.0, ..LqrWeights::default() }, 1e-3),
            (LqrWeights { q: [1.0, -1.0, 1.0, 1.0], ..LqrWeights::default() }, 1e-3),
            (LqrWeights::default(), 0.0),
            (LqrWeights::default(), f64::NAN),
        ] {
            assert!(Lqr::design(&p, &w, h).is_err(), "{w:?} {h}");
        }
    }

    /// The torque that arm_torque asks for gives the arm that acceleration in the model.
    #[test]
    fn arm_torque_makes_the_asked_acceleration() {
        let p = with_friction();
        for x in [[0.3, 2.0, 2.5, -3.0], [-1.0, -8.0, 0.4, 5.0], [0.0, 0.0, core::f64::consts::PI, 0.0]] {
            for a in [-120.0, 0.0, 35.0] {
                let tau = arm_torque(&p, &x, a);
                let got = state_derivative(&p, &x, tau)[OMEGA0];
                assert!((got - a).abs() <= 1e-9 * a.abs().max(1.0), "{got} vs {a}");
            }
        }
    }

    /// The energy law raises the pendulum's energy while it pumps: dE/dt > 0 below the
    /// target (with the arm term off and no friction, dE/dt = −m1 L0 l1 cos θ1 θ̇1 θ̈0 plus
    /// the arm's centrifugal share, which is zero with the arm at rest).
    #[test]
    fn the_energy_law_pumps_energy_in() {
        let p = table1();
        let lqr = Lqr::design(&p, &LqrWeights::default(), 1e-3).unwrap();
        let settings =
            SwingUpSettings { arm_position_gain: 0.0, arm_rate_gain: 0.0, ..SwingUpSettings::for_rig(&p, 10.0) };
        let mut c = SwingUp::new(&p, settings, lqr).unwrap();
        for x in [[0.0, 0.0, 2.5, 1.0], [0.0, 0.0, 2.5, -1.0], [0.0, 0.0, -2.0, 3.0], [0.0, 0.0, 3.0, 0.0]] {
            let tau = c.torque(&x);
            let d = state_derivative(&p, &x, tau);
            let h = 1e-6;
            let e = |s: f64| pendulum_energy(&p, &core::array::from_fn(|i| x[i] + s * d[i]));
            let rate = (e(h) - e(-h)) / (2.0 * h);
            if x[OMEGA1] == 0.0 {
                // At rest dE/dt = 0 whatever the torque: the law kicks with the full push.
                let a = c.arm_acceleration(&x);
                assert!((a.abs() - settings.max_acceleration).abs() <= 1e-12 * a.abs(), "{x:?}: kick {a}");
                assert!(tau != 0.0, "{x:?}");
            } else {
                assert!(rate > 0.0, "{x:?}: dE/dt = {rate}");
            }
            assert!(!c.balancing());
        }
    }

    #[test]
    fn hand_over_has_hysteresis() {
        let p = table1();
        let lqr = Lqr::design(&p, &LqrWeights::default(), 1e-3).unwrap();
        let s = SwingUpSettings::for_rig(&p, 0.2);
        let mut c = SwingUp::new(&p, s, lqr).unwrap();
        let at = |theta1: f64| [0.0, 0.0, theta1, 0.0];
        c.torque(&at(0.5 * (s.catch_angle + s.release_angle)));
        assert!(!c.balancing(), "between the angles, swinging up stays swinging up");
        c.torque(&at(2.0 * core::f64::consts::PI - 0.5 * s.catch_angle));
        assert!(c.balancing(), "within the catch angle (one turn on) the LQR takes over");
        c.torque(&at(0.5 * (s.catch_angle + s.release_angle)));
        assert!(c.balancing(), "between the angles, balancing stays balancing");
        c.torque(&at(-1.1 * s.release_angle));
        assert!(!c.balancing(), "beyond the release angle the swing-up takes over again");
    }

    #[test]
    fn torque_is_saturated() {
        let p = with_friction();
        let lqr = Lqr::design(&p, &LqrWeights::default(), 1e-3).unwrap();
        let mut c = SwingUp::new(&p, SwingUpSettings::for_rig(&p, 0.05), lqr.clone()).unwrap();
        let mut b = Balance { lqr, max_torque: 0.05 };
        for x in [[0.0, 0.0, core::f64::consts::PI, 0.0], [0.0, 30.0, 0.2, 5.0], [2.0, -30.0, 1.0, -9.0]] {
            assert!(c.torque(&x).abs() <= 0.05);
            assert!(b.torque(&x).abs() <= 0.05);
        }
    }

    /// The LQR from 0.1 rad off upright on the nonlinear model with friction settles, and the
    /// closed loop's output grid and held torques are those asked for.
    #[test]
    fn lqr_balances_the_nonlinear_model() {
        let p = with_friction();
        let lqr = Lqr::design(&p, &LqrWeights::default(), 1e-3).unwrap();
        let mut c = Balance { lqr, max_torque: 0.2 };
        let run =
            simulate_closed_loop(&p, &mut c, [0.0, 0.0, 0.1, 0.0], 3.0, 2e-3, 1e-3, Tolerances::default()).unwrap();
        let tr = &run.trajectory;
        assert_eq!(tr.t.len(), 1501);
        assert!((tr.t[1500] - 3.0).abs() < 1e-12);
        for (t, x) in tr.t.iter().zip(&tr.x) {
            if *t >= 2.0 {
                assert!(x[THETA1].abs() <= 1e-3, "t = {t}: θ1 = {}", x[THETA1]);
            }
        }
        assert!(tr.tau.iter().all(|tau| tau.abs() <= 0.2));
    }

    /// Zero-order hold: between two controller samples the torque is constant, so a run
    /// sampled at 100 Hz and written at 1 kHz holds each torque for ten rows, and equals the
    /// open-loop integration of those held torques.
    #[test]
    fn the_torque_is_held_between_controller_samples() {
        let p = with_friction();
        let lqr = Lqr::design(&p, &LqrWeights::default(), 1e-2).unwrap();
        let mut c = Balance { lqr, max_torque: 0.2 };
        let x0 = [0.0, 0.0, 0.05, 0.0];
        let tol = Tolerances::uniform(1e-12).unwrap();
        let run = simulate_closed_loop(&p, &mut c, x0, 0.5, 1e-3, 1e-2, tol).unwrap();
        let tr = &run.trajectory;
        for k in 0..tr.t.len() - 1 {
            if k % 10 != 0 {
                assert_eq!(tr.tau[k], tr.tau[k - 1], "row {k}");
            }
        }
        let mut dp = DormandPrince::new(tol);
        let mut x = x0;
        for k in 0..50 {
            let hold = Hold { t0: k as f64 * 1e-2, t1: (k + 1) as f64 * 1e-2, u: tr.tau[10 * k] };
            advance(&mut dp, &p, &mut x, hold, false).unwrap();
        }
        for i in 0..N_STATES {
            assert!((x[i] - tr.x[500][i]).abs() < 1e-9, "{i}: {} vs {}", x[i], tr.x[500][i]);
        }
    }

    /// The arm term keeps the arm within half a turn of its start through the swing-up and
    /// the catch; without it the arm wanders off further.
    #[test]
    fn the_arm_term_keeps_the_arm_from_drifting() {
        let p = with_friction();
        let lqr = Lqr::design(&p, &LqrWeights::default(), 1e-3).unwrap();
        let x0 = [0.0, 0.0, core::f64::consts::PI, 0.0];
        let arm_travel = |settings: SwingUpSettings| {
            let mut c = SwingUp::new(&p, settings, lqr.clone()).unwrap();
            let run = simulate_closed_loop(&p, &mut c, x0, 10.0, 1e-3, 1e-3, Tolerances::default()).unwrap();
            run.trajectory.x.iter().fold(0.0f64, |m, x| m.max(x[THETA0].abs()))
        };
        let with = arm_travel(SwingUpSettings::for_rig(&p, 0.2));
        let without = arm_travel(SwingUpSettings {
            arm_position_gain: 0.0,
            arm_rate_gain: 0.0,
            ..SwingUpSettings::for_rig(&p, 0.2)
        });
        assert!(with < core::f64::consts::PI, "the arm went {with} rad from its start");
        assert!(without > 1.5 * with, "without the arm term: {without} rad, with it {with} rad");
    }

    #[test]
    fn swing_up_from_rest_is_caught() {
        let p = with_friction();
        let lqr = Lqr::design(&p, &LqrWeights::default(), 1e-3).unwrap();
        let mut c = SwingUp::new(&p, SwingUpSettings::for_rig(&p, 0.2), lqr).unwrap();
        let x0 = [0.0, 0.0, core::f64::consts::PI, 0.0];
        let run = simulate_closed_loop(&p, &mut c, x0, 10.0, 1e-3, 1e-3, Tolerances::default()).unwrap();
        let tr = &run.trajectory;
        let last_out = tr.x.iter().rposition(|x| wrap_angle(x[THETA1]).abs() > 0.1).unwrap_or(0);
        assert!(tr.t[last_out] < 8.0, "upright only from {} s", tr.t[last_out]);
        assert!(run.balancing[tr.t.len() - 1]);
        assert!(tr.tau.iter().all(|tau| tau.abs() <= 0.2));
        assert!(tr.tau[0] != 0.0, "from exact rest the law starts the pendulum itself");
    }
    /// Why the design drops the Coulomb friction: the gain designed on the linearisation
    /// with the tanh law's slope fc/eps at rest (a damping the moving rig does not have)
    /// loses the pendulum the swing-up hands over, where the gain of [`design_parameters`]
    /// catches it.
    #[test]
    fn a_gain_designed_on_the_coulomb_slope_loses_the_catch() {
        let p = with_friction();
        let w = LqrWeights::default();
        let h = 1e-3;
        let (ad, bd) = Linearization::upright(&p).discretize(h);
        let q = StateMatrix::from_diagonal(&SVector::from(w.q));
        let r = SMatrix::<f64, N_INPUTS, N_INPUTS>::from_element(w.r);
        let pm = dare(&ad, &bd, &q, &r).unwrap();
        let gain = (r + bd.transpose() * pm * bd).try_inverse().unwrap() * bd.transpose() * pm * ad;
        let on_slope = Lqr { weights: w, period: h, ad, bd, p: pm, k: core::array::from_fn(|j| gain[(0, j)]) };
        let designed = Lqr::design(&p, &w, h).unwrap();
        assert!(on_slope.closed_loop_spectral_radius() < 1.0, "stable on its own linear model");
        let x0 = [0.0, 0.0, core::f64::consts::PI, 0.0];
        let upright_at_end = |lqr: Lqr| {
            let mut c = SwingUp::new(&p, SwingUpSettings::for_rig(&p, 0.2), lqr).unwrap();
            let run = simulate_closed_loop(&p, &mut c, x0, 14.0, 1e-3, h, Tolerances::default()).unwrap();
            wrap_angle(run.trajectory.x.last().unwrap()[THETA1]).abs() < 0.1
        };
        assert!(upright_at_end(designed), "the design without the Coulomb slope catches the pendulum");
        assert!(
            !upright_at_end(on_slope),
            "the design on the Coulomb slope catches it too ([`design_parameters`]' reason no longer holds)"
        );
    }
}
