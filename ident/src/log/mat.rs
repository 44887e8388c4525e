//! Rig logs in MATLAB Level 5 MAT-files (as `save` writes them by default, compressed or not,
//! and as Simulink, ControlDesk and `scipy.io.savemat` write them).
//!
//! A [`MatSelection`] says which variable, or which row, column or line of a matrix or 3-D
//! array, holds each channel of the log, in MATLAB's 1-based notation:
//! `t=time,tau=u(1,:),theta0=y(1,:),theta1=y(2,:)`, `theta1=y_all(2,1,:)`. The channels read
//! are then checked, converted and split exactly as the columns of a CSV log are (the shared
//! part of [`super::read`]), so every option of [`LogFormat`] but those of the CSV layout
//! (header, delimiter, comment, columns) applies.
//!
//! The file is walked by this module (its header, each variable's element, compressed ones
//! inflated, each variable's class, shape and name), so that every problem names the file, the
//! byte where it is and the variable; the numbers of the variables selected are decoded by the
//! `matfile` crate.

use std::io::Read;
use std::path::Path;

use super::read::{Angle, LogRead, Samples, finish};
use super::{LogFormat, RigLog, TimeBase};
use crate::IdentError;
use furuta_model::DriveKind;

/// The channels a MAT-file log can hold: the name in a `--mat` selection and what it is.
/// A channel's default variable is its name (and `time` for `t`).
pub const MAT_CHANNELS: &[(&str, &str)] = &[
    ("t", "time [s]"),
    ("tau", "torque τ [N·m]"),
    ("voltage", "voltage of a voltage drive [V]"),
    ("current_command", "current command of a current drive [A]"),
    ("current", "motor current of a drive log [A]"),
    ("theta0", "arm angle θ0 [rad]"),
    ("theta1", "pendulum angle θ1 [rad]"),
];

/// The input channels of [`MAT_CHANNELS`] and their drives: a log has one of them.
const INPUTS: [(&str, DriveKind); 3] =
    [("tau", DriveKind::Torque), ("voltage", DriveKind::Voltage), ("current_command", DriveKind::Current)];

/// Largest MAT-file read [bytes]: 2 GiB, far more than [`super::MAX_SAMPLES`] samples of a log.
pub const MAX_MAT_BYTES: u64 = 2 << 30;

/// Largest total size of a MAT-file's variables once inflated [bytes]: 2 GiB.
const MAX_INFLATED_BYTES: u64 = 2 << 30;

/// One index of a selection: `:` (the whole dimension) or a 1-based position.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum MatIndex {
    /// `:`, every element along the dimension.
    All,
    /// This 1-based position along the dimension.
    At(usize),
}

/// Where one channel is in a MAT-file: a variable, and optionally one index per dimension
/// (MATLAB's `y(2,:)`), of which at most one may select more than one element.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MatSelector {
    /// The variable's name.
    pub variable: String,
    /// The indices, one per dimension; empty for the whole variable (which must be a vector).
    pub indices: Vec<MatIndex>,
}

impl std::fmt::Display for MatSelector {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.variable)?;
        if !self.indices.is_empty() {
            let parts: Vec<String> = self
                .indices
                .iter()
                .map(|i| match i {
                    MatIndex::All => ":".to_string(),
                    MatIndex::At(k) => k.to_string(),
                })
                .collect();
            write!(f, "({})", parts.join(","))?;
        }
        Ok(())
    }
}

/// Which variable holds each channel of a MAT-file log (command line: `--mat`). A channel not
/// given is read from the variable of its own name (`t`, else `time`; `tau`; `theta0`;
/// `theta1`); the time is not read with [`TimeBase::Period`] (`--sample-period`).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct MatSelection {
    /// The channels given, by name (one of [`MAT_CHANNELS`]), in the order given.
    pub channels: Vec<(String, MatSelector)>,
}

/// The error of an invalid `--mat` value.
fn option_error(message: String) -> IdentError {
    IdentError::InvalidOption { name: "mat".into(), message }
}

/// The known channels, listed for messages.
fn channel_list() -> String {
    MAT_CHANNELS.iter().map(|(n, what)| format!("{n} ({what})")).collect::<Vec<_>>().join(", ")
}

impl MatSelection {
    /// Parses a selection such as `t=time,tau=u(1,:),theta0=y(1,:),theta1=y_all(2,1,:)`.
    ///
    /// # Errors
    /// [`IdentError::InvalidOption`] (`mat`) for an item without `=`, a channel that is not one
    /// of [`MAT_CHANNELS`] (the message lists them) or given twice, an empty variable name,
    /// unbalanced parentheses, or an index that is neither `:` nor a whole number from 1.
    pub fn parse(text: &str) -> Result<Self, IdentError> {
        let mut items = Vec::new();
        let (mut depth, mut start) = (0i32, 0);
        for (i, c) in text.char_indices() {
            match c {
                '(' => depth += 1,
                ')' => depth -= 1,
                ',' if depth == 0 => {
                    items.push(&text[start..i]);
                    start = i + 1;
                }
                _ => {}
            }
        }
        items.push(&text[start..]);
        let mut channels: Vec<(String, MatSelector)> = Vec::new();
        for item in items.into_iter().map(str::trim).filter(|s| !s.is_empty()) {
            let Some((name, selector)) = item.split_once('=') else {
                return Err(option_error(format!(
                    "`{item}` is not CHANNEL=VARIABLE (e.g. theta1=y(2,:)); the channels are {}",
                    channel_list()
                )));
            };
            let name = name.trim();
            if !MAT_CHANNELS.iter().any(|(n, _)| *n == name) {
                return Err(option_error(format!(
                    "unknown channel `{name}` in `{item}`; the channels are {}",
                    channel_list()
                )));
            }
            if channels.iter().any(|(n, _)| n == name) {
                return Err(option_error(format!("channel `{name}` is given twice")));
            }
            let selector = parse_selector(selector.trim(), item)?;
            channels.push((name.to_string(), selector));
        }
        if channels.is_empty() {
            return Err(option_error(format!(
                "no channel given: give CHANNEL=VARIABLE, e.g. theta1=y(2,:); the channels are {}",
                channel_list()
            )));
        }
        Ok(Self { channels })
    }

    /// The selector given for `channel`, if any.
    pub fn get(&self, channel: &str) -> Option<&MatSelector> {
        self.channels.iter().find(|(n, _)| n == channel).map(|(_, s)| s)
    }
}

/// Parses `name` or `name(i,j,…)` (`item` is the whole `channel=…` for messages).
fn parse_selector(s: &str, item: &str) -> Result<MatSelector, IdentError> {
    let (variable, indices) = match s.find('(') {
        None => (s, None),
        Some(open) => {
            let Some(inner) = s[open + 1..].strip_suffix(')') else {
                return Err(option_error(format!("`{item}`: the indices must end with `)`, as in y(2,:)")));
            };
            (s[..open].trim(), Some(inner))
        }
    };
    if variable.is_empty() || variable.contains([')', '(', '=', ' ', ':']) {
        return Err(option_error(format!("`{item}`: `{variable}` is not a variable name")));
    }
    let indices = match indices {
        None => Vec::new(),
        Some(inner) => inner
            .split(',')
            .map(str::trim)
            .map(|i| match i {
                ":" => Ok(MatIndex::All),
                _ => match i.parse::<usize>() {
                    Ok(k) if k >= 1 => Ok(MatIndex::At(k)),
                    Ok(_) => Err(option_error(format!("`{item}`: indices start at 1, as in MATLAB"))),
                    Err(_) => {
                        Err(option_error(format!("`{item}`: index `{i}` is neither `:` nor a whole number from 1")))
                    }
                },
            })
            .collect::<Result<_, _>>()?,
    };
    Ok(MatSelector { variable: variable.to_string(), indices })
}

/// Whether `path` names a MAT-file (extension `.mat`, in any case).
pub fn is_mat_path(path: &Path) -> bool {
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case("mat"))
}

/// Reads a rig log from a Level 5 MAT-file: the channels `selection` names (or the variables
/// of the channels' names), then everything [`super::read_logs`] does after parsing: `format`'s
/// time scale or sample period, torque scale, angle units (degrees, encoder counts), reversal,
/// hanging zero, arm lock, time window, jitter, gaps (pieces), `--tau-acts` and unwrapping.
/// The CSV layout of `format` (header, delimiter, comment, columns) is not used.
///
/// # Errors
/// Every error names the file; [`IdentError::LogFile`] for a file that is not a Level 5
/// MAT-file (a 7.3 HDF5 file, a Level 4 file, text) or is truncated or corrupt (with the byte
/// where), a variable that is missing (the message lists those present), not numeric (a
/// struct, cell, char or sparse array), complex, of a shape the selection does not fit, an
/// index out of range, channels of different lengths, a value that is not finite, and the
/// errors of the checks shared with CSV logs (too few samples, time not increasing or not
/// uniform, counts not whole); [`IdentError::Io`] if the file cannot be read;
/// [`IdentError::InvalidOption`] for a format that cannot be used.
pub fn read_mat_logs(path: &Path, format: &LogFormat, selection: &MatSelection) -> Result<LogRead, IdentError> {
    read_mat(path, format, selection, true)
}

/// [`read_mat_logs`] as one piece: a gap in time is an error, and notes are not returned.
///
/// # Errors
/// Those of [`read_mat_logs`], and [`IdentError::LogFile`] at a gap.
pub fn read_mat_log(path: &Path, format: &LogFormat, selection: &MatSelection) -> Result<RigLog, IdentError> {
    let file = path.display().to_string();
    read_mat(path, format, selection, false)?
        .logs
        .into_iter()
        .next()
        .ok_or_else(|| IdentError::LogFile { file, message: "the log has no samples".into() })
}

/// The names of the variables of the MAT-file at `path`, in file order.
///
/// # Errors
/// Those of [`read_mat_logs`] for a file that cannot be read or is not a Level 5 MAT-file.
pub fn mat_variables(path: &Path) -> Result<Vec<String>, IdentError> {
    let (file, bytes) = mat_bytes(path)?;
    let contents = scan(&bytes).map_err(|message| IdentError::LogFile { file, message })?;
    Ok(contents.variables.into_iter().map(|v| v.name).collect())
}

/// The file's name for messages and its bytes, at most [`MAX_MAT_BYTES`].
fn mat_bytes(path: &Path) -> Result<(String, Vec<u8>), IdentError> {
    let file = path.display().to_string();
    let io = |error| IdentError::Io { file: file.clone(), error };
    let f = std::fs::File::open(path).map_err(io)?;
    let size = f.metadata().map_err(io)?.len();
    if size > MAX_MAT_BYTES {
        return Err(IdentError::LogFile {
            file,
            message: format!(
                "the file has {size} bytes, more than the {MAX_MAT_BYTES} a MAT-file log may have: save a shorter log"
            ),
        });
    }
    let mut bytes = Vec::with_capacity(size as usize);
    f.take(MAX_MAT_BYTES + 1).read_to_end(&mut bytes).map_err(io)?;
    Ok((file, bytes))
}

/// [`read_mat_logs`] (`split`) or [`read_mat_log`].
fn read_mat(path: &Path, format: &LogFormat, selection: &MatSelection, split: bool) -> Result<LogRead, IdentError> {
    // The CSV layout is not used: its checks (columns by name need a header) do not apply.
    LogFormat { header: true, ..format.clone() }.check()?;
    let (file, bytes) = mat_bytes(path)?;
    let fail = |message: String| IdentError::LogFile { file: file.clone(), message };
    let contents = scan(&bytes).map_err(fail)?;
    parse_mat(&contents, &file, format, selection, split)
}

/// Takes the channels out of the scanned file and reads them as a log.
fn parse_mat(
    contents: &Contents,
    file: &str,
    format: &LogFormat,
    selection: &MatSelection,
    split: bool,
) -> Result<LogRead, IdentError> {
    let fail = |message: String| IdentError::LogFile { file: file.to_string(), message };
    let timed = matches!(format.time, TimeBase::Column { .. });
    if let (false, Some(t)) = (timed, selection.get("t")) {
        return Err(IdentError::InvalidOption {
            name: "sample-period".into(),
            message: format!("--mat t={t} names a time vector, and --sample-period says the log has none: give one"),
        });
    }
    // The input: the one selected, else `tau` if the file has it, else a drive's command it has.
    let has = |name: &str| selection.get(name).is_some() || contents.find(name).is_some();
    let drive = if format.arm_locked {
        DriveKind::Torque
    } else {
        let selected: Vec<&(&str, DriveKind)> = INPUTS.iter().filter(|(n, _)| selection.get(n).is_some()).collect();
        if selected.len() > 1 {
            let names: Vec<&str> = selected.iter().map(|(n, _)| *n).collect();
            return Err(IdentError::InvalidOption {
                name: "mat".into(),
                message: format!(
                    "--mat names {}: a log has one input (the torque, a voltage or a current command)",
                    names.join(" and ")
                ),
            });
        }
        match selected.first() {
            Some((_, d)) => *d,
            None => INPUTS.iter().find(|(n, _)| contents.find(n).is_some()).map_or(DriveKind::Torque, |(_, d)| *d),
        }
    };
    let input = INPUTS.iter().find(|(_, d)| *d == drive).map_or("tau", |(n, _)| *n);
    if drive == DriveKind::Torque && selection.get("current").is_some() {
        return Err(IdentError::InvalidOption {
            name: "mat".into(),
            message: "--mat current=…: a motor current is read with the log of a voltage or current drive only (a \
                      `voltage` or `current_command` channel)"
                .into(),
        });
    }
    let wanted: Vec<&str> = MAT_CHANNELS
        .iter()
        .map(|(n, _)| *n)
        .filter(|n| match *n {
            "t" => timed,
            "theta0" => !format.arm_locked,
            "tau" | "voltage" | "current_command" => !format.arm_locked && *n == input,
            "current" => drive != DriveKind::Torque && has("current"),
            _ => true,
        })
        .collect();
    // Each channel's selector: as given, or the variable of its name.
    let mut channels: Vec<(&str, MatSelector)> = Vec::new();
    for name in wanted {
        let selector = match selection.get(name) {
            Some(s) => s.clone(),
            None => {
                let defaults: &[&str] = if name == "t" { &["t", "time"] } else { &[name] };
                match defaults.iter().find(|d| contents.find(d).is_some()) {
                    Some(d) => MatSelector { variable: d.to_string(), indices: Vec::new() },
                    None => {
                        let hint = if name == "t" {
                            "name the time vector with --mat t=VARIABLE, or give --sample-period if the log has none"
                                .to_string()
                        } else {
                            format!("name the variable with --mat {name}=VARIABLE (e.g. {name}=y(1,:))")
                        };
                        return Err(fail(format!(
                            "no variable {} for the {}: {hint}; the file has {}",
                            defaults.iter().map(|d| format!("`{d}`")).collect::<Vec<_>>().join(" or "),
                            channel_what(name),
                            contents.listing()
                        )));
                    }
                }
            }
        };
        channels.push((name, selector));
    }
    let mut values: Vec<(&str, String, Vec<f64>)> = Vec::new();
    for (name, selector) in &channels {
        let label = format!("{name} = {selector}");
        let v = select(contents, selector).map_err(|m| fail(format!("{label}: {m}")))?;
        values.push((name, label, v));
    }
    if let Some((_, _, first)) = values.first() {
        if values.iter().any(|(_, _, v)| v.len() != first.len()) {
            let list: Vec<String> = values.iter().map(|(_, l, v)| format!("{l} has {}", v.len())).collect();
            return Err(fail(format!(
                "the channels have different numbers of samples: {}; every channel needs one value per sample",
                list.join(", ")
            )));
        }
    }
    let get = |name: &str| values.iter().find(|(n, _, _)| *n == name);
    let n = values.first().map_or(0, |(_, _, v)| v.len());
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

/// What a channel is, for messages.
fn channel_what(name: &str) -> &'static str {
    MAT_CHANNELS.iter().find(|(n, _)| *n == name).map_or("channel", |(_, w)| w)
}

/// The values `selector` picks from its variable, in order along the selected dimension; `Err`
/// with the message (without the file or channel) otherwise.
fn select(contents: &Contents, selector: &MatSelector) -> Result<Vec<f64>, String> {
    let name = &selector.variable;
    let Some(var) = contents.find(name) else {
        return Err(format!("no variable `{name}`; the file has {}", contents.listing()));
    };
    if var.class == 5 {
        return Err(format!("`{name}` is a sparse matrix, which is not read: store it as a full one (full({name}))"));
    }
    if let Some(what) = non_numeric(var.class) {
        return Err(format!("`{name}` is {what}, not a numeric array: select a numeric variable"));
    }
    if var.complex {
        return Err(format!("`{name}` is complex: a log's channels are real numbers"));
    }
    let shape = shape(&var.dims);
    let dims = &var.dims;
    // The index along each dimension (None: all of it), dimensions beyond the variable's
    // being of extent 1.
    let mut picks: Vec<Option<usize>> = Vec::new();
    let mut extents: Vec<usize> = dims.clone();
    if selector.indices.is_empty() {
        if dims.iter().filter(|&&d| d > 1).count() > 1 {
            return Err(format!(
                "`{name}` is a {shape} array, not a vector: select one line of it, e.g. {}",
                example(name, dims)
            ));
        }
        picks = vec![None; dims.len()];
    } else {
        let m = selector.indices.len();
        if m == 1 && dims.iter().filter(|&&d| d > 1).count() > 1 {
            return Err(format!(
                "`{name}` is {shape}: {selector} is MATLAB's linear indexing (one index counting down the columns), \
                 which a selection does not take: give one index per dimension, e.g. {}",
                example(name, dims)
            ));
        }
        if m < dims.len() && dims[m..].iter().any(|&d| d != 1) {
            return Err(format!(
                "`{name}` is {shape}: {selector} gives {m} ind{} for its {} dimensions; give one per dimension, e.g. {}",
                if m == 1 { "ex" } else { "ices" },
                dims.len(),
                example(name, dims)
            ));
        }
        extents.resize(m.max(dims.len()), 1);
        for (axis, index) in selector.indices.iter().enumerate() {
            match index {
                MatIndex::All => picks.push(None),
                MatIndex::At(i) => {
                    if *i > extents[axis] {
                        return Err(format!(
                            "index {i} of dimension {} is out of range: `{name}` is {shape}",
                            axis + 1
                        ));
                    }
                    picks.push(Some(i - 1));
                }
            }
        }
        picks.resize(extents.len(), Some(0));
        let open: Vec<usize> = (0..extents.len()).filter(|&a| picks[a].is_none() && extents[a] > 1).collect();
        if open.len() > 1 {
            return Err(format!(
                "{selector} selects a block of `{name}` ({shape}) with {} dimensions, not a vector: put `:` in one \
                 dimension only, e.g. {}",
                open.len(),
                example(name, dims)
            ));
        }
    }
    let data = decode(contents, var).map_err(|m| format!("`{name}`: {m}"))?;
    // Column-major strides.
    let mut strides = vec![1usize; extents.len()];
    for a in 1..extents.len() {
        strides[a] = strides[a - 1].saturating_mul(extents[a - 1]);
    }
    let base: usize = picks.iter().zip(&strides).map(|(p, s)| p.unwrap_or(0) * s).sum();
    let along = (0..extents.len()).find(|&a| picks[a].is_none() && extents[a] > 1);
    let count = along.map_or(if extents.contains(&0) { 0 } else { 1 }, |a| extents[a]);
    let stride = along.map_or(0, |a| strides[a]);
    (0..count)
        .map(|k| {
            data.get(base + k * stride)
                .copied()
                .ok_or_else(|| format!("`{name}` holds fewer values than its shape {shape}"))
        })
        .collect()
}

/// A selection of one line of an array of dimensions `dims`: `:` along the longest, 1 elsewhere.
fn example(name: &str, dims: &[usize]) -> String {
    let longest = (0..dims.len()).max_by_key(|&a| dims[a]).unwrap_or(0);
    let parts: Vec<&str> = (0..dims.len()).map(|a| if a == longest { ":" } else { "1" }).collect();
    format!("{name}({})", parts.join(","))
}

/// A shape as MATLAB shows it: `3×1000`.
fn shape(dims: &[usize]) -> String {
    dims.iter().map(usize::to_string).collect::<Vec<_>>().join("×")
}

/// What a MAT-file class that holds no numbers is; `None` for the numeric classes.
fn non_numeric(class: u8) -> Option<&'static str> {
    match class {
        6..=15 => None,
        1 => Some("a cell array"),
        2 => Some("a struct"),
        3 => Some("an object"),
        4 => Some("a char array (text)"),
        5 => Some("a sparse matrix"),
        16 => Some("a function handle"),
        17 => Some("an opaque object (a string, table or timeseries: store its numbers as a double array)"),
        _ => Some("of an unknown class"),
    }
}

/// The name of a numeric class, for listings.
fn class_name(class: u8) -> &'static str {
    match class {
        1 => "cell",
        2 => "struct",
        3 => "object",
        4 => "char",
        5 => "sparse",
        6 => "double",
        7 => "single",
        8 => "int8",
        9 => "uint8",
        10 => "int16",
        11 => "uint16",
        12 => "int32",
        13 => "uint32",
        14 => "int64",
        15 => "uint64",
        16 => "function handle",
        17 => "opaque",
        _ => "unknown class",
    }
}

/// One variable of a MAT-file as walked: its element's header fields and its contents.
#[derive(Debug)]
struct Variable {
    /// The variable's name.
    name: String,
    /// Its MATLAB class (`mxDOUBLE_CLASS` = 6, …).
    class: u8,
    /// Whether it has an imaginary part.
    complex: bool,
    /// Its dimensions (at least two).
    dims: Vec<usize>,
    /// Its `miMATRIX` element's contents, inflated if it was compressed.
    body: Vec<u8>,
}

/// A MAT-file as walked: its 128-byte header and its variables.
#[derive(Debug)]
struct Contents {
    /// The header as in the file (text, subsystem offset, version, byte order).
    header: Vec<u8>,
    /// Whether the file is big-endian (`MI`).
    big_endian: bool,
    /// The variables in file order.
    variables: Vec<Variable>,
}

impl Contents {
    /// The variable called `name` (the first, should a file have two).
    fn find(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// The variables, with shape and class, for messages.
    fn listing(&self) -> String {
        if self.variables.is_empty() {
            return "no variables".to_string();
        }
        let mut shown: Vec<String> = self
            .variables
            .iter()
            .take(20)
            .map(|v| {
                let complex = if v.complex { " complex" } else { "" };
                format!("`{}` ({} {}{complex})", v.name, shape(&v.dims), class_name(v.class))
            })
            .collect();
        if self.variables.len() > 20 {
            shown.push(format!("and {} more", self.variables.len() - 20));
        }
        shown.join(", ")
    }

    /// The 32-bit word at `bytes[at..at + 4]` in the file's byte order; `None` past the end.
    fn u32(&self, bytes: &[u8], at: usize) -> Option<u32> {
        word(bytes, at, self.big_endian)
    }
}

/// The 32-bit word at `bytes[at..at + 4]`, big- or little-endian; `None` past the end.
fn word(bytes: &[u8], at: usize, big_endian: bool) -> Option<u32> {
    let b: [u8; 4] = bytes.get(at..at.checked_add(4)?)?.try_into().ok()?;
    Some(if big_endian { u32::from_be_bytes(b) } else { u32::from_le_bytes(b) })
}

/// `n` rounded up to a multiple of 8.
fn pad8(n: usize) -> usize {
    n.div_ceil(8) * 8
}

/// `miMATRIX`, the data type of a variable's element.
const MI_MATRIX: u32 = 14;
/// `miCOMPRESSED`, a zlib stream holding one `miMATRIX` element.
const MI_COMPRESSED: u32 = 15;

/// Walks a Level 5 MAT-file: the header, then each variable's element (inflating compressed
/// ones) and the flags, dimensions and name at its start. `Err` with the message (without the
/// file's name).
fn scan(bytes: &[u8]) -> Result<Contents, String> {
    if bytes.len() < 128 {
        return Err(format!(
            "not a MAT-file: {} bytes, shorter than the 128-byte header of a Level 5 MAT-file (truncated?)",
            bytes.len()
        ));
    }
    let text = String::from_utf8_lossy(&bytes[..116]);
    if text.starts_with("MATLAB 7.3") || bytes.get(512..520) == Some(b"\x89HDF\r\n\x1a\n") {
        return Err("a MATLAB 7.3 (HDF5) MAT-file, which is not read: save it as a Level 5 file (`save(file, '-v7')`)"
            .to_string());
    }
    let big_endian = match &bytes[126..128] {
        b"IM" => false,
        b"MI" => true,
        _ if bytes[..128].iter().all(|b| b.is_ascii_graphic() || b.is_ascii_whitespace()) => {
            return Err("not a MAT-file but text: a CSV log is read without --mat (and not named *.mat)".to_string());
        }
        _ => {
            return Err(
                "not a Level 5 MAT-file: its header has no byte-order mark (`IM` or `MI` at byte 126); a Level 4 \
                 MAT-file or another format? (save it with `save(file, '-v7')`)"
                    .to_string(),
            );
        }
    };
    let version = u16::from_le_bytes([bytes[124], bytes[125]]);
    let version = if big_endian { version.swap_bytes() } else { version };
    if version != 0x0100 || bytes[..4].contains(&0) {
        return Err(format!(
            "not a Level 5 MAT-file: header version 0x{version:04x} (a Level 5 file has 0x0100; save it with \
             `save(file, '-v7')`)"
        ));
    }
    let mut contents = Contents { header: bytes[..128].to_vec(), big_endian, variables: Vec::new() };
    let mut at = 128;
    let mut inflated = 0u64;
    while at < bytes.len() {
        let rest = &bytes[at..];
        if rest.len() < 8 {
            if rest.iter().all(|&b| b == 0) {
                break;
            }
            return Err(format!(
                "truncated or corrupt: {} stray bytes at byte {at}, too few for an element",
                rest.len()
            ));
        }
        let (Some(kind), Some(n)) = (contents.u32(bytes, at), contents.u32(bytes, at + 4)) else { break };
        let n = n as usize;
        let end = at + 8 + n;
        if end > bytes.len() {
            return Err(format!(
                "truncated: the element at byte {at} declares {n} bytes, but the file ends {} bytes after its start",
                bytes.len() - at - 8
            ));
        }
        let data = &bytes[at + 8..end];
        let (body, next) = match kind {
            MI_MATRIX => (data.to_vec(), (at + 8 + pad8(n)).min(bytes.len())),
            MI_COMPRESSED => {
                let limit = MAX_INFLATED_BYTES - inflated;
                let mut out = Vec::new();
                let result = libflate::zlib::Decoder::new(data).and_then(|d| d.take(limit + 1).read_to_end(&mut out));
                if result.is_err() {
                    return Err(format!(
                        "corrupt: the compressed variable at byte {at} does not inflate (its zlib stream is damaged \
                         or cut short)"
                    ));
                }
                inflated += out.len() as u64;
                if inflated > MAX_INFLATED_BYTES {
                    return Err(format!("its variables inflate to more than {MAX_INFLATED_BYTES} bytes"));
                }
                let (Some(inner), Some(m)) = (contents.u32(&out, 0), contents.u32(&out, 4)) else {
                    return Err(format!("corrupt: the compressed variable at byte {at} inflates to too few bytes"));
                };
                if inner != MI_MATRIX {
                    return Err(format!(
                        "corrupt: the compressed element at byte {at} holds data of type {inner}, not a variable"
                    ));
                }
                let m = m as usize;
                let Some(body) = out.get(8..8 + m) else {
                    return Err(format!(
                        "truncated: the compressed variable at byte {at} declares {m} bytes but inflates to {}",
                        out.len() - 8
                    ));
                };
                (body.to_vec(), end)
            }
            other => {
                return Err(format!(
                    "corrupt: the element at byte {at} is of data type {other}, not a variable (miMATRIX {MI_MATRIX} \
                     or miCOMPRESSED {MI_COMPRESSED})"
                ));
            }
        };
        if !body.is_empty() {
            let var = variable(&contents, body).map_err(|m| format!("corrupt: the variable at byte {at}: {m}"))?;
            contents.variables.push(var);
        }
        at = next;
    }
    Ok(contents)
}

/// The flags, dimensions and name at the start of a variable's contents `body`.
fn variable(contents: &Contents, body: Vec<u8>) -> Result<Variable, String> {
    let u32_at = |at: usize| contents.u32(&body, at).ok_or_else(|| "its contents end early".to_string());
    // Array flags: miUINT32, 8 bytes: flags and class, nzmax.
    if u32_at(0)? != 6 || u32_at(4)? != 8 {
        return Err("its array flags are missing".into());
    }
    let flags = u32_at(8)?;
    let class = (flags & 0xff) as u8;
    let complex = flags & 0x0800 != 0;
    // Dimensions: miINT32, at least two.
    if u32_at(16)? != 5 {
        return Err("its dimensions are missing".into());
    }
    let n = u32_at(20)? as usize;
    if n < 8 || n % 4 != 0 || 24 + n > body.len() {
        return Err(format!("its dimensions take {n} bytes"));
    }
    let mut dims = Vec::new();
    let mut total = 1usize;
    for k in 0..n / 4 {
        let d = u32_at(24 + 4 * k)? as i32;
        let d = usize::try_from(d).map_err(|_| format!("dimension {} is {d}", k + 1))?;
        total = total.checked_mul(d).filter(|&t| t <= body.len()).ok_or("its dimensions exceed its data")?;
        dims.push(d);
    }
    // Name: miINT8, in the small element format when at most 4 bytes.
    let at = 24 + pad8(n);
    let tag = u32_at(at)?;
    let (name, _) = if tag >> 16 != 0 {
        let len = (tag >> 16) as usize;
        if tag & 0xffff != 1 || len > 4 {
            return Err("its name is malformed".into());
        }
        (body.get(at + 4..at + 4 + len).ok_or("its name is cut short")?, at + 8)
    } else {
        if tag != 1 {
            return Err("its name is malformed".into());
        }
        let len = u32_at(at + 4)? as usize;
        (body.get(at + 8..at + 8 + len).ok_or("its name is cut short")?, at + 8 + pad8(len))
    };
    let name = String::from_utf8_lossy(name).into_owned();
    Ok(Variable { name, class, complex, dims, body })
}

/// The numbers of a numeric variable, decoded by the `matfile` crate from a MAT-file made of
/// the original header and this one variable, uncompressed. `Err` with the message.
fn decode(contents: &Contents, var: &Variable) -> Result<Vec<f64>, String> {
    let mut file = contents.header.clone();
    let tag = |v: u32| if contents.big_endian { v.to_be_bytes() } else { v.to_le_bytes() };
    file.extend_from_slice(&tag(MI_MATRIX));
    let len = u32::try_from(var.body.len()).map_err(|_| "too large".to_string())?;
    file.extend_from_slice(&tag(len));
    let start = file.len();
    file.extend_from_slice(&var.body);
    file.resize(128 + 8 + pad8(var.body.len()), 0);
    if var.class == 12 {
        // matfile 0.5 expects the elements of an int32 variable to be stored as uint32 and
        // refuses the int32 ones MATLAB and scipy write: the variable is decoded as int64,
        // which holds every int32 exactly. The class is the first byte (little-endian) or the
        // fourth (big-endian) of the array flags' value, at byte 8 of the contents.
        file[start + if contents.big_endian { 11 } else { 8 }] = 14;
    }
    let bad = || {
        format!(
            "its data are corrupt: they do not match its class ({}) and shape ({})",
            class_name(var.class),
            shape(&var.dims)
        )
    };
    // The crate reads what this module has walked; a panic in it on a malformed variable is
    // still an error here, not a crash.
    let parsed = std::panic::catch_unwind(|| matfile::MatFile::parse(file.as_slice())).map_err(|_| bad())?;
    let parsed = parsed.map_err(|_| bad())?;
    let array = parsed.arrays().first().ok_or_else(bad)?;
    use matfile::NumericData as D;
    let values: Vec<f64> = match array.data() {
        D::Double { real, .. } => real.clone(),
        D::Single { real, .. } => real.iter().map(|&x| f64::from(x)).collect(),
        D::Int8 { real, .. } => real.iter().map(|&x| f64::from(x)).collect(),
        D::UInt8 { real, .. } => real.iter().map(|&x| f64::from(x)).collect(),
        D::Int16 { real, .. } => real.iter().map(|&x| f64::from(x)).collect(),
        D::UInt16 { real, .. } => real.iter().map(|&x| f64::from(x)).collect(),
        D::Int32 { real, .. } => real.iter().map(|&x| f64::from(x)).collect(),
        D::UInt32 { real, .. } => real.iter().map(|&x| f64::from(x)).collect(),
        D::Int64 { real, .. } => real.iter().map(|&x| x as f64).collect(),
        D::UInt64 { real, .. } => real.iter().map(|&x| x as f64).collect(),
    };
    if values.len() != var.dims.iter().product::<usize>() {
        return Err(bad());
    }
    Ok(values)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn selections_parse_and_print_back() {
        let s = MatSelection::parse("t=time, tau=u(1,:),theta0=y(1,:),theta1=y_all(2,1,:)").unwrap();
        let shown: Vec<String> = s.channels.iter().map(|(n, s)| format!("{n}={s}")).collect();
        assert_eq!(shown.join(","), "t=time,tau=u(1,:),theta0=y(1,:),theta1=y_all(2,1,:)");
        for bad in ["omega0=u", "t", "t=y(0,:)", "t=y(1,:", "t=a,t=b", "t=y(x,:)", ""] {
            assert!(matches!(MatSelection::parse(bad), Err(IdentError::InvalidOption { .. })), "{bad}");
        }
    }

    #[test]
    fn arbitrary_bytes_are_errors_not_panics() {
        // A valid header followed by pseudo-random bytes, and every truncation of a small file.
        let mut header = b"MATLAB 5.0 MAT-file".to_vec();
        header.resize(124, b' ');
        header.extend_from_slice(&[0, 1, b'I', b'M']);
        let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
        for len in 0..600 {
            let mut bytes = header.clone();
            for _ in 0..len {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                bytes.push(if len % 3 == 0 { (x % 20) as u8 } else { x as u8 });
            }
            if let Ok(c) = scan(&bytes) {
                for v in &c.variables {
                    let _ = decode(&c, v);
                }
            }
        }
    }
}
