//! `furuta synth`: a synthetic rig log, as a rig with the given parameters would record it.
//! A parameter file with a current or voltage drive makes the excitation the drive's command
//! and the log a drive log (`t,voltage,theta0,theta1[,current]`). `--input` plays an input
//! table (`t,tau`, `t,voltage`, `t,current_command`; see [`super::input_table`]).

use crate::cli::SynthArgs;
use anyhow::{Result, bail};
use furuta_ident::inputs::Inputs;
use furuta_ident::synth::{DriveSynthSettings, MAX_DELAY, SynthSettings, synthesize, synthesize_drive};
use furuta_model::{DRIVE_PARAMETERS, Drive, DriveKind, DriveParameterId, Excitation, ParameterId, Parameters, Pulse};
use std::process::ExitCode;

/// Log length without --duration or --input [s].
const DEFAULT_DURATION: f64 = 10.0;

/// The excitation's amplitude on a torque rig without --amplitude [N·m].
const DEFAULT_TORQUE: f64 = 0.05;

/// The share of a drive's limit (v_max, i_max) the excitation takes without --amplitude.
const DEFAULT_SHARE_OF_LIMIT: f64 = 0.2;

/// The excitation's amplitude without --amplitude, in the drive's unit: [`DEFAULT_TORQUE`] on a
/// torque rig, [`DEFAULT_SHARE_OF_LIMIT`] of the drive's limit, or, for a drive with no limit,
/// the command whose (quasi-static, at rest) torque is [`DEFAULT_TORQUE`].
pub fn default_amplitude(drive: &Drive) -> f64 {
    let p = &drive.parameters;
    match drive.kind {
        DriveKind::Torque => DEFAULT_TORQUE,
        DriveKind::Voltage if p.v_max.is_finite() => DEFAULT_SHARE_OF_LIMIT * p.v_max,
        DriveKind::Voltage => DEFAULT_TORQUE * p.rm / p.km,
        DriveKind::Current if p.i_max.is_finite() => DEFAULT_SHARE_OF_LIMIT * p.i_max,
        DriveKind::Current => DEFAULT_TORQUE / p.km,
    }
}

/// Runs `furuta synth`.
pub fn run(a: &SynthArgs) -> Result<ExitCode> {
    let mut inputs = Inputs::new();
    let file = super::params::load_parameter_file(a.params.as_deref(), &mut inputs)?;
    let (mut params, mut drive) = (file.parameters, file.drive);
    if let Some(list) = &a.set {
        apply_set(&mut params, &mut drive, list)?;
    }
    let kind = drive.kind;
    // Encoder lines: the option, else the file's cpr0/cpr1 (whole numbers from 1 up), else 500 and 1024.
    let file_lines = |j: usize| file.cpr[j].and_then(|c| u32::try_from(c).ok());
    let lines0 = a.lines0.or(file_lines(0)).unwrap_or(500);
    let lines1 = a.lines1.or(file_lines(1)).unwrap_or(1024);
    if kind == DriveKind::Torque {
        for (given, name) in [(a.current_column, "--current-column"), (a.delay.is_some(), "--delay")] {
            if given {
                bail!("{name} needs a parameter file with `drive = \"current\"` or `drive = \"voltage\"` (--params)");
            }
        }
    }
    if !(a.current_noise.is_finite() && a.current_noise >= 0.0) {
        bail!("--current-noise must be a non-negative number [A], not {}", a.current_noise);
    }
    let (input_delay, current_delay) = match &a.delay {
        Some(list) => parse_delays(list, kind)?,
        None => (0, 0),
    };
    let amplitude = a.amplitude.unwrap_or_else(|| default_amplitude(&drive));
    for (name, v) in [
        ("--amplitude", amplitude),
        ("--width", a.width),
        ("--period", a.period),
        ("--f-min", a.f_min),
        ("--f-max", a.f_max),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            bail!("{name} must be a non-negative number, not {v}");
        }
    }
    if matches!(a.excitation.as_str(), "multisine" | "chirp") {
        if !(a.f_max > a.f_min) {
            bail!("--f-max ({} Hz) must be above --f-min ({} Hz)", a.f_max, a.f_min);
        }
        if a.f_max > 0.5 * a.rate {
            bail!(
                "--f-max ({} Hz) is above half the sample rate --rate ({} Hz): the log could not represent it",
                a.f_max,
                a.rate
            );
        }
    }
    if a.arm_locked && a.excitation != "none" && a.excitation != "multisine" {
        bail!("--arm-locked holds the arm, so it takes no torque: leave out --excitation {}", a.excitation);
    }
    let table = match &a.input {
        Some(path) => {
            if a.arm_locked {
                bail!("--arm-locked holds the arm, so it takes no input: leave out --input {}", path.display());
            }
            let table = super::input_table::read(path, kind.input_name(), &mut inputs)?;
            Some((table.excitation(path)?, table.t[table.t.len() - 1]))
        }
        None => None,
    };
    if let (Some(d), Some((_, end)), Some(path)) = (a.duration, &table, &a.input) {
        if d > end * (1.0 + 1e-12) {
            bail!(
                "--duration {d} s is longer than the input table {} (its last row is at {end} s): the log would hold \
                 its last value for the rest; give --duration {end} or less",
                path.display()
            );
        }
    }
    let duration = a.duration.or(table.as_ref().map(|t| t.1)).unwrap_or(DEFAULT_DURATION);
    let excitation = match a.excitation.as_str() {
        _ if table.is_some() => table.map(|t| t.0).unwrap_or(Excitation::Zero),
        "none" => Excitation::Zero,
        "pulse" => Excitation::Pulse(Pulse { amplitude, start: 0.0, duration: a.width }),
        "pulse-train" => {
            if !(a.period > 0.0 && a.width <= 0.5 * a.period) {
                bail!("--width ({} s) must be at most half of --period ({} s) for a pulse train", a.width, a.period);
            }
            Excitation::PulseTrain { amplitude, period: a.period, width: a.width }
        }
        "chirp" => {
            if a.period <= 0.0 {
                bail!("--period (the sweep length) must be > 0 s");
            }
            Excitation::Chirp { amplitude, f0: a.f_min, f1: a.f_max, duration: a.period }
        }
        _ => Excitation::Multisine { rms: amplitude, f_min: a.f_min, f_max: a.f_max, count: 20 },
    };
    for (name, v) in [("--theta0", a.theta0), ("--theta1", a.theta1)] {
        if !v.is_finite() {
            bail!("{name} must be a finite angle in rad, not {v}");
        }
    }
    let settings = SynthSettings {
        parameters: params,
        excitation,
        duration,
        sample_rate: a.rate,
        cpr0: Some(lines0).filter(|&n| n > 0),
        cpr1: Some(lines1).filter(|&n| n > 0),
        torque_noise: a.torque_noise,
        seed: a.seed,
        initial_state: [a.theta0, 0.0, a.theta1, 0.0],
        arm_locked: a.arm_locked,
        encoder_phase: [0.0; 2],
        theta1_zero_error: a.theta1_zero.to_radians(),
    };
    // Each encoder's phase: given, or drawn from the seed.
    let drawn = settings.with_drawn_encoder_phases(a.seed).encoder_phase;
    let mut settings = settings;
    for (j, (given, name)) in
        [(a.encoder_phase0, "--encoder-phase0"), (a.encoder_phase1, "--encoder-phase1")].into_iter().enumerate()
    {
        settings.encoder_phase[j] = match given {
            Some(f) if f.is_finite() && (0.0..1.0).contains(&f) => f,
            Some(f) => bail!("{name} must be a fraction of a count in [0, 1), not {f}"),
            None => drawn[j],
        };
    }
    if !a.theta1_zero.is_finite() {
        bail!("--theta1-zero must be a finite angle in degrees, not {}", a.theta1_zero);
    }
    if kind == DriveKind::Torque {
        let log = synthesize(&settings)?;
        crate::output::write_or_stdout(a.output.as_deref(), log.to_csv_string().as_bytes(), &inputs)?;
        return Ok(ExitCode::SUCCESS);
    }
    if a.arm_locked {
        bail!(
            "--arm-locked is a drop test with no drive input: use a torque-drive parameter file (drive = \"{kind}\" here)"
        );
    }
    let (limit_name, limit) = match kind {
        DriveKind::Voltage => ("v_max", drive.parameters.v_max),
        _ => ("i_max", drive.parameters.i_max),
    };
    let limit = if limit.is_finite() {
        format!("the model clamps it at ±{limit_name} = {limit} {}", kind.input_unit())
    } else {
        format!("no clamp (the file gives no {limit_name})")
    };
    eprintln!(
        "drive = \"{kind}\": the excitation is the {} [{}], {}; {limit}; the column `{}` holds it{}",
        kind.input_name().replace('_', " "),
        kind.input_unit(),
        match &a.input {
            Some(path) => format!("the table {}", path.display()),
            None => format!(
                "amplitude {amplitude} {}{}",
                kind.input_unit(),
                if a.amplitude.is_none() { " (the default for this drive; --amplitude sets it)" } else { "" }
            ),
        },
        kind.input_name(),
        if a.current_column {
            format!(", `current` the motor current [A] (noise {} A)", a.current_noise)
        } else {
            String::new()
        }
    );
    let d = DriveSynthSettings {
        drive,
        log_current: a.current_column,
        current_noise: a.current_noise,
        input_delay,
        current_delay,
    };
    let log = synthesize_drive(&settings, &d)?;
    crate::output::write_or_stdout(a.output.as_deref(), log.to_csv_string().as_bytes(), &inputs)?;
    Ok(ExitCode::SUCCESS)
}

/// Parses `--delay NAME=SAMPLES,…` for a drive of kind `kind`: the input's delay (named by
/// the drive's input, `voltage` or `current_command`) and the current's (`current`) [samples].
fn parse_delays(list: &str, kind: DriveKind) -> Result<(usize, usize)> {
    let (mut input, mut current) = (0, 0);
    let input_name = kind.input_name();
    for (name, value, v) in super::params::name_values(list, "--delay", |item| {
        format!("--delay: `{item}` is not NAME=SAMPLES (e.g. {input_name}=1)")
    })? {
        if !(v.fract() == 0.0 && (0.0..=MAX_DELAY as f64).contains(&v)) {
            bail!("--delay: `{name}={value}`: a delay is a whole number of samples from 0 to {MAX_DELAY}");
        }
        if name == input_name {
            input = v as usize;
        } else if name == "current" {
            current = v as usize;
        } else {
            bail!("--delay: no channel `{name}` in a {kind}-drive log (its delays: {input_name}, current)");
        }
    }
    Ok((input, current))
}

/// Applies `--set NAME=VALUE,…` to the model's parameters `params` and the drive's `drive`
/// (`km`, `Rm`, `wc`, `i_max`, `v_max`, … of the drive the parameter file chose), each value
/// checked against its range and the drive's parameters together ([`Drive::validate_with_current`]: wc > 0 and Lm > 0 taken).
fn apply_set(params: &mut Parameters, drive: &mut Drive, list: &str) -> Result<()> {
    let pairs =
        super::params::name_values(list, "--set", |item| format!("--set: `{item}` is not NAME=VALUE (e.g. m1=0.038)"))?;
    let mut model = Vec::new();
    for (name, value, v) in pairs {
        if let Some(id) = DriveParameterId::from_name(name) {
            let info = id.info();
            if !info.drives.contains(&drive.kind) {
                let users: Vec<String> = info.drives.iter().map(|k| format!("\"{k}\"")).collect();
                bail!(
                    "--set: `{name}` is a parameter of drive = {} only, and this run's drive is \"{}\"{}",
                    users.join(" or "),
                    drive.kind,
                    if drive.kind == DriveKind::Torque { " (give --params FILE with a `drive` key)" } else { "" }
                );
            }
            drive.parameters[id] = v;
            drive.validate_with_current().map_err(|e| anyhow::anyhow!("--set {name}={value}: {e}"))?;
        } else if ParameterId::from_name(name).is_some() {
            model.push(format!("{name}={value}"));
        } else {
            let mut known: Vec<&str> = ParameterId::ALL.iter().map(|id| id.name()).collect();
            known.extend(DRIVE_PARAMETERS.iter().filter(|i| i.drives.contains(&drive.kind)).map(|i| i.name));
            bail!("--set: unknown parameter `{name}` (known: {})", known.join(", "));
        }
    }
    super::params::apply_assignments(params, &model.join(","), "--set")?;
    Ok(())
}
