//! `furuta linearize`: the model linearized at an equilibrium or any state
//! ([`Linearization`]: A, B exact by dual numbers, C selecting θ0 and θ1, D = 0), printed
//! with the eigenvalues of A and the rank of the controllability matrix [B, AB, A²B, A³B].

use crate::cli::LinearizeArgs;
use anyhow::{Result, bail};
use furuta_ident::inputs::Inputs;
use furuta_model::state::{STATES, THETA1};
use furuta_model::{Linearization, N_STATES, OUTPUTS, State, state_derivative};
use nalgebra::SMatrix;
use std::fmt::Write as _;
use std::process::ExitCode;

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
            for (name, value, v) in super::params::name_values(list, "--at", malformed)? {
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
    let mut inputs = Inputs::new();
    let p = super::params::load_params(a.params.as_deref(), &mut inputs)?;
    let (x, tau) = parse_at(&a.at)?;
    let lin = Linearization::at(&p, &x, tau);
    let dx = state_derivative(&p, &x, tau);
    print!("{}", report(&lin, &dx));
    if let Some(out) = &a.json {
        let mut text = serde_json::to_string_pretty(&json(&lin))?;
        text.push('\n');
        crate::output::write_atomic(out, text.as_bytes(), &inputs)?;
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
