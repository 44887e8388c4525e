//! `furuta validate`: how well given parameters predict logs they were not fitted on.

use crate::cli::ValidateArgs;
use anyhow::Result;
use furuta_ident::inputs::Inputs;
use furuta_ident::oe::OutputErrorSettings;
use furuta_ident::validate;
use std::process::ExitCode;

/// Runs `furuta validate`.
pub fn run(a: &ValidateArgs) -> Result<ExitCode> {
    let mut format = super::identify::log_format(&a.format)?;
    super::identify::mat_selection(&a.format)?;
    let mut inputs = Inputs::new();
    let file = super::params::load_parameter_file(Some(&a.params), &mut inputs)?;
    // A log without an input by name is read as the rig's drive's (the error names its input).
    format.rig_drive = Some(file.drive.kind);
    let delays = a.delay.as_deref().map(furuta_ident::drive_fit::Delays::parse).transpose().map_err(|e| match e {
        furuta_ident::IdentError::InvalidOption { message, .. } => anyhow::anyhow!("--delay: {message}"),
        other => other.into(),
    })?;
    // The rig's file gives its logger's delays when --delay does not.
    let from_file = delays.is_none() && file.delays.is_given();
    let delays = delays.or_else(|| from_file.then(|| furuta_ident::drive_fit::Delays::from(file.delays)));
    // The output is checked before the fits, so a bad path costs no fit.
    if let Some(path) = &a.json {
        crate::output::check_writable(path, "--json")?;
        let given: Vec<&std::path::Path> = a.logs.iter().map(|p| p.as_path()).chain([a.params.as_path()]).collect();
        crate::output::check_not_input(&[(path.as_path(), "--json")], &given)?;
    }
    let mut logs = super::identify::read_logs(&a.logs, &format, &a.format, &mut inputs)?;
    furuta_ident::pipeline::with_file_encoders(&file, &mut logs);
    let mut v =
        validate::validate_driven(&logs, &file.parameters, &file.drive, delays, &OutputErrorSettings::default())?;
    if let (true, Some(d)) = (from_file, delays) {
        v.notes.push(format!(
            "the logs' delays are {}'s: input {} and current {} samples removed (--delay sets others)",
            a.params.display(),
            d.input,
            d.current
        ));
    }
    print!("{}", validate::table(&v));
    if let Some(path) = &a.json {
        inputs.write_file(path, validate::json(&v))?;
        eprintln!("wrote {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}
