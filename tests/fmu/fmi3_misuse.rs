//! The FMI 3.0 misuse catalogue of `tests/fmu/support/fmi3_misuse.rs`, one test per group,
//! through the fmi3 C ABI of the built library. Each test prints how many cases it ran
//! (`cargo test --release --test fmu misuse -- --nocapture` prints these beside the FMI 2.0
//! catalogue's).

#![allow(clippy::unwrap_used)] // a test fails loudly on purpose

use crate::support::fmi3_misuse as misuse3;

fn report(group: &str, cases: usize) {
    println!("misuse catalogue (FMI 3.0): {group}: {cases} cases");
    assert!(cases > 0);
}

#[test]
fn every_fmi3_function_in_every_state() {
    report("state table", misuse3::state_table());
}

#[test]
fn after_an_fmi3_error_the_instance_is_unchanged_and_usable() {
    report("after fmi3Error", misuse3::after_error());
}

#[test]
fn fmi3_null_and_foreign_pointers() {
    report("NULL and foreign pointers", misuse3::null_arguments());
}

#[test]
fn fmi3_bad_values_and_lengths() {
    report("bad values and lengths", misuse3::bad_values());
}

#[test]
fn fmi3_instantiate_with_wrong_arguments() {
    report("fmi3Instantiate arguments", misuse3::instantiate_arguments());
}

#[test]
fn fmi3_instantiate_and_free_cycles() {
    misuse3::instantiate_free_cycles(1000);
    report("instantiate/free cycles", 1000);
}
