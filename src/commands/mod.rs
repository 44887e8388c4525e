//! One module per subcommand.

use crate::cli::{Cli, Command};
use anyhow::{Context, Result};
use furuta_model::Parameters;
use std::path::Path;
use std::process::ExitCode;

mod animate;
mod demo;
mod fmu;
mod identify;
mod linearize;
mod plot;
mod simulate;
mod synth;

/// Runs the chosen subcommand.
pub fn run(cli: Cli) -> Result<ExitCode> {
    match cli.command {
        Command::Demo(a) => demo::run(&a),
        Command::Fmu(a) => fmu::run(&a),
        Command::Simulate(a) => simulate::run(&a),
        Command::Identify(a) => identify::run(&a),
        Command::Synth(a) => synth::run(&a),
        Command::Plot(a) => plot::run(&a),
        Command::Animate(a) => animate::run(&a),
        Command::Linearize(a) => linearize::run(&a),
    }
}

/// Reads a parameter file, or Table I when `path` is `None`.
pub fn load_params(path: Option<&Path>) -> Result<Parameters> {
    let Some(path) = path else { return Ok(Parameters::default()) };
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    Parameters::from_toml_str(&text).with_context(|| format!("{}", path.display()))
}

/// Parses `NAME=VALUE,NAME=VALUE` into `params`, naming the option in errors.
pub fn apply_assignments(params: &mut Parameters, list: &str, option: &str) -> Result<Vec<&'static str>> {
    let mut names = Vec::new();
    for item in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let (name, value) =
            item.split_once('=').with_context(|| format!("{option}: `{item}` is not NAME=VALUE (e.g. m1=0.038)"))?;
        let value: f64 = value
            .trim()
            .parse()
            .with_context(|| format!("{option}: the value of `{}` is not a number: `{}`", name.trim(), value.trim()))?;
        params.set(name.trim(), value).with_context(|| option.to_string())?;
        names.push(parameter_name(name.trim(), option)?);
    }
    Ok(names)
}

/// The static name of a parameter, or an error naming the option.
pub fn parameter_name(name: &str, option: &str) -> Result<&'static str> {
    furuta_model::PARAMETERS.iter().find(|p| p.name == name).map(|p| p.name).with_context(|| {
        let known: Vec<&str> = furuta_model::PARAMETERS.iter().map(|p| p.name).collect();
        format!("{option}: unknown parameter `{name}` (known: {})", known.join(", "))
    })
}
