//! The equations of motion, eqs. (10)–(11) of the paper, plus joint friction, and the
//! mechanics driven through a drive ([`Drive`]).
//!
//! M(θ1) q̈ + C(θ1, q̇) q̇ + G(θ1) + F(q̇) = (τ + τ_b − k0 θ0, 0), with q = (θ0, θ1),
//! F = (b0 θ̇0 + c0(θ̇0) tanh(θ̇0/eps), b1 θ̇1 + c1(θ̇1) tanh(θ̇1/eps)) and the Coulomb torque
//! c_i(ω) = fc_i, or with a Stribeck term (fs_i > 0) c_i(ω) = fc_i + (fs_i − fc_i)·exp(−(ω/vs_i)²).
//! The arm spring k0 and the bias torque τ_b are 0 in the paper's model, and so is fs_i.
//!
//! The driven mechanics take the drive's input u (N·m, A or V) instead of τ: with the drive's
//! torque at the state's arm rate ([`driven_derivative`]), with the motor current i [A] as a
//! fifth state ([`derivative_with_current`]), or with a current loop's current in closed form
//! over one RK4 step ([`loop_rk4_step`]).

use crate::drive::Drive;
use crate::params::Parameters;
use crate::scalar::Real;
use crate::state::{self, N as N_STATES, OMEGA0, OMEGA1, State, StateWithCurrent, THETA0, THETA1};

/// The symmetric 2×2 mass matrix M(θ1) [kg·m²].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassMatrix<T = f64> {
    /// M11 = I0 + m1 L0² + m1 l1² sin²θ1 [kg·m²].
    pub m11: T,
    /// M12 = M21 = m1 L0 l1 cos θ1 [kg·m²].
    pub m12: T,
    /// M22 = J1 + m1 l1² [kg·m²].
    pub m22: T,
}

impl<T: Real> MassMatrix<T> {
    /// Determinant M11 M22 − M12² [kg²·m⁴]; positive for valid parameters.
    #[inline]
    pub fn det(&self) -> T {
        self.m11 * self.m22 - self.m12 * self.m12
    }

    /// Solves M a = r in closed form (Cramer's rule).
    #[inline]
    pub fn solve(&self, r0: T, r1: T) -> (T, T) {
        let det = self.det();
        ((self.m22 * r0 - self.m12 * r1) / det, (self.m11 * r1 - self.m12 * r0) / det)
    }
}

/// The terms of eqs. (10)–(11) shared by the mass matrix and the accelerations,
/// computed once per evaluation.
struct Terms<T> {
    /// sin θ1, cos θ1.
    s: T,
    c: T,
    /// m1 l1² [kg·m²].
    ml2: T,
    /// m1 L0 l1 [kg·m²].
    mll: T,
    /// M(θ1) [kg·m²].
    m: MassMatrix<T>,
}

#[inline]
fn terms<T: Real>(p: &Parameters<T>, theta1: T) -> Terms<T> {
    let (s, c) = theta1.sin_cos();
    let ml2 = p.m1 * p.l1 * p.l1;
    let mll = p.m1 * p.l0 * p.l1;
    let m = MassMatrix { m11: p.i0 + p.m1 * p.l0 * p.l0 + ml2 * s * s, m12: mll * c, m22: pivot_inertia(p) };
    Terms { s, c, ml2, mll, m }
}

/// The pendulum's inertia about its pivot, M22 = J1 + m1 l1² [kg·m²].
#[inline]
fn pivot_inertia<T: Real>(p: &Parameters<T>) -> T {
    p.j1 + p.m1 * p.l1 * p.l1
}

/// The mass matrix at pendulum angle `theta1` [rad].
#[inline]
pub fn mass_matrix<T: Real>(p: &Parameters<T>, theta1: T) -> MassMatrix<T> {
    terms(p, theta1).m
}

/// One joint's friction law: viscous b [N·m·s/rad], Coulomb fc [N·m], Stribeck static torque
/// fs [N·m] (0: no Stribeck term) and speed vs [rad/s].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointFriction<T = f64> {
    /// Viscous coefficient b [N·m·s/rad].
    pub b: T,
    /// Coulomb torque fc [N·m].
    pub fc: T,
    /// Static (Stribeck) torque fs [N·m]; 0 switches the Stribeck term off.
    pub fs: T,
    /// Stribeck speed vs [rad/s] (> 0; unused where fs = 0).
    pub vs: T,
}

impl JointFriction {
    /// The law in another scalar (for example lifted into dual numbers).
    pub fn map<U>(self, f: impl Fn(f64) -> U) -> JointFriction<U> {
        JointFriction { b: f(self.b), fc: f(self.fc), fs: f(self.fs), vs: f(self.vs) }
    }
}

impl<T: Real> JointFriction<T> {
    /// The arm joint's law (b0, fc0, fs0, vs0).
    #[inline]
    pub fn arm(p: &Parameters<T>) -> Self {
        Self { b: p.b0, fc: p.fc0, fs: p.fs0, vs: p.vs0 }
    }

    /// The pendulum joint's law (b1, fc1, fs1, vs1).
    #[inline]
    pub fn pendulum(p: &Parameters<T>) -> Self {
        Self { b: p.b1, fc: p.fc1, fs: p.fs1, vs: p.vs1 }
    }

    /// The friction torque at joint rate `omega` [rad/s] with the Coulomb law's velocity
    /// scale `eps` [rad/s]: b θ̇ + c(θ̇) tanh(θ̇/eps) [N·m], opposing the motion, with
    /// c = fc, or fc + (fs − fc)·exp(−(θ̇/vs)²) where fs > 0.
    #[inline]
    pub fn torque(&self, eps: T, omega: T) -> T {
        let coulomb = if self.fs.re() > 0.0 {
            let r = omega / self.vs;
            self.fc + (self.fs - self.fc) * (-(r * r)).exp()
        } else {
            self.fc
        };
        self.b * omega + coulomb * (omega / eps).tanh()
    }
}

/// The torque on the arm beside the friction and the coupling: the drive's `tau` [N·m] plus
/// the bias τ_b and the spring's −k0·θ0 at arm angle `theta0` [rad].
#[inline]
pub fn arm_torque<T: Real>(p: &Parameters<T>, theta0: T, tau: T) -> T {
    tau + p.tau_bias - p.k0 * theta0
}

/// Accelerations (θ̈0, θ̈1) [rad/s²] at pendulum angle `theta1` [rad], joint rates
/// `omega0`, `omega1` [rad/s] and torque `tau` [N·m] on the arm beside friction and coupling
/// (the motor's, with the spring and the bias added by [`arm_torque`] where they are on).
#[inline]
pub fn accelerations<T: Real>(p: &Parameters<T>, theta1: T, omega0: T, omega1: T, tau: T) -> (T, T) {
    let Terms { s, c, ml2, mll, m } = terms(p, theta1);
    let ml2sc = ml2 * s * c;
    // r = (τ, 0) − C q̇ − G − F
    let r0 = tau - (ml2sc * omega1 * omega0).scale(2.0) + mll * s * omega1 * omega1
        - JointFriction::arm(p).torque(p.eps, omega0);
    let r1 = ml2sc * omega0 * omega0 + p.m1 * p.g * p.l1 * s - JointFriction::pendulum(p).torque(p.eps, omega1);
    m.solve(r0, r1)
}

/// The state derivative ẋ = f(x, τ) for x = (θ0, θ̇0, θ1, θ̇1) and torque `tau` [N·m].
#[inline]
pub fn state_derivative<T: Real>(p: &Parameters<T>, x: &State<T>, tau: T) -> State<T> {
    let (a0, a1) = accelerations(p, x[THETA1], x[OMEGA0], x[OMEGA1], arm_torque(p, x[THETA0], tau));
    let mut dx = [T::cst(0.0); N_STATES];
    dx[THETA0] = x[OMEGA0];
    dx[OMEGA0] = a0;
    dx[THETA1] = x[OMEGA1];
    dx[OMEGA1] = a1;
    dx
}

/// The state derivative ẋ = f(x, u) with the input `u` going through `drive`: the torque
/// [N·m] of the torque drive, the current command [A] of a current drive or the voltage [V]
/// of a voltage drive, turned into the torque by [`Drive::torque`] at the state's arm rate.
/// For [`Drive::TORQUE`] this is [`state_derivative`] with τ = u, bit for bit.
#[inline]
pub fn driven_derivative<T: Real>(p: &Parameters<T>, drive: &Drive<T>, x: &State<T>, u: T) -> State<T> {
    state_derivative(p, x, drive.torque(u, x[OMEGA0]))
}

/// The derivative of the state with the motor current, at input `u` (N·m, A or V).
///
/// For a drive with a current state ([`Drive::has_current_state`]) the torque is km·i and i
/// follows [`Drive::current_rate`]; otherwise the torque is [`Drive::torque`] and i is frozen
/// (its rate is 0). The first four components are [`state_derivative`]'s.
#[inline]
pub fn derivative_with_current<T: Real>(
    p: &Parameters<T>,
    drive: &Drive<T>,
    x: &StateWithCurrent<T>,
    u: T,
) -> StateWithCurrent<T> {
    derivative_with_current_and(p, drive, x, u, |tau| tau)
}

/// [`derivative_with_current`] with a disturbance torque `w` [N·m] on the arm beside the
/// drive's: the five-state model of a rig log whose torque has an unlogged noise.
#[inline]
pub fn disturbed_derivative_with_current<T: Real>(
    p: &Parameters<T>,
    drive: &Drive<T>,
    x: &StateWithCurrent<T>,
    u: T,
    w: T,
) -> StateWithCurrent<T> {
    derivative_with_current_and(p, drive, x, u, |tau| tau + w)
}

/// [`derivative_with_current`] with the torque on the arm `disturb(τ)` [N·m] for the drive's
/// torque τ: the one body of the undisturbed (τ itself) and the disturbed (τ + w) derivative.
#[inline]
fn derivative_with_current_and<T: Real>(
    p: &Parameters<T>,
    drive: &Drive<T>,
    x: &StateWithCurrent<T>,
    u: T,
    disturb: impl Fn(T) -> T,
) -> StateWithCurrent<T> {
    let (mechanical, current) = state::split(x);
    let (tau, di) = if drive.has_current_state() {
        (drive.parameters.km * current, drive.current_rate(u, x[OMEGA0], current))
    } else {
        (drive.torque(u, x[OMEGA0]), T::cst(0.0))
    };
    let d = state_derivative(p, &mechanical, disturb(tau));
    state::join(&d, di)
}

/// One RK4 step of `h` [s] of the mechanics driven by a current drive's loop, the command
/// `u` [A] held: the torque in each stage is km·i(t) from [`Drive::loop_current`] at the
/// stage's time, from the current `i` [A] at the step's start. Returns the state and the
/// current after the step.
#[inline]
pub fn loop_rk4_step<T: Real>(p: &Parameters<T>, drive: &Drive<T>, x: &State<T>, i: T, u: T, h: f64) -> (State<T>, T) {
    disturbed_loop_rk4_step(p, drive, x, i, u, T::cst(0.0), h)
}

/// [`loop_rk4_step`] with a disturbance torque `w` [N·m] held on the arm beside the loop's
/// km·i(t): the step the Cramér–Rao bound of a drive log differentiates in the torque noise.
#[inline]
pub fn disturbed_loop_rk4_step<T: Real>(
    p: &Parameters<T>,
    drive: &Drive<T>,
    x: &State<T>,
    i: T,
    u: T,
    w: T,
    h: f64,
) -> (State<T>, T) {
    let km = drive.parameters.km;
    let f = |x: &State<T>, tau: f64| state_derivative(p, x, km * drive.loop_current(i, u, tau) + w);
    let stage = |k: &State<T>, c: f64| -> State<T> { core::array::from_fn(|j| x[j] + k[j].scale(c)) };
    let k1 = f(x, 0.0);
    let k2 = f(&stage(&k1, 0.5 * h), 0.5 * h);
    let k3 = f(&stage(&k2, 0.5 * h), 0.5 * h);
    let k4 = f(&stage(&k3, h), h);
    let out = core::array::from_fn(|j| x[j] + (k1[j] + (k2[j] + k3[j]).scale(2.0) + k4[j]).scale(h / 6.0));
    (out, drive.loop_current(i, u, h))
}

/// The state derivative with the arm held still (θ̇0 ≡ 0), as in a pendulum drop test:
/// (J1 + m1 l1²) θ̈1 = m1 g l1 sin θ1 − b1 θ̇1 − c1(θ̇1) tanh(θ̇1/eps). θ0 and θ̇0 stay constant.
#[inline]
pub fn arm_locked_derivative<T: Real>(p: &Parameters<T>, x: &State<T>) -> State<T> {
    let (s, _) = x[THETA1].sin_cos();
    let a1 = (p.m1 * p.g * p.l1 * s - JointFriction::pendulum(p).torque(p.eps, x[OMEGA1])) / pivot_inertia(p);
    let zero = T::cst(0.0);
    let mut dx = [zero; N_STATES];
    dx[THETA1] = x[OMEGA1];
    dx[OMEGA1] = a1;
    dx
}

/// Total mechanical energy K + V [J], with V = m1 g l1 (cos θ1 − 1) (zero upright, −2 m1 g l1
/// hanging) plus the arm spring's ½ k0 θ0² where k0 ≠ 0.
///
/// Generic over the scalar type like the dynamics (the FMU's directional
/// derivatives of its energy output run it in dual numbers); in `f64` every
/// operation is the one of the former `f64`-only code, in the same order.
pub fn energy<T: Real>(p: &Parameters<T>, x: &State<T>) -> T {
    let (w0, th1, w1) = (x[OMEGA0], x[THETA1], x[OMEGA1]);
    let (s, c) = th1.sin_cos();
    let sq = |v: T| v * v;
    let k = p.i0.scale(0.5) * w0 * w0
        + p.j1.scale(0.5) * w1 * w1
        + p.m1.scale(0.5) * (sq(w0 * p.l0) + sq(p.l1 * w0 * s) + sq(p.l1 * w1) + w0.scale(2.0) * w1 * p.l0 * p.l1 * c);
    let v = p.m1 * p.g * p.l1 * (c - T::cst(1.0));
    if p.k0.re() != 0.0 {
        return k + v + p.k0.scale(0.5) * x[THETA0] * x[THETA0];
    }
    k + v
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::drive::DriveParameters;
    use crate::dual::Dual;
    use crate::params::table1;
    use crate::state::CURRENT;

    /// The paper's own form (Table III): M q̈ = (τ,0) − C q̇ − G, solved with a generic 2×2 inverse.
    fn paper_form(p: &Parameters, x: &[f64; 4], tau: f64) -> (f64, f64) {
        let [_, t0p, t1, t1p] = *x;
        let (s, c) = t1.sin_cos();
        let m11 = p.i0 + p.m1 * p.l0.powi(2) + p.l1.powi(2) * p.m1 * s * s;
        let m12 = p.m1 * p.l0 * p.l1 * c;
        let m22 = p.j1 + p.m1 * p.l1.powi(2);
        let c11 = 2.0 * p.l1.powi(2) * p.m1 * s * c * t1p;
        let c12 = -p.m1 * p.l0 * p.l1 * s * t1p;
        let c21 = -p.m1 * p.l1.powi(2) * s * c * t0p;
        let g2 = -p.m1 * p.g * p.l1 * s;
        let r0 = tau - c11 * t0p - c12 * t1p;
        let r1 = -c21 * t0p - g2;
        let det = m11 * m22 - m12 * m12;
        ((m22 * r0 - m12 * r1) / det, (-m12 * r0 + m11 * r1) / det)
    }

    #[test]
    fn matches_the_papers_matrix_form() {
        let p = table1();
        for &x in &[[0.0, 1.0, 0.3, -2.0], [5.0, -20.0, 3.0, 9.0], [1.0, 16.0, 5.11, 8.45]] {
            for &tau in &[0.0, 0.17, -0.3] {
                let (a0, a1) = accelerations(&p, x[2], x[1], x[3], tau);
                let (e0, e1) = paper_form(&p, &x, tau);
                assert!((a0 - e0).abs() < 1e-9 * (1.0 + e0.abs()), "{a0} vs {e0}");
                assert!((a1 - e1).abs() < 1e-9 * (1.0 + e1.abs()), "{a1} vs {e1}");
            }
        }
    }

    #[test]
    fn hanging_at_rest_is_an_equilibrium() {
        let d = state_derivative(&table1(), &[1.0, 0.0, std::f64::consts::PI, 0.0], 0.0);
        for v in d {
            assert!(v.abs() < 1e-12);
        }
    }

    #[test]
    fn friction_opposes_motion() {
        let mut p = table1();
        p.b0 = 1e-3;
        p.fc0 = 5e-3;
        let (a_free, _) = accelerations(&table1(), 0.0, 2.0, 0.0, 0.0);
        let (a_fric, _) = accelerations(&p, 0.0, 2.0, 0.0, 0.0);
        assert!(a_fric < a_free);
    }

    #[test]
    fn power_balance_matches_energy_rate() {
        // dE/dt = τ θ̇0 − friction power, checked by a central difference along the flow.
        let mut p = table1();
        p.b0 = 2e-4;
        p.fc1 = 1e-3;
        let x = [0.2, 3.0, 2.0, -4.0];
        let tau = 0.05;
        let d = state_derivative(&p, &x, tau);
        let h = 1e-6;
        let xp: Vec<f64> = x.iter().zip(d).map(|(a, b)| a + h * b).collect();
        let xm: Vec<f64> = x.iter().zip(d).map(|(a, b)| a - h * b).collect();
        let de = (energy(&p, &xp.try_into().unwrap()) - energy(&p, &xm.try_into().unwrap())) / (2.0 * h);
        let power = tau * x[1]
            - JointFriction::arm(&p).torque(p.eps, x[1]) * x[1]
            - JointFriction::pendulum(&p).torque(p.eps, x[3]) * x[3];
        assert!((de - power).abs() < 1e-7, "{de} vs {power}");
    }

    #[test]
    fn the_optional_terms_keep_the_power_balance() {
        // With the spring in the energy, dE/dt = (τ + τ_b) θ̇0 − friction power, Stribeck included.
        let mut p = table1();
        (p.b0, p.fc0, p.fs0, p.vs0) = (2e-4, 1e-3, 3e-3, 0.5);
        (p.fc1, p.fs1, p.vs1) = (1e-4, 4e-4, 2.0);
        (p.k0, p.tau_bias) = (2e-3, -1.5e-3);
        p.validate().unwrap();
        let x = [0.7, 0.3, 2.0, -1.1];
        let tau = 0.02;
        let d = state_derivative(&p, &x, tau);
        let h = 1e-6;
        let step = |s: f64| -> [f64; 4] { core::array::from_fn(|j| x[j] + s * h * d[j]) };
        let de = (energy(&p, &step(1.0)) - energy(&p, &step(-1.0))) / (2.0 * h);
        let power = (tau + p.tau_bias) * x[1]
            - JointFriction::arm(&p).torque(p.eps, x[1]) * x[1]
            - JointFriction::pendulum(&p).torque(p.eps, x[3]) * x[3];
        assert!((de - power).abs() < 1e-9, "{de} vs {power}");
    }

    #[test]
    fn the_stribeck_law_falls_from_static_to_coulomb_friction() {
        let law = JointFriction { b: 0.0, fc: 1e-3, fs: 3e-3, vs: 0.2 };
        let eps = 1e-4;
        // Near rest (|ω| ≫ eps but ≪ vs) the static torque, far above vs the Coulomb torque.
        assert!((law.torque(eps, 0.01) - 3e-3).abs() < 1e-5, "{}", law.torque(eps, 0.01));
        assert!((law.torque(eps, 2.0) - 1e-3).abs() < 1e-12);
        assert!((law.torque(eps, -2.0) + 1e-3).abs() < 1e-12);
        // At ω = vs: fc + (fs − fc)/e.
        let at_vs = 1e-3 + 2e-3 * (-1.0f64).exp();
        assert!((law.torque(eps, 0.2) - at_vs).abs() < 1e-12);
        // fs = 0 is the law without the term, whatever vs is.
        let off = JointFriction { fs: 0.0, ..law };
        assert_eq!(off.torque(eps, 0.05), 1e-3 * (0.05f64 / eps).tanh());
    }

    #[test]
    fn a_spring_and_a_bias_act_on_the_arm_only() {
        let mut p = table1();
        (p.k0, p.tau_bias) = (1e-3, 2e-4);
        let x = [0.5, 0.0, 3.0, 0.0];
        let with = state_derivative(&p, &x, 0.0);
        let without = state_derivative(&table1(), &x, 1e-3 * -0.5 + 2e-4);
        assert_eq!(with, without, "the terms are a torque on the arm: τ_b − k0·θ0");
    }

    #[test]
    fn the_current_state_derivative_carries_exact_derivatives() {
        // ∂(di/dt)/∂Lm = −(v − Rm i − km θ̇0)/Lm², through the generic code in dual numbers.
        let p = table1();
        let mut d = Drive::voltage_drive(0.042, 8.4, 10.0);
        d.parameters.lm = 1e-3;
        let x = [0.1, 3.0, 2.0, -1.0, 0.2];
        let lifted = Drive {
            kind: d.kind,
            parameters: DriveParameters { lm: Dual::<1>::variable(1e-3, 0), ..d.parameters.map(Dual::<1>::constant) },
        };
        let dx = derivative_with_current(&p.map(Dual::constant), &lifted, &x.map(Dual::constant), Dual::constant(5.0));
        let plain = derivative_with_current(&p, &d, &x, 5.0);
        let drive_voltage = 5.0 - 8.4 * 0.2 - 0.042 * 3.0;
        assert_eq!(dx.map(|v| v.re), plain);
        assert!((plain[CURRENT] - drive_voltage / 1e-3).abs() < 1e-9);
        assert!((dx[CURRENT].du[0] + drive_voltage / 1e-6).abs() < 1e-6);
        assert_eq!(dx[OMEGA0].du[0], 0.0, "the torque km·i does not depend on Lm directly");
    }

    #[test]
    fn model_sensitivities_match_finite_differences() {
        let p = table1();
        let x = [0.3, 4.0, 2.5, -3.0];
        // derivative of θ̈1 with respect to l1
        let mut pd: Parameters<Dual<1>> = p.map(Dual::constant);
        pd.l1 = Dual::variable(p.l1, 0);
        let xd = x.map(Dual::constant);
        let d = state_derivative(&pd, &xd, Dual::constant(0.05));
        let h = 1e-7;
        let mut pp = p;
        pp.l1 += h;
        let mut pm = p;
        pm.l1 -= h;
        let fd = (state_derivative(&pp, &x, 0.05)[3] - state_derivative(&pm, &x, 0.05)[3]) / (2.0 * h);
        assert!((d[3].du[0] - fd).abs() < 1e-5 * fd.abs().max(1.0), "{} vs {fd}", d[3].du[0]);
    }

    #[test]
    fn mass_matrix_is_positive_definite() {
        let p = table1();
        for i in 0..100 {
            let m = mass_matrix(&p, i as f64 * 0.0628);
            assert!(m.m11 > 0.0 && m.det() > 0.0);
        }
    }
}
