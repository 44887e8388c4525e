//! The Furuta pendulum as an FMI 2.0 Co-Simulation FMU.
//!
//! Built as a `cdylib`, this crate is the FMU's binary: the 34 functions of
//! FMI 2.0's common and Co-Simulation interfaces ([`fmi2_c`]) over the model
//! of `furuta-model`. As an `rlib` it writes the FMU around that binary:
//! [`model_description`] (the XML, generated from the same variable table the
//! binary uses) and [`write_fmu`] (the .fmu archive, with parameters baked in).
//!
//! ```no_run
//! let params = furuta_model::table1();
//! furuta_fmu::write_fmu("target/release/libfuruta_fmu.so".as_ref(), &params, "Furuta.fmu".as_ref())?;
//! # Ok::<(), furuta_fmu::FmuError>(())
//! ```
//!
//! The layers: `fmi2_c` (the exports, one line each) → `boundary` (null checks,
//! slices, `catch_unwind`, `Result` → `fmi2Status`) → `instance` (the safe
//! state machine) → the model. There is no global state: every instance owns
//! everything it uses, so instances may run on different threads at once.

#![warn(clippy::unwrap_used, clippy::expect_used)]
#![cfg_attr(test, allow(clippy::unwrap_used))]

mod boundary;
mod description;
mod error;
pub mod fmi2_c;
mod guid;
mod instance;
mod package;
mod resources;
mod state;
mod variables;

pub use description::{DEFAULT_START_TIME, DEFAULT_STEP_SIZE, DEFAULT_STOP_TIME, model_description};
pub use error::{Category, FmiError, FmuError, Mode, Status};
pub use guid::guid;
pub use package::{binary_path, write_fmu};
pub use resources::PARAMETER_FILE;
pub use state::{FORMAT_VERSION, SERIALIZED_SIZE, StateError};
pub use variables::{
    Causality, DEFAULT_CPR, DEFAULT_STATE, Initial, Slot, StartValue, VARIABLES, VarType, Variability, Variable,
    quadrature_count, variables,
};

/// The FMI model identifier: the name of the binary inside the FMU (`Furuta.so`).
pub const MODEL_IDENTIFIER: &str = "Furuta";
