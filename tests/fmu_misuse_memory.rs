//! 10 000 fmi2Instantiate/fmi2FreeInstance cycles leave the resident set where
//! it was. Alone in its test executable, so that no other test's allocations
//! move the figure.

#![allow(clippy::unwrap_used)] // a test fails loudly on purpose

#[path = "fmu/support/mod.rs"]
mod support;

use support::misuse;

#[test]
fn ten_thousand_instantiate_free_cycles_do_not_grow_memory() {
    // The measurement itself: 8 MB written must show in the resident set.
    let before = misuse::resident_bytes();
    let control = std::hint::black_box(vec![1u8; 8 << 20]);
    let seen = misuse::resident_bytes() - before;
    assert!(seen > 4 << 20, "/proc/self/statm saw {seen} bytes of an 8 MB allocation");
    drop(control);
    let growth = misuse::instantiate_free_cycles(10_000);
    println!("misuse catalogue: 10000 instantiate/free cycles: resident set grew by {growth} bytes");
    // One leaked instance per cycle would be several megabytes; allow for allocator noise.
    assert!(growth < 512 * 1024, "resident set grew by {growth} bytes over 10 000 cycles");
}
