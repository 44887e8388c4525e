//! Helpers shared by the FMU's C ABI tests: [`fmu`] loads the library and wraps
//! an instance, [`misuse`] is the misuse catalogue, [`fuzz_ops`] decodes byte
//! strings into FMI call sequences and serialized states.

#![allow(dead_code)] // each test binary uses part of the helpers

pub mod fmi3;
pub mod fmi3_fuzz;
pub mod fmi3_misuse;
pub mod fmu;
pub mod fuzz_ops;
pub mod misuse;

/// xorshift64* (Vigna, 2016), seeded: small, fast, and the same sequence on every machine.
pub struct Rng(pub u64);

impl Rng {
    /// The next 64 random bits.
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    /// A number in 0..n (0 for n = 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}
