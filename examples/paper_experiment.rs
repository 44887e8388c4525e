//! The paper's open-loop experiment from Rust: Table I, τ = 0.17 N·m for
//! 0 ≤ t < 0.2 s from rest hanging (θ1 = π), 3 s (Antonio-Cruz et al. 2015,
//! Fig. 4); prints the state at the times of the reference solution
//! `furuta_model::reference::PAPER_EXPERIMENT`.
//!
//!     cargo run --release --example paper_experiment

use furuta_model::state::{OMEGA0, OMEGA1, THETA0, THETA1};
use furuta_model::{Excitation, Pulse, Tolerances, simulate, table1};
use std::f64::consts::PI;

fn main() -> Result<(), furuta_model::ModelError> {
    let step = 1e-3;
    let tr =
        simulate(&table1(), [0.0, 0.0, PI, 0.0], &Excitation::Pulse(Pulse::PAPER), 3.0, step, Tolerances::default())?;
    println!("{:>5} {:>14} {:>14} {:>14} {:>14}", "t [s]", "θ0 [rad]", "θ̇0 [rad/s]", "θ1 [rad]", "θ̇1 [rad/s]");
    for t in [0.2, 0.5, 1.0, 2.0, 3.0] {
        let k = (t / step).round() as usize;
        let x = tr.x[k];
        println!("{:>5.1} {:>14.9} {:>14.9} {:>14.9} {:>14.9}", tr.t[k], x[THETA0], x[OMEGA0], x[THETA1], x[OMEGA1]);
    }
    Ok(())
}
