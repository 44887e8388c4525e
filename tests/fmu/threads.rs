//! Several instances at once, each on its own thread, share nothing: each
//! gets exactly the result it would get alone.

#![allow(clippy::unwrap_used)] // a test fails loudly on purpose

use crate::support::fmu;
use fmu::{Instance, OK, REFERENCE, paper_experiment};

fn run_with(theta1: f64, b1: f64) -> [f64; 4] {
    let inst = Instance::new();
    assert_eq!(inst.set_real(&["theta1", "b1"], &[theta1, b1]), OK);
    assert_eq!(inst.setup(None, 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    inst.set_real(&["tau"], &[0.05]);
    for k in 0..1500 {
        assert_eq!(inst.do_step(f64::from(k) * 1e-3, 1e-3), OK);
    }
    inst.state()
}

#[test]
fn two_instances_on_two_threads_at_once() {
    let alone_a = run_with(3.0, 0.0);
    let alone_b = run_with(2.0, 1e-4);
    assert_ne!(alone_a, alone_b);
    let barrier = std::sync::Arc::new(std::sync::Barrier::new(2));
    let spawn = |theta1, b1| {
        let barrier = barrier.clone();
        std::thread::spawn(move || {
            barrier.wait();
            run_with(theta1, b1)
        })
    };
    let a = spawn(3.0, 0.0);
    let b = spawn(2.0, 1e-4);
    assert_eq!(a.join().unwrap(), alone_a);
    assert_eq!(b.join().unwrap(), alone_b);
}

#[test]
fn interleaved_instances_on_one_thread_do_not_interfere() {
    let a = Instance::initialized(None, None);
    let b = Instance::new();
    assert_eq!(b.set_real(&["m1"], &[0.05]), OK);
    assert_eq!(b.setup(Some(1e-6), 0.0, None), OK);
    assert_eq!(b.enter_init(), OK);
    assert_eq!(b.exit_init(), OK);
    a.set_real(&["tau"], &[0.17]);
    b.set_real(&["tau"], &[-0.3]);
    for k in 0..200 {
        assert_eq!(a.do_step(f64::from(k) * 1e-3, 1e-3), OK);
        assert_eq!(b.do_step(f64::from(k) * 1e-3, 1e-3), OK);
    }
    let (_, x_ref) = REFERENCE[0];
    let x = a.state();
    for i in 0..4 {
        assert!((x[i] - x_ref[i]).abs() < 1e-5, "{i}: {} vs {}", x[i], x_ref[i]);
    }
    assert!(b.state()[1] < 0.0, "b turns the other way");
    assert_eq!(b.real(&["m1"]), [0.05]);
    assert_eq!(a.real(&["m1"]), [0.038]);
}

#[test]
fn the_regression_on_four_threads() {
    let handles: Vec<_> =
        (0..4).map(|_| std::thread::spawn(|| paper_experiment(&Instance::initialized(None, Some(3.0))))).collect();
    let results: Vec<_> = handles.into_iter().map(|h| h.join().unwrap()).collect();
    for r in &results {
        assert_eq!(r, &results[0], "bit-identical on every thread");
    }
}
