//! The FMI 3.0 misuse catalogue of `tests/fmu/support/fmi3_misuse.rs`, one test per group,
//! through the fmi3 C ABI of the built library, on the torque FMU and on the FMUs of a current
//! and of a voltage drive, each also with the motor current as a fifth state (a current loop
//! wc > 0, a motor inductance Lm > 0). Each test prints how many cases it ran, in all and on
//! each FMU (`cargo test --release --test fmu misuse -- --nocapture` prints these beside the
//! FMI 2.0 catalogue's).

#![allow(clippy::unwrap_used)] // a test fails loudly on purpose

use crate::support::fmi3_misuse as misuse3;
use crate::support::misuse::per_rig;

/// Prints the cases `group` ran on each FMU, and their total; each FMU ran some.
fn report(group: &str, cases: Vec<(furuta_fmu::Structure, usize)>) {
    let each: Vec<String> = cases.iter().map(|(s, n)| format!("{s} {n}")).collect();
    let total: usize = cases.iter().map(|(_, n)| n).sum();
    println!("misuse catalogue (FMI 3.0): {group}: {total} cases ({})", each.join(", "));
    assert_eq!(cases.len(), 5, "the torque, current and voltage FMUs, the last two also with a current state");
    assert!(cases.iter().all(|&(_, n)| n > 0), "{cases:?}");
}

#[test]
fn every_fmi3_function_in_every_state() {
    report("state table", per_rig(misuse3::state_table_on));
}

#[test]
fn after_an_fmi3_error_the_instance_is_unchanged_and_usable() {
    report("after fmi3Error", per_rig(misuse3::after_error_on));
}

#[test]
fn fmi3_null_and_foreign_pointers() {
    report("NULL and foreign pointers", per_rig(misuse3::null_arguments_on));
}

#[test]
fn fmi3_bad_values_and_lengths() {
    report("bad values and lengths", per_rig(misuse3::bad_values_on));
}

#[test]
fn fmi3_instantiate_with_wrong_arguments() {
    report("fmi3Instantiate arguments", per_rig(misuse3::instantiate_arguments_on));
}

#[test]
fn fmi3_instantiate_and_free_cycles() {
    misuse3::instantiate_free_cycles(1000);
    println!("misuse catalogue (FMI 3.0): instantiate/free cycles: 1000 cases (200 on each of the 5 FMUs)");
}
