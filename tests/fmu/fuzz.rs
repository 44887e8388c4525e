//! Seeded random fuzzing of the FMU through its C ABI, bounded so that it runs
//! in `cargo test`: FMI call sequences and serialized states decoded from
//! random and mutated byte strings (`tests/fmu/support/fuzz_ops.rs` has the decoder
//! and the invariants), on the torque FMU and on the FMUs of a current and of a
//! voltage drive. Starts from inputs that replay the misuse catalogue.
//!
//! `FURUTA_FUZZ_SECONDS` (default 10, per target) and `FURUTA_FUZZ_SEED` set the
//! run; a failing input is printed in hex so that it can be kept below as a
//! regression test. The coverage-guided version of the same targets is `fuzz-fmu/`.

#![allow(clippy::unwrap_used)] // a test fails loudly on purpose

use crate::support::{Rng, fuzz_ops};
use std::time::{Duration, Instant};

fn budget() -> Duration {
    let s = std::env::var("FURUTA_FUZZ_SECONDS").ok().and_then(|s| s.parse().ok()).unwrap_or(10.0);
    Duration::from_secs_f64(s)
}

fn seed() -> u64 {
    std::env::var("FURUTA_FUZZ_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(0x5eed_f00d_cafe_d00d)
}

/// A new input: random bytes, or a seed or earlier input mutated (bytes flipped, inserted, removed, spliced).
fn next_input(rng: &mut Rng, pool: &[Vec<u8>]) -> Vec<u8> {
    if rng.below(4) == 0 || pool.is_empty() {
        return (0..rng.below(300)).map(|_| rng.next() as u8).collect();
    }
    let mut b = pool[rng.below(pool.len())].clone();
    for _ in 0..1 + rng.below(8) {
        match rng.below(5) {
            0 if !b.is_empty() => {
                let i = rng.below(b.len());
                b[i] ^= 1 << rng.below(8);
            }
            1 if !b.is_empty() => {
                let i = rng.below(b.len());
                b[i] = rng.next() as u8;
            }
            2 => {
                let i = rng.below(b.len() + 1);
                b.insert(i, rng.next() as u8);
            }
            3 if !b.is_empty() => {
                b.remove(rng.below(b.len()));
            }
            _ => {
                let other = &pool[rng.below(pool.len())];
                let at = rng.below(other.len() + 1);
                b.extend_from_slice(&other[at..]);
            }
        }
    }
    b
}

/// Runs `target` on the seeds, then on new inputs until the budget is spent; returns the executions.
fn fuzz(name: &str, seeds: Vec<Vec<u8>>, mut target: impl FnMut(&[u8])) -> usize {
    let mut rng = Rng(seed() | 1);
    let mut pool = seeds.clone();
    let start = Instant::now();
    let mut executions = 0;
    let mut run = |input: &[u8]| {
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| target(input)));
        if let Err(e) = r {
            let hex: String = input.iter().map(|b| format!("{b:02x}")).collect();
            eprintln!("{name}: failing input ({} bytes): {hex}", input.len());
            std::panic::resume_unwind(e);
        }
    };
    for s in &seeds {
        run(s);
        executions += 1;
    }
    while start.elapsed() < budget() {
        let input = next_input(&mut rng, &pool);
        run(&input);
        executions += 1;
        // Keep some inputs to mutate further (no coverage here: a bounded sample).
        if executions % 16 == 0 && pool.len() < 512 {
            pool.push(input);
        }
    }
    println!("fuzz {name}: {executions} executions in {:.1} s, seed {:#x}", start.elapsed().as_secs_f64(), seed());
    executions
}

#[test]
fn fuzz_fmi_call_sequences() {
    let mut stats = fuzz_ops::Stats::default();
    let n = fuzz("FMI call sequences", fuzz_ops::seeds(), |input| stats += fuzz_ops::run_calls(input));
    let [torque, current, voltage, current_loop, inductance] = stats.instances;
    println!(
        "fuzz FMI call sequences: {} FMI calls; instances: torque {torque}, current {current}, voltage {voltage}, \
         current loop {current_loop}, inductance {inductance}; {} states of another FMU refused",
        stats.calls, stats.other_drive_refused
    );
    assert!(n > 100 && stats.calls > 1000, "the fuzzer ran: {n} executions, {stats:?}");
    assert!(stats.instances.iter().all(|&k| k > 0), "instances of every FMU: {stats:?}");
}

/// The seeds alone: instances of each FMU, and an FMU state of the current-drive FMU
/// set into a torque FMU's instance (refused).
#[test]
fn the_seeds_run_every_fmu_and_cross_the_drives() {
    let mut stats = fuzz_ops::Stats::default();
    for s in fuzz_ops::seeds() {
        stats += fuzz_ops::run_calls(&s);
    }
    assert!(stats.instances.iter().all(|&k| k > 0), "{stats:?}");
    assert!(stats.other_drive_refused > 0, "{stats:?}");
    assert!(stats.model_exchange >= 3, "the Model Exchange seeds ran: {stats:?}");
}

#[test]
fn fuzz_state_deserializer() {
    let mut read = [0usize; fuzz_ops::N_FMUS];
    let mut fed = [0usize; fuzz_ops::N_FMUS];
    let seeds = (0..=9u8).map(|k| vec![k, 0, 1]).chain(fuzz_ops::seeds()).collect();
    let n = fuzz("serialized states", seeds, |input| {
        let (kind, was_read) = fuzz_ops::run_state_of(input);
        let k = furuta_fmu::Structure::ALL.iter().position(|&d| d == kind).unwrap();
        fed[k] += 1;
        read[k] += usize::from(was_read);
    });
    let total: usize = read.iter().sum();
    println!(
        "fuzz serialized states: {total} of {n} inputs read back (torque {} of {}, current {} of {}, voltage {} of {}, \
         current loop {} of {}, inductance {} of {})",
        read[0], fed[0], read[1], fed[1], read[2], fed[2], read[3], fed[3], read[4], fed[4]
    );
    for k in 0..fuzz_ops::N_FMUS {
        assert!(read[k] > 0 && read[k] < fed[k], "both outcomes occur on every FMU: {read:?} of {fed:?} read");
    }
}

fn hex(s: &str) -> Vec<u8> {
    (0..s.len()).step_by(2).map(|i| u8::from_str_radix(&s[i..i + 2], 16).unwrap()).collect()
}

/// Found by `fuzz_state_deserializer`: a resealed state whose velocities made the
/// energy output NaN, returned by fmi2GetReal with fmi2OK. Now fmi2Error.
#[test]
fn regression_energy_nan_from_a_deserialized_state() {
    let input = hex("6fe1e2993e8e7148b57b9372cf70d259cb6cb4dc214232154d312351e25d11d6\
         99574cceac66cf92d1940d619ed21c39b861762f826c79bbac502e2bdd64b4");
    fuzz_ops::run_state(&input);
}

/// Writes the seeds into `fuzz-fmu/corpus/` for cargo fuzz (by hand:
/// `cargo test --test fmu -- --ignored fuzz::write_seed_corpus`).
#[test]
#[ignore = "writes into the source tree; run by hand"]
fn write_seed_corpus() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz-fmu/corpus");
    for target in ["fmi_calls", "state_bytes"] {
        std::fs::create_dir_all(root.join(target)).unwrap();
        for (i, s) in fuzz_ops::seeds().iter().enumerate() {
            std::fs::write(root.join(target).join(format!("seed-{i}")), s).unwrap();
        }
    }
    for k in 0..=9u8 {
        std::fs::write(root.join("state_bytes").join(format!("seed-state-{k}")), [k, 0, 1]).unwrap();
    }
}
