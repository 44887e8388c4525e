//! Identification of the Furuta pendulum's parameters from recorded rig logs.
//!
//! Three stages, each reachable alone:
//! 1. base parameters by linear least squares on filtered derivatives ([`lsq`]),
//! 2. physically consistent least squares, a convex cone program ([`consistent`]),
//! 3. output error with multiple shooting and exact sensitivities ([`oe`]).
//!
//! Each stage ends in a [`stage::StageResult`]; [`pipeline::identify`] composes them in
//! order and returns a [`Fit`].
//!
//! The ground floor, importing no module above it: the error type, the file writers
//! ([`io`], [`csv_out`]), the files a caller has read ([`inputs`]: the caller's own value, passed
//! to its writer; no global state) and the rig logs with their readers ([`log`], [`RigLog`]).
#![forbid(unsafe_code)]
#![warn(clippy::unwrap_used, clippy::expect_used)]

pub mod consistent;
pub mod crb;
pub mod csv_out;
pub mod design;
pub mod drive_fit;
mod error;
pub mod filter;
pub mod fit;
pub mod inputs;
pub mod io;
pub mod log;
pub mod lsq;
pub mod oe;
pub mod pipeline;
pub mod profile;
pub mod quality;
pub mod quantisation;
pub mod regressor;
pub mod report;
pub mod select;
pub mod stage;
pub mod synth;
pub mod terms;
pub mod validate;

pub use error::IdentError;
pub use fit::{
    DriveReport, EncoderLines, Estimate, Fit, FitQuality, FitStatus, LinesSource, Method, NoiseEstimate, ParameterMask,
    Profiled, RigRecord, Theta1Offset, Theta1OffsetMode,
};
pub use log::RigLog;
