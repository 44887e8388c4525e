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
//! The layers, each file using only files of the layers below it (no file circle): the FMI
//! front ends (`fmi2` and `fmi3`: the exports one line each, by function group in FMI 3.0's
//! case → the boundary that null-checks, builds slices, catches panics and maps `Result` to
//! the status, shared by both versions, with the FMU state handles in `fmi2::fmu_state` → the
//! C types) → `instance` (the safe, version-free state machine: the instance and its
//! lifecycle, logging, value access, stepping, Model Exchange, derivatives, over the core state
//! and its serialized form) → `guid` and `resources` → `error` → `variables` (the FMI types,
//! the structure with its state format's version, the defaults, the const tables, the
//! dependencies) and the leaves `mode` (the interface and the mode) and `status` → the model.
//! There is no global state: every instance owns everything it uses, so instances
//! may run on different threads at once.

#![warn(clippy::unwrap_used, clippy::expect_used)]
#![cfg_attr(test, allow(clippy::unwrap_used))]

mod error;
mod fmi2;
mod fmi3;
mod guid;
mod instance;
mod mode;
mod resources;
mod status;
mod variables;

pub use error::{FmiError, StateError};
pub use fmi2::fmi2_c;
pub use fmi3::fmi3_c;
pub use guid::{MODEL_IDENTIFIER, drive_of_guid, guid, guid_for, guid_of, structure_matches, structure_matches_for};
pub use instance::{Category, DEFAULT_TOLERANCE, EventInfo, SERIALIZED_SIZE, StepOutcome, serialized_size};
pub use mode::{Interface, Mode};
pub use resources::PARAMETER_FILE;
pub use status::Status;
pub use variables::{
    CURRENT_STATE_FORMAT_VERSION, Causality, DEFAULT_CPR, DRIVE_FORMAT_VERSION, Defaults, FORMAT_VERSION, Initial,
    Phase, Slot, StartValue, Structure, VarType, Variability, Variable, drive_offset, drive_parameter_ids,
    drive_parameter_ids_of, lookup_for, variables, variables_for,
};
