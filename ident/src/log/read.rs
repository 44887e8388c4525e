//! Reading and parsing rig logs, streaming and with every problem located.

use std::f64::consts::PI;
use std::path::Path;

use super::{Column, LogFormat, MAX_LINE_BYTES, RigLog, TimeBase};
use crate::IdentError;

/// Reads a rig log from a file, streaming: memory stays bounded by
/// [`LogFormat::max_samples`] and [`MAX_LINE_BYTES`] whatever the file's size.
///
/// # Errors
/// [`IdentError::Io`] if the file cannot be opened or read, and every error of
/// [`parse_log`]; bytes that are not UTF-8 (a binary file) are an
/// [`IdentError::Log`] at their line and field.
pub fn read_log(path: &Path, format: &LogFormat) -> Result<RigLog, IdentError> {
    let file = path.display().to_string();
    let io = |error| IdentError::Io { file: file.clone(), error };
    let mut reader = std::io::BufReader::new(std::fs::File::open(path).map_err(io)?);
    crate::inputs::note(path);
    let bom = std::io::BufRead::fill_buf(&mut reader).map_err(io)?.starts_with(b"\xef\xbb\xbf");
    if bom {
        std::io::BufRead::consume(&mut reader, 3);
    }
    parse_reader(reader, &file, format)
}

/// Parses a rig log from text; `source` names it in messages and becomes [`RigLog::source`].
///
/// Accepts CRLF line ends, a UTF-8 byte-order mark, blank lines and a missing or
/// extra final line end. Time must increase and be uniform within
/// [`LogFormat::jitter_tolerance`]; the returned times are the uniform grid
/// t[0] + k·h, with h the mean period.
///
/// # Errors
/// - [`IdentError::InvalidOption`] for a format that cannot be used (a zero CPR, a column named without a header, …);
/// - [`IdentError::Log`] with line and column for a missing column (line of the header), a short row,
///   a cell that is not a number, NaN or infinite, time not increasing, an interval off the mean period;
/// - [`IdentError::LogFile`] for a log with fewer than [`LogFormat::min_samples`] samples.
/// - [`IdentError::Log`] at the first row beyond [`LogFormat::max_samples`], or
///   a line longer than [`MAX_LINE_BYTES`];
/// - [`IdentError::Log`] at the header for a column named twice.
pub fn parse_log(text: &str, source: &str, format: &LogFormat) -> Result<RigLog, IdentError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    parse_reader(text.as_bytes(), source, format)
}

/// Where the time of a sample comes from, resolved against the header.
#[derive(Clone, Copy)]
enum Time {
    /// 0-based field index and seconds per recorded unit.
    Column(usize, f64),
    /// No time column: sample k is at k·period [s].
    Period(f64),
}

/// [`parse_log`] on a byte stream (the byte-order mark already skipped).
fn parse_reader(input: impl std::io::Read, source: &str, format: &LogFormat) -> Result<RigLog, IdentError> {
    format.check()?;
    let (input, detected) = sniff(input, format).map_err(|error| IdentError::Io { file: source.to_string(), error })?;
    let format = &detected;
    let at = |line: usize, column: usize, message: String| IdentError::Log {
        file: source.to_string(),
        line,
        column,
        message,
    };
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .delimiter(format.delimiter)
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
            Some(Err(e)) => return Err(csv_error(source, &e)),
            None => return Err(IdentError::LogFile { file: source.to_string(), message: "the log is empty".into() }),
        }
    } else {
        None
    };
    let resolve = |c: &Column, what: &str| -> Result<usize, IdentError> {
        match (c, &header) {
            (Column::Index(i), _) => Ok(i - 1),
            (Column::Name(n), Some(h)) => {
                let mut found = h.iter().enumerate().filter(|(_, x)| *x == n).map(|(i, _)| i);
                let first = found.next().ok_or_else(|| {
                    at(
                        header_line,
                        1,
                        format!(
                            "no column `{n}` ({what}); the header has {}",
                            h.iter().map(|x| format!("`{x}`")).collect::<Vec<_>>().join(", ")
                        ),
                    )
                })?;
                // Which of two equally named columns is meant cannot be guessed.
                match found.next() {
                    Some(second) => Err(at(
                        header_line,
                        second + 1,
                        format!("column `{n}` ({what}) appears twice, as fields {} and {}", first + 1, second + 1),
                    )),
                    None => Ok(first),
                }
            }
            (Column::Name(n), None) => Err(IdentError::InvalidOption {
                name: "column".into(),
                message: format!("column `{n}` is given by name, but the log has no header"),
            }),
        }
    };
    let time_col = match &format.time {
        TimeBase::Column { column, scale } => Time::Column(resolve(column, "time")?, *scale),
        TimeBase::Period { period } => Time::Period(*period),
    };
    let th1_col = resolve(&format.theta1, "pendulum angle θ1")?;
    let (tau_col, th0_col) = if format.arm_locked {
        (None, None)
    } else {
        (Some(resolve(&format.tau, "torque τ")?), Some(resolve(&format.theta0, "arm angle θ0")?))
    };

    let mut raw_t = Vec::new();
    let mut lines = Vec::new();
    let mut tau = Vec::new();
    let mut theta0 = Vec::new();
    let mut theta1 = Vec::new();
    let s0 = format.angle0.scale() * if format.theta0_reversed { -1.0 } else { 1.0 };
    let s1 = format.angle1.scale() * if format.theta1_reversed { -1.0 } else { 1.0 };
    let off1 = if format.theta1_hanging_zero { PI } else { 0.0 };
    for record in records {
        let record = record.map_err(|e| csv_error(source, &e))?;
        let line = record.position().map_or(0, |p| p.line() as usize);
        if record.iter().all(str::is_empty) {
            continue;
        }
        if theta1.len() == format.max_samples {
            return Err(at(
                line,
                1,
                format!(
                    "the log has more than {} samples, the most a log may have: split or decimate it",
                    format.max_samples
                ),
            ));
        }
        let cell = |i: usize, what: &str, scale: f64| -> Result<f64, IdentError> {
            let s = record
                .get(i)
                .ok_or_else(|| at(line, i + 1, format!("missing {what}: the row has only {} fields", record.len())))?;
            let v: f64 = s.parse().map_err(|_| at(line, i + 1, format!("{what} `{s}` is not a number")))?;
            if !v.is_finite() {
                return Err(at(line, i + 1, format!("{what} is {s}: only finite numbers are allowed")));
            }
            let scaled = v * scale;
            if !scaled.is_finite() {
                return Err(at(line, i + 1, format!("{what} {s} is out of range once converted to SI units")));
            }
            Ok(scaled)
        };
        if let Time::Column(c, scale) = time_col {
            raw_t.push(cell(c, "time", scale)?);
        }
        theta1.push(cell(th1_col, "pendulum angle", s1)? + off1);
        if let (Some(ct), Some(c0)) = (tau_col, th0_col) {
            tau.push(cell(ct, "torque", format.tau_scale)?);
            theta0.push(cell(c0, "arm angle", s0)?);
        } else {
            tau.push(0.0);
            theta0.push(0.0);
        }
        lines.push(line);
    }
    let n = theta1.len();
    if n < format.min_samples.max(2) {
        return Err(IdentError::LogFile {
            file: source.to_string(),
            message: format!("the log has {n} samples; at least {} are needed", format.min_samples.max(2)),
        });
    }

    let (t0, dt) = match time_col {
        Time::Column(c, _) => {
            for k in 1..n {
                if raw_t[k] <= raw_t[k - 1] {
                    return Err(at(
                        lines[k],
                        c + 1,
                        format!("time does not increase: {} s after {} s on the line before", raw_t[k], raw_t[k - 1]),
                    ));
                }
            }
            // Intervals are checked against their median, so that one missed
            // sample is reported where it is; the grid uses the mean period.
            let mut intervals: Vec<f64> = raw_t.windows(2).map(|w| w[1] - w[0]).collect();
            intervals.sort_by(f64::total_cmp);
            let h = intervals[intervals.len() / 2];
            for k in 1..n {
                let d = raw_t[k] - raw_t[k - 1];
                if (d - h).abs() > format.jitter_tolerance * h {
                    return Err(at(
                        lines[k],
                        c + 1,
                        format!(
                            "time is not uniform: interval {d} s against a median period of {h} s (tolerance {} %); \
                             resample the log or check for missed samples",
                            format.jitter_tolerance * 100.0
                        ),
                    ));
                }
            }
            (raw_t[0], (raw_t[n - 1] - raw_t[0]) / (n - 1) as f64)
        }
        Time::Period(period) => (0.0, period),
    };
    let log = RigLog {
        source: source.to_string(),
        dt,
        t: (0..n).map(|k| t0 + k as f64 * dt).collect(),
        tau,
        theta0,
        theta1,
        arm_locked: format.arm_locked,
        resolution0: if format.arm_locked { None } else { format.angle0.resolution() },
        resolution1: format.angle1.resolution(),
    };
    log.validate()?;
    Ok(log)
}

fn csv_error(source: &str, e: &csv::Error) -> IdentError {
    let located = |line: u64, column: usize, message: String| IdentError::Log {
        file: source.to_string(),
        line: line as usize,
        column,
        message,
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

/// How much of a log's start [`sniff`] reads to see its layout [bytes].
const SNIFF_BYTES: usize = 64 * 1024;

/// Looks at the first lines of a log for the layouts labs and tools write, and returns the
/// input (the bytes read put back in front) with the format adjusted:
/// - a `;` or tab delimiter where the default `,` is not in the header (or first row) but that is;
/// - numpy's `savetxt` header: a first line `# t,tau,theta0,theta1` (comment mark, then as many
///   names as the first row has fields, not all numbers) is the header, not a comment.
fn sniff<R: std::io::Read>(
    mut input: R,
    format: &LogFormat,
) -> std::io::Result<(std::io::Chain<std::io::Cursor<Vec<u8>>, R>, LogFormat)> {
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
    let data = text.lines().find(|l| !l.trim().is_empty() && comment.is_none_or(|c| !l.trim_start().starts_with(c)));
    if format.delimiter == b',' {
        if let Some(line) = data.or(first) {
            let probe = line.trim_start_matches(|c: char| comment == Some(c) || c.is_whitespace());
            if !probe.contains(',') {
                if probe.contains(';') {
                    format.delimiter = b';';
                } else if probe.contains('\t') {
                    format.delimiter = b'\t';
                }
            }
        }
    }
    if let (true, Some(c), Some(line), Some(row)) = (format.header, comment, first, data) {
        let names = line.trim_start();
        if names.starts_with(c) && !std::ptr::eq(line, row) {
            let d = char::from(format.delimiter);
            let names: Vec<&str> = names[c.len_utf8()..].split(d).map(str::trim).collect();
            let fields = row.split(d).count();
            let words = names.iter().any(|n| !n.is_empty() && n.parse::<f64>().is_err());
            if names.len() == fields && words && row.split(d).all(|f| f.trim().parse::<f64>().is_ok()) {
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
