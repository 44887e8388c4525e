//! The FMU through its C ABI: the shared library `libfuruta_fmu.so` loaded with
//! `libloading` and driven as an FMI 2.0 Co-Simulation or Model Exchange importer would
//! (FMI 2.0 standard, ch. 4). One module per concern; the helpers that load the
//! library and drive an instance are in [`support`].
//!
//! `tests/fmu_no_alloc.rs` is a test binary of its own: it installs a counting
//! global allocator. `misuse_memory` measures the resident set in a child
//! process that runs that one test alone.

mod support;

mod bad_input;
mod drive;
mod drive_current_state;
mod fmi3;
mod fmi3_fuzz;
mod fmi3_misuse;
mod fuzz;
mod instantiate;
mod lifecycle;
mod logger;
mod misuse;
mod misuse_memory;
mod model_exchange;
mod package;
mod regression;
mod state;
mod terms;
mod threads;
mod valgrind;
