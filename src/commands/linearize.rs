//! `furuta linearize`: the model linearized at an equilibrium or any state.
//!
//! ẋ = f(x, τ) of eqs. (10)–(11) of the paper (with the joint friction), with
//! x = (θ0, θ̇0, θ1, θ̇1) and the input τ, is run in dual numbers seeded along
//! the four states and τ: one evaluation gives A = ∂f/∂x and B = ∂f/∂τ
//! exactly. The outputs are the measured angles y = (θ0, θ1), so C selects them
//! and D = 0. Also printed: the eigenvalues of A and the rank of the
//! controllability matrix [B, AB, A²B, A³B].

use crate::cli::LinearizeArgs;
use anyhow::{Result, bail};
use furuta_model::Dual;
use furuta_model::state::{STATES, THETA0, THETA1};
use furuta_model::{N_STATES, Parameters, State, state_derivative};
use nalgebra::{SMatrix, SVector};
use std::fmt::Write as _;
use std::process::ExitCode;

/// Number of inputs (τ).
const N_INPUTS: usize = 1;
/// The outputs: the two measured angles, by state index.
const OUTPUTS: [usize; 2] = [THETA0, THETA1];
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
    pub c: SMatrix<f64, 2, N_STATES>,
    /// D = ∂y/∂τ (zero: no feedthrough).
    pub d: SMatrix<f64, 2, N_INPUTS>,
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
}

/// The state an `--at` option names: `upright` (all zero), `hanging` (θ1 = π), or
/// `NAME=VALUE,…` over the state names and `tau`, the others as upright. Returns (x, τ).
pub fn parse_at(spec: &str) -> Result<(State, f64)> {
    let mut x = [0.0; N_STATES];
    let mut tau = 0.0;
    match spec.trim() {
        "upright" => {}
        "hanging" => x[THETA1] = std::f64::consts::PI,
        list => {
            let malformed =
                |item: &str| format!("--at: `{item}` is neither upright, hanging nor NAME=VALUE (e.g. theta1=0.1)");
            for (name, value, v) in super::name_values(list, "--at", malformed)? {
                if !v.is_finite() {
                    bail!("--at: the value of `{name}` is not finite: `{value}`");
                }
                match STATES.iter().position(|s| s.name == name) {
                    Some(i) => x[i] = v,
                    None if name == "tau" => tau = v,
                    None => {
                        let known: Vec<&str> = STATES.iter().map(|s| s.name).chain(["tau"]).collect();
                        bail!("--at: unknown state `{name}` (known: {})", known.join(", "))
                    }
                }
            }
        }
    }
    Ok((x, tau))
}

/// Runs `furuta linearize`.
pub fn run(a: &LinearizeArgs) -> Result<ExitCode> {
    let p = super::load_params(a.params.as_deref())?;
    let (x, tau) = parse_at(&a.at)?;
    let lin = Linearization::at(&p, &x, tau);
    let dx = state_derivative(&p, &x, tau);
    print!("{}", report(&lin, &dx));
    if let Some(out) = &a.json {
        let mut text = serde_json::to_string_pretty(&json(&lin))?;
        text.push('\n');
        crate::output::write_atomic(out, text.as_bytes())?;
        eprintln!("wrote {}", out.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn rows<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> Vec<Vec<f64>> {
    (0..R).map(|i| (0..C).map(|j| m[(i, j)]).collect()).collect()
}

/// The JSON document: names, the four matrices, the eigenvalues as [re, im] pairs and the controllability rank.
pub fn json(lin: &Linearization) -> serde_json::Value {
    let state: Vec<&str> = STATES.iter().map(|s| s.name).collect();
    let output: Vec<&str> = OUTPUTS.iter().map(|&i| STATES[i].name).collect();
    let eig: Vec<[f64; 2]> = lin.eigenvalues().iter().map(|&(re, im)| [re, im]).collect();
    serde_json::json!({
        "state": state,
        "input": ["tau"],
        "output": output,
        "x": lin.x,
        "u": [lin.tau],
        "A": rows(&lin.a),
        "B": rows(&lin.b),
        "C": rows(&lin.c),
        "D": rows(&lin.d),
        "eigenvalues": eig,
        "controllability_rank": lin.controllability_rank(),
    })
}

fn report(lin: &Linearization, dx: &State) -> String {
    let mut s = String::new();
    let at: Vec<String> = STATES.iter().zip(&lin.x).map(|(st, v)| format!("{} = {v} {}", st.name, st.unit)).collect();
    let _ = writeln!(s, "linearized at {}, tau = {} N.m", at.join(", "), lin.tau);
    let residual = dx.iter().fold(0.0f64, |m, d| m.max(d.abs()));
    if residual > 1e-12 {
        let _ = writeln!(s, "(not an equilibrium: |dx/dt| up to {residual:.3e})");
    }
    let names: Vec<&str> = STATES.iter().map(|st| st.name).collect();
    let _ = writeln!(s, "x = ({}), u = (tau), y = (theta0, theta1)", names.join(", "));
    let matrix = |s: &mut String, name: &str, m: Vec<Vec<f64>>| {
        let _ = writeln!(s, "{name} =");
        for row in m {
            let cells: Vec<String> = row.iter().map(|v| format!("{v:>14.6e}")).collect();
            let _ = writeln!(s, "  [{} ]", cells.join(""));
        }
    };
    matrix(&mut s, "A", rows(&lin.a));
    matrix(&mut s, "B", rows(&lin.b));
    matrix(&mut s, "C", rows(&lin.c));
    matrix(&mut s, "D", rows(&lin.d));
    let _ = writeln!(s, "eigenvalues of A [1/s]:");
    for (re, im) in lin.eigenvalues() {
        let _ = writeln!(s, "  {re:>14.6e} {:+.6e}i", im);
    }
    let _ = writeln!(s, "controllability rank: {} of {N_STATES}", lin.controllability_rank());
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use furuta_model::table1;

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

    #[test]
    fn at_names_upright_hanging_or_states() {
        assert_eq!(parse_at("upright").unwrap(), ([0.0; 4], 0.0));
        assert_eq!(parse_at("hanging").unwrap().0[THETA1], std::f64::consts::PI);
        let (x, tau) = parse_at("theta1=0.1, omega0=2,tau=0.01").unwrap();
        assert_eq!((x, tau), ([0.0, 2.0, 0.1, 0.0], 0.01));
        for bad in ["sideways", "theta2=1", "theta1=x", "theta1=inf"] {
            assert!(parse_at(bad).is_err(), "{bad}");
        }
    }
}
