//! Seeded random fuzzing of the FMU's FMI 3.0 functions through the C ABI, bounded so that
//! it runs in `cargo test`: call sequences on Co-Simulation and Model Exchange instances (of
//! the torque FMU and of the drive FMUs, the five-state ones among them)
//! decoded from random and mutated byte strings (`tests/fmu/support/fmi3_fuzz.rs` has the
//! decoder and the oracle). `FURUTA_FUZZ_SEED` picks the seed; `FURUTA_FMI3_FUZZ_INPUTS`
//! the number of inputs (default 3000). A failing input is printed in hex. The
//! coverage-guided version is `fuzz-fmu/fuzz_targets/fmi3_calls.rs`.

#![allow(clippy::unwrap_used)] // a test fails loudly on purpose

use crate::support::Rng;
use crate::support::fmi3_fuzz::{DRIVE_RIGS3, run_calls3_of, seeds3};

#[test]
fn fuzz_fmi3_call_sequences() {
    let seed = std::env::var("FURUTA_FUZZ_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(0x5eed_f3f3_0bad_cafe);
    let inputs: usize = std::env::var("FURUTA_FMI3_FUZZ_INPUTS").ok().and_then(|s| s.parse().ok()).unwrap_or(3000);
    let mut rng = Rng(seed | 1);
    let mut pool = seeds3();
    let (mut executions, mut calls) = (0, 0);
    let mut per_fmu = [0usize; 1 + DRIVE_RIGS3.len()];
    let start = std::time::Instant::now();
    for k in 0..inputs + pool.len() {
        let input = if k < seeds3().len() {
            pool[k].clone()
        } else if rng.below(4) == 0 {
            (0..rng.below(300)).map(|_| rng.next() as u8).collect()
        } else {
            let mut b = pool[rng.below(pool.len())].clone();
            for _ in 0..1 + rng.below(8) {
                let at = rng.below(b.len() + 1);
                match rng.below(3) {
                    0 if at < b.len() => b[at] ^= 1 << rng.below(8),
                    1 => b.insert(at, rng.next() as u8),
                    _ if at < b.len() => {
                        b.remove(at);
                    }
                    _ => b.push(rng.next() as u8),
                }
            }
            b
        };
        let r = std::panic::catch_unwind(|| run_calls3_of(&input));
        match r {
            Ok((fmu, n)) => {
                calls += n;
                per_fmu[fmu] += n;
            }
            Err(e) => {
                let hex: String = input.iter().map(|b| format!("{b:02x}")).collect();
                eprintln!("fmi3 call sequences: failing input ({} bytes): {hex}", input.len());
                std::panic::resume_unwind(e);
            }
        }
        executions += 1;
        if executions % 8 == 0 && pool.len() < 512 {
            pool.push(input);
        }
    }
    println!(
        "fuzz FMI 3.0 call sequences: {executions} inputs, {calls} fmi3 calls in {:.1} s, seed {seed:#x}; calls on \
         the torque, current, voltage, current-loop and inductance FMUs: {per_fmu:?}",
        start.elapsed().as_secs_f64()
    );
    assert!(calls > 10 * executions, "the fuzzer ran: {executions} inputs, {calls} calls");
    assert!(per_fmu.iter().all(|&n| n > 0), "calls on every FMU: {per_fmu:?}");
}
