//! cargo fuzz target: `tests/fmu/support/fuzz_ops.rs`'s `run_calls` on the FMU's exported
//! functions, linked into this executable so that the coverage of the FMU's code guides the fuzzer:
//! instances of the torque FMU and of the FMUs of a current and of a voltage drive (their
//! parameter files written into temporary resources folders on the first input).
#![no_main]

#[allow(dead_code, clippy::all)]
#[path = "../../tests/fmu/support/fmu.rs"]
mod fmu;
#[allow(dead_code, clippy::all)]
#[path = "../../tests/fmu/support/fuzz_ops.rs"]
mod fuzz_ops;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    static LINKED: std::sync::Once = std::sync::Once::new();
    LINKED.call_once(|| assert!(fmu::use_linked_api(), "the FMU functions linked in, not loaded"));
    fuzz_ops::run_calls(data);
});
