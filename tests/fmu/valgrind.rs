//! valgrind memcheck of the FMU driven through its C ABI: the paper's
//! experiment, the misuse catalogue (at a lighter scale: fewer cycles, no
//! million-step integrations) and the fuzz seeds, through the FMI 2.0 and the
//! FMI 3.0 functions, in a child process of this
//! test executable run under `valgrind --leak-check=full --error-exitcode=1`.
//! No invalid read or write, no use of uninitialised memory, no leak.
//!
//! Needs valgrind (`apt-get install valgrind`); fails, saying so, if it is
//! missing, unless `FURUTA_SKIP_VALGRIND=1`.

#![allow(clippy::unwrap_used)] // a test fails loudly on purpose

use crate::support::{fmi3, fmi3_fuzz, fmi3_misuse, fmu, fuzz_ops, misuse};
use std::process::Command;

/// Set for the child process that valgrind runs.
const CHILD_ENV: &str = "FURUTA_VALGRIND_DRIVER";

#[test]
fn memcheck_of_the_c_abi() {
    if std::env::var_os("FURUTA_SKIP_VALGRIND").is_some_and(|v| v == "1") {
        eprintln!("FURUTA_SKIP_VALGRIND=1: valgrind memcheck of the FMU skipped");
        return;
    }
    let version = Command::new("valgrind").arg("--version").output();
    assert!(
        version.as_ref().is_ok_and(|o| o.status.success()),
        "valgrind is not installed: install it (apt-get install valgrind) or set FURUTA_SKIP_VALGRIND=1 to skip this test"
    );
    let out = Command::new("valgrind")
        .args([
            "--tool=memcheck",
            "--leak-check=full",
            "--show-leak-kinds=definite,indirect,possible",
            "--errors-for-leak-kinds=definite,indirect",
        ])
        .args(["--error-exitcode=1", "--track-origins=yes", "--num-callers=30"])
        .arg(std::env::current_exe().unwrap())
        .args(["--exact", "valgrind::driver", "--ignored", "--test-threads=1", "--nocapture"])
        .env(CHILD_ENV, "1")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let summary: Vec<&str> = stderr
        .lines()
        .filter(|l| {
            l.contains("ERROR SUMMARY")
                || l.contains("definitely lost")
                || l.contains("indirectly lost")
                || l.contains("possibly lost")
                || l.contains("in use at exit")
        })
        .collect();
    println!("valgrind memcheck of the C ABI:\n{}", summary.join("\n"));
    println!("{}", stdout.lines().filter(|l| l.starts_with("driver:")).collect::<Vec<_>>().join("\n"));
    assert!(
        out.status.success() && stdout.contains("driver: done"),
        "valgrind found errors or the driver failed ({}):\n{stdout}\n{stderr}",
        out.status
    );
    assert!(stderr.contains("ERROR SUMMARY: 0 errors"), "{stderr}");
    // "Possibly lost" blocks are not counted as errors above, because the test harness's
    // own thread handle is one; none may come from the FMU.
    let mut in_record = false;
    for line in stderr.lines() {
        let text = line.trim_start_matches(|c: char| c == '=' || c.is_ascii_digit()).trim();
        if text.contains("in loss record") {
            in_record = true;
        } else if text.is_empty() {
            in_record = false;
        } else if in_record {
            assert!(!text.contains("furuta_fmu"), "a block lost by the FMU: {text}\n{stderr}");
        }
    }
}

/// What valgrind runs: does nothing unless started by [`memcheck_of_the_c_abi`].
#[test]
#[ignore = "run under valgrind by memcheck_of_the_c_abi"]
fn driver() {
    if std::env::var_os(CHILD_ENV).is_none() {
        return;
    }
    let inst = fmu::Instance::initialized(None, Some(3.0));
    let results = fmu::paper_experiment(&inst);
    let (_, x_ref) = fmu::REFERENCE[4];
    assert!((results[4].1[0] - x_ref[0]).abs() < 1e-6, "the paper's experiment under valgrind");
    drop(inst);
    println!("driver: paper experiment, 3000 steps");
    let scale = misuse::Scale::LIGHT;
    let mut cases = 0;
    for (group, run) in [
        ("state table", misuse::state_table as fn() -> usize),
        ("after fmi2Error", misuse::after_error),
        ("NULL and foreign pointers", misuse::null_arguments),
        ("fmi2Instantiate arguments", misuse::instantiate_arguments),
        ("resource locations", misuse::resource_locations),
        ("pulse edge", misuse::pulse_edge),
        ("bad values", misuse::bad_values),
        ("Model Exchange time", misuse::backward_times),
        ("corrupted states", misuse::corrupted_states),
        ("grid counter overflow", misuse::grid_counter_overflow),
    ] {
        let n = run();
        println!("driver: {group}: {n} cases");
        cases += n;
    }
    cases += misuse::extreme_steps(scale) + misuse::threads(scale);
    misuse::instantiate_free_cycles(scale.cycles);
    cases += 1;
    println!("driver: extreme steps, {} threads, {} instantiate/free cycles", scale.threads, scale.cycles);
    let seeds = fuzz_ops::seeds();
    for s in &seeds {
        fuzz_ops::run_calls(s);
        fuzz_ops::run_state(s);
    }
    println!("driver: {cases} misuse cases, {} fuzz seeds", 2 * seeds.len());
    fmi3_driver();
    println!("driver: done");
}

/// The FMI 3.0 part of [`driver`]: the paper's experiment in Co-Simulation, a Model Exchange
/// run with directional and adjoint derivatives and FMU states, the FMI 3.0 misuse catalogue
/// and its fuzz seeds.
fn fmi3_driver() {
    let inst = fmi3::Instance3::initialized(fmi3::Kind::CoSimulation, Some(3.0));
    let (rows, _) = fmi3::paper_experiment3(&inst);
    let (_, x_ref) = fmu::REFERENCE[4];
    assert!((rows[4].1[0] - x_ref[0]).abs() < 1e-6, "the paper's experiment through FMI 3.0 under valgrind");
    let bytes = inst.serialized();
    assert_eq!(inst.restore(&bytes), fmu::OK);
    drop(inst);
    let me = fmi3::Instance3::continuous_time();
    for k in 0..100 {
        assert_eq!(me.set_time(f64::from(k) * 1e-3), fmu::OK);
        assert_eq!(me.derivatives().0, fmu::OK);
        assert_eq!(me.completed_integrator_step().0, fmu::OK);
    }
    assert_eq!(me.directional(&["der(omega1)"], &["theta1", "tau"], &[1.0, 0.5]).0, fmu::OK);
    assert_eq!(me.adjoint(&["der(omega1)", "energy"], &["theta1", "tau"], &[1.0, 0.5]).0, fmu::OK);
    drop(me);
    println!("driver: FMI 3.0 paper experiment, 3000 steps; Model Exchange, 100 evaluations");
    let mut cases = 0;
    for (group, run) in [
        ("state table", fmi3_misuse::state_table as fn() -> usize),
        ("after fmi3Error", fmi3_misuse::after_error),
        ("NULL and foreign pointers", fmi3_misuse::null_arguments),
        ("bad values and lengths", fmi3_misuse::bad_values),
        ("fmi3Instantiate arguments", fmi3_misuse::instantiate_arguments),
    ] {
        let n = run();
        println!("driver: FMI 3.0 {group}: {n} cases");
        cases += n;
    }
    fmi3_misuse::instantiate_free_cycles(misuse::Scale::LIGHT.cycles as usize);
    let seeds = fmi3_fuzz::seeds3();
    for s in &seeds {
        fmi3_fuzz::run_calls3(s);
    }
    println!("driver: {cases} FMI 3.0 misuse cases, {} fmi3 fuzz seeds", seeds.len());
}
