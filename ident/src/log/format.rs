//! The layout of a rig log file: which column holds what, in which unit.

use std::f64::consts::PI;

use crate::IdentError;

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
    /// Raw ×4 (quadrature) counts of an incremental encoder with `lines` lines
    /// per revolution: 4·`lines` counts per revolution, angle = counts·2π/(4·lines)
    /// (command line: `--lines0`, `--lines1`).
    Lines {
        /// Encoder lines per revolution N before ×4 decoding [1] (`furuta synth` defaults: 500 arm, 1024 pendulum).
        lines: u32,
    },
    /// Raw counts, `per_rev` of them per revolution: angle = counts·2π/`per_rev`
    /// (command line: `--counts0`, `--counts1`).
    Counts {
        /// Counts per revolution [1] (a ×4-decoded 500-line encoder: 2000).
        per_rev: u32,
    },
}

impl AngleUnit {
    /// Radians per recorded unit.
    pub(super) fn scale(self) -> f64 {
        match self.counts_per_rev() {
            Some(n) => 2.0 * PI / n,
            None if self == AngleUnit::Degrees => PI / 180.0,
            None => 1.0,
        }
    }

    /// Counts per revolution [1] of a unit of raw encoder counts; `None` for radians and degrees.
    pub fn counts_per_rev(self) -> Option<f64> {
        match self {
            AngleUnit::Lines { lines } => Some(4.0 * f64::from(lines)),
            AngleUnit::Counts { per_rev } => Some(f64::from(per_rev)),
            AngleUnit::Radians | AngleUnit::Degrees => None,
        }
    }

    /// The command-line option that declares this unit for angle `axis` (0 arm, 1 pendulum),
    /// with its value (`--lines0 500`); `None` for radians and degrees.
    pub fn option(self, axis: usize) -> Option<String> {
        match self {
            AngleUnit::Lines { lines } => Some(format!("--lines{axis} {lines}")),
            AngleUnit::Counts { per_rev } => Some(format!("--counts{axis} {per_rev}")),
            AngleUnit::Radians | AngleUnit::Degrees => None,
        }
    }
}

/// How the fields of a row are separated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Delimiter {
    /// Seen from the first row of numbers (or the header): `,` where it has one, else `;`,
    /// else single tabs, else runs of spaces and tabs.
    Detect,
    /// This one byte (`,`, `;`, a tab).
    Byte(u8),
    /// One or more spaces or tabs; leading and trailing ones are ignored.
    Whitespace,
}

/// Which sample interval the torque recorded in row k acts on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TauActs {
    /// On [t_k, t_k+1), from its row's time on (a zero-order hold, as `furuta synth` and rig
    /// loggers that write the command they are about to apply record it). The default.
    After,
    /// On [t_k−1, t_k), up to its row's time (FMPy's result files: an input is recorded with the
    /// outputs at the end of the step it acted on). Read as the torque of row k+1 applied from
    /// t_k; the first row's torque is unused and the last row of each piece is dropped.
    Before,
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
    /// Field delimiter. Default [`Delimiter::Detect`].
    pub delimiter: Delimiter,
    /// Lines starting with this byte are comments and skipped. Default `Some(b'#')`.
    pub comment: Option<u8>,
    /// Where the time comes from. Default: column `t` in seconds (a header without `t` but
    /// with `time`, as FMPy writes, has its `time` read instead).
    pub time: TimeBase,
    /// Motor torque column. Default `tau`. Not read for arm-locked logs.
    pub tau: Column,
    /// Newton-metres per recorded torque unit [N·m]. Default 1.
    pub tau_scale: f64,
    /// Voltage column of a voltage drive's log (`--voltage-column`); without it a header with
    /// no `tau` but a `voltage` (or `current_command`) column is read as a drive's log.
    /// Default none.
    pub voltage: Option<Column>,
    /// Volts per recorded voltage unit [V] (`--voltage-scale`). Default 1.
    pub voltage_scale: f64,
    /// Column of the logged motor current [A] of a drive log (`--current-column`); without it a
    /// drive log's `current` column is read if there is one. Default none.
    pub current: Option<Column>,
    /// Amperes per recorded unit of the logged motor current [A] (`--current-scale`: 1e-3 for
    /// a current logged in mA, −1 for one of the opposite sign). Default 1.
    pub current_scale: f64,
    /// The drive of the rig's parameter file (its `drive = …`), where known: a log that has
    /// none of the inputs by their default names (`tau`, `voltage`, `current_command`) is then
    /// read as that drive's log, so that the error asks for that drive's input (a voltage [V]
    /// with `--voltage-column` or `--mat voltage=…`, a current command [A]) and not for a
    /// torque [N·m]. Default none (the torque).
    pub rig_drive: Option<furuta_model::DriveKind>,
    /// Which interval a row's torque acts on. Default [`TauActs::After`].
    pub tau_acts: TauActs,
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
    /// relative to h [1] (command line: `--jitter`). Default 0.02 (2 %): tighter than any real
    /// sampling problem (a missed sample is 100 %), looser than timestamps rounded to the
    /// logger's clock. An interval longer than [`GAP_PERIODS`] periods (and beyond the
    /// tolerance) is a gap: the log is read as pieces on either side of it.
    pub jitter_tolerance: f64,
    /// Only the rows at this time or later are read [s] (after `time` scaling). Default none.
    pub start: Option<f64>,
    /// Only the rows at this time or earlier are read [s]. Default none.
    pub stop: Option<f64>,
    /// Fewest samples a log (or each piece of a log split at gaps) must have; shorter pieces
    /// are dropped with a note. Default 10.
    pub min_samples: usize,
    /// Most samples a log may have; a longer log is refused at the first row
    /// beyond the limit, so reading stays bounded in time and memory. Default
    /// [`MAX_SAMPLES`].
    pub max_samples: usize,
}

/// An interval longer than this many median sample periods [1] (and beyond
/// [`LogFormat::jitter_tolerance`]) is a gap in the log, not jitter: 1.5, half-way between one
/// period and a missed sample.
pub const GAP_PERIODS: f64 = 1.5;

/// The default [`LogFormat::max_samples`]: 2 000 000 samples, 33 minutes at
/// 1 kHz, far longer than an identification experiment needs.
///
/// Measured on the 2-core test machine (release build, `/usr/bin/time -v`) with a
/// 229 MB log of ten million rows: before the limit (and before streaming the
/// file), `furuta identify --method ls` on it ran 32 s and peaked at 3.9 GB
/// RSS; with the limit the same file is refused at its row 2 000 001 after
/// 0.9 s with an 83 MB peak RSS. The command-line test
/// `log_over_the_sample_limit_is_refused_in_bounded_time_and_memory` checks the
/// bound on a log of `MAX_SAMPLES` + 1 rows followed by a 1 GiB sparse tail.
pub const MAX_SAMPLES: usize = 2_000_000;

/// Longest line a log may have [bytes]: 64 KiB, a thousand times a rig log's
/// row. A longer line (a binary file without line ends) is refused before it is
/// buffered whole.
pub const MAX_LINE_BYTES: usize = 64 * 1024;

impl Default for LogFormat {
    fn default() -> Self {
        Self {
            header: true,
            delimiter: Delimiter::Detect,
            comment: Some(b'#'),
            time: TimeBase::Column { column: Column::name("t"), scale: 1.0 },
            tau: Column::name("tau"),
            tau_scale: 1.0,
            voltage: None,
            voltage_scale: 1.0,
            current: None,
            current_scale: 1.0,
            rig_drive: None,
            tau_acts: TauActs::After,
            theta0: Column::name("theta0"),
            theta1: Column::name("theta1"),
            angle0: AngleUnit::Radians,
            angle1: AngleUnit::Radians,
            theta0_reversed: false,
            theta1_reversed: false,
            theta1_hanging_zero: false,
            arm_locked: false,
            jitter_tolerance: 0.02,
            start: None,
            stop: None,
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

    /// Checks that the format can be used: positive scales and periods, at least one count per
    /// revolution, a jitter tolerance in (0, 1), a time window that is not empty, columns that
    /// can be found. Every error names the command-line option that sets the value.
    pub(super) fn check(&self) -> Result<(), IdentError> {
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
        if !(self.voltage_scale.is_finite() && self.voltage_scale != 0.0) {
            return bad("voltage-scale", format!("{} is not a usable scale", self.voltage_scale));
        }
        if !(self.current_scale.is_finite() && self.current_scale != 0.0) {
            return bad("current-scale", format!("{} is not a usable scale", self.current_scale));
        }
        for (axis, unit) in [(0, self.angle0), (1, self.angle1)] {
            match unit {
                AngleUnit::Lines { lines: 0 } => {
                    return bad(&format!("lines{axis}"), "an encoder has at least 1 line".to_string());
                }
                AngleUnit::Counts { per_rev: 0 } => {
                    return bad(&format!("counts{axis}"), "a revolution has at least 1 count".to_string());
                }
                _ => {}
            }
        }
        if !(self.jitter_tolerance.is_finite() && self.jitter_tolerance > 0.0 && self.jitter_tolerance < 1.0) {
            return bad(
                "jitter",
                format!("{} is not a fraction of the sample period in (0, 1)", self.jitter_tolerance),
            );
        }
        for (name, v) in [("start", self.start), ("stop", self.stop)] {
            if let Some(v) = v.filter(|v| !v.is_finite()) {
                return bad(name, format!("{v} is not a time in seconds"));
            }
        }
        if let (Some(a), Some(b)) = (self.start, self.stop) {
            if b <= a {
                return bad("stop", format!("{b} s is not after --start {a} s: the window is empty"));
            }
        }
        let time = match &self.time {
            TimeBase::Column { column, .. } => Some((column, "time-column")),
            TimeBase::Period { .. } => None,
        };
        let columns = [(&self.tau, "tau-column"), (&self.theta0, "theta0-column")]
            .into_iter()
            .chain(self.voltage.as_ref().map(|c| (c, "voltage-column")))
            .chain(self.current.as_ref().map(|c| (c, "current-column")))
            .filter(|_| !self.arm_locked)
            .chain(Some((&self.theta1, "theta1-column")))
            .chain(time);
        for (c, option) in columns {
            match c {
                Column::Index(0) => return bad(option, "column numbers start at 1".to_string()),
                Column::Name(n) if !self.header => {
                    return bad(
                        option,
                        format!(
                            "column `{n}` is given by name, but --no-header says the log has no header: give \
                             --{option} the column's number (1-based), or drop --no-header"
                        ),
                    );
                }
                _ => {}
            }
        }
        Ok(())
    }
}
