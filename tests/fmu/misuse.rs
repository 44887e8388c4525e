//! The misuse catalogue of `tests/fmu/support/misuse.rs`, one test per group, through
//! the real C ABI of the built library. Each test prints how many cases it ran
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
use misuse::Scale;

fn report(group: &str, cases: usize) {
    println!("misuse catalogue: {group}: {cases} cases");
    assert!(cases > 0);
}

#[test]
fn every_function_in_every_state() {
    report("state table", misuse::state_table());
}

#[test]
fn after_an_error_the_instance_is_still_usable() {
    report("after fmi2Error", misuse::after_error());
}

#[test]
fn null_and_foreign_pointers() {
    report("NULL and foreign pointers", misuse::null_arguments());
}

#[test]
fn instantiate_with_wrong_arguments() {
    report("fmi2Instantiate arguments", misuse::instantiate_arguments());
}

#[test]
fn odd_resource_locations() {
    report("resource locations", misuse::resource_locations());
}

#[test]
fn tiny_and_huge_communication_steps() {
    report("extreme steps", misuse::extreme_steps(Scale::FULL));
}

#[test]
fn steps_ending_on_the_pulse_edge() {
    report("pulse edge", misuse::pulse_edge());
}

#[test]
fn non_finite_and_out_of_range_values() {
    report("bad values", misuse::bad_values());
}

#[test]
fn eight_threads_each_with_its_own_instance() {
    report("threads", misuse::threads(Scale::FULL));
}

#[test]
fn corrupted_serialized_states() {
    report("corrupted states", misuse::corrupted_states());
}

#[test]
fn regression_grid_counter_overflow_from_a_crafted_state() {
    report("grid counter overflow", misuse::grid_counter_overflow());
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
    report("state from another process", cases);
}

/// The child process of [`serialized_state_from_another_process`]; does nothing on its own.
#[test]
#[ignore = "run by serialized_state_from_another_process in a child process"]
fn child_serializes_a_state() {
    if let Some(file) = std::env::var_os(CHILD_ENV) {
        misuse::serialize_for_another_process(std::path::Path::new(&file));
    }
}
