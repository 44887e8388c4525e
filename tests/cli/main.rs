//! The `furuta` command line as a process (`CARGO_BIN_EXE_furuta`): every
//! subcommand's outputs and exit codes, malformed inputs, the animation page
//! in a headless browser, the cargo examples and the README's claims.

#[path = "../../ident/tests/support/mod.rs"]
mod support;

mod animate_browser;
mod animate_cli;
mod arm_locked_l1;
mod examples_run;
mod ident_malformed;
mod ident_robust;
mod identify;
mod linearize;
mod ls_poor_fit;
mod params_malformed;
mod process_noise;
mod profile;
mod readme;
mod simulate;
mod validate;
