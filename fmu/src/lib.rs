//! The Furuta pendulum as an FMI 2.0 and FMI 3.0 Co-Simulation and Model Exchange FMU.
//!
//! Built as a `cdylib`, this crate is the FMU's binary: the 44 functions of
//! FMI 2.0's common, Co-Simulation and Model Exchange interfaces ([`fmi2_c`]) and the
//! 75 functions of FMI 3.0 ([`fmi3_c`]), from the same library, over the model of
//! `furuta-model`, with exact directional (and, in FMI 3.0, adjoint) derivatives from
//! the model run in dual numbers. As an `rlib` it gives the packer (the `furuta-fmu-pack`
//! crate, which writes modelDescription.xml and the .fmu archive of either version) the
//! variable table ([`variables()`]) and the GUID ([`guid_for`], whose structural part the
//! binary checks with [`structure_matches`]; FMI 3.0's instantiationToken is the same GUID),
//! so the XML and the binary cannot disagree.
//!
//! The layers: the FMI front ends (`fmi2` and `fmi3`: the C types, the exports one
//! line each, and the boundary that null-checks, builds slices, catches
//! panics and maps `Result` to the status, shared by both versions) → `instance` (the
//! safe, version-free state machine: core state, logging, value access, stepping) → the
//! model. There is no global state: every instance owns everything it uses, so instances
//! may run on different threads at once.

#![warn(clippy::unwrap_used, clippy::expect_used)]
#![cfg_attr(test, allow(clippy::unwrap_used))]

mod error;
mod fmi2;
mod fmi3;
mod guid;
mod instance;
mod resources;
mod state;
mod variables;

pub use error::FmiError;
pub use fmi2::fmi2_c;
pub use fmi2::types::Status;
pub use fmi3::fmi3_c;
pub use guid::{drive_of_guid, guid, guid_for, guid_of, structure_matches, structure_matches_for};
pub use instance::{Category, DEFAULT_TOLERANCE, EventInfo, Interface, Mode, StepOutcome};
pub use resources::PARAMETER_FILE;
pub use state::{
    CURRENT_STATE_FORMAT_VERSION, DRIVE_FORMAT_VERSION, FORMAT_VERSION, SERIALIZED_SIZE, StateError, serialized_size,
};
pub use variables::{
    Causality, DEFAULT_CPR, Defaults, Initial, Phase, Slot, StartValue, Structure, VarType, Variability, Variable,
    drive_parameter_ids, drive_parameter_ids_of, lookup_for, variables, variables_for,
};

/// The FMI model identifier: the name of the binary inside the FMU (`Furuta.so`).
pub const MODEL_IDENTIFIER: &str = "Furuta";
