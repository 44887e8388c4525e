//! The FMI 3.0 front end (Co-Simulation and Model Exchange): the C types, the exported functions
//! and the boundary between them and the safe [`crate::instance`], the same instance layer
//! the FMI 2.0 front end calls.
//!
//! `fmi3_c` (the exports, one line each) → `boundary` (instantiation and the logger callback of
//! FMI 3.0, the argument checks FMI 3.0 adds; null checks, slices, `catch_unwind` and the
//! `Result` → status mapping are the FMI 2.0 boundary's, as the status codes are the same) →
//! the instance.

pub(crate) mod boundary;
pub mod fmi3_c;
pub mod types;
