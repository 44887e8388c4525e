//! The `furuta` command line as a process (`CARGO_BIN_EXE_furuta`): every
//! subcommand's outputs and exit codes, malformed inputs, the animation page
//! in a headless browser, the cargo examples, and the documentation's commands and links.

/// The fuzzers' seeded mutator, shared by the malformed-input tests of parameter and geometry files.
#[path = "../../fuzz/src/mutate.rs"]
mod mutate;
#[path = "../../ident/tests/support/mod.rs"]
mod support;

mod animate_browser;
mod animate_cli;
mod arm_locked_l1;
mod controller;
mod controller_drive;
mod current_drive_mistakes;
mod design;
mod docs_commands;
mod docs_links;
mod drive;
mod drive_current_loop;
mod drive_ident;
mod drive_mistakes;
mod error_names;
mod examples_run;
mod fmu_drive;
mod fmu_fmi3;
mod fmu_installed;
mod ident_malformed;
mod ident_robust;
mod identify;
mod linearize;
mod linearize_drive;
mod log_common;
mod log_counts;
mod log_delimiters;
mod log_fmpy;
mod log_gaps;
mod log_layouts;
mod log_mat;
mod log_mat_struct;
mod log_wrap;
mod low_rate;
mod ls_poor_fit;
mod oe_stall;
mod overwrite;
mod params_malformed;
mod plot_fit_logs;
mod plot_log_format;
mod plot_wrap;
mod process_noise;
mod profile;
mod profile_drive;
mod readme;
mod real_encoders;
mod rig_file;
mod rig_params;
mod simulate;
mod simulate_current;
mod synth_default_amplitude;
mod synth_drive;
mod synth_inductance;
mod terms;
mod validate;
mod verdict_params;
mod verdict_rate;
mod verdict_slips;
mod weak_torque;

/// The real drop test of `resources/real/` (its README gives provenance and format).
pub const DROP_TEST: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/resources/real/drop_test_data.csv");

/// The log-format options that read [`DROP_TEST`]: arm held, no header, sample index × 0.01 s,
/// the pendulum angle in degrees from hanging in column 2.
pub const DROP_TEST_FORMAT: [&str; 10] = [
    "--arm-locked",
    "--no-header",
    "--time-column",
    "1",
    "--time-scale",
    "0.01",
    "--theta1-column",
    "2",
    "--degrees",
    "--theta1-zero-hanging",
];

/// Runs the `furuta` binary of this build with `args`.
pub fn furuta(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_furuta")).args(args).output().unwrap()
}

/// Asserts that the command succeeded, showing what it printed when not.
pub fn ok(out: &std::process::Output) {
    assert!(out.status.success(), "{}", text(out));
}

/// Standard output, then standard error.
pub fn text(out: &std::process::Output) -> String {
    format!("{}\n{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr))
}

/// A path as a command-line argument.
pub fn p(path: &std::path::Path) -> &str {
    path.to_str().unwrap()
}
