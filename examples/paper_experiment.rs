//! The paper's open-loop experiment from Rust: Table I, τ = 0.17 N·m for
//! 0 ≤ t < 0.2 s from rest hanging (θ1 = π), 3 s (Antonio-Cruz et al. 2015,
//! Fig. 4); prints the state at the times of the reference solution
//! `furuta_model::reference::PAPER_EXPERIMENT`; given a file name, also writes the
//! figure of θ0, θ1 and τ over time there (an SVG). It writes nothing else.
//!
//!     cargo run --release --example paper_experiment
//!     cargo run --release --example paper_experiment -- figure.svg

#[path = "support/figure.rs"]
mod figure;

use furuta_model::state::{OMEGA0, OMEGA1, THETA0, THETA1};
use furuta_model::{Excitation, Pulse, Tolerances, simulate, table1};
use std::f64::consts::PI;
use std::path::PathBuf;

fn main() -> Result<(), String> {
    let figure: Option<PathBuf> = std::env::args_os().nth(1).map(PathBuf::from);
    if let Some(path) = &figure {
        figure::check(path)?;
    }
    let step = 1e-3;
    let tr =
        simulate(&table1(), [0.0, 0.0, PI, 0.0], &Excitation::Pulse(Pulse::PAPER), 3.0, step, Tolerances::default())
            .map_err(|e| e.to_string())?;
    println!("{:>5} {:>14} {:>14} {:>14} {:>14}", "t [s]", "θ0 [rad]", "θ̇0 [rad/s]", "θ1 [rad]", "θ̇1 [rad/s]");
    for t in [0.2, 0.5, 1.0, 2.0, 3.0] {
        let k = (t / step).round() as usize;
        let x = tr.x[k];
        println!("{:>5.1} {:>14.9} {:>14.9} {:>14.9} {:>14.9}", tr.t[k], x[THETA0], x[OMEGA0], x[THETA1], x[OMEGA1]);
    }
    if let Some(path) = figure {
        let series =
            |f: &dyn Fn(usize) -> f64| -> Vec<(f64, f64)> { (0..tr.t.len()).map(|k| (tr.t[k], f(k))).collect() };
        figure::write_svg(
            &path,
            "The paper's experiment: 0.17 N·m for 0.2 s (Table I)",
            &[
                ("θ0 [rad]", vec![("arm", series(&|k| tr.x[k][THETA0]))]),
                ("θ1 [rad]", vec![("pendulum", series(&|k| tr.x[k][THETA1]))]),
                ("τ [N·m]", vec![("torque", series(&|k| tr.tau[k]))]),
            ],
        )?;
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}
