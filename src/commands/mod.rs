//! One module per subcommand.

use crate::cli::{Cli, Command};
use anyhow::{Context, Result};
use furuta_ident::inputs::Inputs;
use furuta_model::{ParameterId, Parameters};
use std::path::Path;
use std::process::ExitCode;

mod animate;
mod demo;
mod design;
mod fmu;
mod identify;
mod input_table;
mod linearize;
mod plot;
mod rig_params;
mod simulate;
mod synth;
mod validate;

/// Runs the chosen subcommand.
pub fn run(cli: Cli) -> Result<ExitCode> {
    match cli.command {
        Command::Demo(a) => demo::run(&a),
        Command::Fmu(a) => fmu::run(&a),
        Command::Simulate(a) => simulate::run(&a),
        Command::Identify(a) => identify::run(&a),
        Command::Synth(a) => synth::run(&a),
        Command::Design(a) => design::run(&a),
        Command::Plot(a) => plot::run(&a),
        Command::Animate(a) => animate::run(&a),
        Command::Linearize(a) => linearize::run(&a),
        Command::Validate(a) => validate::run(&a),
        Command::RigParams(a) => rig_params::run(&a),
    }
}

/// Reads a parameter file with its drive and encoders, a motor current state among them (a
/// current loop with wc > 0, a motor inductance Lm > 0), or Table I with the torque drive when
/// `path` is `None`; the file read is noted in `inputs`.
pub fn load_parameter_file(path: Option<&Path>, inputs: &mut Inputs) -> Result<furuta_model::ParameterFile> {
    let Some(path) = path else { return Ok(Parameters::default().into()) };
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    inputs.note(path);
    furuta_model::ParameterFile::with_current_from_toml_str(&text).with_context(|| format!("{}", path.display()))
}

/// Reads a parameter file, or Table I when `path` is `None`; a file choosing a drive other
/// than the torque drive is refused at its `drive` key; the file read is noted in `inputs`.
pub fn load_params(path: Option<&Path>, inputs: &mut Inputs) -> Result<Parameters> {
    let Some(path) = path else { return Ok(Parameters::default()) };
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    inputs.note(path);
    Parameters::from_toml_str(&text).with_context(|| format!("{}", path.display()))
}

/// Splits `NAME=VALUE,NAME=VALUE` into (name, value as written, value) triples, trimmed,
/// naming `option` in errors; `malformed` words the error for an item without `=`.
pub fn name_values<'a>(
    list: &'a str,
    option: &str,
    malformed: impl Fn(&str) -> String,
) -> Result<Vec<(&'a str, &'a str, f64)>> {
    let mut pairs = Vec::new();
    for item in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let (name, value) = item.split_once('=').with_context(|| malformed(item))?;
        let (name, value) = (name.trim(), value.trim());
        let v: f64 =
            value.parse().with_context(|| format!("{option}: the value of `{name}` is not a number: `{value}`"))?;
        pairs.push((name, value, v));
    }
    Ok(pairs)
}

/// Parses `NAME=VALUE,NAME=VALUE` into `params`, naming the option in errors; returns the parameters set.
pub fn apply_assignments(params: &mut Parameters, list: &str, option: &str) -> Result<Vec<ParameterId>> {
    let mut ids = Vec::new();
    for (name, _, value) in
        name_values(list, option, |item| format!("{option}: `{item}` is not NAME=VALUE (e.g. m1=0.038)"))?
    {
        params.set(name, value).with_context(|| option.to_string())?;
        ids.push(parameter_id(name, option)?);
    }
    Ok(ids)
}

/// The parameter called `name`, or an error naming the option and the known names.
pub fn parameter_id(name: &str, option: &str) -> Result<ParameterId> {
    ParameterId::from_name(name).with_context(|| {
        let known: Vec<&str> = ParameterId::ALL.iter().map(|id| id.name()).collect();
        format!("{option}: unknown parameter `{name}` (known: {})", known.join(", "))
    })
}

/// A simulated trajectory as CSV (`t,tau,` then every state by its name: `theta0,omega0,theta1,omega1`, SI units), through the
/// identification crate's one CSV writer: times to the nanosecond, values exact.
pub fn trajectory_csv(tr: &furuta_model::Trajectory) -> String {
    trajectory_csv_with_input(tr, "tau", None)
}

/// [`trajectory_csv`] with the input column called `input` (`voltage`, `current_command` for a
/// drive's command), and the motor current `current` [A] at each sample as a last column
/// `current` when given.
pub fn trajectory_csv_with_input(tr: &furuta_model::Trajectory, input: &str, current: Option<&[f64]>) -> String {
    use furuta_model::{N_STATES, state::STATES};
    /// A row: time, input, the states and the current, of which the first `.1` values are written.
    struct Row([f64; 3 + N_STATES], usize);
    impl AsRef<[f64]> for Row {
        fn as_ref(&self) -> &[f64] {
            &self.0[..self.1]
        }
    }
    let mut header: Vec<&str> = ["t", input].into_iter().chain(STATES.iter().map(|s| s.name)).collect();
    if current.is_some() {
        header.push("current");
    }
    let rows = tr.t.iter().zip(&tr.tau).zip(&tr.x).enumerate().map(|(k, ((&t, &u), x))| {
        let mut row = Row([0.0; 3 + N_STATES], 2 + N_STATES);
        row.0[0] = t;
        row.0[1] = u;
        row.0[2..2 + N_STATES].copy_from_slice(x);
        if let Some(&i) = current.and_then(|c| c.get(k)) {
            (row.0[2 + N_STATES], row.1) = (i, 3 + N_STATES);
        }
        row
    });
    furuta_ident::csv_out::time_series(&header, rows)
}
