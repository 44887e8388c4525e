//! The CSV dialect of rig logs: reading and parsing text logs, streaming and with every
//! problem located at its line and field (delimiters detected, headers resolved, lines
//! bounded); the samples read are then checked and split as every format's are
//! ([`super::samples::finish`]).

use std::io::Read;
use std::path::Path;

use super::format::{Column, Delimiter, LogFormat, MAX_LINE_BYTES, TimeBase};
use super::rig_log::RigLog;
use super::samples::{Angle, LogRead, Samples, finish};
use crate::IdentError;
use furuta_model::DriveKind;

/// Reads a rig log from a file, streaming: memory stays bounded by
/// [`LogFormat::max_samples`] and [`MAX_LINE_BYTES`] whatever the file's size.
/// A gap in the time column splits the log into pieces (see [`parse_logs`]).
///
/// # Errors
/// [`IdentError::Io`] if the file cannot be opened or read, and every error of
/// [`parse_logs`]; bytes that are not UTF-8 (a binary file) are an
/// [`IdentError::Log`] at their line and field.
pub fn read_logs(path: &Path, format: &LogFormat) -> Result<LogRead, IdentError> {
    read_file(path, format, true)
}

/// Reads a rig log from a file as one piece: [`read_logs`], with a gap in the time column an
/// error at its line instead of a split. Notes are not returned (angles are still unwrapped).
///
/// # Errors
/// Those of [`read_logs`], and [`IdentError::Log`] at a gap.
pub fn read_log(path: &Path, format: &LogFormat) -> Result<RigLog, IdentError> {
    read_file(path, format, false).and_then(|r| one(r, &path.display().to_string()))
}

/// Parses a rig log from text; `source` names it in messages and in [`RigLog::source`].
///
/// Accepts CRLF line ends, a UTF-8 byte-order mark, blank lines and a missing or extra final
/// line end; the delimiter is detected ([`Delimiter::Detect`]) unless given. Time must
/// increase; within a piece it must be uniform within [`LogFormat::jitter_tolerance`], and an
/// interval longer than [`GAP_PERIODS`](super::GAP_PERIODS) periods is a gap that starts a new piece (a note says
/// so; pieces shorter than [`LogFormat::min_samples`] are dropped, with a note). Every piece's
/// times are the uniform grid t₀ + k·h, with h the mean period of the intervals that are not
/// gaps (one h for the whole file). Angles that the logger wrapped into one turn ([0, 2π) or
/// (−π, π], or their degrees) are unwrapped, with a note. Raw encoder counts
/// ([`AngleUnit::Lines`](super::AngleUnit::Lines), [`AngleUnit::Counts`](super::AngleUnit::Counts)) must be whole numbers; when they only take
/// multiples of k > 1 counts, the resolution is k counts (a note says so) if k divides the
/// declared counts per revolution, and the log is refused otherwise.
///
/// # Errors
/// - [`IdentError::InvalidOption`] for a format that cannot be used (a zero line count, a
///   column named without a header, …), naming the command-line option;
/// - [`IdentError::Log`] with line and column, and the line quoted, for a missing column (line
///   of the header), a column named twice, a short row, a cell that is not a number, NaN or
///   infinite, a count that is not whole, time not increasing, an interval off the median
///   period, the first row beyond [`LogFormat::max_samples`], a line longer than
///   [`MAX_LINE_BYTES`];
/// - [`IdentError::LogFile`] for a log with fewer than [`LogFormat::min_samples`] samples
///   (or no piece that long), or counts whose step does not divide a revolution.
pub fn parse_logs(text: &str, source: &str, format: &LogFormat) -> Result<LogRead, IdentError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let quote = |line: usize| text.lines().nth(line.checked_sub(1)?).map(str::to_string);
    parse_reader(text.as_bytes(), source, format, &quote, true)
}

/// [`parse_logs`] as one piece: a gap in the time column is an error at its line.
///
/// # Errors
/// Those of [`parse_logs`], and [`IdentError::Log`] at a gap.
pub fn parse_log(text: &str, source: &str, format: &LogFormat) -> Result<RigLog, IdentError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let quote = |line: usize| text.lines().nth(line.checked_sub(1)?).map(str::to_string);
    parse_reader(text.as_bytes(), source, format, &quote, false).and_then(|r| one(r, source))
}

/// The one log of a read that was not split (which has exactly one, or fails).
fn one(read: LogRead, source: &str) -> Result<RigLog, IdentError> {
    read.logs
        .into_iter()
        .next()
        .ok_or_else(|| IdentError::LogFile { file: source.to_string(), message: "the log has no samples".into() })
}

/// [`read_logs`] (`split`) or [`read_log`].
fn read_file(path: &Path, format: &LogFormat, split: bool) -> Result<LogRead, IdentError> {
    let file = path.display().to_string();
    let io = |error| IdentError::Io { file: file.clone(), error };
    let mut reader = std::io::BufReader::new(std::fs::File::open(path).map_err(io)?);
    let bom = std::io::BufRead::fill_buf(&mut reader).map_err(io)?.starts_with(b"\xef\xbb\xbf");
    if bom {
        std::io::BufRead::consume(&mut reader, 3);
    }
    parse_reader(reader, &file, format, &|line| file_line(path, line), split)
}

/// Line `line` (1-based) of the file at `path`, read again for an error message; at most
/// [`MAX_LINE_BYTES`] of it.
fn file_line(path: &Path, line: usize) -> Option<String> {
    use std::io::BufRead;
    let mut r = std::io::BufReader::new(std::fs::File::open(path).ok()?);
    for _ in 1..line {
        // Skip a line, however long, without buffering it.
        loop {
            let buf = r.fill_buf().ok()?;
            if buf.is_empty() {
                return None;
            }
            match buf.iter().position(|&b| b == b'\n') {
                Some(i) => {
                    r.consume(i + 1);
                    break;
                }
                None => {
                    let n = buf.len();
                    r.consume(n);
                }
            }
        }
    }
    let mut bytes = Vec::new();
    r.take(MAX_LINE_BYTES as u64).read_until(b'\n', &mut bytes).ok()?;
    let text = String::from_utf8_lossy(&bytes).into_owned();
    Some(text.strip_prefix('\u{feff}').unwrap_or(&text).to_string())
}

/// Longest quotation of a line in an error message [characters].
const QUOTE_CHARS: usize = 80;

/// `message`, then line `line`'s text (trimmed, at most [`QUOTE_CHARS`] characters) under it.
fn quoted(message: String, line: usize, text: Option<String>) -> String {
    match text.as_deref().map(str::trim).filter(|t| !t.is_empty()) {
        Some(t) => {
            let shown: String = if t.chars().count() > QUOTE_CHARS {
                t.chars().take(QUOTE_CHARS - 1).chain(['…']).collect()
            } else {
                t.to_string()
            };
            format!("{message}\n{line:>6} | {shown}")
        }
        None => message,
    }
}

/// Where the time of a sample comes from, resolved against the header.
#[derive(Clone, Copy)]
enum Time {
    /// 0-based field index and seconds per recorded unit.
    Column(usize, f64),
    /// No time column: sample k is at k·period [s].
    Period(f64),
}

/// [`parse_logs`] (`split`) or [`parse_log`] on a byte stream (the byte-order mark already
/// skipped); `quote` gives a line's text for error messages.
fn parse_reader(
    input: impl Read,
    source: &str,
    format: &LogFormat,
    quote: &dyn Fn(usize) -> Option<String>,
    split: bool,
) -> Result<LogRead, IdentError> {
    format.check()?;
    let (input, detected) = sniff(input, format).map_err(|error| IdentError::Io { file: source.to_string(), error })?;
    let format = &detected;
    let at = |line: usize, column: usize, message: String| IdentError::Log {
        file: source.to_string(),
        line,
        column,
        message: quoted(message, line, quote(line)),
    };
    let file_error = |message: String| IdentError::LogFile { file: source.to_string(), message };
    let (input, delimiter): (Box<dyn Read + '_>, u8) = match format.delimiter {
        Delimiter::Whitespace => (Box::new(Spaces::new(input)), SEPARATOR),
        Delimiter::Byte(b) => (Box::new(input), b),
        Delimiter::Detect => (Box::new(input), b','),
    };
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .delimiter(delimiter)
        .comment(format.comment)
        .trim(csv::Trim::All)
        .from_reader(LineLimit { inner: input, line: 1, line_bytes: 0 });
    let mut records = reader.records();

    // Resolve the columns to 0-based field indices.
    let mut header_line = 1;
    let header: Option<Vec<String>> = if format.header {
        match records.next() {
            Some(Ok(r)) => {
                header_line = r.position().map_or(1, |p| p.line() as usize);
                Some(r.iter().map(str::to_string).collect())
            }
            Some(Err(e)) => return Err(csv_error(source, &e, quote)),
            None => return Err(file_error("the log is empty".into())),
        }
    } else {
        None
    };
    let resolve = |c: &Column, what: &str, option: &str| -> Result<usize, IdentError> {
        match (c, &header) {
            (Column::Index(i), _) => Ok(i - 1),
            (Column::Name(n), Some(h)) => {
                let position = |name: &str| {
                    let mut found = h.iter().enumerate().filter(|(_, x)| *x == name).map(|(i, _)| i);
                    (found.next(), found.next())
                };
                // FMPy's result files name the time `time`.
                let (n, (first, second)) = match position(n) {
                    (None, _) if n == "t" && option == "time-column" && position("time").0.is_some() => {
                        ("time", position("time"))
                    }
                    found => (n.as_str(), found),
                };
                let first = first.ok_or_else(|| {
                    let columns = h.iter().map(|x| format!("`{x}`")).collect::<Vec<_>>().join(", ");
                    // A drive's command where the torque should be: a log of another drive, not a
                    // torque column under another name.
                    let drive = (option == "tau-column")
                        .then(|| {
                            furuta_model::DriveKind::ALL
                                .into_iter()
                                .filter(|d| *d != furuta_model::DriveKind::Torque)
                                .find(|d| h.iter().any(|x| x == d.input_name()))
                        })
                        .flatten();
                    let message = match drive {
                        Some(d) => format!(
                            "no column `{n}` ({what}): the header has {columns}, and `{}` is the command [{}] of a \
                             {d} drive: without --tau-column the log is read as a {d} drive's log, so drop \
                             --tau-column (or give --voltage-column for a voltage of another name)",
                            d.input_name(),
                            d.input_unit()
                        ),
                        None => format!(
                            "no column `{n}` ({what}); the header has {columns}: give --{option} the column's name or \
                             number (1-based)"
                        ),
                    };
                    at(header_line, 1, message)
                })?;
                // Which of two equally named columns is meant cannot be guessed.
                match second {
                    Some(second) => Err(at(
                        header_line,
                        second + 1,
                        format!(
                            "column `{n}` ({what}) appears twice, as fields {} and {}: give --{option} the number \
                             of the one meant",
                            first + 1,
                            second + 1
                        ),
                    )),
                    None => Ok(first),
                }
            }
            (Column::Name(n), None) => Err(IdentError::InvalidOption {
                name: option.into(),
                message: format!(
                    "column `{n}` is given by name, but --no-header says the log has no header: give --{option} \
                     the column's number (1-based), or drop --no-header"
                ),
            }),
        }
    };
    let time_col = match &format.time {
        TimeBase::Column { column, scale } => Time::Column(resolve(column, "time", "time-column")?, *scale),
        TimeBase::Period { period } => Time::Period(*period),
    };
    let th1_col = resolve(&format.theta1, "pendulum angle θ1", "theta1-column")?;
    let has = |name: &str| header.as_ref().is_some_and(|h| h.iter().any(|x| x == name));
    // The input and its drive: the voltage of --voltage-column; else, where the header has no
    // torque column of the default name, the command a drive's header names; else the torque.
    let drive_input = if format.voltage.is_some() {
        Some(DriveKind::Voltage)
    } else if format.tau == Column::name("tau") && !has("tau") {
        // No input by name: the rig's drive, whose input the error then asks for.
        [DriveKind::Voltage, DriveKind::Current]
            .into_iter()
            .find(|d| has(d.input_name()))
            .or(format.rig_drive.filter(|d| *d != DriveKind::Torque))
    } else {
        None
    };
    let drive = if format.arm_locked { DriveKind::Torque } else { drive_input.unwrap_or(DriveKind::Torque) };
    let (tau_col, th0_col, input_scale) = if format.arm_locked {
        (None, None, 1.0)
    } else {
        let (col, scale) = match (drive, &format.voltage) {
            (DriveKind::Voltage, Some(c)) => (resolve(c, "voltage [V]", "voltage-column")?, format.voltage_scale),
            (DriveKind::Torque, _) => (resolve(&format.tau, "torque τ", "tau-column")?, format.tau_scale),
            (d, _) => {
                let scale = if d == DriveKind::Voltage { format.voltage_scale } else { 1.0 };
                let option = if d == DriveKind::Voltage { "voltage-column" } else { "tau-column" };
                let what = format!("{} [{}] of the {d} drive", d.input_name(), d.input_unit());
                let column = resolve(&Column::name(d.input_name()), &what, option);
                if column.is_err() && format.rig_drive == Some(d) {
                    // The parameter file's drive: its input and its current, by name or option.
                    let columns = header.iter().flatten().map(|x| format!("`{x}`")).collect::<Vec<_>>().join(", ");
                    let how = if d == DriveKind::Voltage {
                        "give --voltage-column the voltage's column (name or 1-based number), and --current-column \
                         the logged motor current's, if any"
                    } else {
                        // No option names a current command's column: it goes by its name.
                        "name the command's column `current_command` (no option selects it), and give \
                         --current-column the logged motor current's, if any"
                    };
                    return Err(at(
                        header_line,
                        1,
                        format!(
                            "no column `{}` (the {} [{}] of the {d} drive of the parameter file); the header has \
                             {columns}: {how}",
                            d.input_name(),
                            if d == DriveKind::Voltage { "voltage" } else { "current command" },
                            d.input_unit()
                        ),
                    ));
                }
                (column?, scale)
            }
        };
        (Some(col), Some(resolve(&format.theta0, "arm angle θ0", "theta0-column")?), scale)
    };
    // The logged motor current: --current-column, or a drive log's `current` column.
    let current_col = match &format.current {
        Some(_) if drive == DriveKind::Torque => {
            return Err(IdentError::InvalidOption {
                name: "current-column".into(),
                message: format!(
                    "{source} is read as a torque log (its input is the torque column): a motor current is read with \
                     the log of a voltage or current drive only (a `voltage` or `current_command` column, or \
                     --voltage-column)"
                ),
            });
        }
        Some(c) => Some(resolve(c, "motor current [A]", "current-column")?),
        None if drive != DriveKind::Torque && has("current") => {
            Some(resolve(&Column::name("current"), "motor current [A]", "current-column")?)
        }
        None => None,
    };
    let mut current = Vec::new();

    let mut raw_t = Vec::new();
    let mut lines = Vec::new();
    let mut tau = Vec::new();
    // The angles in radians as recorded: not yet reversed, offset or unwrapped.
    let mut theta0 = Vec::new();
    let mut theta1 = Vec::new();
    let mut angle0 = Angle::new(0, format.angle0);
    let mut angle1 = Angle::new(1, format.angle1);
    let mut row = 0usize;
    for record in records {
        let record = record.map_err(|e| csv_error(source, &e, quote))?;
        let line = record.position().map_or(0, |p| p.line() as usize);
        if record.iter().all(str::is_empty) {
            continue;
        }
        let cell = |i: usize, what: &str| -> Result<f64, IdentError> {
            let s = record
                .get(i)
                .ok_or_else(|| at(line, i + 1, format!("missing {what}: the row has only {} fields", record.len())))?;
            let v: f64 = s.parse().map_err(|_| at(line, i + 1, format!("{what} `{s}` is not a number")))?;
            if !v.is_finite() {
                return Err(at(line, i + 1, format!("{what} is {s}: only finite numbers are allowed")));
            }
            Ok(v)
        };
        let si = |i: usize, what: &str, v: f64, scale: f64| -> Result<f64, IdentError> {
            let scaled = v * scale;
            if !scaled.is_finite() {
                return Err(at(line, i + 1, format!("{what} {v} is out of range once converted to SI units")));
            }
            Ok(scaled)
        };
        let t = match time_col {
            Time::Column(c, scale) => si(c, "time", cell(c, "time")?, scale)?,
            Time::Period(period) => row as f64 * period,
        };
        row += 1;
        if format.start.is_some_and(|s| t < s) || format.stop.is_some_and(|s| t > s) {
            continue;
        }
        if theta1.len() == format.max_samples {
            return Err(at(
                line,
                1,
                format!(
                    "the log has more than {} samples, the most a log may have: split or decimate it, or read a \
                     window of it with --start and --stop",
                    format.max_samples
                ),
            ));
        }
        let angle = |i: usize, what: &str, a: &mut Angle| -> Result<f64, IdentError> {
            let v = cell(i, what)?;
            a.take(v).map_err(|m| at(line, i + 1, m))?;
            si(i, what, v, a.scale)
        };
        theta1.push(angle(th1_col, "pendulum angle", &mut angle1)?);
        if let Some(c) = current_col {
            current.push(si(c, "current", cell(c, "current")?, format.current_scale)?);
        }
        if let (Some(ct), Some(c0)) = (tau_col, th0_col) {
            let what = if drive == DriveKind::Torque { "torque" } else { drive.input_name() };
            tau.push(si(ct, what, cell(ct, what)?, input_scale)?);
            theta0.push(angle(c0, "arm angle", &mut angle0)?);
        } else {
            tau.push(0.0);
            theta0.push(0.0);
        }
        raw_t.push(t);
        lines.push(line);
    }
    let period = match time_col {
        Time::Column(..) => None,
        Time::Period(period) => Some(period),
    };
    let time_column = match time_col {
        Time::Column(c, _) => c + 1,
        Time::Period(_) => 1,
    };
    let current = current_col.map(|_| current);
    let samples = Samples { t: raw_t, tau, drive, current, theta0, theta1, angle0, angle1 };
    finish(samples, source, format, period, split, &|k, message| at(lines[k], time_column, message), &|k| {
        format!("line {}", lines[k])
    })
}

fn csv_error(source: &str, e: &csv::Error, quote: &dyn Fn(usize) -> Option<String>) -> IdentError {
    let located = |line: u64, column: usize, message: String| IdentError::Log {
        file: source.to_string(),
        line: line as usize,
        column,
        message: quoted(message, line as usize, quote(line as usize)),
    };
    match e.kind() {
        csv::ErrorKind::Utf8 { pos, err } => located(
            pos.as_ref().map_or(0, csv::Position::line),
            err.field() + 1,
            "not UTF-8 text: is this a binary file rather than a CSV log?".to_string(),
        ),
        csv::ErrorKind::Io(io) => match io.get_ref().and_then(|x| x.downcast_ref::<LineTooLong>()) {
            Some(long) => located(
                long.line,
                1,
                format!("the line is longer than {MAX_LINE_BYTES} bytes: is this a binary file rather than a CSV log?"),
            ),
            None => IdentError::Io { file: source.to_string(), error: std::io::Error::new(io.kind(), io.to_string()) },
        },
        _ => {
            let line = e.position().map_or(0, csv::Position::line);
            located(line, 1, format!("not readable as CSV: {e}"))
        }
    }
}

/// What [`sniff`] returns: the input with the bytes it read put back in front, and the format
/// with what it saw.
type Sniffed<R> = (std::io::Chain<std::io::Cursor<Vec<u8>>, R>, LogFormat);

/// How much of a log's start [`sniff`] reads to see its layout [bytes].
const SNIFF_BYTES: usize = 64 * 1024;

/// Looks at the first lines of a log for the layouts labs and tools write, and returns the
/// input (the bytes read put back in front) with the format adjusted:
/// - with [`Delimiter::Detect`], the delimiter of the first row of numbers (or the header): `,`
///   if it has one, else `;`, else single tabs, else runs of spaces and tabs
///   ([`Delimiter::Whitespace`]);
/// - numpy's `savetxt` header: a first line `# t,tau,theta0,theta1` (comment mark, then as many
///   names as the first row has fields, not all numbers) is the header, not a comment.
fn sniff<R: std::io::Read>(mut input: R, format: &LogFormat) -> std::io::Result<Sniffed<R>> {
    let mut prefix = Vec::new();
    let mut chunk = [0u8; 8192];
    // Enough for the first two lines that are not blank (or the whole of a short log).
    while prefix.len() < SNIFF_BYTES && prefix.split(|&b| b == b'\n').filter(|l| !l.trim_ascii().is_empty()).count() < 3
    {
        let n = input.read(&mut chunk)?;
        if n == 0 {
            break;
        }
        prefix.extend_from_slice(&chunk[..n]);
    }
    let mut format = format.clone();
    let text = String::from_utf8_lossy(&prefix).into_owned();
    let first = text.lines().find(|l| !l.trim().is_empty());
    let comment = format.comment.map(char::from);
    // The first line that is not a comment.
    let mut rows =
        text.lines().filter(|l| !l.trim().is_empty() && comment.is_none_or(|c| !l.trim_start().starts_with(c)));
    let data = rows.next();
    // A row of numbers shows the delimiter best (a header's names may hold spaces): the line
    // after the header if there is one.
    let numbers = if format.header { rows.next().or(data) } else { data };
    if format.delimiter == Delimiter::Detect {
        format.delimiter = match numbers.or(first) {
            Some(line) => {
                let probe = line.trim_matches(|c: char| comment == Some(c) || c.is_whitespace());
                if probe.contains(',') {
                    Delimiter::Byte(b',')
                } else if probe.contains(';') {
                    Delimiter::Byte(b';')
                } else if probe.contains('\t') && !probe.contains(' ') && !probe.contains("\t\t") {
                    Delimiter::Byte(b'\t')
                } else if probe.contains([' ', '\t']) {
                    Delimiter::Whitespace
                } else {
                    Delimiter::Byte(b',')
                }
            }
            None => Delimiter::Byte(b','),
        };
    }
    let split = |line: &'_ str| -> Vec<String> {
        match format.delimiter {
            Delimiter::Whitespace => line.split_whitespace().map(str::to_string).collect(),
            Delimiter::Byte(b) => line.split(char::from(b)).map(|f| f.trim().to_string()).collect(),
            Delimiter::Detect => vec![line.trim().to_string()],
        }
    };
    if let (true, Some(c), Some(line), Some(row)) = (format.header, comment, first, data) {
        let names = line.trim_start();
        if names.starts_with(c) && !std::ptr::eq(line, row) {
            let names = split(&names[c.len_utf8()..]);
            let fields = split(row);
            let words = names.iter().any(|n| !n.is_empty() && n.parse::<f64>().is_err());
            if names.len() == fields.len() && words && fields.iter().all(|f| f.parse::<f64>().is_ok()) {
                // Drop the comment mark of that line: it becomes the header.
                // The first byte that is not white space starts that first line's text.
                if let Some(start) = prefix.iter().position(|b| !b.is_ascii_whitespace()) {
                    if prefix[start] == c as u8 {
                        prefix[start] = b' ';
                    }
                }
            }
        }
    }
    Ok((std::io::Read::chain(std::io::Cursor::new(prefix), input), format))
}

/// A reader that fails at the first line longer than [`MAX_LINE_BYTES`], so
/// that the CSV parser never buffers an unbounded record.
struct LineLimit<R> {
    inner: R,
    /// 1-based line of the next byte.
    line: u64,
    /// Bytes of the current line so far.
    line_bytes: usize,
}

/// The error [`LineLimit`] reads with: the line that is too long.
#[derive(Debug)]
struct LineTooLong {
    line: u64,
}

impl std::fmt::Display for LineTooLong {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "line {} is longer than {MAX_LINE_BYTES} bytes", self.line)
    }
}

impl std::error::Error for LineTooLong {}

impl<R: std::io::Read> std::io::Read for LineLimit<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        for &b in &buf[..n] {
            if b == b'\n' {
                self.line += 1;
                self.line_bytes = 0;
            } else {
                self.line_bytes += 1;
                if self.line_bytes > MAX_LINE_BYTES {
                    return Err(std::io::Error::other(LineTooLong { line: self.line }));
                }
            }
        }
        Ok(n)
    }
}

/// The byte [`Spaces`] separates fields with: ASCII's unit separator, which no text log holds
/// (so a `,` in a whitespace-separated log stays inside its field).
const SEPARATOR: u8 = 0x1f;

/// A reader that turns every run of spaces and tabs between fields into one [`SEPARATOR`], and
/// drops those at the start and end of a line: a whitespace-separated log read as delimited by
/// one byte, with its lines and field numbers unchanged.
struct Spaces<R> {
    inner: R,
    /// Bytes converted but not yet returned.
    out: Vec<u8>,
    /// How many of `out` were returned.
    done: usize,
    /// No field has started on the current line yet.
    line_start: bool,
    /// White space was seen after a field: a `,` goes before the next field.
    pending: bool,
}

impl<R> Spaces<R> {
    fn new(inner: R) -> Self {
        Self { inner, out: Vec::new(), done: 0, line_start: true, pending: false }
    }
}

impl<R: Read> Read for Spaces<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        while self.done == self.out.len() {
            let mut chunk = [0u8; 8192];
            let n = self.inner.read(&mut chunk)?;
            if n == 0 {
                return Ok(0);
            }
            self.out.clear();
            self.done = 0;
            for &b in &chunk[..n] {
                match b {
                    b' ' | b'\t' => self.pending = !self.line_start,
                    b'\r' | b'\n' => {
                        self.pending = false;
                        self.line_start = b == b'\n';
                        self.out.push(b);
                    }
                    _ => {
                        if self.pending {
                            self.out.push(SEPARATOR);
                            self.pending = false;
                        }
                        self.line_start = false;
                        self.out.push(b);
                    }
                }
            }
        }
        let n = buf.len().min(self.out.len() - self.done);
        buf[..n].copy_from_slice(&self.out[self.done..self.done + n]);
        self.done += n;
        Ok(n)
    }
}
