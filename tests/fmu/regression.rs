//! The paper's open-loop experiment through the FMU's C ABI matches the
//! independent reference solution of SEED.md: 1 ms communication steps at the
//! default tolerance, angles within 1e-6 rad, velocities within 1e-5 rad/s.

#![allow(clippy::unwrap_used)] // a test fails loudly on purpose

use crate::support::fmu;
use fmu::{Instance, REFERENCE, paper_experiment, paper_experiment_with_step};

fn check(results: &[(f64, [f64; 4])]) {
    assert_eq!(results.len(), REFERENCE.len());
    for ((t, x), (t_ref, x_ref)) in results.iter().zip(REFERENCE) {
        assert!((t - t_ref).abs() < 1e-12);
        for i in 0..4 {
            let tol = if i % 2 == 0 { 1e-6 } else { 1e-5 };
            let err = (x[i] - x_ref[i]).abs();
            assert!(err < tol, "t = {t} s, component {i}: {} vs {} (error {err:e})", x[i], x_ref[i]);
        }
    }
}

#[test]
fn papers_experiment_at_the_default_tolerance() {
    // Tolerance not defined in fmi2SetupExperiment: the FMU's default (1e-8) applies.
    let inst = Instance::initialized(None, Some(3.0));
    let results = paper_experiment(&inst);
    check(&results);
    let mut time = [0.0];
    time.copy_from_slice(&inst.real(&["time"]));
    assert_eq!(time[0], 3.0, "3000 steps of 1 ms land exactly on 3 s");
}

#[test]
fn papers_experiment_with_the_default_experiments_tolerance_given() {
    let inst = Instance::initialized(Some(1e-8), Some(3.0));
    check(&paper_experiment(&inst));
}

#[test]
fn the_tolerance_reaches_the_integrator() {
    // With 1 ms steps any tolerance is met by one step per interval, so use 0.1 s
    // communication steps: the integrator then chooses its own steps inside them.
    let tight = Instance::initialized(Some(1e-10), Some(3.0));
    check(&paper_experiment_with_step(&tight, 10));
    let loose = Instance::initialized(Some(1e-3), Some(3.0));
    let (_, x) = paper_experiment_with_step(&loose, 10)[4];
    let (_, x_ref) = REFERENCE[4];
    assert!((x[0] - x_ref[0]).abs() > 1e-4, "θ0 error {:e} at tolerance 1e-3", (x[0] - x_ref[0]).abs());
}

#[test]
fn energy_output_is_conserved_after_the_pulse() {
    let inst = Instance::initialized(None, None);
    let h = 1e-3;
    inst.set_real(&["tau"], &[0.17]);
    let e_rest = inst.real(&["energy"])[0];
    let mut e_after = None;
    for k in 0..1000u32 {
        if k == 200 {
            inst.set_real(&["tau"], &[0.0]);
            e_after = Some(inst.real(&["energy"])[0]);
        }
        assert_eq!(inst.do_step(f64::from(k) * h, h), fmu::OK);
    }
    let e_after = e_after.unwrap();
    assert!(e_after > e_rest + 1e-3, "the pulse does work: {e_rest} -> {e_after}");
    let e_end = inst.real(&["energy"])[0];
    assert!((e_end - e_after).abs() < 1e-7, "{e_after} vs {e_end}");
}
