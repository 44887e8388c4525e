//! cargo fuzz target: `tests/fmu/support/fmi3_fuzz.rs`'s `run_calls3` on the FMU's exported
//! FMI 3.0 functions, linked into this executable so that the coverage of the FMU's code guides
//! the fuzzer.
#![no_main]

#[allow(dead_code, clippy::all)]
#[path = "../../tests/fmu/support/fmi3.rs"]
mod fmi3;
#[allow(dead_code, clippy::all)]
#[path = "../../tests/fmu/support/fmi3_fuzz.rs"]
mod fmi3_fuzz;
#[allow(dead_code, clippy::all)]
#[path = "../../tests/fmu/support/fmu.rs"]
mod fmu;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    static LINKED: std::sync::Once = std::sync::Once::new();
    LINKED.call_once(|| assert!(fmi3::use_linked_api3(), "the FMU functions linked in, not loaded"));
    fmi3_fuzz::run_calls3(data);
});
