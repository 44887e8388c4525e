//! The identifier in process: the stages on synthetic logs of a known rig, the
//! pipeline on logs that break the solvers, the log reader on malformed input.
//! The synthetic rig and logs are in `ident/tests/support/mod.rs`, shared with
//! the command line's tests.

#[path = "../support/mod.rs"]
mod support;

mod arm_locked;
mod estimator;
mod log_malformed;
mod lsq;
mod profile;
mod robust;
mod validate;
