//! Loads the FMI 3.0 functions of the built FMU library (the same `libfuruta_fmu.so` as the
//! FMI 2.0 tests, found by [`super::fmu::library_path`]) and drives an instance through them.
//!
//! FMI 3.0's logger callback is not variadic (status, category, message), so the test's
//! logger is an ordinary `extern "C"` function.
//!
//! [`api`] holds the FMI 3.0 functions (resolved from the library, or linked in), [`log`] the
//! test's logger, [`instance`] an instance with its calls and the paper's experiment.
//! The modules are named by `#[path]`: the targets of `fuzz-fmu/` include this file by
//! `#[path]`, and a file included so looks for its modules beside itself rather than in the
//! folder named after it; with the paths spelled out both builds find the same files.
#![allow(dead_code, clippy::unwrap_used)]

#[path = "fmi3/api.rs"]
mod api;
#[path = "fmi3/instance.rs"]
mod instance;
#[path = "fmi3/log.rs"]
mod log;

// Everything the single file held, so that its paths stay; each binary uses part of it.
#[allow(unused_imports)]
pub use {
    api::{Api3, FUNCTIONS, InstantiateCs, InstantiateSe, Log3Fn, api3, use_linked_api3},
    instance::{Instance3, Kind, Options3, Step3, assert_logged_error, paper_experiment3},
    log::{Log3, Message3, logger3},
};
