//! One module per subcommand, and below them the two they share: `params` (parameter files
//! and `NAME=VALUE` lists) and `trajectory` (a simulated trajectory as CSV).

use crate::cli::{Cli, Command};
use anyhow::Result;
use std::process::ExitCode;

mod animate;
mod demo;
mod design;
mod fmu;
mod identify;
mod input_table;
mod linearize;
mod params;
mod plot;
mod rig_params;
mod select;
mod simulate;
mod synth;
mod trajectory;
mod validate;

/// Runs the chosen subcommand.
pub fn run(cli: Cli) -> Result<ExitCode> {
    match cli.command {
        Command::Demo(a) => demo::run(&a),
        Command::Fmu(a) => fmu::run(&a),
        Command::Simulate(a) => simulate::run(&a),
        Command::Identify(a) => identify::run(&a),
        Command::Select(a) => select::run(&a),
        Command::Synth(a) => synth::run(&a),
        Command::Design(a) => design::run(&a),
        Command::Plot(a) => plot::run(&a),
        Command::Animate(a) => animate::run(&a),
        Command::Linearize(a) => linearize::run(&a),
        Command::Validate(a) => validate::run(&a),
        Command::RigParams(a) => rig_params::run(&a),
    }
}
