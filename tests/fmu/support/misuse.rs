//! The FMU misuse catalogue: what an importer can do wrong, through the real C ABI.
//!
//! Shared by `tests/fmu/misuse.rs` (one test per group), `tests/fmu/valgrind.rs`
//! (the whole catalogue under memcheck) and `tests/fmu/misuse_memory.rs`; needs
//! the module `fmu` beside it. Every group function runs its cases on each FMU of
//! [`Rig::all`] (the torque FMU and the FMUs of a current and of a voltage drive, whose
//! input at value reference 1 is the drive's command, each without and with the motor
//! current as a fifth state: wc > 0, Lm > 0), asserts the documented status
//! of each and that the instance is still usable where the standard allows, and
//! returns the number of cases it ran; its `_on` variant runs them on one FMU.
//!
//! The states are those of the FMI 2.0 Co-Simulation state machine (FMI 2.0.4
//! §4.2.4, the table of allowed calls per state; the masks of the reference
//! `fmuTemplate.h` encode the same table). This FMU steps synchronously, so
//! stepInProgress and stepCanceled never occur: fmi2CancelStep is refused in
//! every state. An fmi2Error from a rejected call changes nothing (see
//! `fmu/src/instance/`), so "error" is the state the instance was in before;
//! fmi2Fatal is only reached through a caught panic, which no C-ABI input
//! provokes: the unit test `every_export_after_a_panic_returns_fatal` in
//! `fmu/src/boundary.rs` covers it.
//!
//! One module per group of calls misused: [`rig`] the FMUs the catalogue runs on and how heavy
//! it is, [`machine`] the states and how an instance reaches and shows them, [`table`] every
//! call in every state and after an error, [`pointers`] NULL and foreign pointers,
//! [`instantiate`] fmi2Instantiate's arguments, resource locations and instantiate/free
//! cycles, [`steps`] extreme and pulse-edge steps and threads, [`values`] bad values,
//! [`serialized`] corrupted and foreign serialized states, [`me_time`] Model Exchange's times
//! before the bounds fmi2SetTime keeps (the one group of Model Exchange calls: the state table
//! is Co-Simulation's).
#![allow(dead_code, clippy::unwrap_used)]

mod instantiate;
mod machine;
mod me_time;
mod pointers;
mod rig;
mod serialized;
mod steps;
mod table;
mod values;

// Everything the single file held, so that its paths stay; each binary uses part of it.
#[allow(unused_imports)]
pub use {
    instantiate::{
        instantiate_arguments, instantiate_arguments_on, instantiate_free_cycles, instantiate_raw, resident_bytes,
        resource_locations, resource_locations_on,
    },
    machine::{STATES, State, probe, reach, valid_bytes},
    me_time::{backward_times, backward_times_on},
    pointers::{null_arguments, null_arguments_on},
    rig::{CURRENT_LOOP_RIG, CURRENT_RIG, INDUCTANCE_RIG, INPUT, Rig, Scale, VOLTAGE_RIG, per_rig},
    serialized::{
        corrupted_states, corrupted_states_on, fnv1a_64, from_another_process, grid_counter_overflow,
        grid_counter_overflow_on, offset, reseal, serialize_for_another_process,
    },
    steps::{extreme_steps, extreme_steps_on, pulse_edge, pulse_edge_on, threads, threads_on},
    table::{Call, after_error, after_error_on, calls, state_table, state_table_on},
    values::{bad_values, bad_values_on},
};
