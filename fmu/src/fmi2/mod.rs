//! The FMI 2.0 front end (Co-Simulation and Model Exchange): the C types, the exported functions and
//! the boundary between them and the safe [`crate::instance`].
//!
//! `fmi2_c` (the exports, one line each) → `fmu_state` (the FMU state handles) → `boundary`
//! (null checks, slices, `catch_unwind`, `Result` → `fmi2Status`) → the instance.

pub(crate) mod boundary;
pub mod fmi2_c;
pub(crate) mod fmu_state;
#[cfg(test)]
mod tests;
pub mod types;
