//! Rig logs: reading, validating and writing.
//!
//! The default format is a CSV file with a header and the columns `t` [s],
//! `tau` [N·m], `theta0` [rad] and `theta1` [rad] (θ1 = 0 upright, rest at ±π).
//! [`LogFormat`] describes other layouts: other column names or columns by
//! position, angles in degrees or raw encoder counts, time in other units or no
//! time column at all, a pendulum angle whose zero is the hanging position, and
//! arm-locked logs (a pendulum drop test).
//!
//! Every problem in a file is an [`IdentError::Log`](crate::IdentError::Log) naming the file, the
//! 1-based line and the 1-based column (field number), or an
//! [`IdentError::LogFile`](crate::IdentError::LogFile) for the log as a whole.
//!
//! The module is in layers, each file using only those above it in this list (and crate-wide
//! leaves: the error type, [`crate::csv_out`], [`crate::io`]): the layout of a file
//! ([`format`]: columns, units, time base), the log type itself ([`RigLog`]: invariants and
//! writing, `rig_log`), the checks and splitting every format shares (`samples`), then the two
//! formats: CSV text (`csv`) and MATLAB Level 5 MAT-files (`mat`: the selection syntax, the
//! container walked, the log assembled). This file only re-exports.

mod channels;
mod csv;
mod format;
mod mat;
mod rig_log;
mod samples;
#[cfg(test)]
mod tests;

pub use channels::from_arrays;
pub use csv::{parse_log, parse_logs, read_log, read_logs};
pub use format::{
    AngleUnit, Column, Delimiter, GAP_PERIODS, LogFormat, MAX_LINE_BYTES, MAX_SAMPLES, TauActs, TimeBase,
};
pub use mat::{
    MAT_CHANNELS, MAX_MAT_BYTES, MatIndex, MatSelection, MatSelector, is_mat_path, mat_variables, read_mat_log,
    read_mat_logs,
};
pub use rig_log::RigLog;
pub use samples::LogRead;
