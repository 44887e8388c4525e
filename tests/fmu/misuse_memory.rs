//! 10 000 fmi2Instantiate/fmi2FreeInstance cycles of each FMU (torque, current
//! drive, voltage drive) leave the resident set where it was. Measured in a child
//! process of the test executable that runs this one test alone, so that no other
//! test's allocations move the figure.

#![allow(clippy::unwrap_used)] // a test fails loudly on purpose

use crate::support::misuse;

/// Set for the child process that [`ten_thousand_instantiate_free_cycles_do_not_grow_memory`] runs.
const CHILD_ENV: &str = "FURUTA_MISUSE_MEMORY_CHILD";

#[test]
fn ten_thousand_instantiate_free_cycles_do_not_grow_memory() {
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args(["--exact", "misuse_memory::measured_alone", "--ignored", "--test-threads=1", "--nocapture"])
        .env(CHILD_ENV, "1")
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    print!("{stdout}");
    assert!(out.status.success(), "{stdout}{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("test result: ok. 1 passed"), "the measurement did not run: {stdout}");
}

/// The measurement: does nothing unless started by [`ten_thousand_instantiate_free_cycles_do_not_grow_memory`].
#[test]
#[ignore = "run alone in a child process by ten_thousand_instantiate_free_cycles_do_not_grow_memory"]
fn measured_alone() {
    if std::env::var_os(CHILD_ENV).is_none() {
        return;
    }
    // The measurement itself: 8 MB written must show in the resident set.
    let before = misuse::resident_bytes();
    let control = std::hint::black_box(vec![1u8; 8 << 20]);
    let seen = misuse::resident_bytes() - before;
    assert!(seen > 4 << 20, "/proc/self/statm saw {seen} bytes of an 8 MB allocation");
    drop(control);
    let growth = misuse::instantiate_free_cycles(10_000);
    println!("misuse catalogue: 10000 instantiate/free cycles of each FMU: resident set grew by {growth} bytes");
    // One leaked instance per cycle would be several megabytes; allow for allocator noise.
    assert!(growth < 512 * 1024, "resident set grew by {growth} bytes over 10 000 cycles");
}
