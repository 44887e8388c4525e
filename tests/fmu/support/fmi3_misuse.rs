//! The FMI 3.0 misuse catalogue: every fmi3 function in every state of both interfaces, NULL
//! and foreign pointers, calls after an error, bad values and lengths. Each group function
//! runs its cases on each FMU of [`Rig::all`] (the torque FMU, the current- and voltage-drive
//! FMUs, and those two with the motor current as a fifth state: a current loop wc > 0, a
//! motor inductance Lm > 0) and returns the number of cases it ran; its `_on` variant runs
//! them on one FMU. `tests/fmu/fmi3_misuse.rs` runs them one test per group and
//! `tests/fmu/valgrind.rs` under valgrind.
//!
//! A refused call must return fmi3Error, log an error that names the function, and leave the
//! instance's serialized state byte for byte as it was; an allowed one must return fmi3OK and
//! lead to the state the FMI 3.0 state machine says. The state is recognised by
//! [`probe`]: which of a few calls the instance accepts, each undone through an FMU state.
//!
//! One module per group of calls misused: [`machine`] the states and an instance of a rig in
//! each, [`functions`] every function with where it is allowed and the probe that recognises a
//! state, [`table`] every call in every state and after an error, [`pointers`] NULL and
//! foreign pointers, [`values`] bad values and lengths, [`instantiate`] the instantiation
//! arguments and instantiate/free cycles.
#![allow(dead_code, clippy::unwrap_used)]

mod functions;
mod instantiate;
mod machine;
mod pointers;
mod table;
mod values;

// Everything the single file held, so that its paths stay; each binary uses part of it.
#[allow(unused_imports)]
pub use {
    functions::{Call, calls, probe},
    instantiate::{instantiate_arguments, instantiate_arguments_on, instantiate_free_cycles},
    machine::{STATES, State, instance, options, reach},
    pointers::{null_arguments, null_arguments_on},
    table::{after_error, after_error_on, state_table, state_table_on},
    values::{bad_values, bad_values_on},
};
