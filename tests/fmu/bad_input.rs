//! Every bad input an importer can send gets fmi2Error with a logged reason,
//! changes nothing, and leaves the instance usable.

#![allow(clippy::unwrap_used)] // a test fails loudly on purpose

use crate::support::fmu;
use fmu::{ERROR, Instance, OK, api, vr};
use std::ffi::c_int;

fn assert_refused(inst: &Instance, status: c_int, what: &str, reason: &str) {
    assert_eq!(status, ERROR, "{what}");
    let m = inst.log.last();
    assert_eq!(m.status, ERROR, "{what}");
    assert!(m.text.contains(reason), "{what}: {:?} should mention {reason:?}", m.text);
}

#[test]
fn unknown_value_references() {
    let inst = Instance::initialized(None, None);
    assert_refused(&inst, inst.get_real_vr(&[9999]).0, "get 9999", "unknown value reference 9999");
    assert_refused(&inst, inst.set_real_vr(&[9999], &[1.0]), "set 9999", "9999");
    // A Real value reference asked for as Integer, and the reverse.
    assert_refused(&inst, inst.get_integer_vr(&[vr("theta0")]).0, "theta0 as Integer", "Integer");
    assert_refused(&inst, inst.get_real_vr(&[vr("counts0")]).0, "counts0 as Real", "Real");
    let mut b = [0];
    let vrs = [0u32];
    // SAFETY: valid instance and buffers.
    unsafe {
        assert_refused(&inst, (api().get_boolean)(inst.c, vrs.as_ptr(), 1, b.as_mut_ptr()), "Boolean", "Boolean");
        assert_refused(&inst, (api().set_boolean)(inst.c, vrs.as_ptr(), 1, b.as_ptr()), "Boolean", "Boolean");
        let mut s = [std::ptr::null()];
        assert_refused(&inst, (api().get_string)(inst.c, vrs.as_ptr(), 1, s.as_mut_ptr()), "String", "String");
        assert_refused(&inst, (api().set_string)(inst.c, vrs.as_ptr(), 1, s.as_ptr()), "String", "String");
        assert_eq!((api().get_boolean)(inst.c, std::ptr::null(), 0, std::ptr::null_mut()), OK, "nothing asked");
    }
    assert_eq!(inst.do_step(0.0, 1e-3), OK);
}

#[test]
fn nan_and_infinite_values() {
    let inst = Instance::new();
    for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for name in ["tau", "theta1", "omega0", "b0", "I0"] {
            assert_refused(&inst, inst.set_real(&[name], &[v]), name, name);
        }
    }
    assert_eq!(inst.setup(None, 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.real(&["tau", "theta1", "b0"]), [0.0, std::f64::consts::PI, 0.0], "nothing changed");
    assert_eq!(inst.exit_init(), OK);
    assert_refused(&inst, inst.set_real(&["tau"], &[f64::NAN]), "tau during run", "not finite");
    assert_eq!(inst.do_step(0.0, 1e-3), OK);
}

#[test]
fn parameters_out_of_range_and_the_batch_is_all_or_nothing() {
    let inst = Instance::new();
    for (name, v) in [
        ("I0", 0.0),
        ("L0", -0.1),
        ("m1", 0.0),
        ("l1", -1.0),
        ("J1", -1e-4),
        ("g", 0.0),
        ("b0", -1e-6),
        ("fc1", -1.0),
        ("eps", 0.0),
    ] {
        assert_refused(&inst, inst.set_real(&[name], &[v]), name, name);
    }
    assert_refused(&inst, inst.set_real(&["b1", "m1"], &[1e-3, -1.0]), "batch", "m1");
    assert_refused(&inst, inst.set_integer(&["cpr0"], &[0]), "cpr0 = 0", "cpr0");
    assert_refused(&inst, inst.set_integer(&["cpr1"], &[-1024]), "cpr1 < 0", "cpr1");
    assert_eq!(inst.setup(None, 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.real(&["b1", "m1"]), [0.0, 0.038], "the valid half of the batch was not applied");
    assert_eq!(inst.integer(&["cpr0", "cpr1"]), [500, 1024]);
}

#[test]
fn variables_not_settable_in_the_mode() {
    let inst = Instance::initialized(None, None);
    for name in ["theta0", "omega1", "I0", "eps", "energy", "time"] {
        assert_refused(&inst, inst.set_real(&[name], &[0.1]), name, "cannot be set");
    }
    assert_refused(&inst, inst.set_integer(&["cpr0"], &[100]), "cpr0 after init", "cannot be set");
    assert_refused(&inst, inst.set_integer(&["counts0"], &[1]), "counts0", "cannot be set");
    // Tunable parameters and the input are settable at communication points.
    assert_eq!(inst.set_real(&["b0", "fc0", "b1", "fc1", "tau"], &[1e-4, 1e-3, 1e-5, 1e-4, 0.1]), OK);
}

#[test]
fn bad_communication_steps() {
    let inst = Instance::initialized(None, Some(1.0));
    for h in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        assert_refused(&inst, inst.do_step(0.0, h), &format!("h = {h}"), "communicationStepSize");
    }
    assert_refused(&inst, inst.do_step(0.5, 1e-3), "wrong point", "currentCommunicationPoint");
    assert_refused(&inst, inst.do_step(f64::NAN, 1e-3), "NaN point", "currentCommunicationPoint");
    assert_refused(&inst, inst.do_step(0.0, 1.5), "past stop", "past the stop time");
    assert_eq!(inst.real(&["time"]), [0.0], "nothing moved");
    assert_eq!(inst.do_step(0.0, 0.5), OK);
    // A point off by rounding only is the instance's time.
    assert_eq!(inst.do_step(0.5 + 1e-15, 0.5), OK, "{:?}", inst.log.messages().last());
    assert_eq!(inst.real(&["time"]), [1.0]);
    assert_refused(&inst, inst.do_step(1.0, 1e-3), "at the stop time", "past the stop time");
}

#[test]
fn bad_experiment_setup() {
    let inst = Instance::new();
    assert_refused(&inst, inst.setup(Some(0.0), 0.0, None), "tolerance 0", "tolerance");
    assert_refused(&inst, inst.setup(Some(f64::NAN), 0.0, None), "tolerance NaN", "tolerance");
    assert_refused(&inst, inst.setup(None, f64::INFINITY, None), "start inf", "startTime");
    assert_refused(&inst, inst.setup(None, 1.0, Some(0.5)), "stop before start", "stopTime");
    assert_eq!(inst.setup(None, 1.0, Some(2.0)), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    assert_refused(&inst, inst.do_step(0.0, 0.1), "start time honoured", "currentCommunicationPoint");
    assert_eq!(inst.do_step(1.0, 0.1), OK);
}

#[test]
fn null_pointers() {
    let inst = Instance::initialized(None, None);
    let api = api();
    // SAFETY: NULL where a pointer is required, with n > 0: the FMU must refuse, not crash.
    unsafe {
        let mut v = [0.0];
        let vrs = [vr("theta0")];
        assert_refused(&inst, (api.get_real)(inst.c, std::ptr::null(), 1, v.as_mut_ptr()), "vr NULL", "NULL");
        assert_refused(&inst, (api.get_real)(inst.c, vrs.as_ptr(), 1, std::ptr::null_mut()), "value NULL", "NULL");
        assert_refused(&inst, (api.set_real)(inst.c, vrs.as_ptr(), 1, std::ptr::null()), "value NULL", "NULL");
        assert_refused(&inst, (api.get_fmu_state)(inst.c, std::ptr::null_mut()), "state NULL", "NULL");
        assert_refused(&inst, (api.set_fmu_state)(inst.c, std::ptr::null_mut()), "state NULL", "NULL");
        let mut size = 0;
        assert_refused(&inst, (api.serialized_size)(inst.c, std::ptr::null_mut(), &mut size), "state NULL", "NULL");
        assert_eq!((api.free_fmu_state)(inst.c, std::ptr::null_mut()), OK, "freeing NULL is fine");
        let mut null_state = std::ptr::null_mut();
        assert_eq!((api.free_fmu_state)(inst.c, &mut null_state), OK);
        // NULL instances: refused without a logger to tell.
        assert_eq!((api.do_step)(std::ptr::null_mut(), 0.0, 1e-3, 0), ERROR);
        assert_eq!((api.get_real)(std::ptr::null_mut(), vrs.as_ptr(), 1, v.as_mut_ptr()), ERROR);
        assert_eq!((api.reset)(std::ptr::null_mut()), ERROR);
        (api.free_instance)(std::ptr::null_mut());
        let cats = [std::ptr::null()];
        assert_refused(&inst, (api.set_debug_logging)(inst.c, 1, 1, cats.as_ptr()), "category NULL", "NULL");
    }
    assert_eq!(inst.do_step(0.0, 1e-3), OK);
}

#[test]
fn unknown_log_category() {
    let inst = Instance::new();
    let cats = [c"logNoSuchThing".as_ptr()];
    // SAFETY: valid instance and strings.
    let s = unsafe { (api().set_debug_logging)(inst.c, 1, 1, cats.as_ptr()) };
    assert_refused(&inst, s, "category", "logNoSuchThing");
    let cats = [c"logEvents".as_ptr(), c"logStatusError".as_ptr()];
    // SAFETY: as above.
    assert_eq!(unsafe { (api().set_debug_logging)(inst.c, 1, 2, cats.as_ptr()) }, OK);
}
