//! `furuta select`: which optional model terms the logs support, by held-out prediction.

use crate::cli::SelectArgs;
use anyhow::Result;
use furuta_ident::inputs::Inputs;
use furuta_ident::report;
use furuta_ident::select::select;
use furuta_ident::terms::{Term, Terms};
use std::process::ExitCode;

/// Runs `furuta select`.
pub fn run(s: &SelectArgs) -> Result<ExitCode> {
    let a = &s.identify;
    for (given, option) in [(a.profile.is_some(), "--profile"), (a.plot_profile.is_some(), "--plot-profile")] {
        if given {
            anyhow::bail!(
                "{option}: `furuta select` compares candidates and profiles none; run `furuta identify --terms …` \
                 with the chosen terms for a profile"
            );
        }
    }
    if !a.plot.is_empty() {
        anyhow::bail!(
            "--plot: `furuta select` draws no figure; run `furuta identify --terms … --plot FILE` with the chosen terms"
        );
    }
    let mut format = super::identify::log_format(&a.format)?;
    super::identify::mat_selection(&a.format)?;
    let mut inputs = Inputs::new();
    let file =
        a.params.as_deref().map(|path| super::params::load_parameter_file(Some(path), &mut inputs)).transpose()?;
    format.rig_drive = file.as_ref().map(|f| f.drive.kind);
    let mut settings = super::identify::settings_of(a, file.as_ref())?;
    // --terms names the candidates' terms here: every combination of them is fitted.
    let terms = a.terms.unwrap_or(Terms::of(&Term::ALL));
    settings.terms = Terms::NONE;
    for (path, option) in a.json.iter().map(|p| (p, "--json")).chain(a.params_out.iter().map(|p| (p, "--params-out"))) {
        crate::output::check_writable(path, option)?;
    }
    let outputs: Vec<(&std::path::Path, &str)> = a
        .json
        .iter()
        .map(|p| (p.as_path(), "--json"))
        .chain(a.params_out.iter().map(|p| (p.as_path(), "--params-out")))
        .collect();
    let given_inputs: Vec<&std::path::Path> =
        a.logs.iter().chain(&s.held_out).map(|p| p.as_path()).chain(a.params.as_deref()).collect();
    crate::output::check_not_input(&outputs, &given_inputs)?;
    let mut logs = super::identify::read_logs(&a.logs, &format, &a.format, &mut inputs)?;
    let mut held_out = super::identify::read_logs(&s.held_out, &format, &a.format, &mut inputs)?;
    let rig = furuta_ident::pipeline::rig_record(file.as_ref(), &logs);
    if let Some(f) = &file {
        furuta_ident::pipeline::apply_rig_file(f, &mut logs, &mut settings);
        furuta_ident::pipeline::with_file_encoders(f, &mut held_out);
    }
    for log in logs.iter().chain(&held_out) {
        furuta_ident::drive_fit::check_drive_units(log, &settings.drive)?;
    }
    let progress = super::identify::spinner(a.quiet);
    let mut on_stage = |stage: &str| {
        if let Some(bar) = &progress {
            bar.set_message(format!("selecting: {stage}"));
        }
    };
    let drive = settings.drive;
    let selection = select(&logs, &held_out, &settings, terms, &drive, &mut on_stage);
    if let Some(bar) = progress {
        bar.finish_and_clear();
    }
    let mut selection = selection?;
    for c in &mut selection.candidates {
        c.fit.rig = rig;
    }
    print!("{}", report::selection_table(&selection));
    if let Some(path) = &a.json {
        inputs.write_file(path, report::selection_json(&selection))?;
        eprintln!("wrote {}", path.display());
    }
    let Some(chosen) = selection.chosen.map(|i| &selection.candidates[i]) else {
        if let Some(path) = &a.params_out {
            eprintln!("not writing {}: no candidate converged (see each one's status above)", path.display());
        }
        return Ok(ExitCode::from(3));
    };
    if let Some(path) = &a.params_out {
        inputs.write_file(path, report::parameter_file(&chosen.fit))?;
        eprintln!("wrote {} (the fit with {})", path.display(), chosen.terms.name());
    }
    Ok(ExitCode::SUCCESS)
}
