//! `furuta design`: the excitation that identifies chosen parameters of a rig best within its
//! limits, from the Cramér–Rao bound at the rig's parameters and noise levels
//! ([`furuta_ident::design`]); a table of the prediction on standard output, the signal as a
//! `t,tau` table (`t,voltage` or `t,current_command` for a drive rig).

use crate::cli::DesignArgs;
use anyhow::{Context, Result, bail};
use furuta_ident::IdentError;
use furuta_ident::design::{
    Criterion, DEFAULT_FREE, DesignPoint, DesignSettings, Limits, SignalKind, design, json, point_from_fit, table,
};
use furuta_ident::inputs::Inputs;
use std::process::ExitCode;

/// Largest torque of a torque-drive design without --max-torque [N·m].
const DEFAULT_MAX_TORQUE: f64 = 0.1;

/// Runs `furuta design`.
pub fn run(a: &DesignArgs) -> Result<ExitCode> {
    let outputs: Vec<(&std::path::Path, &str)> = std::iter::once((a.output.as_path(), "--output"))
        .chain(a.json.iter().map(|p| (p.as_path(), "--json")))
        .collect();
    for (path, option) in &outputs {
        crate::output::check_writable(path, option)?;
    }
    let given: Vec<&std::path::Path> = a.params.iter().chain(&a.from_fit).map(|p| p.as_path()).collect();
    crate::output::check_not_input(&outputs, &given)?;
    let mut inputs = Inputs::new();
    if a.output == a.json.clone().unwrap_or_default() {
        bail!("--output and --json name the same file ({})", a.output.display());
    }
    let fallback = DesignPoint::torque_rig(furuta_model::table1());
    let (mut point, mut notes) = match (&a.params, &a.from_fit) {
        (Some(path), _) => {
            let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
            inputs.note(path);
            let file = furuta_model::ParameterFile::with_current_from_toml_str(&text)
                .with_context(|| format!("{}", path.display()))?;
            // Encoder lines where the file gives none: the fallback's.
            let default = [fallback.lines0, fallback.lines1];
            let lines = |j: usize| file.cpr[j].and_then(|c| u32::try_from(c).ok()).unwrap_or(default[j]);
            let mut drive = file.drive;
            let mut notes = Vec::new();
            if drive.parameters.lm > 0.0 && drive.kind == furuta_model::DriveKind::Voltage {
                // As `furuta identify` fits the motor: the design's bound is the estimator's.
                notes.push(format!(
                    "Lm is held at 0 (the quasi-static motor, as identify fits it), not at the given {:e} H of {}",
                    drive.parameters.lm,
                    path.display()
                ));
                drive.parameters.lm = 0.0;
            }
            let point =
                DesignPoint { parameters: file.parameters, lines0: lines(0), lines1: lines(1), drive, ..fallback };
            (point, notes)
        }
        (None, Some(path)) => {
            let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
            inputs.note(path);
            point_from_fit(&text, &fallback).map_err(|e| {
                let why = match e {
                    IdentError::InvalidOption { message, .. } => message,
                    e => e.to_string(),
                };
                anyhow::anyhow!("--from-fit {}: {why}", path.display())
            })?
        }
        (None, None) => (fallback, Vec::new()),
    };
    if let Some(noise) = a.torque_noise {
        point.torque_noise = noise;
    }
    let arm_range = parse_range(&a.arm_range)?;
    let max_input = input_limit(a, &point.drive)?;
    let limits = Limits { max_input, max_arm_speed: a.max_arm_speed, arm_range, keep_hanging: a.keep_hanging };
    let mut s = DesignSettings::new(point, a.duration, a.rate, limits);
    let mut free = DEFAULT_FREE.to_vec();
    s.targets = if a.target.trim() == "all" {
        free.clone()
    } else {
        let mut ids = Vec::new();
        for name in a.target.split(',').map(str::trim).filter(|n| !n.is_empty()) {
            let id = super::params::parameter_id(name, "--target")?;
            if ids.contains(&id) {
                bail!("--target: `{name}` is named twice");
            }
            if !free.contains(&id) {
                free.push(id);
            }
            ids.push(id);
        }
        if ids.is_empty() {
            bail!("--target: give parameter names (e.g. b1,fc1) or `all`");
        }
        ids
    };
    s.free = free;
    s.criterion = if a.criterion == "a" { Criterion::A } else { Criterion::D };
    s.signal = if a.signal == "steps" { SignalKind::Steps { hold: a.hold } } else { SignalKind::Multisine };
    (s.f_min, s.f_max, s.count, s.seed, s.evaluations) = (a.f_min, a.f_max, a.count, a.seed, a.evaluations);
    s.max_held = a.max_held;
    let mut d = design(&s).map_err(|e| anyhow::anyhow!("{}", message(&e)))?;
    notes.append(&mut d.notes);
    d.notes = notes;
    print!("{}", table(&d));
    crate::output::write_atomic(&a.output, d.to_csv_string().as_bytes(), &inputs)?;
    if let Some(path) = &a.json {
        crate::output::write_atomic(path, json(&d).as_bytes(), &inputs)?;
    }
    Ok(ExitCode::SUCCESS)
}

/// The input limit of the design: --max-torque for a torque-drive rig, --max-command (or the
/// drive's own clamp) for a drive rig; the other option is refused, naming the rig's drive.
fn input_limit(a: &DesignArgs, drive: &furuta_model::Drive) -> Result<f64> {
    use furuta_model::{DriveKind, DriveParameterId};
    let clamp = match drive.kind {
        DriveKind::Torque => {
            if let Some(c) = a.max_command {
                bail!(
                    "--max-command {c}: the rig has no drive (its input is the torque): give --max-torque [N·m], or \
                     --params with a current or voltage drive"
                );
            }
            return Ok(a.max_torque.unwrap_or(DEFAULT_MAX_TORQUE));
        }
        DriveKind::Current => DriveParameterId::IMax,
        DriveKind::Voltage => DriveParameterId::VMax,
    };
    let (input, unit) = (drive.kind.input_name().replace('_', " "), drive.kind.input_unit());
    if let Some(t) = a.max_torque {
        bail!("--max-torque {t}: the rig's input is its {} drive's {input} [{unit}]: give --max-command", drive.kind);
    }
    match a.max_command {
        Some(c) => Ok(c),
        None if drive.parameters[clamp].is_finite() => Ok(drive.parameters[clamp]),
        None => bail!(
            "--max-command: the {} drive (of --params or --from-fit) gives no {} to limit its {input} by: give \
             --max-command [{unit}]",
            drive.kind,
            clamp.name()
        ),
    }
}

/// An error of the design, an invalid setting named as its command-line option.
fn message(e: &IdentError) -> String {
    match e {
        IdentError::InvalidOption { name, message } => format!("--{name}: {message}"),
        e => e.to_string(),
    }
}

/// Parses `--arm-range MIN,MAX` [rad].
fn parse_range(text: &str) -> Result<[f64; 2]> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let [lo, hi] = parts[..] else { bail!("--arm-range: `{text}` is not MIN,MAX (e.g. -3,3)") };
    let num = |v: &str| v.parse::<f64>().with_context(|| format!("--arm-range: `{v}` is not a number"));
    Ok([num(lo)?, num(hi)?])
}
