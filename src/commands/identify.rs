//! `furuta identify`: fit the rig's parameters to its logs.

use crate::cli::{IdentifyArgs, LogFormatArgs};
use anyhow::{Context, Result};
use furuta_ident::RigLog;
use furuta_ident::inputs::Inputs;
use furuta_ident::log::{AngleUnit, Column, Delimiter, LogFormat, MatSelection, TauActs, TimeBase};
use furuta_ident::pipeline::{IdentifySettings, identify};
use furuta_ident::profile::{self, ProfileSettings};
use furuta_ident::{FitStatus, report};
use std::io::IsTerminal;
use std::process::ExitCode;

/// Runs `furuta identify`.
pub fn run(a: &IdentifyArgs) -> Result<ExitCode> {
    let mut format = log_format(&a.format)?;
    mat_selection(&a.format)?;
    // The parameter file's values: the fit's known values and starting point, shown beside the result.
    let mut inputs = Inputs::new();
    let file =
        a.params.as_deref().map(|path| super::params::load_parameter_file(Some(path), &mut inputs)).transpose()?;
    let given = file.as_ref().map(|f| (f.parameters, f.drive.parameters));
    // A log without an input by name is read as the rig's drive's (the error names its input).
    format.rig_drive = file.as_ref().map(|f| f.drive.kind);
    let mut settings = settings_of(a, file.as_ref())?;
    // Every output is checked before the fit, so a bad path costs no fit and leaves no other output behind.
    for (path, option) in a.json.iter().map(|p| (p, "--json")).chain(a.params_out.iter().map(|p| (p, "--params-out"))) {
        crate::output::check_writable(path, option)?;
    }
    for path in &a.plot {
        crate::output::check_writable(path, "--plot")?;
        crate::plot::check_extension(path)?;
    }
    if let Some(path) = &a.plot_profile {
        if a.profile.is_none() {
            anyhow::bail!("--plot-profile needs --profile NAMES: the parameters whose profiles to plot");
        }
        crate::output::check_writable(path, "--plot-profile")?;
        crate::plot::check_extension(path)?;
    }
    // No output may replace an input (the logs, the parameter file).
    let outputs: Vec<(&std::path::Path, &str)> = a
        .json
        .iter()
        .map(|p| (p.as_path(), "--json"))
        .chain(a.params_out.iter().map(|p| (p.as_path(), "--params-out")))
        .chain(a.plot.iter().map(|p| (p.as_path(), "--plot")))
        .chain(a.plot_profile.iter().map(|p| (p.as_path(), "--plot-profile")))
        .collect();
    let given_inputs: Vec<&std::path::Path> = a.logs.iter().map(|p| p.as_path()).chain(a.params.as_deref()).collect();
    crate::output::check_not_input(&outputs, &given_inputs)?;
    let mut logs = read_logs(&a.logs, &format, &a.format, &mut inputs)?;
    // The rig as read, before the rig's file fills in what the logs do not say.
    let rig = furuta_ident::pipeline::rig_record(file.as_ref(), &logs);
    if let Some(f) = &file {
        furuta_ident::pipeline::apply_rig_file(f, &mut logs, &mut settings);
    }
    // A drive log in other units than its reader was told (mV, mA, a reversed sign, swapped
    // columns) is refused before the fit, which would report absurd parameters as the rig's.
    for log in &logs {
        furuta_ident::drive_fit::check_drive_units(log, &settings.drive)?;
    }
    // The parameters to profile are checked before the fit, so a bad name costs no fit.
    let profiled = match &a.profile {
        Some(list) => {
            let names: Vec<&str> = list.split(',').map(str::trim).filter(|s| !s.is_empty()).collect();
            profile::check(&names, &settings, &logs).map_err(|e| match e {
                furuta_ident::IdentError::InvalidOption { message, .. } => anyhow::anyhow!("--profile: {message}"),
                other => other.into(),
            })?
        }
        None => Vec::new(),
    };

    let progress = spinner(a.quiet);
    let mut on_stage = |stage: &str| {
        if let Some(bar) = &progress {
            bar.set_message(format!("identifying: {stage}"));
        }
    };
    let fit = identify(&logs, &settings, &mut on_stage).map(|mut fit| {
        if !profiled.is_empty() {
            // A poor fit's numbers are not the rig's: no interval around them means anything.
            if profile::profilable(&fit) && !matches!(fit.status, FitStatus::PoorFit { .. }) {
                // A parameter the fit did not estimate on its own (km of a voltage log without a
                // current) is skipped with a note, the others profiled.
                let (ids, skipped): (Vec<_>, Vec<_>) =
                    profiled.iter().partition(|&&id| profile::unprofilable(&fit, id).is_none());
                for id in skipped {
                    let why = profile::unprofilable(&fit, id).unwrap_or_default();
                    fit.notes.push(format!("the profile likelihood of {id} was not computed: {why}"));
                }
                if !ids.is_empty() {
                    on_stage(&format!("profile likelihood of {}", names(&ids)));
                    // A profile that fails after the fit is a note: the fit itself stands and is written.
                    match profile::profile(&logs, &settings, &fit, &ids, &ProfileSettings::default()) {
                        Ok(profiles) => fit.profiles = profiles,
                        Err(e) => fit
                            .notes
                            .push(format!("the profile likelihood of {} could not be computed: {e}", names(&ids))),
                    }
                }
            } else {
                fit.notes.push(format!(
                    "the profile likelihood of {} was not computed: the logs do not determine the parameters",
                    names(&profiled)
                ));
            }
        }
        fit
    });
    if let Some(bar) = progress {
        bar.finish_and_clear();
    }
    let mut fit = fit?;
    fit.rig = rig;
    if let (Some(f), None, true) = (&file, &a.delay, fit.drive.is_some()) {
        if f.delays.is_given() {
            fit.notes.push(format!(
                "the logs' delays are the parameter file's ({}), not estimated: give --delay to set others",
                a.params.as_deref().map_or_else(String::new, |p| p.display().to_string())
            ));
        }
    }

    let source = a.params.as_ref().map(|path| path.display().to_string());
    let given_values = source.as_deref().zip(given.as_ref()).map(|(s, (p, d))| (s, p, d));
    print!("{}", report::table_with_given(&fit, given_values));
    if let Some(path) = &a.json {
        inputs.write_file(path, report::json(&fit))?;
        eprintln!("wrote {}", path.display());
    }
    // A poor fit (the model explains too little of the logs, or its estimate fails a plausibility
    // check) determines the parameters no better than no fit: no parameter file is written, since
    // `simulate --params` and `fmu --params` would take whatever it held for the rig's values, and
    // a file of the given values alone would read as a result. The status names the cause.
    let determined = !matches!(
        fit.status,
        FitStatus::NotIdentifiable { .. } | FitStatus::PoorFit { .. } | FitStatus::IterationLimit
    );
    if let Some(path) = &a.params_out {
        if determined {
            inputs.write_file(path, report::parameter_file(&fit))?;
            eprintln!("wrote {}", path.display());
        } else if matches!(fit.status, FitStatus::PoorFit { .. }) {
            eprintln!(
                "not writing {}: a poor fit identifies no parameter (see the status above for the cause)",
                path.display()
            );
        } else if fit.status == FitStatus::IterationLimit {
            eprintln!(
                "not writing {}: the fit did not converge (it stopped at its iteration limit; see the notes for what \
                 to try)",
                path.display()
            );
        } else {
            eprintln!(
                "not writing {}: the logs do not determine the parameters (see the status above)",
                path.display()
            );
        }
    }
    for path in &a.plot {
        // The logs as fitted: a drive log's delays removed, a torque log's delay applied, θ1 less
        // its pendulum zero offset.
        let fitted: Vec<RigLog> = furuta_ident::pipeline::as_fitted(&logs, &fit);
        for file in crate::plot::fit_figure(&fitted, &fit, path, &inputs)? {
            eprintln!("wrote {}", file.display());
        }
    }
    if let Some(path) = &a.plot_profile {
        if fit.profiles.is_empty() {
            eprintln!("not writing {}: no profile was computed (see above)", path.display());
        } else {
            crate::plot::profile_figure(&fit, path, &inputs)?;
            eprintln!("wrote {}", path.display());
        }
    }
    Ok(if determined { ExitCode::SUCCESS } else { ExitCode::from(3) })
}

/// A column option: a 1-based number, or a header name.
fn column(s: &str) -> Column {
    match s.parse::<usize>() {
        Ok(i) => Column::Index(i),
        Err(_) => Column::name(s),
    }
}

/// The log format the options `f` describe (shared with `furuta validate`, `plot` and
/// `animate`). Prints a note on standard error for a deprecated option (`--cpr0`, `--cpr1`).
///
/// # Errors
/// None today beyond clap's own checks; the format's values are checked when a log is read.
pub(crate) fn log_format(f: &LogFormatArgs) -> Result<LogFormat> {
    for (axis, cpr) in [(0, f.cpr0), (1, f.cpr1)] {
        if let Some(n) = cpr {
            eprintln!(
                "note: --cpr{axis} {n} means an encoder of {n} lines, 4·{n} = {} raw ×4 counts per revolution: it is \
                 --lines{axis} {n} (give --counts{axis} N for N counts per revolution)",
                4 * u64::from(n)
            );
        }
    }
    let unit = |lines: Option<u32>, counts: Option<u32>| match (lines, counts) {
        (Some(lines), _) => AngleUnit::Lines { lines },
        (None, Some(per_rev)) => AngleUnit::Counts { per_rev },
        (None, None) if f.degrees => AngleUnit::Degrees,
        (None, None) => AngleUnit::Radians,
    };
    Ok(LogFormat {
        header: !f.no_header,
        delimiter: match f.delimiter.as_deref() {
            Some(",") => Delimiter::Byte(b','),
            Some(";") => Delimiter::Byte(b';'),
            Some("tab") => Delimiter::Byte(b'\t'),
            Some(_) => Delimiter::Whitespace,
            None => Delimiter::Detect,
        },
        time: match f.sample_period {
            Some(period) => TimeBase::Period { period },
            None => TimeBase::Column { column: column(&f.time_column), scale: f.time_scale },
        },
        tau: column(&f.tau_column),
        tau_scale: f.tau_scale,
        voltage: f.voltage_column.as_deref().map(column),
        voltage_scale: f.voltage_scale,
        current: f.current_column.as_deref().map(column),
        current_scale: f.current_scale,
        tau_acts: if f.tau_acts == "before" { TauActs::Before } else { TauActs::After },
        theta0: column(&f.theta0_column),
        theta1: column(&f.theta1_column),
        angle0: unit(f.lines0.or(f.cpr0), f.counts0),
        angle1: unit(f.lines1.or(f.cpr1), f.counts1),
        theta0_reversed: f.reverse_theta0,
        theta1_reversed: f.reverse_theta1,
        theta1_hanging_zero: f.theta1_zero_hanging,
        arm_locked: f.arm_locked,
        jitter_tolerance: f.jitter,
        start: f.start,
        stop: f.stop,
        ..LogFormat::default()
    })
}

/// How the options `f` say MAT-file logs are read: `Some` with `--mat` (every log is then read
/// as a MAT-file), `None` without (a log named `*.mat` is read as a MAT-file with the default
/// selection, any other as CSV). Shared with `furuta validate`, `plot` and `animate`.
///
/// # Errors
/// The identification's settings from the options of `a` and the rig's parameter file `file`
/// (its values known and the starting point, its drive the logs'): `--known`, `--free`,
/// `--fix`, `--terms`, `--delay`, `--horizons`, `--process-noise`, `--theta1-offset`,
/// `--max-iterations`.
pub(super) fn settings_of(a: &IdentifyArgs, file: Option<&furuta_model::ParameterFile>) -> Result<IdentifySettings> {
    let given = file.map(|f| (f.parameters, f.drive.parameters));
    let mut settings = IdentifySettings {
        method: a.method,
        known: given.map(|g| g.0).unwrap_or_default(),
        drive: file.map_or(furuta_model::Drive::TORQUE, |f| f.drive),
        ..IdentifySettings::default()
    };
    if let Some(d) = &a.delay {
        // `tau=N` is the torque logs' delay (−1 to 3); the other channels are a drive log's.
        let (tau, drive): (Vec<&str>, Vec<&str>) = d
            .split(',')
            .map(str::trim)
            .filter(|s| !s.is_empty())
            .partition(|item| item.split_once('=').is_some_and(|(name, _)| name.trim() == "tau"));
        for item in tau {
            let value = item.split_once('=').map_or("", |(_, v)| v.trim());
            let samples: i32 =
                value.parse().ok().filter(|v| furuta_ident::pipeline::TAU_DELAYS.contains(v)).with_context(|| {
                    format!(
                        "--delay: `{item}`: the torque's delay is a whole number of samples from {} to {} (−1: the \
                         row's torque acted before it, as FMPy's result files record an input)",
                        furuta_ident::pipeline::TAU_DELAYS.start(),
                        furuta_ident::pipeline::TAU_DELAYS.end()
                    )
                })?;
            settings.tau_delay = Some(samples);
        }
        if !drive.is_empty() {
            settings.delays = Some(furuta_ident::drive_fit::Delays::parse(&drive.join(",")).map_err(|e| match e {
                furuta_ident::IdentError::InvalidOption { message, .. } => anyhow::anyhow!("--delay: {message}"),
                other => other.into(),
            })?);
        }
    }
    if let Some(list) = &a.known {
        let (drive, model) = split_drive_items(list);
        for id in super::params::apply_assignments(&mut settings.known, &model, "--known")? {
            settings.mask.set(id, false);
        }
        for (name, _, value) in
            super::params::name_values(&drive, "--known", |item| format!("--known: `{item}` is not NAME=VALUE"))?
        {
            let id = furuta_model::DriveParameterId::from_name(name).with_context(|| format!("--known: {name}"))?;
            check_drive_parameter(id, settings.drive.kind, "--known")?;
            settings.drive.parameters[id] = value;
            settings.drive.validate_with_current().with_context(|| format!("--known {name}={value}"))?;
            settings.drive_known.push(id);
        }
    }
    let mut freed = Vec::new();
    for (list, free, option) in [(&a.free, true, "--free"), (&a.fix, false, "--fix")] {
        for name in list.iter().flat_map(|l| l.split(',')).map(str::trim).filter(|s| !s.is_empty()) {
            if let Some(id) = furuta_model::DriveParameterId::from_name(name) {
                check_drive_parameter(id, settings.drive.kind, option)?;
                if free {
                    anyhow::bail!(
                        "{option} {name}: the drive's parameters are fitted where the logs determine them (km and Rm \
                         of a voltage drive with a logged current, Rm of one without, km of a current drive); --fix \
                         or --known holds one"
                    );
                }
                settings.drive_known.push(id);
                continue;
            }
            let id = super::params::parameter_id(name, option)?;
            if free {
                freed.push(id);
            } else if freed.contains(&id) {
                anyhow::bail!("--fix {name}: {name} is also given to --free; a parameter is either fitted or fixed");
            }
            settings.mask.set(id, free);
        }
    }
    if let Some(terms) = a.terms {
        let fixed =
            |id: &furuta_model::ParameterId| a.fix.iter().flat_map(|l| l.split(',')).any(|n| n.trim() == id.name());
        if let Some(id) = terms.parameters(false).into_iter().find(fixed) {
            anyhow::bail!(
                "--fix {id}: {id} is a parameter of --terms {}; a parameter is either fitted or fixed",
                terms.name()
            );
        }
        settings.terms = terms;
    }
    if let Some(h) = &a.horizons {
        settings.output_error.horizons = h
            .split(',')
            .map(|s| s.trim().parse::<f64>().with_context(|| format!("--horizons: `{s}` is not a number of seconds")))
            .collect::<Result<_>>()?;
    }
    if let Some(q) = a.process_noise {
        settings.output_error.process_noise = q;
    }
    if let Some(mode) = a.theta1_offset {
        settings.theta1_offset = mode;
    }
    settings.output_error.max_iterations = a.max_iterations;
    Ok(settings)
}

/// The progress spinner of a fit on a terminal, unless `quiet`.
pub(super) fn spinner(quiet: bool) -> Option<indicatif::ProgressBar> {
    (!quiet && std::io::stderr().is_terminal()).then(|| {
        let bar = indicatif::ProgressBar::new_spinner();
        bar.enable_steady_tick(std::time::Duration::from_millis(100));
        bar
    })
}

/// A `--mat` value that cannot be parsed (an unknown channel: the message lists the known ones).
pub(crate) fn mat_selection(f: &LogFormatArgs) -> Result<Option<MatSelection>> {
    f.mat.as_deref().map(MatSelection::parse).transpose().map_err(|e| match e {
        furuta_ident::IdentError::InvalidOption { message, .. } => anyhow::anyhow!("--mat: {message}"),
        other => other.into(),
    })
}

/// The MAT-file selection to read the log at `path` with, if it is read as a MAT-file (see
/// [`mat_selection`]); an option of the CSV layout given for it is an error that names the
/// option and the file.
///
/// # Errors
/// `--no-header`, `--delimiter` or a column option given for a MAT-file.
pub(crate) fn mat_for(
    path: &std::path::Path,
    f: &LogFormatArgs,
    mat: Option<&MatSelection>,
) -> Result<Option<MatSelection>> {
    if mat.is_none() && !furuta_ident::log::is_mat_path(path) {
        return Ok(None);
    }
    let csv_only = [
        ("--no-header", f.no_header),
        ("--delimiter", f.delimiter.is_some()),
        ("--time-column", f.time_column != "t"),
        ("--tau-column", f.tau_column != "tau"),
        ("--voltage-column", f.voltage_column.is_some()),
        ("--current-column", f.current_column.is_some()),
        ("--theta0-column", f.theta0_column != "theta0"),
        ("--theta1-column", f.theta1_column != "theta1"),
    ];
    if let Some((option, _)) = csv_only.iter().find(|(_, given)| *given) {
        anyhow::bail!(
            "{}: {option} describes a CSV log, and this log is read as a MAT-file: name its variables with --mat, \
             e.g. --mat 't=time,tau=u(1,:),theta0=y(1,:),theta1=y(2,:)' (quoted: the shell reads parentheses)",
            path.display()
        );
    }
    Ok(Some(mat.cloned().unwrap_or_default()))
}

/// Reads every log at `paths` with `format`, the format of the options `f` (a MAT-file as
/// [`mat_for`] says, with the `--mat` of `f`), splitting each at
/// its gaps in time (every piece a log of its own), and prints the reader's notes on standard
/// error; each file read is noted in `inputs`.
///
/// # Errors
/// The first log that cannot be read.
pub(crate) fn read_logs(
    paths: &[std::path::PathBuf],
    format: &LogFormat,
    f: &LogFormatArgs,
    inputs: &mut Inputs,
) -> Result<Vec<RigLog>> {
    let mat = mat_selection(f)?;
    let mut logs = Vec::new();
    for path in paths {
        let read = match mat_for(path, f, mat.as_ref())? {
            Some(selection) => furuta_ident::log::read_mat_logs(path, format, &selection)?,
            None => furuta_ident::log::read_logs(path, format)?,
        };
        inputs.note(path);
        for note in &read.notes {
            eprintln!("note: {note}");
        }
        logs.extend(read.logs);
    }
    Ok(logs)
}

/// `list` (`NAME=VALUE,…`) split into the items that name a drive parameter (`km`, `Rm`, …)
/// and the others, each part as a list again.
fn split_drive_items(list: &str) -> (String, String) {
    let (drive, model): (Vec<&str>, Vec<&str>) =
        list.split(',').map(str::trim).filter(|s| !s.is_empty()).partition(|item| {
            furuta_model::DriveParameterId::from_name(item.split('=').next().unwrap_or("").trim()).is_some()
        });
    (drive.join(","), model.join(","))
}

/// Checks that the drive parameter `id`, given to `option`, belongs to the drive `kind` of the
/// parameter file (`wc` is a current drive's, `Rm` a voltage drive's, the torque drive has none).
///
/// # Errors
/// A parameter of another drive: the message names the option and the drive's own parameters.
fn check_drive_parameter(
    id: furuta_model::DriveParameterId,
    kind: furuta_model::DriveKind,
    option: &str,
) -> Result<()> {
    if id.info().drives.contains(&kind) {
        return Ok(());
    }
    let own: Vec<&str> =
        furuta_model::DRIVE_PARAMETERS.iter().filter(|i| i.drives.contains(&kind)).map(|i| i.name).collect();
    if own.is_empty() {
        anyhow::bail!(
            "{option} {}: a drive's parameter, and the fit has the torque drive, which has none: give --params FILE \
             with drive = \"voltage\" or \"current\"",
            id.name()
        );
    }
    anyhow::bail!(
        "{option} {}: not a parameter of the {kind} drive of the parameter file; that drive's parameters are {}",
        id.name(),
        own.join(", ")
    )
}

/// The parameters' names, comma-separated.
fn names(ids: &[furuta_ident::Profiled]) -> String {
    ids.iter().map(|id| id.name()).collect::<Vec<_>>().join(", ")
}
