//! `furuta linearize`: the model linearized at an equilibrium or any state
//! ([`Linearization`]: A, B exact by dual numbers through the rig's drive, C selecting θ0
//! and θ1, D = 0), printed with the eigenvalues of A and the rank of the controllability
//! matrix [B, AB, …] ([`RANK_RULE`]). The input is the drive's: the torque τ [N·m], the
//! current command \[A\] or the voltage \[V\]; a drive with a current state (wc > 0, Lm > 0)
//! adds the motor current `current` \[A\] as a fifth state. By default the smooth Coulomb
//! law's slope fc/eps is dropped from A (as the LQR's design drops it); `--coulomb-slope`
//! keeps it.

use crate::cli::LinearizeArgs;
use anyhow::{Result, bail};
use furuta_ident::inputs::Inputs;
use furuta_model::state::{STATES, THETA1};
use furuta_model::{
    Coulomb, Drive, DriveKind, Dual, Linearization, N_STATES, OUTPUTS, RANK_RULE, State, driven_derivative,
};
use nalgebra::DMatrix;
use std::fmt::Write as _;
use std::process::ExitCode;

/// The state an `--at` option names: `upright` (all zero), `hanging` (θ1 = π), or
/// `NAME=VALUE,…` over the state names and the input `input` (`tau`, `voltage`,
/// `current_command`), the others as upright. Returns (x, u).
pub fn parse_at(spec: &str, input: &str) -> Result<(State, f64)> {
    let mut x = [0.0; N_STATES];
    let mut u = 0.0;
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
                    None if name == input => u = v,
                    None => {
                        let known: Vec<&str> = STATES.iter().map(|s| s.name).chain([input]).collect();
                        bail!("--at: unknown state or input `{name}` (known: {})", known.join(", "))
                    }
                }
            }
        }
    }
    Ok((x, u))
}

/// A named equilibrium of a rig with the optional terms: the arm at rest where its spring
/// balances the bias and the drive's torque at no command, θ0 = (τ_b + τ(0))/k0 (k0 ≠ 0), or
/// without a spring the command that cancels them, τ(u) = −τ_b (the bias and a drive's offset
/// are 0 by default: then the state and input as named). Returns (x, u).
pub fn balanced(p: &furuta_model::Parameters, drive: &Drive, mut x: State) -> (State, f64) {
    let at_rest = drive.quasi_static().torque(0.0, 0.0) + p.tau_bias;
    if at_rest == 0.0 {
        return (x, 0.0);
    }
    if p.k0 != 0.0 {
        x[furuta_model::state::THETA0] = at_rest / p.k0;
        return (x, 0.0);
    }
    (x, -at_rest / torque_per_input(drive, 0.0, 0.0))
}

/// Runs `furuta linearize`.
pub fn run(a: &LinearizeArgs) -> Result<ExitCode> {
    let mut inputs = Inputs::new();
    let file = super::params::load_parameter_file(a.params.as_deref(), &mut inputs)?;
    let (p, drive) = (file.parameters, file.drive);
    let (mut x, mut u) = parse_at(&a.at, drive.kind.input_name())?;
    if matches!(a.at.trim(), "upright" | "hanging") {
        (x, u) = balanced(&p, &drive, x);
    }
    let coulomb = if a.coulomb_slope { Coulomb::SlopeKept } else { Coulomb::SlopeDropped };
    let lin = Linearization::with_drive(&p, &drive, &x, u, coulomb);
    let dx = driven_derivative(&p, &drive.quasi_static(), &x, u);
    print!("{}", report(&lin, &dx, &p));
    if let Some(out) = &a.json {
        let mut text = serde_json::to_string_pretty(&json(&lin))?;
        text.push('\n');
        crate::output::write_atomic(out, text.as_bytes(), &inputs)?;
        eprintln!("wrote {}", out.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows()).map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect()).collect()
}

/// The state names of `lin`: the four mechanical states, and `current` when the motor current is the fifth.
fn state_names(lin: &Linearization) -> Vec<&'static str> {
    let mut names: Vec<&str> = STATES.iter().map(|s| s.name).collect();
    if lin.has_current_state() {
        names.push("current");
    }
    names
}

/// ∂τ/∂u [N·m per unit of u] of the drive with its current at its quasi-static value, at the
/// linearisation's input and arm rate: 1 for the torque, km for a current command, km/Rm for a voltage.
pub fn torque_per_input(drive: &Drive, u: f64, omega0: f64) -> f64 {
    let d = drive.quasi_static();
    let lifted = Drive { kind: d.kind, parameters: d.parameters.map(Dual::<1>::constant) };
    lifted.torque(Dual::variable(u, 0), Dual::constant(omega0)).du[0]
}

/// The JSON document: names, the drive, the four matrices, the eigenvalues as [re, im] pairs,
/// the controllability rank and its rule.
pub fn json(lin: &Linearization) -> serde_json::Value {
    let output: Vec<&str> = OUTPUTS.iter().map(|&i| STATES[i].name).collect();
    let eig: Vec<[f64; 2]> = lin.eigenvalues().iter().map(|&(re, im)| [re, im]).collect();
    serde_json::json!({
        "state": state_names(lin),
        "input": [lin.drive.kind.input_name()],
        "input_unit": [lin.drive.kind.input_unit()],
        "drive": lin.drive.kind.name(),
        "torque_per_input": torque_per_input(&lin.drive, lin.u, lin.x[furuta_model::state::OMEGA0]),
        "coulomb_slope": lin.coulomb == Coulomb::SlopeKept,
        "output": output,
        "x": lin.x,
        "u": [lin.u],
        "A": rows(&lin.a),
        "B": rows(&lin.b),
        "C": rows(&lin.c),
        "D": rows(&lin.d),
        "eigenvalues": eig,
        "controllability_rank": lin.controllability_rank(),
        "controllability_rank_rule": RANK_RULE,
    })
}

fn report(lin: &Linearization, dx: &State, p: &furuta_model::Parameters) -> String {
    let mut s = String::new();
    let kind = lin.drive.kind;
    let (input, unit) = (kind.input_name(), kind.input_unit());
    let mut at: Vec<String> =
        STATES.iter().zip(&lin.x).map(|(st, v)| format!("{} = {v} {}", st.name, st.unit)).collect();
    if lin.has_current_state() {
        at.push(format!("current = {} A (its equilibrium for this state and input)", lin.x[N_STATES]));
    }
    let _ = writeln!(s, "linearized at {}, {input} = {} {unit}", at.join(", "), lin.u);
    let residual = dx.iter().fold(0.0f64, |m, d| m.max(d.abs()));
    if residual > 1e-12 {
        let _ = writeln!(s, "(not an equilibrium: |dx/dt| up to {residual:.3e})");
    }
    let d = &lin.drive.parameters;
    match kind {
        DriveKind::Torque => {}
        DriveKind::Current => {
            let _ = writeln!(
                s,
                "drive = \"current\": the input is the current command [A], torque km*i with km = {} N.m/A{}",
                d.km,
                if lin.has_current_state() {
                    format!("; the loop's current is the fifth state (wc = {} rad/s)", d.wc)
                } else {
                    " (the ideal loop, wc = 0)".to_string()
                }
            );
        }
        DriveKind::Voltage => {
            let _ = writeln!(
                s,
                "drive = \"voltage\": the input is the motor voltage [V] (km = {} N.m/A, Rm = {} Ohm); the back-EMF \
                 damping km^2/Rm = {:.6e} N.m.s/rad is in A{}",
                d.km,
                d.rm,
                d.km * d.km / d.rm,
                if lin.has_current_state() {
                    format!("; the motor current is the fifth state (Lm = {} H)", d.lm)
                } else {
                    " (the quasi-static motor, Lm = 0)".to_string()
                }
            );
        }
    }
    if p.fc0 != 0.0 || p.fc1 != 0.0 {
        let _ = writeln!(
            s,
            "{}",
            match lin.coulomb {
                Coulomb::SlopeDropped => format!(
                    "Coulomb slope dropped: the derivative of fc*tanh(omega/eps) (fc/eps = {:.4e}, {:.4e} N.m.s/rad \
                     at rest, a regularisation) is not in A, as in the LQR's design; --coulomb-slope keeps it",
                    p.fc0 / p.eps,
                    p.fc1 / p.eps
                ),
                Coulomb::SlopeKept => "Coulomb slope kept (--coulomb-slope): A holds the derivative of \
                                       fc*tanh(omega/eps), fc/eps at rest"
                    .to_string(),
            }
        );
    }
    let names = state_names(lin);
    let _ = writeln!(s, "x = ({}), u = ({input}) [{unit}], y = (theta0, theta1)", names.join(", "));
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
    let _ = writeln!(s, "controllability rank: {} of {} ({RANK_RULE})", lin.controllability_rank(), lin.n_states());
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn at_names_upright_hanging_or_states() {
        assert_eq!(parse_at("upright", "tau").unwrap(), ([0.0; 4], 0.0));
        assert_eq!(parse_at("hanging", "tau").unwrap().0[THETA1], std::f64::consts::PI);
        let (x, tau) = parse_at("theta1=0.1, omega0=2,tau=0.01", "tau").unwrap();
        assert_eq!((x, tau), ([0.0, 2.0, 0.1, 0.0], 0.01));
        assert_eq!(parse_at("voltage=2", "voltage").unwrap().1, 2.0);
        for bad in ["sideways", "theta2=1", "theta1=x", "theta1=inf", "voltage=1"] {
            assert!(parse_at(bad, "tau").is_err(), "{bad}");
        }
    }
}
