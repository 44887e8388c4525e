//! Fuzzing of the rig-log and parameter-file readers.
//!
//! `fuzz_targets/` holds the coverage-guided `cargo fuzz` targets (nightly):
//! `cargo +nightly fuzz run log_reader -- -max_total_time=60`. [`mutate`] is
//! the coverage-free mutator that the bounded runs of `cargo test` use on the
//! stable toolchain (`ident/tests/identifier/log_malformed.rs`, `tests/cli/params_malformed.rs`).
#![warn(missing_docs)]

pub mod mutate;
