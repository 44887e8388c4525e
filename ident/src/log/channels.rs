//! A log assembled from named channels of numbers (`t`, `tau` or `voltage` or
//! `current_command`, `current`, `theta0`, `theta1`), each a slice of one value per sample in
//! the unit the format declares: the assembly of a MAT-file's variables, and of arrays a caller
//! holds ([`from_arrays`]: the Python package's `furuta.Log`).

use super::format::{LogFormat, TimeBase};
use super::samples::{Angle, LogRead, Samples, finish};
use crate::IdentError;
use furuta_model::DriveKind;

/// The input channels and their drives: a log has one of them.
pub(super) const INPUTS: [(&str, DriveKind); 3] =
    [("tau", DriveKind::Torque), ("voltage", DriveKind::Voltage), ("current_command", DriveKind::Current)];

/// Reads a log (split at its gaps in time) from the named arrays `channels`, each
/// (`name`, values): `t` (unless the format gives a sample period), one input of [`INPUTS`]
/// (`tau` [N·m], `voltage` [V] or `current_command` [A]; none for an arm-locked log), `current`
/// [A] beside a drive's input, `theta0`, `theta1`, in the units and with the options of `format`
/// (scales, angle units, `tau_acts`, reversal, `start`/`stop`), as a CSV or MAT-file log is read.
/// `source` names the log in messages and in the fit.
///
/// # Errors
/// [`IdentError::LogFile`] naming the channel and the sample (1-based) of a value that is not
/// finite or not a whole count, channels of different lengths, a missing or a second input, an
/// unknown channel; those of the format's checks ([`IdentError::InvalidOption`]); those of
/// reading a log (time not increasing or not uniform, too few samples).
pub fn from_arrays(source: &str, format: &LogFormat, channels: &[(&str, &[f64])]) -> Result<LogRead, IdentError> {
    LogFormat { header: true, ..format.clone() }.check()?;
    let fail = |message: String| IdentError::LogFile { file: source.to_string(), message };
    const KNOWN: [&str; 7] = ["t", "tau", "voltage", "current_command", "current", "theta0", "theta1"];
    for (name, _) in channels {
        if !KNOWN.contains(name) {
            return Err(fail(format!("unknown channel `{name}`; the channels are {}", KNOWN.join(", "))));
        }
    }
    let given = |name: &str| channels.iter().any(|(n, _)| *n == name);
    let inputs: Vec<&(&str, DriveKind)> = INPUTS.iter().filter(|(n, _)| given(n)).collect();
    let drive = if format.arm_locked {
        DriveKind::Torque
    } else {
        match inputs.as_slice() {
            [] => {
                let kind = format.rig_drive.unwrap_or(DriveKind::Torque);
                let name = INPUTS.iter().find(|(_, d)| *d == kind).map_or("tau", |(n, _)| *n);
                return Err(fail(format!(
                    "no `{name}`: a log needs its input (tau [N·m], voltage [V] or current_command [A]), or \
                     arm_locked for a drop test"
                )));
            }
            [(_, d)] => *d,
            more => {
                let names: Vec<&str> = more.iter().map(|(n, _)| *n).collect();
                return Err(fail(format!(
                    "{} given: a log has one input (the torque, a voltage or a current command)",
                    names.join(" and ")
                )));
            }
        }
    };
    if drive == DriveKind::Torque && given("current") && !format.arm_locked {
        return Err(fail(
            "`current` is read with the log of a voltage or current drive only (`voltage` or `current_command`)".into(),
        ));
    }
    let timed = matches!(format.time, TimeBase::Column { .. });
    let mut wanted = vec!["theta1"];
    if timed {
        wanted.push("t");
    }
    if !format.arm_locked {
        wanted.push("theta0");
    }
    for name in wanted {
        if !given(name) {
            return Err(fail(format!("no `{name}`: the log needs one value of {name} per sample")));
        }
    }
    let mut named: Vec<(&str, String, &[f64])> = Vec::new();
    for (name, values) in channels {
        let skip = (*name == "t" && !timed)
            || (format.arm_locked && matches!(*name, "theta0" | "tau" | "voltage" | "current_command" | "current"));
        if !skip {
            named.push((name, format!("`{name}`"), values));
        }
    }
    if let Some((_, _, first)) = named.first() {
        if named.iter().any(|(_, _, v)| v.len() != first.len()) {
            let list: Vec<String> = named.iter().map(|(_, l, v)| format!("{l} has {}", v.len())).collect();
            return Err(fail(format!(
                "the channels have different numbers of samples: {}; every channel needs one value per sample",
                list.join(", ")
            )));
        }
    }
    let input = INPUTS.iter().find(|(_, d)| *d == drive).map_or("tau", |(n, _)| *n);
    assemble(&named, drive, input, source, format, true)
}

/// The log of the channels (name, label for messages, values) of equal length: `input` is the
/// input's channel, of the drive `drive`; `split` reads the pieces between gaps in time as logs
/// of their own.
pub(super) fn assemble(
    channels: &[(&str, String, &[f64])],
    drive: DriveKind,
    input: &str,
    file: &str,
    format: &LogFormat,
    split: bool,
) -> Result<LogRead, IdentError> {
    let fail = |message: String| IdentError::LogFile { file: file.to_string(), message };
    let get = |name: &str| channels.iter().find(|(n, _, _)| *n == name);
    let n = channels.first().map_or(0, |(_, _, v)| v.len());
    let at = |label: &str, k: usize, message: String| fail(format!("{label}, sample {}: {message}", k + 1));
    let (scale, period) = match format.time {
        TimeBase::Column { scale, .. } => (scale, None),
        TimeBase::Period { period } => (1.0, Some(period)),
    };
    let mut samples = Samples {
        t: Vec::new(),
        tau: Vec::new(),
        drive,
        current: get("current").map(|_| Vec::new()),
        theta0: Vec::new(),
        theta1: Vec::new(),
        angle0: Angle::new(0, format.angle0),
        angle1: Angle::new(1, format.angle1),
    };
    // 0-based index in the file of each sample kept.
    let mut index = Vec::new();
    let value = |name: &str, k: usize, scale: f64| -> Result<f64, IdentError> {
        let Some((_, label, v)) = get(name) else { return Ok(0.0) };
        let x = v[k];
        if !x.is_finite() {
            return Err(at(label, k, format!("the value is {x}: only finite numbers are allowed")));
        }
        let si = x * scale;
        if !si.is_finite() {
            return Err(at(label, k, format!("{x} is out of range once converted to SI units")));
        }
        Ok(si)
    };
    for k in 0..n {
        let t = match period {
            None => value("t", k, scale)?,
            Some(h) => k as f64 * h,
        };
        if format.start.is_some_and(|s| t < s) || format.stop.is_some_and(|s| t > s) {
            continue;
        }
        if samples.theta1.len() == format.max_samples {
            return Err(fail(format!(
                "the log has more than {} samples, the most a log may have: split or decimate it, or read a window \
                 of it with --start and --stop",
                format.max_samples
            )));
        }
        let angle = |name: &str, a: &mut Angle| -> Result<f64, IdentError> {
            let Some((_, label, v)) = get(name) else { return Ok(0.0) };
            a.take(v[k]).map_err(|m| at(label, k, m))?;
            value(name, k, a.scale)
        };
        samples.theta1.push(angle("theta1", &mut samples.angle1)?);
        if format.arm_locked {
            samples.theta0.push(0.0);
            samples.tau.push(0.0);
        } else {
            samples.theta0.push(angle("theta0", &mut samples.angle0)?);
            let scale = match drive {
                DriveKind::Torque => format.tau_scale,
                DriveKind::Voltage => format.voltage_scale,
                DriveKind::Current => 1.0,
            };
            samples.tau.push(value(input, k, scale)?);
            if let Some(i) = samples.current.as_mut() {
                i.push(value("current", k, format.current_scale)?);
            }
        }
        samples.t.push(t);
        index.push(k);
    }
    let time_label = get("t").map_or_else(|| "t".to_string(), |(_, l, _)| l.clone());
    finish(samples, file, format, period, split, &|k, message| at(&time_label, index[k], message), &|k| {
        format!("sample {} of {time_label}", index[k] + 1)
    })
}
