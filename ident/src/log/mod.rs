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
//!
//! The module is in four parts: the layout of a file ([`format`]: columns,
//! units, time base), reading and parsing (`read`), MATLAB Level 5 MAT-files
//! (`mat`: which variable holds each channel), and the log type itself
//! ([`RigLog`]: invariants and writing).

mod format;
mod mat;
mod read;
#[cfg(test)]
mod tests;

use std::path::Path;

use crate::IdentError;
use furuta_model::DriveKind;

pub use format::{
    AngleUnit, Column, Delimiter, GAP_PERIODS, LogFormat, MAX_LINE_BYTES, MAX_SAMPLES, TauActs, TimeBase,
};
pub use mat::{
    MAT_CHANNELS, MAX_MAT_BYTES, MatIndex, MatSelection, MatSelector, is_mat_path, mat_variables, read_mat_log,
    read_mat_logs,
};
pub use read::{LogRead, parse_log, parse_logs, read_log, read_logs};

/// One recorded open-loop experiment, in SI units, uniformly sampled.
#[derive(Debug, Clone, PartialEq)]
pub struct RigLog {
    /// Where the log came from (a file name, or `synthetic`), for messages.
    pub source: String,
    /// Sample period h [s].
    pub dt: f64,
    /// Sample times [s], t[k] = t[0] + k·h.
    pub t: Vec<f64>,
    /// The model's input applied on [t_k, t_k+1) (zero-order hold): the motor torque τ [N·m]
    /// of a torque log, the current command [A] or the voltage [V] of a drive log (`drive`).
    pub tau: Vec<f64>,
    /// The drive whose input `tau` holds ([`DriveKind::Torque`] for a torque log).
    pub drive: DriveKind,
    /// The logged motor current i [A] at each sample time, if the log has one.
    pub current: Option<Vec<f64>>,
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
        if let Some(i) = &self.current {
            if i.len() != n {
                return fail(format!("columns of different lengths: t {n}, current {}", i.len()));
            }
            if let Some(k) = i.iter().position(|x| !x.is_finite()) {
                return fail(format!("current is not finite at sample {k}"));
            }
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

    /// A torque log (no drive, no current) of these samples: time `t` [s] on the uniform grid of
    /// period `dt` [s], torque `tau` [N·m], angles `theta0`, `theta1` [rad], named `source`.
    pub fn torque_log(source: &str, dt: f64, t: Vec<f64>, tau: Vec<f64>, theta0: Vec<f64>, theta1: Vec<f64>) -> Self {
        RigLog {
            source: source.into(),
            dt,
            t,
            tau,
            drive: DriveKind::Torque,
            current: None,
            theta0,
            theta1,
            arm_locked: false,
            resolution0: None,
            resolution1: None,
        }
    }

    /// The log as text in the default format (`t,tau,theta0,theta1`, SI units), through the
    /// one CSV writer [`crate::csv_out`]: times to the nanosecond, every other number in the
    /// shortest form that reads back exactly.
    pub fn to_csv_string(&self) -> String {
        let rows = (0..self.len()).map(|k| [self.t[k], self.tau[k], self.theta0[k], self.theta1[k]]);
        crate::csv_out::time_series(&["t", "tau", "theta0", "theta1"], rows)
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
        crate::report::write_file(path, self.to_csv_string())
    }
}
