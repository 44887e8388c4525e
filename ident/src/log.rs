//! Rig logs: reading, validating and writing.
//!
//! The default format is a CSV file with a header and the columns `t` [s],
//! `tau` [N·m], `theta0` [rad] and `theta1` [rad] (θ1 = 0 upright, rest at ±π).
//! [`LogFormat`] describes other layouts: other column names or columns by
//! position, angles in degrees or raw encoder counts, time in other units or no
//! time column at all, a pendulum angle whose zero is the hanging position, and
//! arm-locked logs (a pendulum drop test).
//!
//! Every problem in a file is an [`IdentError::Log`] naming the file, the
//! 1-based line and the 1-based column (field number), or an
//! [`IdentError::LogFile`] for the log as a whole.

use std::f64::consts::PI;
use std::path::Path;

use crate::IdentError;

/// One recorded open-loop experiment, in SI units, uniformly sampled.
#[derive(Debug, Clone, PartialEq)]
pub struct RigLog {
    /// Where the log came from (a file name, or `synthetic`), for messages.
    pub source: String,
    /// Sample period h [s].
    pub dt: f64,
    /// Sample times [s], t[k] = t[0] + k·h.
    pub t: Vec<f64>,
    /// Motor torque τ [N·m] applied on [t_k, t_k+1) (zero-order hold).
    pub tau: Vec<f64>,
    /// Arm angle θ0 [rad].
    pub theta0: Vec<f64>,
    /// Pendulum angle θ1 [rad], 0 upright, rest at ±π.
    pub theta1: Vec<f64>,
    /// The arm was held still (a pendulum drop test): θ0 and τ carry no information.
    pub arm_locked: bool,
    /// Quantisation step of θ0 [rad] (2π/(4·CPR) for a ×4 decoded encoder), if known.
    pub resolution0: Option<f64>,
    /// Quantisation step of θ1 [rad], if known.
    pub resolution1: Option<f64>,
}

/// Where a quantity is found in each row of a log.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Column {
    /// The column whose header cell is this name (needs [`LogFormat::header`]).
    Name(String),
    /// The column at this 1-based position (field number).
    Index(usize),
}

impl Column {
    /// A column given by its header name.
    pub fn name(name: &str) -> Self {
        Column::Name(name.to_string())
    }
}

impl std::fmt::Display for Column {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Column::Name(n) => write!(f, "`{n}`"),
            Column::Index(i) => write!(f, "number {i}"),
        }
    }
}

/// The unit an angle column is recorded in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AngleUnit {
    /// Radians.
    Radians,
    /// Degrees.
    Degrees,
    /// Raw counts of an incremental encoder with `cpr` lines per revolution,
    /// decoded ×4 (quadrature): angle = counts·2π/(4·CPR), and the log's
    /// resolution is set to 2π/(4·CPR).
    Counts {
        /// Encoder lines per revolution (CPR) before ×4 decoding. The seed's rig: 500 (arm), 1024 (pendulum).
        cpr: u32,
    },
}

impl AngleUnit {
    /// Radians per recorded unit.
    fn scale(self) -> f64 {
        match self {
            AngleUnit::Radians => 1.0,
            AngleUnit::Degrees => PI / 180.0,
            AngleUnit::Counts { cpr } => 2.0 * PI / (4.0 * f64::from(cpr)),
        }
    }

    /// Quantisation step [rad], known only for encoder counts.
    fn resolution(self) -> Option<f64> {
        match self {
            AngleUnit::Counts { .. } => Some(self.scale()),
            _ => None,
        }
    }
}

/// How time is recorded in a log.
#[derive(Debug, Clone, PartialEq)]
pub enum TimeBase {
    /// A time column; its values times `scale` are seconds (`scale` = 1e-3 for milliseconds).
    Column {
        /// Where the time is.
        column: Column,
        /// Seconds per recorded unit [s]. 1 for seconds, 1e-3 for milliseconds.
        scale: f64,
    },
    /// No time column: sample k is at t = k·`period`.
    Period {
        /// Sample period h [s].
        period: f64,
    },
}

/// The layout of a rig log file. [`LogFormat::default`] is the project's own
/// format (`t,tau,theta0,theta1`, SI units, θ1 = 0 upright).
///
/// ```
/// use furuta_ident::log::{AngleUnit, Column, LogFormat, TimeBase};
/// // The real drop test: no header, (index, pendulum angle in degrees from hanging), 10 ms.
/// let format = LogFormat {
///     header: false,
///     time: TimeBase::Column { column: Column::Index(1), scale: 0.01 },
///     theta1: Column::Index(2),
///     angle1: AngleUnit::Degrees,
///     theta1_hanging_zero: true,
///     arm_locked: true,
///     ..LogFormat::default()
/// };
/// let log = furuta_ident::log::parse_log("1,10\n2,9\n3,8\n4,7\n5,6\n6,5\n7,4\n8,3\n9,2\n10,1\n", "drop", &format).unwrap();
/// assert!((log.theta1[0] - (std::f64::consts::PI + 10f64.to_radians())).abs() < 1e-12);
/// assert!((log.dt - 0.01).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct LogFormat {
    /// The first record is a header naming the columns. Default true.
    pub header: bool,
    /// Field delimiter. Default `b','`.
    pub delimiter: u8,
    /// Lines starting with this byte are comments and skipped. Default `Some(b'#')`.
    pub comment: Option<u8>,
    /// Where the time comes from. Default: column `t` in seconds.
    pub time: TimeBase,
    /// Motor torque column. Default `tau`. Not read for arm-locked logs.
    pub tau: Column,
    /// Newton-metres per recorded torque unit [N·m]. Default 1.
    pub tau_scale: f64,
    /// Arm angle column. Default `theta0`. Not read for arm-locked logs.
    pub theta0: Column,
    /// Pendulum angle column. Default `theta1`.
    pub theta1: Column,
    /// Unit of the arm angle. Default radians.
    pub angle0: AngleUnit,
    /// Unit of the pendulum angle. Default radians.
    pub angle1: AngleUnit,
    /// The arm angle is counted the other way round (θ0 = −recorded). Default false.
    pub theta0_reversed: bool,
    /// The pendulum angle is counted the other way round (θ1 = −recorded, before any offset). Default false.
    pub theta1_reversed: bool,
    /// The recorded pendulum angle is 0 hanging (as in a drop test), so θ1 = recorded + π. Default false (0 upright).
    pub theta1_hanging_zero: bool,
    /// The arm was held still: only the time (if any) and pendulum columns are read; θ0 = 0 and τ = 0. Default false.
    pub arm_locked: bool,
    /// Largest allowed deviation of each sample interval from the median interval,
    /// relative to h [1]. Default 0.02 (2 %): tighter than any real sampling
    /// problem (a missed sample is 100 %), looser than timestamps rounded to
    /// the logger's clock.
    pub jitter_tolerance: f64,
    /// Fewest samples a log must have. Default 10.
    pub min_samples: usize,
    /// Most samples a log may have; a longer log is refused at the first row
    /// beyond the limit, so reading stays bounded in time and memory. Default
    /// [`MAX_SAMPLES`].
    pub max_samples: usize,
}

/// The default [`LogFormat::max_samples`]: 2 000 000 samples, 33 minutes at
/// 1 kHz, far longer than an identification experiment needs.
///
/// Measured on the 2-core test machine (release build, `/usr/bin/time -v`) with a
/// 229 MB log of ten million rows: before the limit (and before streaming the
/// file), `furuta identify --method ls` on it ran 32 s and peaked at 3.9 GB
/// RSS; with the limit the same file is refused at its row 2 000 001 after
/// 0.9 s with an 83 MB peak RSS. `tests/ident_malformed.rs`
/// (`ten_million_rows_are_refused_in_bounded_time_and_memory`) repeats the
/// measurement.
pub const MAX_SAMPLES: usize = 2_000_000;

/// Longest line a log may have [bytes]: 64 KiB, a thousand times a rig log's
/// row. A longer line (a binary file without line ends) is refused before it is
/// buffered whole.
pub const MAX_LINE_BYTES: usize = 64 * 1024;

impl Default for LogFormat {
    fn default() -> Self {
        Self {
            header: true,
            delimiter: b',',
            comment: Some(b'#'),
            time: TimeBase::Column { column: Column::name("t"), scale: 1.0 },
            tau: Column::name("tau"),
            tau_scale: 1.0,
            theta0: Column::name("theta0"),
            theta1: Column::name("theta1"),
            angle0: AngleUnit::Radians,
            angle1: AngleUnit::Radians,
            theta0_reversed: false,
            theta1_reversed: false,
            theta1_hanging_zero: false,
            arm_locked: false,
            jitter_tolerance: 0.02,
            min_samples: 10,
            max_samples: MAX_SAMPLES,
        }
    }
}

impl LogFormat {
    /// The format of an arm-locked log in the default layout (`t`, `theta1`).
    pub fn arm_locked() -> Self {
        Self { arm_locked: true, ..Self::default() }
    }

    fn check(&self) -> Result<(), IdentError> {
        let bad = |name: &str, message: String| Err(IdentError::InvalidOption { name: name.to_string(), message });
        match &self.time {
            TimeBase::Column { scale, .. } if !(scale.is_finite() && *scale > 0.0) => {
                return bad("time-scale", format!("{scale} is not a positive number of seconds"));
            }
            TimeBase::Period { period } if !(period.is_finite() && *period > 0.0) => {
                return bad("sample-period", format!("{period} s is not a positive period"));
            }
            _ => {}
        }
        if !(self.tau_scale.is_finite() && self.tau_scale != 0.0) {
            return bad("tau-scale", format!("{} is not a usable scale", self.tau_scale));
        }
        for (name, unit) in [("cpr0", self.angle0), ("cpr1", self.angle1)] {
            if let AngleUnit::Counts { cpr: 0 } = unit {
                return bad(name, "the encoder's CPR must be at least 1".to_string());
            }
        }
        if !(self.jitter_tolerance.is_finite() && self.jitter_tolerance > 0.0 && self.jitter_tolerance < 1.0) {
            return bad("jitter-tolerance", format!("{} is not in (0, 1)", self.jitter_tolerance));
        }
        let columns =
            [&self.tau, &self.theta0].into_iter().filter(|_| !self.arm_locked).chain(Some(&self.theta1)).chain(
                match &self.time {
                    TimeBase::Column { column, .. } => Some(column),
                    TimeBase::Period { .. } => None,
                },
            );
        for c in columns {
            match c {
                Column::Index(0) => return bad("column", "column numbers start at 1".to_string()),
                Column::Name(n) if !self.header => {
                    return bad("column", format!("column `{n}` is given by name, but the log has no header"));
                }
                _ => {}
            }
        }
        Ok(())
    }
}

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

/// [`parse_log`] on a byte stream (the byte-order mark already skipped).
fn parse_reader(input: impl std::io::Read, source: &str, format: &LogFormat) -> Result<RigLog, IdentError> {
    format.check()?;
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
        TimeBase::Column { column, scale } => Some((resolve(column, "time")?, *scale)),
        TimeBase::Period { .. } => None,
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
        if let Some((c, scale)) = time_col {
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

    let (t0, dt) = match (time_col, &format.time) {
        (Some((c, _)), _) => {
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
        (None, TimeBase::Period { period }) => (0.0, *period),
        (None, TimeBase::Column { .. }) => unreachable!("a time column always resolves or fails above"),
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

impl RigLog {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether the log has no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Length of the log, t[n−1] − t[0] [s].
    pub fn duration(&self) -> f64 {
        match (self.t.first(), self.t.last()) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        }
    }

    /// Checks the log's invariants: equal lengths, at least two samples, a
    /// positive finite period, a uniform time grid, finite values, and zero
    /// θ0 and τ if the arm is locked.
    ///
    /// # Errors
    /// [`IdentError::LogFile`] saying which invariant fails.
    pub fn validate(&self) -> Result<(), IdentError> {
        let fail = |message: String| Err(IdentError::LogFile { file: self.source.clone(), message });
        let n = self.t.len();
        if self.tau.len() != n || self.theta0.len() != n || self.theta1.len() != n {
            return fail(format!(
                "columns of different lengths: t {n}, tau {}, theta0 {}, theta1 {}",
                self.tau.len(),
                self.theta0.len(),
                self.theta1.len()
            ));
        }
        if n < 2 {
            return fail(format!("the log has {n} samples; at least 2 are needed"));
        }
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return fail(format!("sample period {} s is not positive", self.dt));
        }
        for (name, v) in [("t", &self.t), ("tau", &self.tau), ("theta0", &self.theta0), ("theta1", &self.theta1)] {
            if let Some(k) = v.iter().position(|x| !x.is_finite()) {
                return fail(format!("{name} is not finite at sample {k}"));
            }
        }
        for k in 1..n {
            let expected = self.t[0] + k as f64 * self.dt;
            if (self.t[k] - expected).abs() > 1e-6 * self.dt + 1e-12 * expected.abs() {
                return fail(format!("t[{k}] = {} s is off the uniform grid t0 + k·h = {expected} s", self.t[k]));
            }
        }
        if self.arm_locked && (self.tau.iter().any(|&x| x != 0.0) || self.theta0.iter().any(|&x| x != self.theta0[0])) {
            return fail("an arm-locked log must have τ = 0 and a constant θ0".to_string());
        }
        for (name, r) in [("resolution0", self.resolution0), ("resolution1", self.resolution1)] {
            if let Some(r) = r {
                if !(r.is_finite() && r > 0.0) {
                    return fail(format!("{name} = {r} rad is not positive"));
                }
            }
        }
        Ok(())
    }

    /// The log as text in the default format (`t,tau,theta0,theta1`, SI units),
    /// every number in the shortest form that reads back exactly.
    pub fn to_csv_string(&self) -> String {
        let mut s = String::with_capacity(self.len() * 64);
        s.push_str("t,tau,theta0,theta1\n");
        for k in 0..self.len() {
            s.push_str(&format!("{},{},{},{}\n", self.t[k], self.tau[k], self.theta0[k], self.theta1[k]));
        }
        s
    }

    /// Writes the log in the default format, atomically (a temporary file in the
    /// same directory, then a rename): a failed write leaves no partial file.
    /// Resolutions are not stored; an arm-locked log is written with its zero
    /// θ0 and τ and reads back with [`LogFormat::arm_locked`].
    ///
    /// # Errors
    /// [`IdentError::LogFile`] for a log that fails [`RigLog::validate`],
    /// [`IdentError::Io`] if the file cannot be written.
    pub fn write_csv(&self, path: &Path) -> Result<(), IdentError> {
        self.validate()?;
        crate::report::write_file(path, &self.to_csv_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn default_text(n: usize) -> String {
        let mut s = String::from("t,tau,theta0,theta1\n");
        for k in 0..n {
            s.push_str(&format!("{},{},{},{}\n", k as f64 * 0.001, 0.01 * k as f64, 0.1, 3.0));
        }
        s
    }

    fn log_error(e: IdentError) -> (usize, usize, String) {
        match e {
            IdentError::Log { line, column, message, .. } => (line, column, message),
            other => panic!("expected a located error, got {other:?}"),
        }
    }

    #[test]
    fn reads_the_default_format() {
        let log = parse_log(&default_text(20), "a.csv", &LogFormat::default()).unwrap();
        assert_eq!(log.len(), 20);
        assert!((log.dt - 0.001).abs() < 1e-15);
        assert!((log.tau[3] - 0.03).abs() < 1e-15);
        assert_eq!(log.theta1[5], 3.0);
        assert_eq!(log.resolution0, None);
        assert!(!log.arm_locked);
    }

    #[test]
    fn accepts_crlf_bom_blank_lines_and_reordered_columns() {
        let mut s = String::from("\u{feff}theta1,t,theta0,tau\r\n");
        for k in 0..12 {
            s.push_str(&format!("{},{},0.5,{}\r\n", 3.1, k as f64 * 0.01, 0.2));
        }
        s.push_str("\r\n\r\n");
        let log = parse_log(&s, "crlf.csv", &LogFormat::default()).unwrap();
        assert_eq!(log.len(), 12);
        assert_eq!(log.theta0[0], 0.5);
        assert_eq!(log.tau[11], 0.2);
        assert!((log.dt - 0.01).abs() < 1e-15);
    }

    #[test]
    fn missing_column_names_line_1_and_the_columns_present() {
        let s = default_text(20).replacen("theta1", "phi", 1);
        let (line, column, message) = log_error(parse_log(&s, "m.csv", &LogFormat::default()).unwrap_err());
        assert_eq!((line, column), (1, 1));
        assert!(message.contains("`theta1`") && message.contains("`phi`"), "{message}");
    }

    #[test]
    fn non_numeric_cell_names_line_and_column() {
        let s = default_text(20).replacen("0.1,3", "0.1,abc", 1);
        let e = parse_log(&s, "n.csv", &LogFormat::default()).unwrap_err();
        assert!(e.to_string().starts_with("n.csv: line 2, column 4:"), "{e}");
        let (_, _, message) = log_error(e);
        assert!(message.contains("abc"), "{message}");
    }

    #[test]
    fn nan_and_inf_are_rejected_with_their_position() {
        let mut lines: Vec<String> = default_text(20).lines().map(str::to_string).collect();
        lines[5] = "0.004,NaN,0.1,3".into();
        let (line, column, _) = log_error(parse_log(&lines.join("\n"), "x", &LogFormat::default()).unwrap_err());
        assert_eq!((line, column), (6, 2));
        lines[5] = "0.004,0,inf,3".into();
        let (line, column, message) = log_error(parse_log(&lines.join("\n"), "x", &LogFormat::default()).unwrap_err());
        assert_eq!((line, column), (6, 3));
        assert!(message.contains("finite"), "{message}");
    }

    #[test]
    fn time_not_increasing_or_not_uniform_is_located() {
        let mut lines: Vec<String> = default_text(20).lines().map(str::to_string).collect();
        lines[8] = "0.006,0,0.1,3".into(); // same time as the line before
        let (line, column, message) = log_error(parse_log(&lines.join("\n"), "x", &LogFormat::default()).unwrap_err());
        assert_eq!((line, column), (9, 1));
        assert!(message.contains("does not increase"), "{message}");
        let mut lines: Vec<String> = default_text(20).lines().map(str::to_string).collect();
        lines.remove(10); // a missed sample: line 11 now jumps two periods
        let (line, column, message) = log_error(parse_log(&lines.join("\n"), "x", &LogFormat::default()).unwrap_err());
        assert_eq!((line, column), (11, 1));
        assert!(message.contains("not uniform"), "{message}");
    }

    #[test]
    fn small_jitter_is_accepted_and_regularised() {
        let mut s = String::from("t,tau,theta0,theta1\n");
        for k in 0..20 {
            let jitter = if k % 3 == 1 { 5e-6 } else { 0.0 };
            s.push_str(&format!("{},0,0,3\n", k as f64 * 0.001 + jitter));
        }
        let log = parse_log(&s, "j", &LogFormat::default()).unwrap();
        // the grid runs through the first and last time stamps (the last is 5 µs late)
        assert!((log.t[7] - (0.007 + 7.0 * 5e-6 / 19.0)).abs() < 1e-12);
    }

    #[test]
    fn too_short_is_a_log_file_error() {
        let e = parse_log(&default_text(3), "short.csv", &LogFormat::default()).unwrap_err();
        assert!(matches!(e, IdentError::LogFile { ref file, .. } if file == "short.csv"), "{e:?}");
        let e = parse_log("t,tau,theta0,theta1\n", "empty.csv", &LogFormat::default()).unwrap_err();
        assert!(matches!(e, IdentError::LogFile { .. }), "{e:?}");
    }

    #[test]
    fn short_row_names_the_missing_field() {
        let mut lines: Vec<String> = default_text(20).lines().map(str::to_string).collect();
        lines[3] = "0.002,0,0.1".into();
        let (line, column, message) = log_error(parse_log(&lines.join("\n"), "x", &LogFormat::default()).unwrap_err());
        assert_eq!((line, column), (4, 4));
        assert!(message.contains("missing"), "{message}");
    }

    #[test]
    fn encoder_counts_degrees_and_milliseconds() {
        let format = LogFormat {
            time: TimeBase::Column { column: Column::name("ms"), scale: 1e-3 },
            theta0: Column::name("enc0"),
            theta1: Column::name("deg"),
            angle0: AngleUnit::Counts { cpr: 500 },
            angle1: AngleUnit::Degrees,
            ..LogFormat::default()
        };
        let mut s = String::from("ms,tau,enc0,deg\n");
        for k in 0..10 {
            s.push_str(&format!("{},0,{},{}\n", 100 + 2 * k, 500 * k, 90));
        }
        let log = parse_log(&s, "enc", &format).unwrap();
        assert!((log.dt - 0.002).abs() < 1e-15);
        assert!((log.t[0] - 0.1).abs() < 1e-15);
        // 500 counts of a ×4-decoded 500 CPR encoder are a quarter turn
        assert!((log.theta0[1] - PI / 2.0).abs() < 1e-12);
        assert!((log.theta1[0] - PI / 2.0).abs() < 1e-12);
        assert!((log.resolution0.unwrap() - 2.0 * PI / 2000.0).abs() < 1e-15);
        assert_eq!(log.resolution1, None);
    }

    #[test]
    fn headerless_period_hanging_zero_and_reversed() {
        let format = LogFormat {
            header: false,
            time: TimeBase::Period { period: 0.01 },
            theta1: Column::Index(1),
            angle1: AngleUnit::Degrees,
            theta1_hanging_zero: true,
            theta1_reversed: true,
            arm_locked: true,
            ..LogFormat::default()
        };
        let s: String = (0..15).map(|k| format!("{}\n", k as f64)).collect();
        let log = parse_log(&s, "drop", &format).unwrap();
        assert!(log.arm_locked);
        assert!((log.theta1[2] - (PI - 2f64.to_radians())).abs() < 1e-12);
        assert!(log.tau.iter().all(|&x| x == 0.0) && log.theta0.iter().all(|&x| x == 0.0));
        assert!((log.t[14] - 0.14).abs() < 1e-12);
    }

    #[test]
    fn column_by_name_without_header_is_an_option_error() {
        let format = LogFormat { header: false, ..LogFormat::default() };
        assert!(matches!(parse_log("1,2,3,4\n", "x", &format), Err(IdentError::InvalidOption { .. })));
        let format = LogFormat { angle1: AngleUnit::Counts { cpr: 0 }, ..LogFormat::default() };
        assert!(matches!(parse_log(&default_text(20), "x", &format), Err(IdentError::InvalidOption { .. })));
    }

    #[test]
    fn reads_the_real_drop_test() {
        // The copy in resources/ (kept with its provenance), else the shared original.
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let candidates =
            [root.join("resources/real/drop_test_data.csv"), root.join("../shared/data/real/drop_test_data.csv")];
        let Some(text) = candidates.iter().find_map(|p| std::fs::read_to_string(p).ok()) else {
            eprintln!("skipped: drop_test_data.csv is not in resources/ nor in ../shared");
            return;
        };
        let text = text.as_str();
        let format = LogFormat {
            header: false,
            time: TimeBase::Column { column: Column::Index(1), scale: 0.01 },
            theta1: Column::Index(2),
            angle1: AngleUnit::Degrees,
            theta1_hanging_zero: true,
            arm_locked: true,
            ..LogFormat::default()
        };
        let log = parse_log(text, "drop_test_data.csv", &format).unwrap();
        // 1281 rows, CRLF line ends, no line end after the last
        assert_eq!(log.len(), 1281);
        assert!((log.dt - 0.01).abs() < 1e-12);
        assert!((log.theta1[0] - (PI + 91.63f64.to_radians())).abs() < 1e-12);
    }

    #[test]
    fn write_then_read_round_trip_is_exact() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("log.csv");
        let mut log = parse_log(&default_text(30), "a", &LogFormat::default()).unwrap();
        log.theta1[4] = 3.0 + 1.0 / 3.0;
        log.write_csv(&path).unwrap();
        let mut back = read_log(&path, &LogFormat::default()).unwrap();
        back.source = "a".into();
        assert_eq!(back, log);
        // nothing else left in the directory (no temporary file)
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn validate_catches_broken_logs() {
        let mut log = parse_log(&default_text(20), "a", &LogFormat::default()).unwrap();
        log.tau.pop();
        assert!(log.validate().is_err());
        let mut log = parse_log(&default_text(20), "a", &LogFormat::default()).unwrap();
        log.t[5] += 1e-4;
        assert!(log.validate().is_err());
        let mut log = parse_log(&default_text(20), "a", &LogFormat::default()).unwrap();
        log.theta0[2] = f64::NAN;
        assert!(log.validate().is_err());
    }

    #[test]
    fn regression_duplicated_column_was_silently_read_as_the_first() {
        let s = default_text(20).replacen("theta1", "theta1,theta1", 1).replace(",3\n", ",3,4\n");
        let (line, column, message) = log_error(parse_log(&s, "d", &LogFormat::default()).unwrap_err());
        assert_eq!((line, column), (1, 5));
        assert!(message.contains("twice"), "{message}");
        // an extra column of another name is read past
        let s = default_text(20).replacen("theta1", "theta1,note", 1).replace(",3\n", ",3,x\n");
        assert_eq!(parse_log(&s, "e", &LogFormat::default()).unwrap().len(), 20);
    }

    #[test]
    fn regression_binary_file_was_an_unlocated_io_error() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bin.csv");
        let text = default_text(20);
        let line3 = text.match_indices('\n').nth(1).unwrap().0 + 1;
        let mut bytes = text.into_bytes();
        bytes[line3 + "0.001,0.01,".len()] = 0xff; // line 3, the third field
        std::fs::write(&path, &bytes).unwrap();
        let e = read_log(&path, &LogFormat::default()).unwrap_err();
        assert!(e.to_string().starts_with(&format!("{}: line 3, column 3:", path.display())), "{e}");
        assert!(e.to_string().contains("UTF-8"), "{e}");
    }

    #[test]
    fn regression_a_line_without_end_was_buffered_whole() {
        let mut s = default_text(20);
        s.push_str(&"7".repeat(MAX_LINE_BYTES + 1));
        let (line, column, message) = log_error(parse_log(&s, "long", &LogFormat::default()).unwrap_err());
        assert_eq!((line, column), (22, 1));
        assert!(message.contains(&MAX_LINE_BYTES.to_string()), "{message}");
    }

    #[test]
    fn regression_rows_beyond_max_samples_were_read_without_bound() {
        let format = LogFormat { max_samples: 15, ..LogFormat::default() };
        assert_eq!(parse_log(&default_text(15), "a", &format).unwrap().len(), 15);
        let (line, column, message) = log_error(parse_log(&default_text(16), "a", &format).unwrap_err());
        assert_eq!((line, column), (17, 1));
        assert!(message.contains("more than 15 samples"), "{message}");
    }

    #[test]
    fn regression_overflow_when_scaling_was_reported_without_a_line() {
        let format =
            LogFormat { time: TimeBase::Column { column: Column::name("t"), scale: 10.0 }, ..LogFormat::default() };
        let s = default_text(20).replacen("\n0.003,", "\n1e308,", 1);
        let (line, column, message) = log_error(parse_log(&s, "o", &format).unwrap_err());
        assert_eq!((line, column), (5, 1));
        assert!(message.contains("out of range"), "{message}");
    }

    #[test]
    fn read_log_skips_a_bom_and_reads_crlf_and_a_last_line_without_end() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bom.csv");
        let text = default_text(20).replace('\n', "\r\n");
        let bytes = [b"\xef\xbb\xbf".as_slice(), text.trim_end().as_bytes()].concat();
        std::fs::write(&path, bytes).unwrap();
        let log = read_log(&path, &LogFormat::default()).unwrap();
        assert_eq!(log.len(), 20);
        assert_eq!(log.theta1[19], 3.0);
    }
}
