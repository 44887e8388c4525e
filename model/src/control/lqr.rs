//! The discrete-time LQR that balances the pendulum upright: its design on the
//! zero-order-hold discretisation of the linearisation at upright (the discrete Riccati
//! equation by the structure-preserving doubling algorithm), and [`Balance`], the LQR alone
//! as a controller.
//!
//! On a rig with a drive the LQR's input is the drive's command (current command \[A\] or
//! voltage \[V\]): it is designed on the linearisation through the drive's quasi-static model
//! (the ideal current loop, the motor without inductance: 4 states, the voltage drive's
//! back-EMF damping km²/Rm in A), even where the rig's drive has a current state (wc > 0,
//! Lm > 0): the QUBE-Servo 2's Lm/Rm = 0.14 ms is far below a 1 ms sample, so the current
//! settles within each sample and the quasi-static design holds; the closed loop itself
//! integrates the full drive. The input weight is R·(∂τ/∂u)² ([`Lqr::input_weight`]), so
//! the cost weighs the torque the command makes as the torque design weighs the torque.

use super::controller::{Controller, saturate};
use crate::drive::Drive;
use crate::dual::Dual;
use crate::error::ModelError;
use crate::linearize::{Coulomb, Linearization, N_INPUTS};
use crate::params::Parameters;
use crate::state::{N as N_STATES, State, THETA0, THETA1};
use nalgebra::{SMatrix, SVector};

/// A 4×4 matrix over the state.
pub type StateMatrix = SMatrix<f64, N_STATES, N_STATES>;
/// A 4×1 matrix: the input column of the state equation.
pub type InputMatrix = SMatrix<f64, N_STATES, N_INPUTS>;

/// The angle `theta` \[rad\] wrapped into (−π, π]: the distance from 0 the short way round.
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

/// The weights of the LQR cost Σ x_kᵀ Q x_k + R τ_k² (on a drive rig τ_k is the torque the
/// command u_k makes at rest, (∂τ/∂u)·u_k).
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

/// A discrete-time LQR for the linearisation at upright: u_k = −K x_k, u the torque τ [N·m]
/// or a drive's command (current command \[A\], voltage \[V\]).
#[derive(Debug, Clone, PartialEq)]
pub struct Lqr {
    /// The weights it was designed with.
    pub weights: LqrWeights,
    /// The sample period h \[s\].
    pub period: f64,
    /// The drive it was designed through, quasi-static ([`Drive::quasi_static`]); [`Drive::TORQUE`] for a torque rig.
    pub drive: Drive,
    /// The weight R_u = R·(∂τ/∂u)² of the input in the cost [1/(N·m)², 1/A², 1/V²]:
    /// ∂τ/∂u = 1 for the torque, km [N·m/A] for a current command, km/Rm [N·m/V] for a voltage.
    pub input_weight: f64,
    /// The zero-order-hold discretisation of A at `period`, Ad = e^{A h}.
    pub ad: StateMatrix,
    /// The zero-order-hold discretisation of B at `period`, Bd = ∫₀ʰ e^{A s} ds B [s/(kg·m²)].
    pub bd: InputMatrix,
    /// The stabilising solution P of the discrete Riccati equation
    /// P = Q + Adᵀ P Ad − Adᵀ P Bd (R + Bdᵀ P Bd)⁻¹ Bdᵀ P Ad.
    pub p: StateMatrix,
    /// The gain K = (R_u + Bdᵀ P Bd)⁻¹ Bdᵀ P Ad, per state: [N·m/rad, N·m·s/rad, N·m/rad,
    /// N·m·s/rad] (A/… or V/… through a drive).
    pub k: [f64; N_STATES],
}

impl Lqr {
    /// Designs the LQR for the torque-driven model with parameters `p` linearized at upright
    /// without the Coulomb slope ([`Coulomb::SlopeDropped`]; the same as [`design_parameters`]
    /// at rest), sampled every `period` \[s\] with the torque held.
    ///
    /// # Errors
    /// [`ModelError::InvalidSetting`] for a period that is not positive and finite, a
    /// negative or non-finite Q entry, an R that is not positive and finite, or when the
    /// Riccati equation has no stabilising solution; [`ModelError::InvalidParameter`] for
    /// invalid parameters.
    pub fn design(p: &Parameters, weights: &LqrWeights, period: f64) -> Result<Lqr, ModelError> {
        Lqr::design_through(p, &Drive::TORQUE, weights, period)
    }

    /// [`Lqr::design`] through `drive`: the input is the drive's command, held over each
    /// sample, the design on the quasi-static drive (see the module's doc) with the input
    /// weight R·(∂τ/∂u)².
    ///
    /// # Errors
    /// Those of [`Lqr::design`], and [`ModelError::InvalidParameter`] for invalid drive parameters.
    pub fn design_through(p: &Parameters, drive: &Drive, weights: &LqrWeights, period: f64) -> Result<Lqr, ModelError> {
        p.validate()?;
        drive.validate_with_current()?;
        let drive = drive.quasi_static();
        if !(period.is_finite() && period > 0.0) {
            return Err(ModelError::InvalidSetting { name: "period", value: period, reason: "must be > 0" });
        }
        if let Some(&q) = weights.q.iter().find(|q| !(q.is_finite() && **q >= 0.0)) {
            return Err(ModelError::InvalidSetting { name: "Q", value: q, reason: "entries must be >= 0" });
        }
        if !(weights.r.is_finite() && weights.r > 0.0) {
            return Err(ModelError::InvalidSetting { name: "R", value: weights.r, reason: "must be > 0" });
        }
        let lin = Linearization::with_drive(p, &drive, &[0.0; N_STATES], 0.0, Coulomb::SlopeDropped);
        let (ad, bd) = lin.discretize(period);
        let (ad, bd) = (StateMatrix::from_fn(|i, j| ad[(i, j)]), InputMatrix::from_fn(|i, j| bd[(i, j)]));
        let lifted = Drive { kind: drive.kind, parameters: drive.parameters.map(Dual::<1>::constant) };
        let per_input = lifted.torque(Dual::variable(0.0, 0), Dual::constant(0.0)).du[0];
        let input_weight = weights.r * per_input * per_input;
        let q = StateMatrix::from_diagonal(&SVector::from(weights.q));
        let r = SMatrix::<f64, N_INPUTS, N_INPUTS>::from_element(input_weight);
        let pm = dare(&ad, &bd, &q, &r)?;
        let gain = (r + bd.transpose() * pm * bd)
            .try_inverse()
            .map(|s| s * bd.transpose() * pm * ad)
            .ok_or(ModelError::InvalidSetting { name: "R", value: weights.r, reason: "R + Bdᵀ P Bd is singular" })?;
        let k = core::array::from_fn(|j| gain[(0, j)]);
        let lqr = Lqr { weights: *weights, period, drive, input_weight, ad, bd, p: pm, k };
        if lqr.closed_loop_spectral_radius() >= 1.0 {
            return Err(ModelError::InvalidSetting {
                name: "LQR",
                value: lqr.closed_loop_spectral_radius(),
                reason: "the Riccati solution does not stabilise the sampled plant (spectral radius of Ad − Bd K)",
            });
        }
        Ok(lqr)
    }

    /// The unsaturated input −K e (τ [N·m], or the drive's command \[A\] or \[V\]) for the state
    /// `x`, with e its deviation from upright ([`upright_error`]).
    pub fn input(&self, x: &State) -> f64 {
        let e = upright_error(x);
        -self.k.iter().zip(e).map(|(k, e)| k * e).sum::<f64>()
    }

    /// The largest modulus of the eigenvalues of Ad − Bd K (below 1: the sampled loop is stable).
    pub fn closed_loop_spectral_radius(&self) -> f64 {
        let k = SMatrix::<f64, N_INPUTS, N_STATES>::from_row_slice(&self.k);
        (self.ad - self.bd * k).complex_eigenvalues().iter().fold(0.0, |m, z| m.max(z.norm()))
    }
}

/// `p` without its Coulomb friction (fc0 = fc1 = 0), the viscous friction (b0, b1 [N·m·s/rad])
/// kept: at rest its linearisation is the one with the Coulomb slope dropped
/// ([`Coulomb::SlopeDropped`]), which the LQR is designed on.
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

/// The LQR alone, its input saturated at ±`limit`.
#[derive(Debug, Clone, PartialEq)]
pub struct Balance {
    /// The regulator.
    pub lqr: Lqr,
    /// The input limit: τ_max [N·m] on a torque rig, the command limit (i_max \[A\], v_max \[V\],
    /// [`Drive::command_limit`]) through a drive.
    pub limit: f64,
}

impl Controller for Balance {
    fn input(&mut self, x: &State) -> f64 {
        saturate(self.lqr.input(x), self.limit)
    }

    fn limit(&self) -> f64 {
        self.limit
    }

    fn balancing(&self) -> bool {
        true
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::params::table1;

    /// Table I with the friction of a worn rig (the identification's example rig).
    pub(crate) fn with_friction() -> Parameters {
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
}
