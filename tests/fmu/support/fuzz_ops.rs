//! Fuzz drivers of the FMU: bytes → a sequence of FMI calls on the exported
//! functions, and bytes → mutations of a serialized FMU state fed to
//! fmi2DeSerializeFMUstate. Shared by `tests/fmu/fuzz.rs` (seeded random
//! inputs, bounded, part of `cargo test`) and `fuzz-fmu/` (cargo fuzz,
//! coverage-guided, by hand); needs the module `fmu` beside it.
//!
//! The instances are of the torque FMU and of the FMUs of a current and of a voltage
//! drive, each also with the motor current as a fifth state ([`DRIVE_RIGS`], packed into a
//! resources folder of the run), whose input at value reference 1 is the drive's command.
//!
//! The oracle: no call returns fmi2Fatal (this FMU only returns it for a caught
//! panic, which is a bug) or a status outside 0..=4; a call the FMI 2.0 state
//! machine forbids in the instance's state (tracked here from the statuses seen)
//! is fmi2Error; fmi2GetReal never answers fmi2OK with a NaN; after fmi2OK from
//! fmi2DoStep the time has not passed the stop time and the state is finite; a
//! non-finite value is refused (but +inf on a drive's limit, which means no limit);
//! a serialized state is only read by an FMU of the drive that wrote it. A Model Exchange
//! instance runs its own sequence through the Model Exchange state machine, with the oracle of
//! [`model_exchange`] (time that only moves forward, counts that change only at events).
//!
//! One module per part: [`fmus`] the FMUs an instance can be of, [`input`] the reader of the
//! fuzz bytes, [`known`] what the driver knows of an instance or a serialized state,
//! [`model_exchange`] the calls on a Model Exchange instance,
//! [`world`] the instances and the FMI call decoded onto one, [`mutate`] the mutations of
//! serialized bytes, [`run`] the two entry points, [`seeds`] the inputs the fuzzers start from.
//! The modules are named by `#[path]`: the targets of `fuzz-fmu/` include this file by
//! `#[path]`, and a file included so looks for its modules beside itself rather than in the
//! folder named after it; with the paths spelled out both builds find the same files.
#![allow(dead_code, clippy::unwrap_used)]

#[path = "fuzz_ops/fmus.rs"]
mod fmus;
#[path = "fuzz_ops/input.rs"]
mod input;
#[path = "fuzz_ops/known.rs"]
mod known;
#[path = "fuzz_ops/model_exchange.rs"]
mod model_exchange;
#[path = "fuzz_ops/mutate.rs"]
mod mutate;
#[path = "fuzz_ops/run.rs"]
mod run;
#[path = "fuzz_ops/seeds.rs"]
mod seeds;
#[path = "fuzz_ops/world.rs"]
mod world;

// Everything the single file held, so that its paths stay; each binary uses part of it.
#[allow(unused_imports)]
pub use {
    fmus::{DRIVE_RIGS, Fmus, N_FMUS},
    input::Input,
    mutate::mutate,
    run::{run_calls, run_state, run_state_of},
    seeds::seeds,
    world::Stats,
};
