//! `furuta plot`: θ0, θ1 and τ over time from trajectory CSV files and rig logs.

use super::identify::log_format;
use crate::cli::{LogFormatArgs, PlotArgs};
use crate::plot::{Curve, Panel, stacked, unwrapped, wrap, wrapped_with_breaks};
use anyhow::{Context, Result, anyhow};
use furuta_ident::inputs::Inputs;
use furuta_ident::log::{Column, LogFormat, read_log};
use std::path::Path;
use std::process::ExitCode;

/// The columns of one trajectory file that a figure uses.
#[derive(Debug, Clone, Default)]
pub struct TrajectoryColumns {
    /// Legend name (the file's stem).
    pub name: String,
    /// Times [s].
    pub t: Vec<f64>,
    /// Arm angle θ0 [rad], if present.
    pub theta0: Option<Vec<f64>>,
    /// Pendulum angle θ1 [rad], if present.
    pub theta1: Option<Vec<f64>>,
    /// Torque τ [N·m], if present.
    pub tau: Option<Vec<f64>>,
    /// Voltage v [V] of a voltage-drive log, if present.
    pub voltage: Option<Vec<f64>>,
    /// Current command u [A] of a current-drive log, if present.
    pub current_command: Option<Vec<f64>>,
    /// Logged motor current i [A], if present.
    pub current: Option<Vec<f64>>,
}

/// The columns a figure draws, by the name a trajectory CSV or log gives them, with the label of
/// their panel and whether they are angles (wrapped by --wrap).
const DRAWN: [(&str, &str, bool); 6] = [
    ("theta0", "θ0 [rad]", true),
    ("theta1", "θ1 [rad]", true),
    ("tau", "τ [N·m]", false),
    ("voltage", "voltage v [V]", false),
    ("current_command", "current command u [A]", false),
    ("current", "current i [A]", false),
];

impl TrajectoryColumns {
    /// The column named `name` in [`DRAWN`], if this trajectory has it.
    fn column(&self, name: &str) -> Option<&Vec<f64>> {
        match name {
            "theta0" => self.theta0.as_ref(),
            "theta1" => self.theta1.as_ref(),
            "tau" => self.tau.as_ref(),
            "voltage" => self.voltage.as_ref(),
            "current_command" => self.current_command.as_ref(),
            "current" => self.current.as_ref(),
            _ => None,
        }
    }

    /// Sets the column named `name` in [`DRAWN`].
    fn set_column(&mut self, name: &str, v: Vec<f64>) {
        let slot = match name {
            "theta0" => &mut self.theta0,
            "theta1" => &mut self.theta1,
            "tau" => &mut self.tau,
            "voltage" => &mut self.voltage,
            "current_command" => &mut self.current_command,
            "current" => &mut self.current,
            _ => return,
        };
        *slot = Some(v);
    }
}

/// Why the trajectory reader did not read a file.
enum Refused {
    /// The header lacks the trajectory layout's columns: the file may still be a log that the
    /// log reader reads (another delimiter, numpy's `# t,…` header line).
    Layout,
    /// The file has the layout but cannot be read (missing, a cell that is not a number, …).
    Data(anyhow::Error),
}

/// Reads `t` (or `time`) and whichever of the [`DRAWN`] columns (`theta0`, `theta1`, `tau`, a
/// drive's `voltage` or `current_command`, the `current`) a comma-separated file
/// with a header has, at the times it has them (not necessarily uniform). A header without `t`
/// (or `time`) or without any of the others is [`Refused::Layout`].
fn read_trajectory(path: &Path) -> Result<TrajectoryColumns, Refused> {
    let file = path.display().to_string();
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_path(path)
        .with_context(|| format!("cannot read {file}"))
        .map_err(Refused::Data)?;
    let header =
        reader.headers().with_context(|| format!("{file}: line 1: no readable header")).map_err(Refused::Data)?.clone();
    let find = |name: &str| header.iter().position(|h| h.trim_start_matches('\u{feff}') == name);
    let Some(it) = find("t").or_else(|| find("time")) else {
        return Err(Refused::Layout);
    };
    let cols: Vec<(&str, usize)> = DRAWN.iter().filter_map(|&(name, ..)| find(name).map(|c| (name, c))).collect();
    if !cols.iter().any(|(name, _)| ["theta0", "theta1", "tau"].contains(name)) {
        return Err(Refused::Layout);
    }
    let mut out = TrajectoryColumns { name: stem(path), ..Default::default() };
    let mut data: Vec<Vec<f64>> = vec![Vec::new(); cols.len()];
    for (i, record) in reader.records().enumerate() {
        let record = record.with_context(|| format!("{file}: cannot read line {}", i + 2)).map_err(Refused::Data)?;
        let line = record.position().map_or(i as u64 + 2, |p| p.line());
        let cell = |c: usize| -> Result<f64, Refused> {
            let text = record
                .get(c)
                .with_context(|| format!("{file}: line {line}: column {} is missing", c + 1))
                .map_err(Refused::Data)?;
            let v: f64 = text
                .parse()
                .with_context(|| format!("{file}: line {line}, column {}: `{text}` is not a number", c + 1))
                .map_err(Refused::Data)?;
            if !v.is_finite() {
                return Err(Refused::Data(anyhow!("{file}: line {line}, column {}: `{text}` is not finite", c + 1)));
            }
            Ok(v)
        };
        out.t.push(cell(it)?);
        for (d, &(_, c)) in data.iter_mut().zip(&cols) {
            d.push(cell(c)?);
        }
    }
    if out.t.len() < 2 {
        return Err(Refused::Data(anyhow!("{file}: fewer than two rows to plot")));
    }
    for ((name, _), d) in cols.into_iter().zip(data) {
        out.set_column(name, d);
    }
    Ok(out)
}

/// The legend name of a file: its stem.
fn stem(path: &Path) -> String {
    path.file_stem().map_or("trajectory".into(), |s| s.to_string_lossy().into_owned())
}

/// How `plot` and `animate` read their files: with the log-format options at their defaults, a
/// trajectory (`t` or `time`, and any of `theta0`, `theta1`, `tau`, as `furuta simulate`,
/// `furuta synth` and FMPy write), else (or where the file is not one) a log as `identify`
/// reads it ([`furuta_ident::log::read_log`]), a missing torque column allowed.
#[derive(Debug, Clone)]
pub struct TrajectoryReader {
    /// The log format the options describe.
    format: LogFormat,
    /// Whether the options are all at their defaults.
    defaults: bool,
    /// The torque column `identify` reads without a `--tau-column`.
    default_tau: Column,
    /// The log-format options, for MAT-files (`--mat`, or a file named `*.mat`).
    args: LogFormatArgs,
    /// The `--mat` selection, if given.
    mat: Option<furuta_ident::log::MatSelection>,
}

impl TrajectoryReader {
    /// The reader of the log-format options `f` (those of `identify`).
    ///
    /// # Errors
    /// Options that describe no usable format.
    pub fn new(f: &LogFormatArgs) -> Result<Self> {
        let format = log_format(f)?;
        let default = default_format()?;
        let mat = super::identify::mat_selection(f)?;
        Ok(Self { defaults: format == default, default_tau: default.tau, format, args: f.clone(), mat })
    }

    /// Whether the logs are read as arm-locked (θ0 and τ not recorded).
    pub fn arm_locked(&self) -> bool {
        self.format.arm_locked
    }

    /// Reads the file at `path`, and notes it in `inputs` once read.
    ///
    /// # Errors
    /// A file that cannot be read in either way, located (file, line, column).
    pub fn read(&self, path: &Path, inputs: &mut Inputs) -> Result<TrajectoryColumns> {
        let read = self.read_any(path);
        if read.is_ok() {
            inputs.note(path);
        }
        read
    }

    /// [`TrajectoryReader::read`] without noting the file.
    fn read_any(&self, path: &Path) -> Result<TrajectoryColumns> {
        if let Some(selection) = super::identify::mat_for(path, &self.args, self.mat.as_ref())? {
            return self.read_mat(path, selection);
        }
        if !self.defaults {
            return self.read_log(path);
        }
        match read_trajectory(path) {
            Ok(tr) => Ok(tr),
            Err(Refused::Data(e)) => Err(e),
            // Not the trajectory layout: a log in another layout `identify` reads without options?
            Err(Refused::Layout) => self.read_log(path).map_err(|e| {
                anyhow!(
                    "{e}\n(read as `furuta identify` reads a log; for another layout give the log-format \
                     options, e.g. --time-column, --theta0-column, --theta1-column, --no-header)"
                )
            }),
        }
    }

    /// Reads the MAT-file at `path` as `identify` does: a torque not given in `--mat` and not in
    /// the file is absent (drawn without τ); an arm-locked log has neither θ0 nor τ.
    fn read_mat(&self, path: &Path, mut selection: furuta_ident::log::MatSelection) -> Result<TrajectoryColumns> {
        let locked = self.format.arm_locked;
        let inputs = ["tau", "voltage", "current_command"];
        let tau_absent = !locked
            && inputs.iter().all(|n| selection.get(n).is_none())
            && !furuta_ident::log::mat_variables(path)?.iter().any(|v| inputs.contains(&v.as_str()));
        if tau_absent {
            // The reader reads a torque: the pendulum's, dropped below.
            let theta1 = selection
                .get("theta1")
                .cloned()
                .unwrap_or(furuta_ident::log::MatSelector { variable: "theta1".into(), indices: Vec::new() });
            selection.channels.push(("tau".into(), theta1));
        }
        let mut format = LogFormat { min_samples: 2, ..self.format.clone() };
        if tau_absent {
            format.tau_scale = 1.0;
        }
        let log = furuta_ident::log::read_mat_log(path, &format, &selection)?;
        Ok(drawn(path, log, locked, tau_absent))
    }

    /// Reads `path` with the log reader: a torque column not given and not in the header is
    /// absent (drawn without τ); an arm-locked log has neither θ0 nor τ.
    fn read_log(&self, path: &Path) -> Result<TrajectoryColumns> {
        let locked = self.format.arm_locked;
        // The input is absent where no column holds it: neither the torque nor (as the reader
        // takes it from the header) a drive's voltage or current command.
        let tau_absent = !locked
            && self.format.tau == self.default_tau
            && self.format.voltage.is_none()
            && match &self.format.tau {
                Column::Name(name) => {
                    !self.format.header || {
                        let names = header_names(path, &self.format);
                        ![name.as_str(), "voltage", "current_command"].iter().any(|n| names.iter().any(|h| h == n))
                    }
                }
                Column::Index(_) => false,
            };
        let mut format = LogFormat { min_samples: 2, ..self.format.clone() };
        if tau_absent {
            // The reader reads a torque column: the pendulum's, dropped below.
            format.tau = format.theta1.clone();
            format.tau_scale = 1.0;
        }
        let log = read_log(path, &format)?;
        Ok(drawn(path, log, locked, tau_absent))
    }
}

/// The columns drawn of a `log` read from `path`: no θ0 or input if the arm was `locked`, no
/// input if the file has none (`tau_absent`); a drive log's input under its own name and unit
/// (voltage [V], current command [A]), never as a torque, and its logged current.
fn drawn(path: &Path, log: furuta_ident::RigLog, locked: bool, tau_absent: bool) -> TrajectoryColumns {
    let mut out = TrajectoryColumns {
        name: stem(path),
        theta0: (!locked).then_some(log.theta0),
        theta1: Some(log.theta1),
        current: log.current,
        ..Default::default()
    };
    if !locked && !tau_absent {
        out.set_column(log.drive.input_name(), log.tau);
    }
    out.t = log.t;
    out
}

/// The format `identify` reads without options.
fn default_format() -> Result<LogFormat> {
    use clap::{Args, FromArgMatches};
    let matches = LogFormatArgs::augment_args(clap::Command::new("furuta")).try_get_matches_from(["furuta"])?;
    log_format(&LogFormatArgs::from_arg_matches(&matches)?)
}

/// The names in the header of the log at `path` as far as its first lines tell: the cells of
/// the first line that is not blank (a numpy `# t,tau,…` line without its mark) and of the
/// first that is not a comment either, split at any of `,`, `;`, tab and spaces, quotes
/// removed. Empty for a
/// file that cannot be read (the log reader then says why).
fn header_names(path: &Path, format: &LogFormat) -> Vec<String> {
    use std::io::Read;
    let mut head = Vec::new();
    let _ = std::fs::File::open(path).and_then(|f| f.take(64 * 1024).read_to_end(&mut head));
    let text = String::from_utf8_lossy(&head);
    let mut lines = text.lines().map(|l| l.trim_start_matches('\u{feff}').trim()).filter(|l| !l.is_empty());
    let comment = format.comment.map(char::from);
    let first = lines.clone().next();
    let row = lines.find(|l| comment.is_none_or(|c| !l.starts_with(c)));
    first
        .into_iter()
        .chain(row)
        .flat_map(|l| {
            l.trim_start_matches(|c| Some(c) == comment)
                .split(|c: char| c == ',' || c == ';' || c.is_whitespace())
                .map(|cell| cell.trim_matches('"').to_string())
                .collect::<Vec<_>>()
        })
        .filter(|s| !s.is_empty())
        .collect()
}

/// Linear interpolation of (t, y) at time `s`, held at the ends.
fn interpolate(t: &[f64], y: &[f64], s: f64) -> f64 {
    let k = t.partition_point(|&v| v <= s);
    if k == 0 {
        return y[0];
    }
    if k >= t.len() {
        return y[t.len() - 1];
    }
    let (t0, t1) = (t[k - 1], t[k]);
    if t1 > t0 { y[k - 1] + (y[k] - y[k - 1]) * (s - t0) / (t1 - t0) } else { y[k] }
}

/// Builds the panels θ0, θ1, τ (and errors against the first trajectory). With `wrap_angles`
/// the angles are drawn in [−π, π], the line broken where it crosses ±π, and the errors are
/// those of the wrapped angles, |wrap(θ − θref)| ≤ π.
pub fn panels(trajs: &[TrajectoryColumns], wrap_angles: bool, errors: bool) -> Vec<Panel> {
    let mut out = Vec::new();
    for (name, label, is_angle) in DRAWN {
        let curves: Vec<Curve> = trajs
            .iter()
            .filter_map(|tr| {
                tr.column(name).map(|y| {
                    let (t, y) =
                        if is_angle && wrap_angles { wrapped_with_breaks(&tr.t, y) } else { (tr.t.clone(), y.clone()) };
                    Curve { label: tr.name.clone(), t, y }
                })
            })
            .collect();
        if !curves.is_empty() {
            out.push(Panel { y_label: label.into(), curves });
        }
    }
    if errors && trajs.len() > 1 {
        for (label, name) in [("e0 = |θ0 − θ0ref| [rad]", "theta0"), ("e1 = |θ1 − θ1ref| [rad]", "theta1")] {
            let Some(reference) = trajs[0].column(name) else { continue };
            let curves: Vec<Curve> = trajs[1..]
                .iter()
                .filter_map(|tr| {
                    tr.column(name).map(|y| {
                        // Wrapped, the other angle is interpolated along its unwrapped course
                        // (never across a wrap) and the difference taken the short way round.
                        let y = if wrap_angles { unwrapped(y) } else { y.clone() };
                        let e = |s: f64, r: f64| {
                            let d = interpolate(&tr.t, &y, s) - r;
                            if wrap_angles { wrap(d).abs() } else { d.abs() }
                        };
                        Curve {
                            label: format!("{} vs {}", tr.name, trajs[0].name),
                            t: trajs[0].t.clone(),
                            y: trajs[0].t.iter().zip(reference).map(|(&s, &r)| e(s, r)).collect(),
                        }
                    })
                })
                .collect();
            if !curves.is_empty() {
                out.push(Panel { y_label: label.into(), curves });
            }
        }
    }
    out
}

/// Runs `furuta plot`.
pub fn run(a: &PlotArgs) -> Result<ExitCode> {
    crate::plot::check_extension(&a.output)?;
    let given: Vec<&Path> = a.inputs.iter().map(|p| p.as_path()).collect();
    crate::output::check_not_input(&[(a.output.as_path(), "--output")], &given)?;
    let reader = TrajectoryReader::new(&a.format)?;
    let mut inputs = Inputs::new();
    let trajs = a.inputs.iter().map(|p| reader.read(p, &mut inputs)).collect::<Result<Vec<_>>>()?;
    stacked(&a.output, &a.title, &panels(&trajs, a.wrap, a.errors), &inputs)?;
    eprintln!("wrote {}", a.output.display());
    Ok(ExitCode::SUCCESS)
}
