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
    /// Raw counts of an incremental encoder with `cpr` lines per revolution,
    /// decoded ×4 (quadrature): angle = counts·2π/(4·CPR), and the log's
    /// resolution is set to 2π/(4·CPR).
    Counts {
        /// Encoder lines per revolution (CPR) before ×4 decoding (`furuta synth` defaults: 500 arm, 1024 pendulum).
        cpr: u32,
    },
}

impl AngleUnit {
    /// Radians per recorded unit.
    pub(super) fn scale(self) -> f64 {
        match self {
            AngleUnit::Radians => 1.0,
            AngleUnit::Degrees => PI / 180.0,
            AngleUnit::Counts { cpr } => crate::quantisation::encoder_resolution(f64::from(cpr)),
        }
    }

    /// Quantisation step [rad], known only for encoder counts.
    pub(super) fn resolution(self) -> Option<f64> {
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

    /// Checks that the format can be used: positive scales and periods, CPR ≥ 1, columns that can be found.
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
