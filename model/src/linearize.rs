//! The model linearized at an equilibrium or any state, exactly (dual numbers).
//!
//! ẋ = f(x, τ) of eqs. (10)–(11) of the paper (with the joint friction), with
//! x = (θ0, θ̇0, θ1, θ̇1) and the input τ, is run in dual numbers seeded along
//! the four states and τ: one evaluation gives A = ∂f/∂x and B = ∂f/∂τ
//! exactly. The outputs are the measured angles y = (θ0, θ1), so C selects them
//! and D = 0.

use crate::dual::Dual;
use crate::dynamics::state_derivative;
use crate::params::Parameters;
use crate::state::{N as N_STATES, N_JOINTS, State, THETA0, THETA1};
use nalgebra::{SMatrix, SVector};

/// Number of inputs of the linearization (τ).
pub const N_INPUTS: usize = 1;
/// Number of outputs of the linearization (θ0, θ1).
pub const N_OUTPUTS: usize = OUTPUTS.len();
/// The outputs y = (θ0, θ1) [rad], by state index.
pub const OUTPUTS: [usize; N_JOINTS] = [THETA0, THETA1];
/// Singular values below this fraction of the largest count as zero in the controllability rank.
const RANK_TOLERANCE: f64 = 1e-10;

/// A linearization ẋ ≈ A δx + B δτ, y ≈ C δx + D δτ at (x, τ).
#[derive(Debug, Clone, PartialEq)]
pub struct Linearization {
    /// The state x = (θ0 \[rad\], θ̇0 [rad/s], θ1 \[rad\], θ̇1 [rad/s]) linearized at.
    pub x: State,
    /// The torque τ [N·m] linearized at.
    pub tau: f64,
    /// A = ∂f/∂x \[1/s, 1/s²\].
    pub a: SMatrix<f64, N_STATES, N_STATES>,
    /// B = ∂f/∂τ [1/(kg·m²)].
    pub b: SMatrix<f64, N_STATES, N_INPUTS>,
    /// C = ∂y/∂x (selects θ0 and θ1).
    pub c: SMatrix<f64, N_OUTPUTS, N_STATES>,
    /// D = ∂y/∂τ (zero: no feedthrough).
    pub d: SMatrix<f64, N_OUTPUTS, N_INPUTS>,
}

impl Linearization {
    /// Linearizes the model with parameters `p` at state `x` and torque `tau` [N·m].
    pub fn at(p: &Parameters, x: &State, tau: f64) -> Linearization {
        const N: usize = N_STATES + N_INPUTS;
        let pd = p.map(Dual::<N>::constant);
        let xd: [Dual<N>; N_STATES] = core::array::from_fn(|i| Dual::variable(x[i], i));
        let f = state_derivative(&pd, &xd, Dual::variable(tau, N_STATES));
        let a = SMatrix::from_fn(|i, j| f[i].du[j]);
        let b = SMatrix::from_fn(|i, _| f[i].du[N_STATES]);
        let c = SMatrix::from_fn(|i, j| if OUTPUTS[i] == j { 1.0 } else { 0.0 });
        Linearization { x: *x, tau, a, b, c, d: SMatrix::zeros() }
    }

    /// The linearization at the upright equilibrium (x = 0, τ = 0).
    pub fn upright(p: &Parameters) -> Linearization {
        Linearization::at(p, &[0.0; N_STATES], 0.0)
    }

    /// The eigenvalues of A as (re, im) [1/s], sorted by decreasing real part, then imaginary part.
    pub fn eigenvalues(&self) -> Vec<(f64, f64)> {
        let mut e: Vec<(f64, f64)> = self.a.complex_eigenvalues().iter().map(|z| (z.re, z.im)).collect();
        e.sort_by(|p, q| q.0.total_cmp(&p.0).then(q.1.total_cmp(&p.1)));
        e
    }

    /// The rank of the controllability matrix [B, AB, A²B, A³B].
    pub fn controllability_rank(&self) -> usize {
        let mut k = SMatrix::<f64, N_STATES, { N_STATES * N_INPUTS }>::zeros();
        let mut col: SVector<f64, N_STATES> = self.b.column(0).into();
        for j in 0..N_STATES {
            k.set_column(j, &col);
            col = self.a * col;
        }
        let sv = k.singular_values();
        let max = sv.max();
        sv.iter().filter(|&&s| s > RANK_TOLERANCE * max).count()
    }

    /// The zero-order-hold discretisation at sample period `h` [s]: x_{k+1} = Ad x_k + Bd τ_k
    /// with Ad = e^{A h} and Bd = ∫₀ʰ e^{A s} ds B, both read from the exponential of the
    /// block matrix [[A, B], [0, 0]] h.
    pub fn discretize(&self, h: f64) -> (SMatrix<f64, N_STATES, N_STATES>, SMatrix<f64, N_STATES, N_INPUTS>) {
        const N: usize = N_STATES + N_INPUTS;
        let mut m = SMatrix::<f64, N, N>::zeros();
        m.fixed_view_mut::<N_STATES, N_STATES>(0, 0).copy_from(&(self.a * h));
        m.fixed_view_mut::<N_STATES, N_INPUTS>(0, N_STATES).copy_from(&(self.b * h));
        let e = m.exp();
        (e.fixed_view::<N_STATES, N_STATES>(0, 0).into(), e.fixed_view::<N_STATES, N_INPUTS>(0, N_STATES).into())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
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
                        let v = lin.a * SVector::from(*x) + lin.b * tau;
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
