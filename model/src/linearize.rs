//! The model linearized at an equilibrium or any state, exactly (dual numbers), with the
//! input of its drive.
//!
//! ẋ = f(x, u) of eqs. (10)–(11) of the paper (with the joint friction) is run in dual
//! numbers seeded along the states and the input: one evaluation gives A = ∂f/∂x and
//! B = ∂f/∂u exactly. The input u is the drive's ([`Drive`]): the torque τ [N·m], the current
//! command \[A\] or the voltage \[V\]; the drive's own functions turn it into the torque, so the
//! voltage drive's back-EMF damping km²/Rm appears in A and its km/Rm in B. With the
//! quasi-static drives (the torque drive, the ideal current loop wc = 0, the motor without
//! inductance Lm = 0) the state is x = (θ0, θ̇0, θ1, θ̇1); with a current loop of finite
//! bandwidth (wc > 0) or a motor with inductance (Lm > 0) the motor current i \[A\] is a fifth
//! state ([`derivative_with_current`]), linearized at its equilibrium value for (x, u)
//! ([`Drive::current`]). The outputs are the measured angles y = (θ0, θ1), so C selects
//! them and D = 0.
//!
//! # The Coulomb slope
//!
//! The smooth Coulomb law fc·tanh(θ̇/eps) has the slope fc/eps at rest: a damping of
//! 0.3 N·m·s/rad for fc0 = 3 mN·m and eps = 0.01 rad/s, a pole near −fc0/eps/I0 (≈ −600 1/s
//! on Table I with that friction), which holds only while |θ̇| < eps and comes from the
//! regularisation eps, not from the rig. [`Coulomb::SlopeDropped`] (what `furuta linearize`
//! and the LQR use by default) drops that slope: the tanh's derivative with respect to the
//! rates is removed from A, its value kept (so at a state with θ̇ ≠ 0 the Coulomb torque
//! still enters A through the mass matrix's dependence on θ1). [`Coulomb::SlopeKept`] is
//! the plain Jacobian of f.
//!
//! # The controllability rank
//!
//! The rank of K = [B, AB, …, Aⁿ⁻¹B] is counted on K with each column scaled to unit length
//! (a zero column left zero): the columns of K grow like the powers of A's largest poles
//! (10⁸ between B and A³B with the Coulomb slope, 10¹⁵ with a motor inductance), which
//! would bury the smallest singular values in the rounding of the largest. A singular value
//! of the scaled K counts when it exceeds numpy's `matrix_rank` tolerance
//! σmax·max(rows, columns)·ε (ε = 2.2e-16), so numpy's `matrix_rank` of the column-scaled K
//! built from the printed A and B gives the same rank ([`RANK_RULE`]).

use crate::drive::Drive;
use crate::dual::Dual;
use crate::dynamics::{JointFriction, derivative_with_current, driven_derivative, mass_matrix};
use crate::params::Parameters;
use crate::state::{self, CURRENT, N as N_STATES, N_JOINTS, N_WITH_CURRENT, OMEGA0, OMEGA1, State, THETA0, THETA1};
use nalgebra::DMatrix;

/// Number of inputs of the linearization (τ or the drive's command).
pub const N_INPUTS: usize = 1;
/// Number of outputs of the linearization (θ0, θ1).
pub const N_OUTPUTS: usize = OUTPUTS.len();
/// The outputs y = (θ0, θ1) \[rad\], by state index.
pub const OUTPUTS: [usize; N_JOINTS] = [THETA0, THETA1];
/// How [`Linearization::controllability_rank`] counts, in words for reports.
pub const RANK_RULE: &str = "singular values of [B, AB, ...] with each column scaled to unit length, counted \
     above sigma_max * max(rows, columns) * 2.2e-16 (numpy's matrix_rank rule)";

/// Whether a linearization keeps the slope of the smooth Coulomb law (see the module's doc).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Coulomb {
    /// The slope fc/eps·sech²(θ̇/eps) dropped from A (the default, and the LQR's design).
    #[default]
    SlopeDropped,
    /// The plain Jacobian, the slope kept.
    SlopeKept,
}

/// A linearization ẋ ≈ A δx + B δu, y ≈ C δx + D δu at (x, u), with 4 states or, for a drive
/// with a current state, 5 (the motor current i \[A\] last).
#[derive(Debug, Clone, PartialEq)]
pub struct Linearization {
    /// The drive whose command is the input u.
    pub drive: Drive,
    /// Whether the Coulomb slope is in A.
    pub coulomb: Coulomb,
    /// The state linearized at: θ0 \[rad\], θ̇0 [rad/s], θ1 \[rad\], θ̇1 [rad/s] (and i \[A\]).
    pub x: Vec<f64>,
    /// The input u linearized at: τ [N·m], current command \[A\] or voltage \[V\].
    pub u: f64,
    /// A = ∂f/∂x \[1/s, 1/s², …\] (n × n).
    pub a: DMatrix<f64>,
    /// B = ∂f/∂u [1/(kg·m²) per unit of u] (n × 1).
    pub b: DMatrix<f64>,
    /// C = ∂y/∂x (selects θ0 and θ1; 2 × n).
    pub c: DMatrix<f64>,
    /// D = ∂y/∂u (zero: no feedthrough; 2 × 1).
    pub d: DMatrix<f64>,
}

impl Linearization {
    /// The plain Jacobian (Coulomb slope kept) of the torque-driven model with parameters `p`
    /// at state `x` and torque `tau` [N·m].
    pub fn at(p: &Parameters, x: &State, tau: f64) -> Linearization {
        Linearization::with_drive(p, &Drive::TORQUE, x, tau, Coulomb::SlopeKept)
    }

    /// The torque-driven model at the upright equilibrium (x = 0, τ = 0), Coulomb slope kept.
    pub fn upright(p: &Parameters) -> Linearization {
        Linearization::at(p, &[0.0; N_STATES], 0.0)
    }

    /// Linearizes the model with parameters `p` driven by `drive` at the mechanical state `x`
    /// and the drive's input `u` (N·m, A or V); a drive with a current state gets the fifth
    /// state i at its equilibrium value [`Drive::current`] for (x, u).
    pub fn with_drive(p: &Parameters, drive: &Drive, x: &State, u: f64, coulomb: Coulomb) -> Linearization {
        let (xs, a, b) = if drive.has_current_state() {
            const N: usize = N_WITH_CURRENT + N_INPUTS;
            let i = drive.current(u, x[OMEGA0]).unwrap_or(0.0);
            let y = state::join(x, i);
            let pd = p.map(Dual::<N>::constant);
            let dd = Drive { kind: drive.kind, parameters: drive.parameters.map(Dual::<N>::constant) };
            let yd: [Dual<N>; N_WITH_CURRENT] = core::array::from_fn(|j| Dual::variable(y[j], j));
            let f = derivative_with_current(&pd, &dd, &yd, Dual::variable(u, N_WITH_CURRENT));
            let n = N_WITH_CURRENT;
            (y.to_vec(), DMatrix::from_fn(n, n, |i, j| f[i].du[j]), DMatrix::from_fn(n, 1, |i, _| f[i].du[n]))
        } else {
            const N: usize = N_STATES + N_INPUTS;
            let pd = p.map(Dual::<N>::constant);
            let dd = Drive { kind: drive.kind, parameters: drive.parameters.map(Dual::<N>::constant) };
            let xd: [Dual<N>; N_STATES] = core::array::from_fn(|j| Dual::variable(x[j], j));
            let uu = Dual::variable(u, N_STATES);
            let f = driven_derivative(&pd, &dd, &xd, uu);
            let n = N_STATES;
            (x.to_vec(), DMatrix::from_fn(n, n, |i, j| f[i].du[j]), DMatrix::from_fn(n, 1, |i, _| f[i].du[n]))
        };
        let mut lin = Linearization {
            drive: *drive,
            coulomb,
            c: DMatrix::from_fn(N_OUTPUTS, xs.len(), |i, j| if OUTPUTS[i] == j { 1.0 } else { 0.0 }),
            d: DMatrix::zeros(N_OUTPUTS, N_INPUTS),
            x: xs,
            u,
            a,
            b,
        };
        if coulomb == Coulomb::SlopeDropped {
            lin.drop_coulomb_slope(p);
        }
        lin
    }

    /// Removes the Coulomb law's slope from A: the accelerations are M⁻¹ (… − F), so the
    /// slope s_j = ∂(c_j(θ̇_j) tanh(θ̇_j/eps))/∂θ̇_j of joint j (its Coulomb torque c_j with
    /// the Stribeck term where it is on) adds −(M⁻¹)_ij s_j to ∂θ̈_i/∂θ̇_j.
    fn drop_coulomb_slope(&mut self, p: &Parameters) {
        let rates = [OMEGA0, OMEGA1];
        let laws = [JointFriction::arm(p), JointFriction::pendulum(p)];
        let m = mass_matrix(p, self.x[THETA1]);
        let inverse_columns = [m.solve(1.0, 0.0), m.solve(0.0, 1.0)];
        for j in 0..N_JOINTS {
            let w = Dual::<1>::variable(self.x[rates[j]], 0);
            let law = JointFriction { b: 0.0, ..laws[j] }.map(Dual::constant);
            let slope = law.torque(Dual::constant(p.eps), w).du[0];
            let (m0j, m1j) = inverse_columns[j];
            self.a[(OMEGA0, rates[j])] += m0j * slope;
            self.a[(OMEGA1, rates[j])] += m1j * slope;
        }
    }

    /// The number of states n (4, or 5 with the motor current).
    pub fn n_states(&self) -> usize {
        self.x.len()
    }

    /// Whether the motor current is the fifth state, at [`CURRENT`].
    pub fn has_current_state(&self) -> bool {
        self.n_states() > CURRENT
    }

    /// The eigenvalues of A as (re, im) [1/s], sorted by decreasing real part, then imaginary part.
    pub fn eigenvalues(&self) -> Vec<(f64, f64)> {
        let mut e: Vec<(f64, f64)> = self.a.complex_eigenvalues().iter().map(|z| (z.re, z.im)).collect();
        e.sort_by(|p, q| q.0.total_cmp(&p.0).then(q.1.total_cmp(&p.1)));
        e
    }

    /// The controllability matrix [B, AB, …, Aⁿ⁻¹B] (n × n).
    pub fn controllability_matrix(&self) -> DMatrix<f64> {
        let n = self.n_states();
        let mut k = DMatrix::zeros(n, n * N_INPUTS);
        let mut col = self.b.column(0).into_owned();
        for j in 0..n {
            k.set_column(j, &col);
            col = &self.a * col;
        }
        k
    }

    /// The rank of the controllability matrix by [`RANK_RULE`]: its columns scaled to unit
    /// length, singular values above σmax·max(rows, columns)·ε.
    pub fn controllability_rank(&self) -> usize {
        let mut k = self.controllability_matrix();
        for mut c in k.column_iter_mut() {
            let norm = c.norm();
            if norm > 0.0 {
                c /= norm;
            }
        }
        let sv = k.singular_values();
        let tol = sv.max() * k.nrows().max(k.ncols()) as f64 * f64::EPSILON;
        sv.iter().filter(|&&s| s > tol).count()
    }

    /// The zero-order-hold discretisation at sample period `h` \[s\]: x_{k+1} = Ad x_k + Bd u_k
    /// with Ad = e^{A h} and Bd = ∫₀ʰ e^{A s} ds B, both read from the exponential of the
    /// block matrix [[A, B], [0, 0]] h.
    pub fn discretize(&self, h: f64) -> (DMatrix<f64>, DMatrix<f64>) {
        let n = self.n_states();
        let mut m = DMatrix::<f64>::zeros(n + N_INPUTS, n + N_INPUTS);
        m.view_mut((0, 0), (n, n)).copy_from(&(&self.a * h));
        m.view_mut((0, n), (n, N_INPUTS)).copy_from(&(&self.b * h));
        let e = m.exp();
        (e.view((0, 0), (n, n)).into_owned(), e.view((0, n), (n, N_INPUTS)).into_owned())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::state_derivative;
    use crate::integrate::rk4_step;
    use crate::params::table1;

    #[test]
    fn a_and_b_match_central_differences() {
        let mut p = table1();
        (p.b0, p.fc0, p.b1, p.fc1) = (1e-4, 2e-3, 5e-5, 1e-3);
        let x = [0.3, 0.017, 2.1, -0.012];
        let lin = Linearization::at(&p, &x, 0.05);
        let h = 1e-7;
        for j in 0..=N_STATES {
            let shifted = |d: f64| {
                let (mut xs, mut t) = (x, 0.05);
                if j < N_STATES {
                    xs[j] += d
                } else {
                    t += d
                }
                state_derivative(&p, &xs, t)
            };
            let (fp, fm) = (shifted(h), shifted(-h));
            for i in 0..N_STATES {
                let fd = (fp[i] - fm[i]) / (2.0 * h);
                let exact = if j < N_STATES { lin.a[(i, j)] } else { lin.b[(i, 0)] };
                assert!((exact - fd).abs() <= 1e-6 * fd.abs().max(1.0), "({i}, {j}): {exact} vs {fd}");
            }
        }
    }

    /// Dropping the slope at rest is the linearisation without Coulomb friction; away from
    /// rest it removes the slope alone (central differences of f with the tanh's argument
    /// frozen at the point agree).
    #[test]
    fn the_coulomb_slope_is_dropped_and_only_it() {
        let p = Parameters { b0: 4e-4, fc0: 3e-3, b1: 2e-5, fc1: 1e-4, ..table1() };
        let at_rest = Linearization::with_drive(&p, &Drive::TORQUE, &[0.0; 4], 0.0, Coulomb::SlopeDropped);
        let no_fc = Linearization::upright(&Parameters { fc0: 0.0, fc1: 0.0, ..p });
        assert!((&at_rest.a - &no_fc.a).norm() <= 1e-12 * no_fc.a.norm());
        let kept = Linearization::upright(&p);
        assert!(kept.eigenvalues().iter().any(|e| e.0 < -400.0), "{:?}", kept.eigenvalues());
        assert!(at_rest.eigenvalues().iter().all(|e| e.0 > -10.0), "{:?}", at_rest.eigenvalues());
        let x = [0.3, 0.004, 2.1, -0.003];
        let dropped = Linearization::with_drive(&p, &Drive::TORQUE, &x, 0.05, Coulomb::SlopeDropped);
        let frozen = |xs: &State| {
            let q = Parameters { fc0: 0.0, fc1: 0.0, ..p };
            let f = [p.fc0 * (x[OMEGA0] / p.eps).tanh(), p.fc1 * (x[OMEGA1] / p.eps).tanh()];
            let m = mass_matrix(&q, xs[THETA1]);
            let base = state_derivative(&q, xs, 0.05);
            let (d0, d1) = m.solve(f[0], f[1]);
            let mut out = base;
            (out[OMEGA0], out[OMEGA1]) = (base[OMEGA0] - d0, base[OMEGA1] - d1);
            out
        };
        let h = 1e-7;
        for j in 0..N_STATES {
            let (mut xp, mut xm) = (x, x);
            xp[j] += h;
            xm[j] -= h;
            let (fp, fm) = (frozen(&xp), frozen(&xm));
            for i in 0..N_STATES {
                let fd = (fp[i] - fm[i]) / (2.0 * h);
                assert!((dropped.a[(i, j)] - fd).abs() <= 1e-6 * fd.abs().max(1.0), "({i}, {j})");
            }
        }
    }

    /// Through a voltage drive B is km/Rm times the torque's B, and A gains the back-EMF
    /// damping −km²/Rm in the arm torque; with Lm > 0 the current is a fifth state whose row is
    /// (−km/Lm on θ̇0, −Rm/Lm on i) with B = 1/Lm.
    #[test]
    fn the_drives_input_and_current_state() {
        let p = table1();
        let (km, rm) = (0.042, 8.4);
        let torque = Linearization::upright(&p);
        let v =
            Linearization::with_drive(&p, &Drive::voltage_drive(km, rm, 10.0), &[0.0; 4], 0.0, Coulomb::SlopeDropped);
        assert_eq!(v.n_states(), 4);
        for i in 0..4 {
            assert!((v.b[(i, 0)] - km / rm * torque.b[(i, 0)]).abs() <= 1e-12 * torque.b[(i, 0)].abs().max(1e-300));
            let emf = -km * km / rm * torque.b[(i, 0)];
            assert!((v.a[(i, OMEGA0)] - torque.a[(i, OMEGA0)] - emf).abs() <= 1e-12 * emf.abs().max(1e-300));
        }
        let mut d = Drive::voltage_drive(km, rm, 10.0);
        d.parameters.lm = 1.16e-3;
        let l = Linearization::with_drive(&p, &d, &[0.0; 4], 0.0, Coulomb::SlopeDropped);
        assert!(l.has_current_state());
        assert!((l.a[(CURRENT, OMEGA0)] + km / 1.16e-3).abs() < 1e-9);
        assert!((l.a[(CURRENT, CURRENT)] + rm / 1.16e-3).abs() < 1e-9);
        assert!((l.b[(CURRENT, 0)] - 1.0 / 1.16e-3).abs() < 1e-9);
        assert!((l.a[(OMEGA1, CURRENT)] - km * torque.b[(OMEGA1, 0)]).abs() < 1e-9);
        assert_eq!((v.controllability_rank(), l.controllability_rank(), torque.controllability_rank()), (4, 5, 4));
    }

    /// Ad and Bd against fine RK4 steps of the linear system ẋ = A x + B τ over one period.
    #[test]
    fn discretisation_matches_an_integration_of_the_linear_system() {
        let mut p = table1();
        (p.b0, p.fc1) = (4e-4, 1e-4);
        let lin = Linearization::upright(&p);
        let h = 1e-3;
        let (ad, bd) = lin.discretize(h);
        let n = 200;
        let flow = |x0: [f64; N_STATES], tau: f64| {
            let mut x = x0;
            for _ in 0..n {
                x = rk4_step(
                    |x: &[f64; N_STATES]| {
                        let v = &lin.a * DMatrix::from_column_slice(N_STATES, 1, x) + &lin.b * tau;
                        core::array::from_fn(|i| v[i])
                    },
                    &x,
                    h / n as f64,
                );
            }
            x
        };
        for j in 0..N_STATES {
            let mut e = [0.0; N_STATES];
            e[j] = 1.0;
            let x = flow(e, 0.0);
            for i in 0..N_STATES {
                assert!((ad[(i, j)] - x[i]).abs() <= 1e-12 * x[i].abs().max(1.0), "Ad({i},{j})");
            }
        }
        let x = flow([0.0; N_STATES], 1.0);
        for i in 0..N_STATES {
            assert!((bd[(i, 0)] - x[i]).abs() <= 1e-10 * x[i].abs().max(1e-6), "Bd({i}): {} vs {}", bd[(i, 0)], x[i]);
        }
    }
}
