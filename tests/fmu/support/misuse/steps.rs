//! Communication steps at the edges: 1e-12 s and 1e6 s steps with and without a stop time
//! ([`extreme_steps`]), steps that end exactly on the pulse edge ([`pulse_edge`]), and
//! instances stepping on many threads at once ([`threads`]).

use super::super::fmu::{self, DISCARD, ERROR, Instance, OK};
use super::machine::{get_state, probe};
use super::rig::{INPUT, Rig, Scale, on_all};
use furuta_model::DriveKind;

use super::machine::State::StepFailed as Sf;

/// Communication steps of 1e-12 s and 1e6 s, with and without a stop time.
pub fn extreme_steps(scale: Scale) -> usize {
    on_all(|rig| extreme_steps_on(rig, scale))
}

/// [`extreme_steps`] on `rig`.
pub fn extreme_steps_on(rig: &Rig, scale: Scale) -> usize {
    let mut cases = 0;
    let finite = |inst: &Instance, context: &str| {
        let v = inst.real(&["time", "theta0", "omega0", "theta1", "omega1", "energy"]);
        assert!(v.iter().all(|x| x.is_finite()), "{context}: {v:?}");
        v
    };
    // 1e-12 s steps, no stop time: the time is origin + n·h, no drift.
    let inst = rig.initialized(None, None);
    assert_eq!(inst.set_real_vr(&[INPUT], &[rig.amplitude()]), OK);
    for k in 0..1000 {
        assert_eq!(inst.do_step(f64::from(k) * 1e-12, 1e-12), OK, "step {k}");
    }
    assert_eq!(finite(&inst, "1e-12")[0], 1000.0 * 1e-12);
    cases += 1;
    // 1e-12 s steps up to a stop time of 5e-12 s: the fifth lands on it, the sixth is refused.
    let inst = rig.initialized(None, Some(5e-12));
    for k in 0..5 {
        assert_eq!(inst.do_step(f64::from(k) * 1e-12, 1e-12), OK);
    }
    assert_eq!(inst.do_step(5e-12, 1e-12), ERROR);
    assert_eq!(inst.real(&["time"]), [5e-12]);
    cases += 2;
    // A subnormal step.
    let inst = rig.initialized(None, None);
    assert_eq!(inst.do_step(0.0, f64::from_bits(1)), OK);
    assert!(finite(&inst, "subnormal")[0] <= 1e-300);
    cases += 1;
    // 1e6 s in one step, hanging at rest or moving, with and without a stop time on it:
    // the pendulum's period (0.8 s) bounds the integrator's stable step, so one call
    // would need more than its budget of 1e6 steps: fmi2Discard, the step's start kept,
    // stepFailed (from where fmi2SetFMUstate or fmi2Reset go on). Never a hang, never NaN.
    let moving = [false, true];
    for (stop, moving) in [(None, moving[0]), (Some(1e6), moving[0]), (None, moving[1])] {
        if !scale.long_steps && (moving || stop.is_none() || rig.kind != DriveKind::Torque) {
            continue;
        }
        let context = format!("1e6 s, stop {stop:?}, moving {moving}");
        let inst = rig.initialized(None, stop);
        assert_eq!(inst.set_real_vr(&[INPUT], &[if moving { rig.amplitude() } else { 0.0 }]), OK);
        let before = inst.state();
        let (saved_status, mut saved) = inst.get_fmu_state();
        assert_eq!(saved_status, OK);
        match inst.do_step(0.0, 1e6) {
            DISCARD => {
                assert_eq!(inst.state(), before, "{context}");
                probe(&inst, Sf, &context);
                assert_eq!(inst.set_fmu_state(saved), OK);
                assert_eq!(inst.do_step(0.0, 1e-3), OK, "{context}: going on from the saved state");
            }
            s => {
                assert_eq!(s, OK, "{context}");
                assert_eq!(finite(&inst, &context)[0], 1e6);
            }
        }
        assert_eq!(inst.free_fmu_state(&mut saved), OK);
        cases += 1;
    }
    // 1e6 s with a stop time before it: refused, nothing changed.
    let inst = rig.initialized(None, Some(3.0));
    assert_eq!(inst.do_step(0.0, 1e6), ERROR);
    assert_eq!(inst.real(&["time"]), [0.0]);
    cases += 1;
    // 1e-12 s steps at t = 1e6 s, below the resolution of the time there: the time
    // stays representable (t + h rounds to t), nothing is refused, nothing drifts.
    let inst = rig.instance();
    assert_eq!(inst.setup(None, 1e6, Some(1e6 + 1.0)), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    for k in 0..10 {
        assert_eq!(inst.do_step(1e6 + f64::from(k) * 1e-12, 1e-12), OK);
    }
    assert_eq!(finite(&inst, "1e-12 at 1e6")[0], 1e6);
    assert_eq!(inst.do_step(1e6, 0.5), OK);
    assert_eq!(inst.real(&["time"]), [1e6 + 0.5]);
    cases += 2;
    cases
}

/// Communication steps that end exactly on the pulse edge (τ = 0.17 N·m on [0, 0.2 s),
/// for a drive [`Rig::amplitude`] on its input): the state at 1 s matches the reference
/// (for a drive the model's own solution) whatever the step sizes up to the edge.
pub fn pulse_edge() -> usize {
    on_all(pulse_edge_on)
}

/// [`pulse_edge`] on `rig`.
pub fn pulse_edge_on(rig: &Rig) -> usize {
    let mut cases = 0;
    let x_ref = match rig.kind {
        DriveKind::Torque => fmu::REFERENCE[2].1,
        _ => rig.simulated(rig.amplitude(), 1.0),
    };
    let check = |inst: &Instance, context: &str| {
        let t = inst.real(&["time"])[0];
        let mut k = 0;
        while t + f64::from(k) * 1e-3 < 1.0 - 1e-9 {
            assert_eq!(inst.do_step(t + f64::from(k) * 1e-3, 1e-3), OK, "{context}");
            k += 1;
        }
        let [time] = inst.real(&["time"])[..] else { unreachable!() };
        assert!((time - 1.0).abs() < 1e-9, "{context}: {time}");
        let x = inst.state();
        for i in 0..4 {
            assert!((x[i] - x_ref[i]).abs() < 2e-5, "{} FMU, {context}: x[{i}] = {} vs {}", rig.kind, x[i], x_ref[i]);
        }
    };
    for (what, steps) in [
        ("one step of 0.2 s", vec![0.2]),
        ("two of 0.1 s", vec![0.1, 0.1]),
        ("four of 0.05 s", vec![0.05; 4]),
        ("three of 0.2/3 s", vec![0.2 / 3.0; 3]),
        ("0.15 s then 0.05 s", vec![0.15, 0.05]),
        ("1e-12 s then the rest", vec![1e-12, 0.2 - 1e-12]),
    ] {
        let inst = rig.initialized(Some(1e-10), None);
        assert_eq!(inst.set_real_vr(&[INPUT], &[rig.amplitude()]), OK);
        let mut t = 0.0;
        for h in steps {
            assert_eq!(inst.do_step(t, h), OK, "{what}");
            t = inst.real(&["time"])[0];
        }
        assert!((t - 0.2).abs() <= 1e-15, "{what}: ends at {t:e}");
        assert_eq!(inst.set_real_vr(&[INPUT], &[0.0]), OK);
        check(&inst, what);
        cases += 1;
    }
    // A stop time on the edge: the last step lands on it exactly (not 0.2 + an ulp) and the next is refused.
    let inst = rig.initialized(Some(1e-10), Some(0.2));
    assert_eq!(inst.set_real_vr(&[INPUT], &[rig.amplitude()]), OK);
    for k in 0..3 {
        assert_eq!(inst.do_step(f64::from(k) * (0.2 / 3.0), 0.2 / 3.0), OK);
    }
    assert_eq!(inst.real(&["time"]), [0.2]);
    assert_eq!(inst.do_step(0.2, 1e-3), ERROR);
    cases += 2;
    cases
}

/// `threads` instances, each on its own thread, at once: every result equals the
/// one-thread run bit for bit (each thread has its own parameters, and saves,
/// serializes, deserializes and restores its state on the way).
pub fn threads(scale: Scale) -> usize {
    on_all(|rig| threads_on(rig, scale))
}

/// [`threads`] on `rig`.
pub fn threads_on(rig: &Rig, scale: Scale) -> usize {
    let run = |i: usize| -> (Vec<u8>, [f64; 4]) {
        let inst = rig.instance();
        let theta1 = 3.0 - 0.05 * i as f64;
        let u = 0.1 * rig.amplitude() * i as f64;
        assert_eq!(rig.set(&inst, &["theta1", "b1", rig.kind.input_name()], &[theta1, 1e-5 * i as f64, u]), OK);
        assert_eq!(inst.setup(None, 0.0, None), OK);
        assert_eq!(inst.enter_init(), OK);
        assert_eq!(inst.exit_init(), OK);
        let half = scale.thread_steps / 2;
        for k in 0..half {
            assert_eq!(inst.do_step(f64::from(k) * 1e-3, 1e-3), OK);
        }
        let mut saved = get_state(&inst);
        let (s, bytes) = inst.serialize(saved);
        assert_eq!(s, OK);
        for k in half..scale.thread_steps {
            assert_eq!(inst.do_step(f64::from(k) * 1e-3, 1e-3), OK);
        }
        let end = inst.state();
        let (s, mut back) = inst.deserialize(&bytes);
        assert_eq!(s, OK);
        assert_eq!(inst.set_fmu_state(back), OK);
        for k in half..scale.thread_steps {
            assert_eq!(inst.do_step(f64::from(k) * 1e-3, 1e-3), OK);
        }
        assert_eq!(inst.state(), end, "thread {i}: the replay from the deserialized state");
        assert_eq!(inst.free_fmu_state(&mut back), OK);
        assert_eq!(inst.free_fmu_state(&mut saved), OK);
        (bytes, end)
    };
    let alone: Vec<_> = (0..scale.threads).map(run).collect();
    let barrier = std::sync::Arc::new(std::sync::Barrier::new(scale.threads));
    let together: Vec<_> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..scale.threads)
            .map(|i| {
                let barrier = barrier.clone();
                s.spawn(move || {
                    barrier.wait();
                    run(i)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (i, (a, t)) in alone.iter().zip(&together).enumerate() {
        assert_eq!(a, t, "thread {i}");
    }
    assert_ne!(alone[0].1, alone[1].1, "the threads ran different experiments");
    scale.threads
}
