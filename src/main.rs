//! `furuta`: the Furuta pendulum test-bed from the command line.
//!
//! Exit codes: 0 success; 2 bad input or a failed command (the message says
//! what and where); 3 an identification whose data do not determine the
//! parameters asked for (status `not_identifiable`, or `poor_fit`: the model
//! explains too little of the logs).

use clap::Parser;
use std::process::ExitCode;

mod cli;
mod commands;
mod output;
mod plot;

fn main() -> ExitCode {
    let args = cli::Cli::parse();
    match commands::run(args) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
