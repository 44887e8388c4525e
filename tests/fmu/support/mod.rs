//! Helpers shared by the FMU's C ABI tests: [`fmu`] loads the library and wraps
//! an instance, [`misuse`] is the misuse catalogue, [`fuzz_ops`] decodes byte
//! strings into FMI call sequences and serialized states.

#![allow(dead_code)] // each test binary uses part of the helpers

pub mod fmu;
pub mod fuzz_ops;
pub mod misuse;
