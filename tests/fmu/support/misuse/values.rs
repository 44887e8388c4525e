//! Bad values ([`bad_values`]): every Real variable set to NaN and ±inf in every state where it
//! could be set, out-of-range and extreme parameters, inputs and states, and
//! fmi2SetupExperiment settings.

use super::super::fmu::{DISCARD, ERROR, Instance, OK, vr};
use super::machine::{get_state, probe, reach};
use super::rig::{Rig, on_all};
use furuta_fmu::VarType;
use furuta_model::DriveParameterId;
use std::ffi::c_int;

use super::machine::State::{InitializationMode as Init, Instantiated as Inst, StepComplete as Sc, StepFailed as Sf};

/// Whether `name` is a drive's limit (i_max [A], v_max [V]), which may be +inf: no limit.
fn is_limit(name: &str) -> bool {
    matches!(DriveParameterId::from_name(name), Some(DriveParameterId::IMax | DriveParameterId::VMax))
}

/// Every Real variable set to NaN and ±inf, in every state where it could be set (but
/// +inf on a drive's limit, which is legal); out-of-range and extreme parameters
/// (the drive's among them), inputs, states and settings.
pub fn bad_values() -> usize {
    on_all(bad_values_on)
}

/// [`bad_values`] on `rig`.
pub fn bad_values_on(rig: &Rig) -> usize {
    let mut cases = 0;
    let reals: Vec<_> = rig.variables().iter().filter(|v| v.ty == VarType::Real).collect();
    for state in [Inst, Init, Sc] {
        let (inst, _) = reach(rig, state);
        let mut saved = get_state(&inst);
        let before = inst.serialize(saved).1;
        assert_eq!(inst.free_fmu_state(&mut saved), OK);
        for v in &reals {
            for x in [f64::NAN, -f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                if x == f64::INFINITY && is_limit(v.name) {
                    continue;
                }
                assert_eq!(inst.set_real_vr(&[v.value_reference], &[x]), ERROR, "{} = {x} in {state:?}", v.name);
                cases += 1;
            }
        }
        let mut now = get_state(&inst);
        assert_eq!(inst.serialize(now).1, before, "nothing changed in {state:?}");
        assert_eq!(inst.free_fmu_state(&mut now), OK);
        probe(&inst, state, "after non-finite values");
    }
    // Parameters out of their range (each must be > 0, or >= 0 for the frictions; the
    // drive's as its parameter table says; the signed ones, the arm spring, the bias torque
    // and the drive's offset, only finite).
    let drive: Vec<&str> =
        rig.variables().iter().filter_map(|v| DriveParameterId::from_name(v.name)).map(|d| d.name()).collect();
    let mut positive = vec!["I0", "L0", "m1", "l1", "J1", "g", "eps", "vs0", "vs1"];
    let mut nonnegative = vec!["b0", "fc0", "b1", "fc1", "fs0", "fs1"];
    let mut signed = vec!["k0", "tau_bias"];
    for name in &drive {
        let info = DriveParameterId::from_name(name).unwrap().info();
        if info.signed {
            signed.push(name)
        } else if info.min_inclusive {
            nonnegative.push(name)
        } else {
            positive.push(name)
        }
    }
    let inst = rig.instance();
    for name in positive.iter().chain(&nonnegative) {
        let mut bad = vec![-1.0, -5e-324, f64::MIN];
        if positive.contains(name) {
            bad.extend([0.0, -0.0]);
        }
        for x in bad {
            assert_eq!(rig.set(&inst, &[name], &[x]), ERROR, "{name} = {x}");
            cases += 1;
        }
    }
    for cpr in [0, -1, c_int::MIN] {
        assert_eq!(inst.set_integer(&["cpr0"], &[cpr]), ERROR, "cpr0 = {cpr}");
        cases += 1;
    }
    probe(&inst, Inst, "after out-of-range parameters");
    cases += parameter_sets_the_model_refuses(rig);
    // Extreme but legal values: accepted; a step then succeeds with finite values or is discarded.
    let step_outcome = |inst: &Instance, context: &str| match inst.do_step(0.0, 0.01) {
        OK => {
            let v = inst.real(&["theta0", "omega0", "theta1", "omega1", "energy"]);
            assert!(v.iter().all(|x| x.is_finite()), "{context}: fmi2OK with {v:?}");
        }
        DISCARD => probe(inst, Sf, context),
        s => panic!("{context}: status {s}"),
    };
    let extremes: Vec<(&str, f64)> = positive
        .iter()
        .chain(&nonnegative)
        .flat_map(|n| [(*n, 1e300), (*n, 5e-324), (*n, f64::MAX)])
        .chain(drive.iter().filter(|n| is_limit(n)).map(|n| (*n, f64::INFINITY)))
        .chain(signed.iter().flat_map(|n| [(*n, 1e300), (*n, -1e300), (*n, -5e-324), (*n, -f64::MAX)]))
        .chain([
            (rig.kind.input_name(), 1e308),
            (rig.kind.input_name(), -f64::MAX),
            ("theta0", 1e300),
            ("omega0", -1e200),
            ("theta1", f64::MAX),
            ("omega1", 1e150),
        ])
        .collect();
    for (name, x) in extremes {
        let inst = rig.instance();
        let context = format!("{name} = {x:e}");
        // Legal by the variable's range; the model may still refuse a combination it cannot compute with.
        let s = rig.set(&inst, &[name], &[x]);
        cases += 1;
        if s == ERROR {
            probe(&inst, Inst, &context);
            continue;
        }
        assert_eq!(s, OK, "{context}");
        assert_eq!(inst.setup(None, 0.0, None), OK);
        assert_eq!(inst.enter_init(), OK);
        assert_eq!(inst.exit_init(), OK);
        // An output that cannot be represented is an error, never a wrong number.
        let (s, counts) = inst.get_integer_vr(&[vr("counts0"), vr("counts1")]);
        assert!(s == OK || s == ERROR, "{context}: {s}");
        if s == OK {
            assert!(counts.iter().all(|&n| n != i32::MIN), "{context}");
        }
        step_outcome(&inst, &context);
    }
    let inst = rig.instance();
    assert_eq!(inst.set_integer(&["cpr0", "cpr1"], &[c_int::MAX, 1]), OK);
    assert_eq!(inst.set_real(&["theta0"], &[1e3]), OK);
    assert_eq!(inst.setup(None, 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.get_integer_vr(&[vr("counts0")]).0, ERROR, "a count past i32 is refused");
    assert_eq!(inst.get_integer_vr(&[vr("counts1")]).0, OK);
    cases += 2;
    // fmi2SetupExperiment settings.
    for (tol, start, stop, expected) in [
        (Some(f64::INFINITY), 0.0, None, ERROR),
        (Some(-1e-6), 0.0, None, ERROR),
        (Some(1.0), 0.0, None, ERROR),
        (Some(5e-324), 0.0, None, OK),
        (None, f64::NAN, None, ERROR),
        (None, f64::NEG_INFINITY, None, ERROR),
        (None, 0.0, Some(f64::NAN), ERROR),
        (None, 0.0, Some(f64::INFINITY), ERROR),
        (None, 1.0, Some(1.0 - 1e-12), ERROR),
        (None, 1.0, Some(1.0), OK),
        (None, -1e300, None, OK),
        (None, 1e300, Some(f64::MAX), OK),
    ] {
        let inst = rig.instance();
        let context = format!("tolerance {tol:?}, start {start}, stop {stop:?}");
        assert_eq!(inst.setup(tol, start, stop), expected, "{context}");
        if expected == OK {
            assert_eq!(inst.enter_init(), OK);
            assert_eq!(inst.exit_init(), OK);
            let s = inst.do_step(start, 1.0);
            let t = inst.real(&["time"])[0];
            assert!([OK, DISCARD, ERROR].contains(&s), "{context}: {s}");
            assert!(stop.is_none_or(|stop| t <= stop), "{context}: time {t} past the stop time");
        } else {
            probe(&inst, Inst, &context);
        }
        cases += 1;
    }
    cases
}

/// A Stribeck torque below its joint's Coulomb torque (0 < fs < fc), a set whose every value
/// is in its own range but that the model refuses: set one at a time before initialization,
/// fmi2ExitInitializationMode refuses it naming the variable (the instance stays in
/// initialization mode, where it can be corrected); during the run the change that makes it
/// is refused and changes nothing.
fn parameter_sets_the_model_refuses(rig: &Rig) -> usize {
    let mut cases = 0;
    for (fs, fc) in [("fs0", "fc0"), ("fs1", "fc1")] {
        let inst = rig.instance();
        assert_eq!(rig.set(&inst, &[fs], &[1e-3]), OK);
        assert_eq!(rig.set(&inst, &[fc], &[2e-3]), OK, "each value is in its range");
        assert_eq!(inst.setup(None, 0.0, None), OK);
        assert_eq!(inst.enter_init(), OK);
        assert_eq!(inst.exit_init(), ERROR, "{fs} < {fc}");
        let text = inst.log.last().text;
        assert!(text.contains("fmi2ExitInitializationMode") && text.contains(fs), "{text}");
        probe(&inst, Init, &format!("after {fs} < {fc}"));
        assert_eq!(rig.set(&inst, &[fs], &[3e-3]), OK);
        assert_eq!(inst.exit_init(), OK, "corrected");
        let (s, before) = inst.get_real_vr(&[rig.vr(fs), rig.vr(fc)]);
        assert_eq!(s, OK);
        assert_eq!(rig.set(&inst, &[fc], &[4e-3]), ERROR, "{fc} above {fs} during the run");
        assert!(inst.log.last().text.contains(fs), "{}", inst.log.last().text);
        assert_eq!(inst.get_real_vr(&[rig.vr(fs), rig.vr(fc)]).1, before, "nothing changed");
        assert_eq!(rig.set(&inst, &[fc, fs], &[4e-3, 5e-3]), OK, "both in one call");
        probe(&inst, Sc, &format!("after {fs} and {fc} changed together"));
        cases += 4;
    }
    cases
}
