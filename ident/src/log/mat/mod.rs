//! Rig logs in MATLAB Level 5 MAT-files (as `save` writes them by default, compressed or not,
//! and as Simulink, ControlDesk and `scipy.io.savemat` write them).
//!
//! A [`MatSelection`] says which variable, or which row, column or line of a matrix or 3-D
//! array, holds each channel of the log, in MATLAB's 1-based notation:
//! `t=time,tau=u(1,:),theta0=y(1,:),theta1=y(2,:)`, `theta1=y_all(2,1,:)`; the variable may be a
//! field of a struct, nested to any depth, as Simulink's To Workspace block saves its "Structure
//! With Time" and "Structure" formats (`t=simout.time,theta1=simout.signals.values(:,3)`), a
//! struct array's element picked by a 1-based index (`ScopeData.signals(2).values`; a struct
//! array of more than one element without an index is an error). MATLAB objects (a
//! `timeseries`, saved as an opaque MCOS object or an old-style class object; a Simulink
//! `Dataset`) are refused with how to save their numbers instead. The channels read
//! are then checked, converted and split exactly as the columns of a CSV log are (the shared
//! part of [`super::samples`]), so every option of [`LogFormat`] but those of the CSV layout
//! (header, delimiter, comment, columns) applies.
//!
//! In three parts: the selection syntax ([`selection`]), the container walk (`container`: the
//! file's header, each variable's element, compressed ones inflated, each variable's class,
//! shape and name, so that every problem names the file, the byte where it is and the variable;
//! the numbers of the variables selected are decoded by the `matfile` crate), and here the
//! assembly of a log from the variables selected.

mod container;
mod selection;

use std::borrow::Cow;
use std::io::Read;
use std::path::Path;

use super::channels::{INPUTS, assemble};
use super::format::{LogFormat, TimeBase};
use super::rig_log::RigLog;
use super::samples::LogRead;
use crate::IdentError;
use container::{Contents, Variable, decode, fields, list, non_numeric, scan, shape};
use furuta_model::DriveKind;
use selection::path_steps;
pub use selection::{MAT_CHANNELS, MatIndex, MatSelection, MatSelector};

/// Largest MAT-file read [bytes]: 2 GiB, far more than [`MAX_SAMPLES`](super::format::MAX_SAMPLES) samples of a log.
pub const MAX_MAT_BYTES: u64 = 2 << 30;

/// Whether `path` names a MAT-file (extension `.mat`, in any case).
pub fn is_mat_path(path: &Path) -> bool {
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case("mat"))
}

/// Reads a rig log from a Level 5 MAT-file: the channels `selection` names (or the variables
/// of the channels' names), then everything [`read_logs`](super::csv::read_logs) does after parsing: `format`'s
/// time scale or sample period, torque scale, angle units (degrees, encoder counts), reversal,
/// hanging zero, arm lock, time window, jitter, gaps (pieces), `--tau-acts` and unwrapping.
/// The CSV layout of `format` (header, delimiter, comment, columns) is not used.
///
/// # Errors
/// Every error names the file; [`IdentError::LogFile`] for a file that is not a Level 5
/// MAT-file (a 7.3 HDF5 file, a Level 4 file, text) or is truncated or corrupt (with the byte
/// where), a variable or struct field that is missing (the message lists those present, or
/// the struct's fields), not numeric (a struct, cell, char or sparse array, an object such as
/// a timeseries: the message says how to save it), empty, a struct array without an element's
/// index, complex, of a shape the selection does not fit, an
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
            // A file with no input by name: the rig's drive, whose input the error then asks for.
            None => INPUTS
                .iter()
                .find(|(n, _)| contents.find(n).is_some())
                .map_or(format.rig_drive.unwrap_or(DriveKind::Torque), |(_, d)| *d),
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
                        } else if matches!(name, "voltage" | "current_command") {
                            // A drive's log: its input by its own name, and the current beside it.
                            let rig =
                                if format.rig_drive == Some(drive) { " (the parameter file's drive)" } else { "" };
                            format!(
                                "the log is read as a {drive} drive's{rig}: name its input with --mat \
                                 {name}=VARIABLE (e.g. {name}=y(1,:)), and its logged motor current, if any, with \
                                 current=VARIABLE"
                            )
                        } else {
                            format!("name the variable with --mat {name}=VARIABLE (e.g. {name}=y(1,:))")
                        };
                        return Err(fail(format!(
                            "no variable {} for the {}: {hint}; the file has {}{}",
                            defaults.iter().map(|d| format!("`{d}`")).collect::<Vec<_>>().join(" or "),
                            channel_what(name),
                            contents.listing(),
                            struct_hint(contents)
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
    let channels: Vec<(&str, String, &[f64])> = values.iter().map(|(n, l, v)| (*n, l.clone(), v.as_slice())).collect();
    assemble(&channels, drive, input, file, format, split)
}

/// What a channel is, for messages.
fn channel_what(name: &str) -> &'static str {
    MAT_CHANNELS.iter().find(|(n, _)| *n == name).map_or("channel", |(_, w)| w)
}

/// How a field of a struct is selected, for the messages on a variable that is missing: `""`
/// when the file has no struct.
fn struct_hint(contents: &Contents) -> String {
    match contents.variables.iter().find(|v| v.class == 2 && !v.name.is_empty()) {
        Some(v) => format!(" (a field of a struct is selected as STRUCT.FIELD, e.g. {}.FIELD)", v.name),
        None => String::new(),
    }
}

/// Why an object (a `timeseries`, a Simulink `Dataset`, a `string`, …) `var`, selected as
/// `shown`, is not read, and how to save its numbers so that they are; `None` for a variable
/// that is no object.
fn object_refusal(var: &Variable, shown: &str) -> Option<String> {
    let class = var.class_name.as_deref().filter(|_| matches!(var.class, 3 | 17))?;
    let top = shown.split(['.', '(']).next().unwrap_or(shown);
    Some(match class {
        "timeseries" => format!(
            "`{shown}` is a timeseries object, which is not read: save its Time and Data as arrays, e.g. `t = \
             {top}.Time; y = {top}.Data; save(f, 't', 'y')` (then --mat t=t,theta1=y(:,2),…), or log with To \
             Workspace in Structure With Time format (then --mat t=simout.time,theta1=simout.signals.values(:,2),…)"
        ),
        c if c.ends_with("Dataset") => format!(
            "`{shown}` is a {c} object (Simulink's signal logging), which is not read: log the signals with To \
             Workspace in Structure With Time format, or save each signal's Values.Time and Values.Data as arrays"
        ),
        "string" => format!("`{shown}` is a string object (text), not a numeric array: select a numeric variable"),
        c => format!(
            "`{shown}` is an object of class `{c}`, which is not read: save the numbers it holds as double arrays \
             (or as the fields of a struct)"
        ),
    })
}

/// The variable, or field of a struct variable, that the path `path` names (see
/// [`MatSelector::variable`]), and the path as shown in messages; `Err` with the message.
fn resolve<'a>(contents: &'a Contents, path: &str) -> Result<(Cow<'a, Variable>, String), String> {
    let steps = path_steps(path)?;
    let top = steps[0].name;
    let Some(var) = contents.find(top) else {
        return Err(format!("no variable `{top}`; the file has {}{}", contents.listing(), struct_hint(contents)));
    };
    let mut var = Cow::Borrowed(var);
    let mut shown = top.to_string();
    for w in steps.windows(2) {
        let (step, next) = (&w[0], &w[1]);
        if let Some(m) = object_refusal(&var, &shown) {
            return Err(m);
        }
        if var.class != 2 {
            return Err(format!("`{shown}` is a {}, not a struct: it has no field `{}`", var.what(), next.name));
        }
        let count: usize = var.dims.iter().product();
        let element = match step.element {
            None if count == 1 => 0,
            None => {
                return Err(format!(
                    "`{shown}` is a {} struct array, not one struct: pick one of its elements, e.g. {shown}(1).{}",
                    shape(&var.dims),
                    next.name
                ));
            }
            Some(e) if e > count => {
                return Err(format!("element {e} is out of range: `{shown}` is a {} struct array", shape(&var.dims)));
            }
            Some(e) => e - 1,
        };
        let (names, mut elements) = fields(contents, &var).map_err(|m| format!("`{shown}`: {m}"))?;
        if step.element.is_some() {
            shown = format!("{shown}({})", element + 1);
        }
        let Some(i) = names.iter().position(|n| n == next.name) else {
            let have = if names.is_empty() { "none".to_string() } else { list(elements[element].iter()) };
            return Err(format!("`{shown}` has no field `{}`; its fields are {have}", next.name));
        };
        let field = elements.swap_remove(element).swap_remove(i);
        shown = format!("{shown}.{}", next.name);
        var = Cow::Owned(field);
    }
    Ok((var, shown))
}

/// The values `selector` picks from its variable, in order along the selected dimension; `Err`
/// with the message (without the file or channel) otherwise.
fn select(contents: &Contents, selector: &MatSelector) -> Result<Vec<f64>, String> {
    let (var, name) = resolve(contents, &selector.variable)?;
    let name = name.as_str();
    if let Some(m) = object_refusal(&var, name) {
        return Err(m);
    }
    if var.class == 2 {
        let fields = fields(contents, &var).ok().filter(|(_, e)| e.len() == 1).map(|(_, e)| list(e[0].iter()));
        return Err(match fields {
            Some(f) => format!(
                "`{name}` is a struct, not a numeric array: select one of its fields, e.g. {name}.FIELD; its fields \
                 are {f}"
            ),
            None => format!("`{name}` is a {} struct, not a numeric array: select a field of one element", var.what()),
        });
    }
    if var.class == 5 {
        return Err(format!("`{name}` is a sparse matrix, which is not read: store it as a full one (full({name}))"));
    }
    if let Some(what) = non_numeric(var.class) {
        return Err(format!("`{name}` is {what}, not a numeric array: select a numeric variable"));
    }
    if var.complex {
        return Err(format!("`{name}` is complex: a log's channels are real numbers"));
    }
    if var.dims.contains(&0) {
        let time = if name.ends_with(".time") {
            ": a To Workspace block saving in Structure format logs no time; give --sample-period (the block's \
             sample time), or log in Structure With Time format"
        } else {
            ""
        };
        return Err(format!("`{name}` is empty ({}){time}", shape(&var.dims)));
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
    let data = decode(contents, &var).map_err(|m| format!("`{name}`: {m}"))?;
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
