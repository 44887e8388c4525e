//! NULL and foreign pointers ([`null_arguments`]): every function given a NULL or a foreign
//! instance, NULL arrays and out-pointers on live instances of both interfaces, and FMU state
//! handles that are not this library's.

use super::super::fmi3::{Instance3, Kind, api3};
use super::super::fmu::{ERROR, vr};
use super::super::misuse::Rig;
use super::functions::{calls, probe};
use super::machine::State::*;
use super::machine::{on_all, reach};
use std::ffi::{c_char, c_int, c_void};

/// An aligned buffer that is not an instance or FMU state of this library.
fn foreign() -> Box<[u64; 256]> {
    Box::new([0x5a5a_5a5a_5a5a_5a5a; 256])
}

/// [`null_arguments_on`] on every FMU of [`Rig::all`].
pub fn null_arguments() -> usize {
    on_all(null_arguments_on)
}

/// Every function given a NULL or a foreign instance (fmi3Error, nothing touched), and NULL
/// arrays with n > 0 or NULL out-pointers on a live instance (fmi3Error, logged); also FMU
/// state handles that are not this library's.
pub fn null_arguments_on(rig: &Rig) -> usize {
    let a = api3();
    let n = rig.structure.n_states();
    let mut cases = 0;
    let mut other = foreign();
    let foreign_ptr = other.as_mut_ptr().cast::<c_void>();
    // Every function that takes an instance, with valid other arguments.
    for c in [std::ptr::null_mut(), foreign_ptr] {
        let fake = Instance3 { c, kind: Kind::CoSimulation, log: Box::default(), n_states: n };
        for call in calls() {
            assert_eq!((call.call)(&fake), ERROR, "{} with instance {c:?}", call.name);
            cases += 1;
        }
        // Dropping `fake` calls fmi3FreeInstance, which refuses NULL and foreign pointers.
        drop(fake);
        cases += 1;
    }
    assert!(other.iter().all(|&w| w == 0x5a5a_5a5a_5a5a_5a5a), "a foreign buffer was written");
    // NULL arrays and out-pointers on live instances of both interfaces.
    let cs = reach(rig, CsStep);
    let me = reach(rig, MeContinuousTime);
    let null_f64 = std::ptr::null_mut::<f64>();
    let null_b = std::ptr::null_mut::<bool>();
    let v = [vr("theta0")];
    let mut out = [0.0];
    let (mut b1, mut b2, mut b3, mut b4, mut b5, mut t) = (false, false, false, false, false, 0.0);
    let mut checked = 0;
    let check = |name: &str, inst: &Instance3, s: c_int| {
        assert_eq!(s, ERROR, "{name}");
        let m = inst.log.last();
        assert!(m.text.starts_with(name) && m.status == ERROR, "{name}: {m:?}");
    };
    macro_rules! case {
        ($name:expr, $inst:expr, $call:expr $(,)?) => {{
            let s = $call;
            check($name, $inst, s);
            checked += 1;
        }};
    }
    // SAFETY: every array is valid for its length except the NULL one refused; nothing else is touched.
    unsafe {
        case!("fmi3GetFloat64", &cs, (a.get_float64)(cs.c, v.as_ptr(), 1, null_f64, 1));
        case!("fmi3GetFloat64", &cs, (a.get_float64)(cs.c, std::ptr::null(), 1, out.as_mut_ptr(), 1));
        case!("fmi3SetFloat64", &cs, (a.set_float64)(cs.c, v.as_ptr(), 1, std::ptr::null(), 1));
        case!("fmi3GetInt32", &cs, (a.get_int32)(cs.c, v.as_ptr(), 1, std::ptr::null_mut(), 1));
        case!("fmi3SetInt32", &cs, (a.set_int32)(cs.c, std::ptr::null(), 1, [1].as_ptr(), 1));
        case!("fmi3GetBoolean", &cs, (a.get_boolean)(cs.c, std::ptr::null(), 1, null_b, 1));
        case!("fmi3GetFMUState", &cs, (a.get_fmu_state)(cs.c, std::ptr::null_mut()));
        case!("fmi3SetFMUState", &cs, (a.set_fmu_state)(cs.c, std::ptr::null_mut()));
        case!("fmi3SetFMUState", &cs, (a.set_fmu_state)(cs.c, foreign_ptr));
        case!("fmi3FreeFMUState", &cs, (a.free_fmu_state)(cs.c, &mut foreign_ptr.clone()));
        case!("fmi3SerializedFMUStateSize", &cs, (a.serialized_size)(cs.c, std::ptr::null_mut(), &mut 0));
        case!("fmi3SerializeFMUState", &cs, (a.serialize)(cs.c, foreign_ptr, [0u8; 8].as_mut_ptr(), 8));
        case!("fmi3DeserializeFMUState", &cs, (a.deserialize)(cs.c, std::ptr::null(), 16, &mut std::ptr::null_mut()));
        case!("fmi3DeserializeFMUState", &cs, (a.deserialize)(cs.c, [0u8; 4].as_ptr(), 4, std::ptr::null_mut()));
        case!(
            "fmi3GetDirectionalDerivative",
            &cs,
            (a.get_directional_derivative)(
                cs.c,
                v.as_ptr(),
                1,
                std::ptr::null(),
                1,
                [1.0].as_ptr(),
                1,
                out.as_mut_ptr(),
                1
            ),
        );
        case!(
            "fmi3GetDirectionalDerivative",
            &cs,
            (a.get_directional_derivative)(cs.c, v.as_ptr(), 1, v.as_ptr(), 1, [1.0].as_ptr(), 1, null_f64, 1),
        );
        case!(
            "fmi3GetAdjointDerivative",
            &cs,
            (a.get_adjoint_derivative)(cs.c, v.as_ptr(), 1, v.as_ptr(), 1, std::ptr::null(), 1, out.as_mut_ptr(), 1),
        );
        case!("fmi3DoStep", &cs, (a.do_step)(cs.c, 0.0, 1e-3, false, null_b, &mut b1, &mut b2, &mut t));
        case!("fmi3DoStep", &cs, (a.do_step)(cs.c, 0.0, 1e-3, false, &mut b1, null_b, &mut b2, &mut t));
        case!("fmi3DoStep", &cs, (a.do_step)(cs.c, 0.0, 1e-3, false, &mut b1, &mut b2, null_b, &mut t));
        case!("fmi3DoStep", &cs, (a.do_step)(cs.c, 0.0, 1e-3, false, &mut b1, &mut b2, &mut b3, null_f64));
        case!("fmi3SetDebugLogging", &cs, (a.set_debug_logging)(cs.c, true, 1, [std::ptr::null::<c_char>()].as_ptr()),);
        case!("fmi3SetDebugLogging", &cs, (a.set_debug_logging)(cs.c, true, 2, std::ptr::null()));
        case!("fmi3SetContinuousStates", &me, (a.set_continuous_states)(me.c, std::ptr::null(), n));
        case!("fmi3GetContinuousStates", &me, (a.get_continuous_states)(me.c, null_f64, n));
        case!("fmi3GetContinuousStateDerivatives", &me, (a.get_continuous_state_derivatives)(me.c, null_f64, n));
        case!("fmi3GetNominalsOfContinuousStates", &me, (a.get_nominals_of_continuous_states)(me.c, null_f64, n));
        case!("fmi3GetEventIndicators", &me, (a.get_event_indicators)(me.c, null_f64, 1));
        case!("fmi3GetNumberOfContinuousStates", &me, (a.get_number_of_continuous_states)(me.c, std::ptr::null_mut()));
        case!("fmi3GetNumberOfEventIndicators", &me, (a.get_number_of_event_indicators)(me.c, std::ptr::null_mut()));
        case!("fmi3CompletedIntegratorStep", &me, (a.completed_integrator_step)(me.c, true, null_b, &mut b1));
        case!("fmi3CompletedIntegratorStep", &me, (a.completed_integrator_step)(me.c, true, &mut b1, null_b));
    }
    cases += checked;
    // fmi3UpdateDiscreteStates with each of its six out-pointers NULL in turn.
    let ev = reach(rig, MeEvent);
    for k in 0..6 {
        let p = |j: usize, b: &mut bool| if j == k { null_b } else { b as *mut bool };
        // SAFETY: live instance; every out-pointer valid but the NULL one refused.
        let s = unsafe {
            (a.update_discrete_states)(
                ev.c,
                p(0, &mut b1),
                p(1, &mut b2),
                p(2, &mut b3),
                p(3, &mut b4),
                p(4, &mut b5),
                if k == 5 { null_f64 } else { &mut t },
            )
        };
        assert_eq!(s, ERROR, "fmi3UpdateDiscreteStates with argument {k} NULL");
        cases += 1;
    }
    probe(&cs, CsStep, "after the NULL arguments");
    probe(&me, MeContinuousTime, "after the NULL arguments");
    probe(&ev, MeEvent, "after the NULL arguments");
    cases
}
