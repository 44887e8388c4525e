//! What several subcommands read the same way: parameter files (with the files read noted as
//! the command's inputs) and `NAME=VALUE,…` lists of parameters.

use anyhow::{Context, Result};
use furuta_ident::inputs::Inputs;
use furuta_model::{ParameterId, Parameters};
use std::path::Path;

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
