//! The misuse catalogue of `tests/fmu/support/misuse.rs`, one test per group, through
//! the real C ABI of the built library, on the torque FMU and on the FMUs of a current
//! and of a voltage drive, each also with the motor current as a fifth state (a current
//! loop wc > 0, a motor inductance Lm > 0). Each test prints how many cases it ran, in all and on each FMU
//! (`cargo test --test fmu misuse:: -- --nocapture`).
//!
//! Already covered elsewhere and not repeated here: the standard sequence,
//! reset, status inquiries and unsupported functions (`lifecycle.rs`),
//! the GUID/type/name refusals and the baked-parameter URIs (`instantiate.rs`),
//! unknown value references, not-settable variables and bad setups
//! (`bad_input.rs`), state replay and a few corrupted byte strings
//! (`state.rs`), two and four threads (`threads.rs`). The tables here
//! are exhaustive, so a handful of their cells repeat one of those cases.

#![allow(clippy::unwrap_used)] // a test fails loudly on purpose

use crate::support::misuse;
use misuse::{Rig, Scale, per_rig};

/// Prints the cases `group` ran on each FMU, and their total; each FMU ran some.
fn report(group: &str, cases: Vec<(furuta_fmu::Structure, usize)>) {
    let each: Vec<String> = cases.iter().map(|(kind, n)| format!("{kind} {n}")).collect();
    let total: usize = cases.iter().map(|(_, n)| n).sum();
    println!("misuse catalogue: {group}: {total} cases ({})", each.join(", "));
    assert_eq!(cases.len(), 5, "the torque, current and voltage FMUs, the last two also with a current state");
    assert!(cases.iter().all(|&(_, n)| n > 0), "{cases:?}");
}

#[test]
fn every_function_in_every_state() {
    report("state table", per_rig(misuse::state_table_on));
}

#[test]
fn after_an_error_the_instance_is_still_usable() {
    report("after fmi2Error", per_rig(misuse::after_error_on));
}

#[test]
fn null_and_foreign_pointers() {
    report("NULL and foreign pointers", per_rig(misuse::null_arguments_on));
}

#[test]
fn instantiate_with_wrong_arguments() {
    report("fmi2Instantiate arguments", per_rig(misuse::instantiate_arguments_on));
}

#[test]
fn odd_resource_locations() {
    report("resource locations", per_rig(misuse::resource_locations_on));
}

#[test]
fn tiny_and_huge_communication_steps() {
    report("extreme steps", per_rig(|r: &Rig| misuse::extreme_steps_on(r, Scale::FULL)));
}

#[test]
fn steps_ending_on_the_pulse_edge() {
    report("pulse edge", per_rig(misuse::pulse_edge_on));
}

#[test]
fn non_finite_and_out_of_range_values() {
    report("bad values", per_rig(misuse::bad_values_on));
}

#[test]
fn eight_threads_each_with_its_own_instance() {
    report("threads", per_rig(|r: &Rig| misuse::threads_on(r, Scale::FULL)));
}

#[test]
fn model_exchange_time_only_moves_forward() {
    report("Model Exchange time", per_rig(misuse::backward_times_on));
}

#[test]
fn corrupted_serialized_states() {
    report("corrupted states", per_rig(misuse::corrupted_states_on));
}

#[test]
fn regression_grid_counter_overflow_from_a_crafted_state() {
    report("grid counter overflow", per_rig(misuse::grid_counter_overflow_on));
}

/// Set by [`serialized_state_from_another_process`] for the child it spawns.
const CHILD_ENV: &str = "FURUTA_MISUSE_SERIALIZE_TO";

#[test]
fn serialized_state_from_another_process() {
    let cases = misuse::from_another_process(|file| {
        std::process::Command::new(std::env::current_exe().unwrap())
            .args(["--exact", "misuse::child_serializes_a_state", "--ignored", "--test-threads=1", "--quiet"])
            .env(CHILD_ENV, file)
            .status()
            .unwrap()
    });
    println!("misuse catalogue: state from another process: {cases} cases (one per FMU)");
    assert_eq!(cases, 5);
}

/// The child process of [`serialized_state_from_another_process`]; does nothing on its own.
#[test]
#[ignore = "run by serialized_state_from_another_process in a child process"]
fn child_serializes_a_state() {
    if let Some(file) = std::env::var_os(CHILD_ENV) {
        misuse::serialize_for_another_process(std::path::Path::new(&file));
    }
}
