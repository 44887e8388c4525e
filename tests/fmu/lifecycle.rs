//! The FMI 2.0 Co-Simulation lifecycle through the C ABI: every function is
//! exported, the state machine accepts the standard's order, refuses every
//! call out of order with fmi2Error and a logged reason, and fmi2Reset works.

#![allow(clippy::unwrap_used)] // a test fails loudly on purpose

use crate::support::fmu;
use fmu::{DISCARD, ERROR, FUNCTIONS, Instance, OK, api, vr};
use std::ffi::CStr;

#[test]
fn every_fmi2_function_is_exported() {
    // SAFETY: only looks symbols up.
    let lib = unsafe { libloading::Library::new(fmu::library_path()) }.unwrap();
    for name in FUNCTIONS {
        let sym = format!("{name}\0");
        // SAFETY: only the address is taken.
        let f = unsafe { lib.get::<*const ()>(sym.as_bytes()) };
        assert!(f.is_ok(), "{name} is not exported");
    }
}

#[test]
fn version_and_platform() {
    // SAFETY: both return static strings.
    unsafe {
        assert_eq!(CStr::from_ptr((api().get_version)()).to_str().unwrap(), "2.0");
        assert_eq!(CStr::from_ptr((api().get_types_platform)()).to_str().unwrap(), "default");
    }
}

#[test]
fn the_standard_sequence_works_and_reset_returns_to_instantiated() {
    let inst = Instance::new();
    assert_eq!(inst.set_real(&["theta1", "b0"], &[3.0, 1e-4]), OK);
    assert_eq!(inst.setup(Some(1e-8), 0.0, Some(1.0)), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.real(&["theta1", "b0"]), [3.0, 1e-4]);
    assert_eq!(inst.exit_init(), OK);
    for k in 0..10 {
        assert_eq!(inst.do_step(f64::from(k) * 0.01, 0.01), OK);
    }
    let x_run = inst.state();
    assert_ne!(x_run[2], 3.0, "the pendulum moved");
    assert_eq!(inst.terminate(), OK);
    assert_eq!(inst.real(&["time"]), [0.1]);
    assert_eq!(inst.reset(), OK);
    // After reset: defaults again, and the whole sequence runs again.
    assert_eq!(inst.setup(None, 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.real(&["theta1", "b0", "time"]), [std::f64::consts::PI, 0.0, 0.0]);
    assert_eq!(inst.exit_init(), OK);
    assert_eq!(inst.do_step(0.0, 0.01), OK);
}

#[test]
fn reset_then_the_same_run_gives_the_same_numbers() {
    let inst = Instance::initialized(None, None);
    let run = |inst: &Instance| {
        inst.set_real(&["tau"], &[0.17]);
        for k in 0..100 {
            assert_eq!(inst.do_step(f64::from(k) * 1e-3, 1e-3), OK);
        }
        inst.state()
    };
    let first = run(&inst);
    assert_eq!(inst.reset(), OK);
    assert_eq!(inst.setup(None, 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    assert_eq!(run(&inst), first);
}

#[test]
fn calls_in_the_wrong_state_are_refused_with_a_reason() {
    let inst = Instance::new();
    let c = inst.c;
    let api = api();
    // SAFETY: valid instance and buffers throughout.
    type Call<'a> = Box<dyn Fn() -> i32 + 'a>;
    let cases: Vec<(&str, Call)> = vec![
        ("fmi2DoStep", Box::new(|| inst.do_step(0.0, 1e-3))),
        ("fmi2ExitInitializationMode", Box::new(|| inst.exit_init())),
        ("fmi2Terminate", Box::new(|| inst.terminate())),
        ("fmi2GetReal", Box::new(|| inst.get_real_vr(&[vr("time")]).0)),
        ("fmi2GetRealStatus", Box::new(move || unsafe { (api.get_real_status)(c, 2, &mut 0.0) })),
        ("fmi2GetBooleanStatus", Box::new(move || unsafe { (api.get_boolean_status)(c, 3, &mut 0) })),
        ("fmi2CancelStep", Box::new(move || unsafe { (api.cancel_step)(c) })),
    ];
    for (name, call) in &cases {
        inst.log.clear();
        assert_eq!(call(), ERROR, "{name} in Instantiated");
        let m = inst.log.last();
        assert_eq!(m.status, ERROR);
        assert_eq!(m.category, "logStatusError");
        assert!(m.text.starts_with(name) && m.text.contains("Instantiated"), "{}", m.text);
    }
    // Still usable after all those refusals.
    assert_eq!(inst.setup(None, 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.setup(None, 0.0, None), ERROR, "setup only in Instantiated");
    assert_eq!(inst.enter_init(), ERROR);
    assert_eq!(inst.do_step(0.0, 1e-3), ERROR, "no step during initialization");
    assert_eq!(inst.exit_init(), OK);
    assert_eq!(inst.exit_init(), ERROR);
    assert_eq!(inst.do_step(0.0, 1e-3), OK);
    assert_eq!(inst.terminate(), OK);
    assert_eq!(inst.do_step(1e-3, 1e-3), ERROR, "no step after terminate");
    assert_eq!(inst.set_real(&["tau"], &[0.1]), ERROR, "no set after terminate");
    assert_eq!(inst.real(&["time"]), [1e-3], "get after terminate is fine");
}

#[test]
fn status_inquiries_follow_the_standard() {
    let inst = Instance::initialized(None, None);
    assert_eq!(inst.do_step(0.0, 0.05), OK);
    let api = api();
    let (mut t, mut b, mut s, mut i) = (f64::NAN, -1, -1, -1);
    let mut text: *const std::ffi::c_char = std::ptr::null();
    // SAFETY: valid instance and out-pointers.
    unsafe {
        assert_eq!((api.get_real_status)(inst.c, 2, &mut t), OK);
        assert_eq!(t, 0.05, "fmi2LastSuccessfulTime");
        assert_eq!((api.get_boolean_status)(inst.c, 3, &mut b), OK);
        assert_eq!(b, 0, "fmi2Terminated");
        assert_eq!((api.get_status)(inst.c, 0, &mut s), DISCARD, "no asynchronous step, so no fmi2DoStepStatus");
        assert_eq!((api.get_integer_status)(inst.c, 0, &mut i), DISCARD);
        assert_eq!((api.get_string_status)(inst.c, 1, &mut text), DISCARD);
        assert_eq!((api.get_real_status)(inst.c, 0, &mut t), DISCARD);
        assert_eq!((api.get_real_status)(inst.c, 2, std::ptr::null_mut()), ERROR, "NULL out-pointer");
    }
    assert_eq!(inst.log.last().category, "logStatusError");
}

#[test]
fn unsupported_capabilities_say_so() {
    let inst = Instance::initialized(None, None);
    let api = api();
    let vr = [vr("theta0")];
    let mut out = [0.0];
    let order = [1];
    // SAFETY: valid instance and buffers.
    unsafe {
        // providesDirectionalDerivative is true: dθ0 = 1·Δθ0 (the model_exchange module checks the rest).
        let seed = [2.0];
        assert_eq!(
            (api.get_directional_derivative)(inst.c, vr.as_ptr(), 1, vr.as_ptr(), 1, seed.as_ptr(), out.as_mut_ptr()),
            OK
        );
        assert_eq!(out, seed);
        assert_eq!((api.set_real_input_derivatives)(inst.c, vr.as_ptr(), 1, order.as_ptr(), out.as_ptr()), ERROR);
        assert!(inst.log.last().text.contains("canInterpolateInputs"));
        assert_eq!((api.get_real_output_derivatives)(inst.c, vr.as_ptr(), 1, order.as_ptr(), out.as_mut_ptr()), ERROR);
        assert!(inst.log.last().text.contains("maxOutputDerivativeOrder"));
    }
    assert_eq!(inst.do_step(0.0, 1e-3), OK, "still usable");
}

#[test]
fn a_failed_step_is_a_discard_and_the_importer_can_go_back() {
    let inst = Instance::initialized(None, None);
    assert_eq!(inst.do_step(0.0, 0.1), OK);
    let (s, saved) = inst.get_fmu_state();
    assert_eq!(s, OK);
    let before = inst.state();
    // A torque of 1e300 N·m makes the integrator give up.
    assert_eq!(inst.set_real(&["tau"], &[1e300]), OK);
    assert_eq!(inst.do_step(0.1, 1.0), DISCARD);
    let m = inst.log.last();
    assert_eq!((m.status, m.category.as_str()), (DISCARD, "logStatusDiscard"));
    assert_eq!(inst.state(), before, "the state of the step's start is kept");
    let (mut t, mut b) = (f64::NAN, 0);
    // SAFETY: valid instance and out-pointers.
    unsafe {
        assert_eq!((api().get_real_status)(inst.c, 2, &mut t), OK);
        assert_eq!((api().get_boolean_status)(inst.c, 3, &mut b), OK);
    }
    assert_eq!((t, b), (0.1, 1));
    assert_eq!(inst.do_step(0.1, 0.1), ERROR, "stepFailed allows no further step");
    assert_eq!(inst.set_fmu_state(saved), OK, "but the saved state can be restored");
    assert_eq!(inst.do_step(0.1, 0.1), OK);
    let mut saved = saved;
    assert_eq!(inst.free_fmu_state(&mut saved), OK);
}
