//! NULL and foreign pointers: a NULL, foreign or misaligned component for every function that
//! takes one, NULL arrays and out-pointers for every function that takes them, and FMU states
//! that are not this library's ([`null_arguments`]).

use super::super::fmu::{ERROR, OK, api, vr};
use super::machine::{get_state, probe, reach, valid_bytes};
use super::rig::{INPUT, Rig, on_all};
use std::ffi::{c_char, c_int, c_void};

use super::machine::State::StepComplete as Sc;

/// An aligned buffer that is not an instance or FMU state of this library.
fn foreign() -> Box<[u64; 256]> {
    Box::new([0x5a5a_5a5a_5a5a_5a5a; 256])
}

/// A NULL component for every function that takes one, and NULL arrays with
/// n > 0 (or NULL out-pointers) for every function that takes them; also
/// pointers that are not this library's instances or states. fmi2Error every
/// time, and the instance stays usable.
pub fn null_arguments() -> usize {
    on_all(null_arguments_on)
}

/// [`null_arguments`] on `rig`.
pub fn null_arguments_on(rig: &Rig) -> usize {
    let mut cases = 0;
    let null = std::ptr::null_mut::<c_void>();
    let a = api();
    let vrs = [vr("theta0")];
    let mut v = [0.0];
    let mut n = [0];
    let mut p: *mut c_void = std::ptr::null_mut();
    let mut size = 0usize;
    let mut text: *const c_char = std::ptr::null();
    let bytes = valid_bytes(rig);
    let mut buf = vec![0u8; rig.size()];
    let null_component_calls = |c: *mut c_void, p: *mut c_void| -> Vec<(&str, c_int)> {
        let (mut v, mut n, mut pp, mut size, mut text, mut buf) =
            ([0.0], [0], std::ptr::null_mut(), 0usize, std::ptr::null(), vec![0u8; 300]);
        // SAFETY: every array is valid for its length; `c` is NULL or foreign, which the library refuses.
        unsafe {
            vec![
                ("fmi2SetDebugLogging", (a.set_debug_logging)(c, 1, 0, std::ptr::null())),
                ("fmi2SetupExperiment", (a.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0)),
                ("fmi2EnterInitializationMode", (a.enter_initialization_mode)(c)),
                ("fmi2ExitInitializationMode", (a.exit_initialization_mode)(c)),
                ("fmi2Terminate", (a.terminate)(c)),
                ("fmi2Reset", (a.reset)(c)),
                ("fmi2GetReal", (a.get_real)(c, vrs.as_ptr(), 1, v.as_mut_ptr())),
                ("fmi2GetInteger", (a.get_integer)(c, vrs.as_ptr(), 1, n.as_mut_ptr())),
                ("fmi2GetBoolean", (a.get_boolean)(c, vrs.as_ptr(), 1, n.as_mut_ptr())),
                ("fmi2GetString", (a.get_string)(c, vrs.as_ptr(), 1, &mut text)),
                ("fmi2SetReal", (a.set_real)(c, vrs.as_ptr(), 1, v.as_ptr())),
                ("fmi2SetInteger", (a.set_integer)(c, vrs.as_ptr(), 1, n.as_ptr())),
                ("fmi2SetBoolean", (a.set_boolean)(c, vrs.as_ptr(), 1, n.as_ptr())),
                ("fmi2SetString", (a.set_string)(c, vrs.as_ptr(), 1, &text)),
                ("fmi2GetFMUstate", (a.get_fmu_state)(c, &mut pp)),
                ("fmi2SetFMUstate", (a.set_fmu_state)(c, p)),
                ("fmi2FreeFMUstate", (a.free_fmu_state)(c, &mut pp)),
                ("fmi2SerializedFMUstateSize", (a.serialized_size)(c, p, &mut size)),
                ("fmi2SerializeFMUstate", (a.serialize)(c, p, buf.as_mut_ptr().cast(), buf.len())),
                ("fmi2DeSerializeFMUstate", (a.deserialize)(c, buf.as_ptr().cast(), buf.len(), &mut pp)),
                (
                    "fmi2GetDirectionalDerivative",
                    (a.get_directional_derivative)(c, vrs.as_ptr(), 1, vrs.as_ptr(), 1, v.as_ptr(), v.as_mut_ptr()),
                ),
                (
                    "fmi2SetRealInputDerivatives",
                    (a.set_real_input_derivatives)(c, vrs.as_ptr(), 1, n.as_ptr(), v.as_ptr()),
                ),
                (
                    "fmi2GetRealOutputDerivatives",
                    (a.get_real_output_derivatives)(c, vrs.as_ptr(), 1, n.as_ptr(), v.as_mut_ptr()),
                ),
                ("fmi2DoStep", (a.do_step)(c, 0.0, 1e-3, 0)),
                ("fmi2CancelStep", (a.cancel_step)(c)),
                ("fmi2GetStatus", (a.get_status)(c, 0, &mut n[0])),
                ("fmi2GetRealStatus", (a.get_real_status)(c, 2, &mut v[0])),
                ("fmi2GetIntegerStatus", (a.get_integer_status)(c, 0, &mut n[0])),
                ("fmi2GetBooleanStatus", (a.get_boolean_status)(c, 3, &mut n[0])),
                ("fmi2GetStringStatus", (a.get_string_status)(c, 1, &mut text)),
            ]
        }
    };
    let (inst, _) = reach(rig, Sc);
    let mut state = get_state(&inst);
    let mut not_a_component = foreign();
    let misaligned = (&raw mut not_a_component[1]).cast::<u8>().wrapping_add(1).cast::<c_void>();
    for (kind, c) in [("NULL", null), ("foreign", (&raw mut *not_a_component).cast()), ("misaligned", misaligned)] {
        for (name, s) in null_component_calls(c, state) {
            assert_eq!(s, ERROR, "{name} with a {kind} component");
            cases += 1;
        }
        // SAFETY: NULL or not an instance of this library: fmi2FreeInstance must ignore it.
        unsafe { (a.free_instance)(c) };
        cases += 1;
    }
    assert!(not_a_component.iter().all(|&w| w == 0x5a5a_5a5a_5a5a_5a5a), "a foreign component is never written to");

    let c = inst.c;
    let mut not_a_state = foreign();
    let foreign_state = (&raw mut *not_a_state).cast::<c_void>();
    let cats = [c"logEvents".as_ptr(), std::ptr::null()];
    // SAFETY: each call passes NULL (or a foreign state) exactly where the library must refuse it;
    // every other pointer is valid for its length.
    let null_array_calls: Vec<(&str, c_int)> = unsafe {
        vec![
            ("fmi2SetDebugLogging categories", (a.set_debug_logging)(c, 1, 2, std::ptr::null())),
            ("fmi2SetDebugLogging categories[1]", (a.set_debug_logging)(c, 1, 2, cats.as_ptr())),
            ("fmi2GetReal vr", (a.get_real)(c, std::ptr::null(), 1, v.as_mut_ptr())),
            ("fmi2GetReal value", (a.get_real)(c, vrs.as_ptr(), 1, std::ptr::null_mut())),
            ("fmi2GetInteger vr", (a.get_integer)(c, std::ptr::null(), 1, n.as_mut_ptr())),
            ("fmi2GetInteger value", (a.get_integer)(c, [vr("cpr0")].as_ptr(), 1, std::ptr::null_mut())),
            ("fmi2GetBoolean vr", (a.get_boolean)(c, std::ptr::null(), 1, n.as_mut_ptr())),
            ("fmi2GetBoolean value", (a.get_boolean)(c, vrs.as_ptr(), 1, std::ptr::null_mut())),
            ("fmi2GetString vr", (a.get_string)(c, std::ptr::null(), 1, &mut text)),
            ("fmi2GetString value", (a.get_string)(c, vrs.as_ptr(), 1, std::ptr::null_mut())),
            ("fmi2SetReal vr", (a.set_real)(c, std::ptr::null(), 1, v.as_ptr())),
            ("fmi2SetReal value", (a.set_real)(c, [INPUT].as_ptr(), 1, std::ptr::null())),
            ("fmi2SetInteger vr", (a.set_integer)(c, std::ptr::null(), 1, n.as_ptr())),
            ("fmi2SetInteger value", (a.set_integer)(c, [vr("cpr0")].as_ptr(), 1, std::ptr::null())),
            ("fmi2SetBoolean vr", (a.set_boolean)(c, std::ptr::null(), 1, n.as_ptr())),
            ("fmi2SetBoolean value", (a.set_boolean)(c, vrs.as_ptr(), 1, std::ptr::null())),
            ("fmi2SetString vr", (a.set_string)(c, std::ptr::null(), 1, &text)),
            ("fmi2SetString value", (a.set_string)(c, vrs.as_ptr(), 1, std::ptr::null())),
            ("fmi2GetFMUstate FMUstate", (a.get_fmu_state)(c, std::ptr::null_mut())),
            ("fmi2GetFMUstate *FMUstate foreign", {
                let mut f = foreign_state;
                (a.get_fmu_state)(c, &mut f)
            }),
            ("fmi2SetFMUstate FMUstate", (a.set_fmu_state)(c, std::ptr::null_mut())),
            ("fmi2SetFMUstate foreign", (a.set_fmu_state)(c, foreign_state)),
            ("fmi2FreeFMUstate foreign", {
                let mut f = foreign_state;
                (a.free_fmu_state)(c, &mut f)
            }),
            ("fmi2SerializedFMUstateSize FMUstate", (a.serialized_size)(c, std::ptr::null_mut(), &mut size)),
            ("fmi2SerializedFMUstateSize size", (a.serialized_size)(c, state, std::ptr::null_mut())),
            ("fmi2SerializedFMUstateSize foreign", (a.serialized_size)(c, foreign_state, &mut size)),
            (
                "fmi2SerializeFMUstate FMUstate",
                (a.serialize)(c, std::ptr::null_mut(), buf.as_mut_ptr().cast(), buf.len()),
            ),
            ("fmi2SerializeFMUstate serializedState", (a.serialize)(c, state, std::ptr::null_mut(), buf.len())),
            ("fmi2SerializeFMUstate foreign", (a.serialize)(c, foreign_state, buf.as_mut_ptr().cast(), buf.len())),
            ("fmi2DeSerializeFMUstate serializedState", (a.deserialize)(c, std::ptr::null(), bytes.len(), &mut p)),
            (
                "fmi2DeSerializeFMUstate FMUstate",
                (a.deserialize)(c, bytes.as_ptr().cast(), bytes.len(), std::ptr::null_mut()),
            ),
            (
                "fmi2GetDirectionalDerivative",
                (a.get_directional_derivative)(
                    c,
                    std::ptr::null(),
                    1,
                    std::ptr::null(),
                    1,
                    std::ptr::null(),
                    std::ptr::null_mut(),
                ),
            ),
            (
                "fmi2SetRealInputDerivatives",
                (a.set_real_input_derivatives)(c, std::ptr::null(), 1, std::ptr::null(), std::ptr::null()),
            ),
            (
                "fmi2GetRealOutputDerivatives",
                (a.get_real_output_derivatives)(c, std::ptr::null(), 1, std::ptr::null(), std::ptr::null_mut()),
            ),
            ("fmi2GetStatus value", (a.get_status)(c, 0, std::ptr::null_mut())),
            ("fmi2GetRealStatus value", (a.get_real_status)(c, 2, std::ptr::null_mut())),
            ("fmi2GetIntegerStatus value", (a.get_integer_status)(c, 0, std::ptr::null_mut())),
            ("fmi2GetBooleanStatus value", (a.get_boolean_status)(c, 3, std::ptr::null_mut())),
            ("fmi2GetStringStatus value", (a.get_string_status)(c, 1, std::ptr::null_mut())),
        ]
    };
    for (name, s) in &null_array_calls {
        assert_eq!(*s, ERROR, "{name}");
        cases += 1;
    }
    assert!(p.is_null(), "no FMU state handed out for NULL bytes");
    assert!(not_a_state.iter().all(|&w| w == 0x5a5a_5a5a_5a5a_5a5a), "a foreign FMU state is never written to");
    // NULL with n = 0 is legal everywhere.
    // SAFETY: n = 0: nothing is read or written.
    unsafe {
        assert_eq!((a.get_real)(c, std::ptr::null(), 0, std::ptr::null_mut()), OK);
        assert_eq!((a.set_real)(c, std::ptr::null(), 0, std::ptr::null()), OK);
        assert_eq!((a.get_integer)(c, std::ptr::null(), 0, std::ptr::null_mut()), OK);
        assert_eq!((a.set_integer)(c, std::ptr::null(), 0, std::ptr::null()), OK);
        assert_eq!((a.free_fmu_state)(c, std::ptr::null_mut()), OK);
    }
    cases += 5;
    probe(&inst, Sc, "after the NULL arguments");
    assert_eq!(inst.do_step(1e-3, 1e-3), OK);
    assert_eq!(inst.free_fmu_state(&mut state), OK);
    cases
}
