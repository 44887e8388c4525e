//! The FMU through its C ABI: the shared library `libfuruta_fmu.so` loaded with
//! `libloading` and driven as an FMI 2.0 Co-Simulation importer would
//! (FMI 2.0 standard, ch. 4). One module per concern; the helpers that load the
//! library and drive an instance are in [`support`].
//!
//! Two checks need a process of their own and are separate test binaries:
//! `tests/fmu_no_alloc.rs` (installs a counting global allocator) and
//! `tests/fmu_misuse_memory.rs` (measures this process's resident set).

mod support;

mod bad_input;
mod fuzz;
mod instantiate;
mod lifecycle;
mod logger;
mod misuse;
mod package;
mod regression;
mod state;
mod threads;
mod valgrind;
