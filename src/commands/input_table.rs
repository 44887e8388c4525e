//! Input tables: a CSV of sample times and one input, `t,tau` (or `t,voltage`,
//! `t,current_command` for a drive's command), each row's value held until the next row, as
//! `furuta design` writes them and the logs hold their input. A header row names the columns:
//! the time `t` (or `time`, as FMPy names it) and the input; other columns are ignored; empty
//! lines and lines starting with `#` are skipped.

use anyhow::{Context, Result, bail};
use furuta_ident::RigLog;
use furuta_ident::inputs::Inputs;
use furuta_ident::log::LogFormat;
use furuta_model::Excitation;
use std::path::Path;

/// An input table read from a file.
#[derive(Debug, Clone, PartialEq)]
pub struct InputTable {
    /// Sample times [s].
    pub t: Vec<f64>,
    /// The input held from each time [N·m, A or V].
    pub u: Vec<f64>,
    /// The input column's name.
    pub input: String,
}

impl InputTable {
    /// The table as a zero-order-hold excitation.
    pub fn excitation(&self, path: &Path) -> Result<Excitation> {
        Excitation::from_table(self.t.clone(), self.u.clone()).map_err(|e| {
            // Row r of the table is the r-th data row; say which line of the file it is in the message.
            anyhow::anyhow!("{}: data row {}: {}", path.display(), e.row + 1, e.message)
        })
    }
}

/// The header's column names of the CSV text, and the 1-based line they are on.
fn header(text: &str) -> Option<(usize, Vec<String>)> {
    text.lines()
        .enumerate()
        .find(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
        .map(|(i, l)| (i + 1, l.split(',').map(|c| c.trim().trim_matches('"').to_string()).collect()))
}

/// Reads the input table at `path` whose input column is `input` (`tau`, `voltage` or
/// `current_command`); a table with another of those names is refused naming both.
///
/// # Errors
/// A file that cannot be read; no header, no time column, no input column; a field that is
/// not a number (file, line and column given); times that do not increase; fewer than two rows.
pub fn read(path: &Path, input: &str, inputs: &mut Inputs) -> Result<InputTable> {
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    inputs.note(path);
    let (line, names) =
        header(&text).with_context(|| format!("{}: no header row (e.g. `t,{input}`)", path.display()))?;
    let time = names.iter().position(|n| n == "t").or_else(|| names.iter().position(|n| n == "time"));
    let Some(time) = time else {
        bail!("{}, line {line}: no time column `t` (or `time`) in the header `{}`", path.display(), names.join(","));
    };
    let Some(col) = names.iter().position(|n| n == input) else {
        let inputs = furuta_model::DriveKind::ALL.map(furuta_model::DriveKind::input_name);
        if let Some(other) = names.iter().find(|n| inputs.contains(&n.as_str())) {
            bail!(
                "{}, line {line}: the table's input is `{other}`, but this rig's input is `{input}` (its parameter \
                 file's drive sets it)",
                path.display()
            );
        }
        bail!("{}, line {line}: no input column `{input}` in the header `{}`", path.display(), names.join(","));
    };
    let (mut t, mut u) = (Vec::new(), Vec::new());
    for (i, l) in text.lines().enumerate().skip(line) {
        if l.trim().is_empty() || l.trim_start().starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = l.split(',').map(str::trim).collect();
        let field = |c: usize| -> Result<f64> {
            let v = fields.get(c).with_context(|| {
                format!(
                    "{}, line {}: {} fields, no column {} (`{}`)",
                    path.display(),
                    i + 1,
                    fields.len(),
                    c + 1,
                    names[c]
                )
            })?;
            v.parse::<f64>().ok().filter(|x| x.is_finite()).with_context(|| {
                format!(
                    "{}, line {}, column {} (`{}`): `{v}` is not a finite number",
                    path.display(),
                    i + 1,
                    c + 1,
                    names[c]
                )
            })
        };
        let (ti, ui) = (field(time)?, field(col)?);
        if let Some(&last) = t.last() {
            if !(ti > last) {
                bail!("{}, line {}: the time {ti} s does not follow the row before ({last} s)", path.display(), i + 1);
            }
        }
        t.push(ti);
        u.push(ui);
    }
    if t.len() < 2 {
        bail!("{}: an input table needs at least two rows, it has {}", path.display(), t.len());
    }
    Ok(InputTable { t, u, input: input.to_string() })
}

/// Reads `path` for `simulate --input`: a rig log (with `theta0` and `theta1` columns) as
/// `identify` reads it by default, or an input table `t,tau` (`t,voltage`, `t,current_command`:
/// a drive's command, as `furuta design` writes it for a drive rig), returned as a log of its
/// times and inputs starting hanging at rest (θ0 = 0, θ1 = π; --theta0/--theta1 override them),
/// with `true` for an input table. The file read is noted in `inputs`.
///
/// # Errors
/// Those of the log reader (prefixed `--input`) and of [`read`].
pub fn read_log_or_table(path: &Path, inputs: &mut Inputs) -> Result<(RigLog, bool)> {
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    // An input table: no angle columns, one drive's input column (the first found names the drive).
    let drive = header(&text).and_then(|(_, names)| {
        if names.iter().any(|n| n == "theta0" || n == "theta1") {
            return None;
        }
        furuta_model::DriveKind::ALL.into_iter().find(|k| names.iter().any(|n| n == k.input_name()))
    });
    let Some(drive) = drive else {
        let log =
            furuta_ident::log::read_log(path, &LogFormat::default()).map_err(|e| anyhow::anyhow!("--input: {e}"))?;
        inputs.note(path);
        return Ok((log, false));
    };
    let table = read(path, drive.input_name(), inputs).with_context(|| "--input".to_string())?;
    let n = table.t.len();
    let dt = (table.t[n - 1] - table.t[0]) / (n - 1) as f64;
    for k in 1..n {
        let step = table.t[k] - table.t[k - 1];
        if (step - dt).abs() > 1e-6 * dt + 1e-9 {
            bail!(
                "--input {}: data row {}: the rows are not evenly spaced ({step} s after the row before, {dt} s on \
                 average); `simulate --input` writes on the table's grid",
                path.display(),
                k + 1
            );
        }
    }
    let log = RigLog {
        source: path.display().to_string(),
        dt,
        theta0: vec![0.0; n],
        theta1: vec![std::f64::consts::PI; n],
        t: table.t,
        tau: table.u,
        drive,
        current: None,
        arm_locked: false,
        resolution0: None,
        resolution1: None,
    };
    Ok((log, true))
}
