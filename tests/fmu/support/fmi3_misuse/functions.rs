//! Every fmi3 function that takes an instance ([`calls`]: each with the states it is allowed in
//! and the state it leads to), and the probe that recognises a state by which of them an
//! instance accepts ([`probe`]).

use super::super::fmi3::{Instance3, api3};
use super::super::fmu::{ERROR, OK, vr};
use super::super::misuse::INPUT;
use super::machine::State::{self, *};
use std::ffi::c_int;

/// One function called on an instance, with where the state machine allows it and what follows.
pub struct Call {
    pub name: &'static str,
    pub call: fn(&Instance3) -> c_int,
    pub allowed: fn(State) -> bool,
    pub leads_to: fn(State) -> State,
}

fn stays(s: State) -> State {
    s
}

fn never(_: State) -> bool {
    false
}

fn always(_: State) -> bool {
    true
}

fn roundtrip(i: &Instance3) -> c_int {
    let (s, mut p) = i.get_state();
    if s != OK {
        return s;
    }
    let mut size = 0usize;
    // SAFETY: live instance and state, valid buffers.
    unsafe {
        let s = (api3().serialized_size)(i.c, p, &mut size);
        if s != OK {
            return s;
        }
        let mut buf = vec![0u8; size];
        assert_eq!((api3().serialize)(i.c, p, buf.as_mut_ptr(), size), OK);
        let mut q = std::ptr::null_mut();
        let s = (api3().deserialize)(i.c, buf.as_ptr(), size, &mut q);
        assert_eq!(i.free_state(&mut p), OK);
        if s == OK {
            assert_eq!(i.free_state(&mut q), OK);
        }
        s
    }
}

/// Every fmi3 function that takes an instance, with the states it is allowed in.
pub fn calls() -> Vec<Call> {
    vec![
        Call {
            name: "fmi3SetDebugLogging",
            // SAFETY: live instance, no categories.
            call: |i| unsafe { (api3().set_debug_logging)(i.c, true, 0, std::ptr::null()) },
            allowed: always,
            leads_to: stays,
        },
        Call {
            name: "fmi3EnterInitializationMode",
            call: |i| i.enter_init(None, 0.0, None),
            allowed: State::instantiated,
            leads_to: |s| if s.is_cs() { CsInitialization } else { MeInitialization },
        },
        Call {
            name: "fmi3ExitInitializationMode",
            call: Instance3::exit_init,
            allowed: State::initialization,
            leads_to: |s| if s.is_cs() { CsStep } else { MeEvent },
        },
        Call {
            name: "fmi3EnterEventMode",
            call: Instance3::enter_event_mode,
            allowed: |s| s == MeContinuousTime,
            leads_to: |_| MeEvent,
        },
        Call {
            name: "fmi3Terminate",
            call: Instance3::terminate,
            allowed: |s| matches!(s, CsStep | CsStepFailed | MeEvent | MeContinuousTime),
            leads_to: |s| if s.is_cs() { CsTerminated } else { MeTerminated },
        },
        Call {
            name: "fmi3Reset",
            call: Instance3::reset,
            allowed: always,
            leads_to: |s| if s.is_cs() { CsInstantiated } else { MeInstantiated },
        },
        Call {
            name: "fmi3GetFloat64",
            call: |i| i.get_f64_vr(&[vr("theta0")]).0,
            allowed: State::get,
            leads_to: stays,
        },
        Call {
            name: "fmi3SetFloat64",
            call: |i| i.set_f64_vr(&[INPUT], &[0.01]),
            allowed: State::set,
            leads_to: stays,
        },
        Call { name: "fmi3GetInt32", call: |i| i.get_i32(&["cpr0"]).0, allowed: State::get, leads_to: stays },
        Call {
            name: "fmi3SetInt32",
            call: |i| i.set_i32(&["cpr0"], &[500]),
            allowed: |s| s.instantiated() || s.initialization(),
            leads_to: stays,
        },
        Call {
            name: "fmi3GetBoolean",
            // SAFETY: live instance; no values.
            call: |i| unsafe { (api3().get_boolean)(i.c, std::ptr::null(), 0, std::ptr::null_mut(), 0) },
            allowed: State::get,
            leads_to: stays,
        },
        Call {
            name: "fmi3SetBoolean",
            // SAFETY: live instance; no values.
            call: |i| unsafe { (api3().set_boolean)(i.c, std::ptr::null(), 0, std::ptr::null(), 0) },
            allowed: State::set,
            leads_to: stays,
        },
        Call {
            name: "fmi3GetFloat32",
            // SAFETY: live instance; no values.
            call: |i| unsafe { (api3().get_float32)(i.c, std::ptr::null(), 0, std::ptr::null_mut(), 0) },
            allowed: State::get,
            leads_to: stays,
        },
        Call {
            name: "fmi3SetUInt64",
            // SAFETY: live instance; no values.
            call: |i| unsafe { (api3().set_uint64)(i.c, std::ptr::null(), 0, std::ptr::null(), 0) },
            allowed: State::set,
            leads_to: stays,
        },
        Call {
            name: "fmi3GetString",
            // SAFETY: live instance; no values.
            call: |i| unsafe { (api3().get_string)(i.c, std::ptr::null(), 0, std::ptr::null_mut(), 0) },
            allowed: State::get,
            leads_to: stays,
        },
        Call {
            name: "fmi3GetBinary",
            // SAFETY: live instance; no values.
            call: |i| unsafe {
                (api3().get_binary)(i.c, std::ptr::null(), 0, std::ptr::null_mut(), std::ptr::null_mut(), 0)
            },
            allowed: State::get,
            leads_to: stays,
        },
        Call {
            name: "fmi3GetClock",
            // SAFETY: live instance; no values.
            call: |i| unsafe { (api3().get_clock)(i.c, std::ptr::null(), 0, std::ptr::null_mut()) },
            allowed: State::get,
            leads_to: stays,
        },
        Call {
            name: "fmi3GetBoolean",
            // A value reference of a Float64 variable: no Boolean variable has it.
            // SAFETY: live instance; arrays of one element.
            call: |i| unsafe { (api3().get_boolean)(i.c, [vr("theta0")].as_ptr(), 1, &mut false, 1) },
            allowed: never,
            leads_to: stays,
        },
        Call {
            name: "fmi3GetFMUState",
            call: |i| {
                let (s, mut p) = i.get_state();
                if s == OK {
                    assert_eq!(i.free_state(&mut p), OK);
                }
                s
            },
            allowed: always,
            leads_to: stays,
        },
        Call {
            name: "fmi3SetFMUState",
            call: |i| {
                let (s, mut p) = i.get_state();
                if s != OK {
                    return s;
                }
                let s = i.set_state(p);
                assert_eq!(i.free_state(&mut p), OK);
                s
            },
            allowed: always,
            leads_to: stays,
        },
        Call { name: "fmi3SerializeFMUState", call: roundtrip, allowed: always, leads_to: stays },
        Call {
            name: "fmi3GetDirectionalDerivative",
            call: |i| i.directional_vr(&[vr("energy")], &[vr("omega1"), INPUT], &[1.0, 1.0]).0,
            allowed: State::get,
            leads_to: stays,
        },
        Call {
            name: "fmi3GetAdjointDerivative",
            call: |i| i.adjoint_vr(&[vr("energy")], &[vr("omega1"), INPUT], &[1.0]).0,
            allowed: State::get,
            leads_to: stays,
        },
        Call {
            name: "fmi3DoStep",
            // From the instance's time (0 where it cannot be read).
            call: |i| i.do_step(i.get_f64_vr(&[vr("time")]).1[0], 1e-3).status,
            allowed: |s| s == CsStep,
            leads_to: stays,
        },
        Call {
            name: "fmi3UpdateDiscreteStates",
            call: |i| i.update_discrete_states().0,
            allowed: |s| s == MeEvent,
            leads_to: stays,
        },
        Call {
            name: "fmi3EnterContinuousTimeMode",
            call: Instance3::enter_continuous_time_mode,
            allowed: |s| s == MeEvent,
            leads_to: |_| MeContinuousTime,
        },
        Call {
            name: "fmi3CompletedIntegratorStep",
            call: |i| i.completed_integrator_step().0,
            allowed: |s| s == MeContinuousTime,
            leads_to: stays,
        },
        Call {
            name: "fmi3SetTime",
            call: |i| i.set_time(0.0),
            allowed: |s| matches!(s, MeEvent | MeContinuousTime),
            leads_to: stays,
        },
        Call {
            name: "fmi3SetContinuousStates",
            call: |i| i.set_states(&default_state(i.n_states)),
            allowed: |s| s == MeContinuousTime,
            leads_to: stays,
        },
        Call {
            name: "fmi3GetContinuousStateDerivatives",
            call: |i| i.derivatives_n().0,
            allowed: State::me_read,
            leads_to: stays,
        },
        Call {
            name: "fmi3GetEventIndicators",
            // SAFETY: live instance; no indicators.
            call: |i| unsafe { (api3().get_event_indicators)(i.c, std::ptr::null_mut(), 0) },
            allowed: State::me_read,
            leads_to: stays,
        },
        Call { name: "fmi3GetContinuousStates", call: |i| i.states_n().0, allowed: State::me_read, leads_to: stays },
        Call {
            name: "fmi3GetNominalsOfContinuousStates",
            call: |i| {
                let mut x = vec![0.0; i.n_states];
                // SAFETY: live instance, n_states elements.
                unsafe { (api3().get_nominals_of_continuous_states)(i.c, x.as_mut_ptr(), x.len()) }
            },
            allowed: |s| !s.is_cs(),
            leads_to: stays,
        },
        Call {
            name: "fmi3GetNumberOfEventIndicators",
            // SAFETY: live instance, valid out-pointer.
            call: |i| unsafe { (api3().get_number_of_event_indicators)(i.c, &mut 7) },
            allowed: |s| !s.is_cs(),
            leads_to: stays,
        },
        Call {
            name: "fmi3GetNumberOfContinuousStates",
            // SAFETY: live instance, valid out-pointer.
            call: |i| unsafe { (api3().get_number_of_continuous_states)(i.c, &mut 7) },
            allowed: |s| !s.is_cs(),
            leads_to: stays,
        },
        Call {
            name: "fmi3EnterConfigurationMode",
            // SAFETY: live instance.
            call: |i| unsafe { (api3().enter_configuration_mode)(i.c) },
            allowed: never,
            leads_to: stays,
        },
        Call {
            name: "fmi3ExitConfigurationMode",
            // SAFETY: live instance.
            call: |i| unsafe { (api3().exit_configuration_mode)(i.c) },
            allowed: never,
            leads_to: stays,
        },
        Call {
            name: "fmi3GetIntervalDecimal",
            // SAFETY: live instance; arrays of one element.
            call: |i| unsafe { (api3().get_interval_decimal)(i.c, [vr("theta0")].as_ptr(), 1, &mut 0.0, &mut 0) },
            allowed: never,
            leads_to: stays,
        },
        Call {
            name: "fmi3EvaluateDiscreteStates",
            // SAFETY: live instance.
            call: |i| unsafe { (api3().evaluate_discrete_states)(i.c) },
            allowed: never,
            leads_to: stays,
        },
        Call {
            name: "fmi3EnterStepMode",
            // SAFETY: live instance.
            call: |i| unsafe { (api3().enter_step_mode)(i.c) },
            allowed: never,
            leads_to: stays,
        },
        Call {
            name: "fmi3GetOutputDerivatives",
            // SAFETY: live instance; arrays of one element.
            call: |i| unsafe {
                (api3().get_output_derivatives)(i.c, [vr("theta0")].as_ptr(), 1, [1].as_ptr(), &mut 0.0, 1)
            },
            allowed: never,
            leads_to: stays,
        },
        Call {
            name: "fmi3GetNumberOfVariableDependencies",
            // SAFETY: live instance, valid out-pointer.
            call: |i| unsafe { (api3().get_number_of_variable_dependencies)(i.c, vr("theta0"), &mut 0) },
            allowed: never,
            leads_to: stays,
        },
        Call {
            name: "fmi3ActivateModelPartition",
            // SAFETY: live instance.
            call: |i| unsafe { (api3().activate_model_partition)(i.c, 0, 0.0) },
            allowed: never,
            leads_to: stays,
        },
    ]
}

/// The continuous states of a fresh instance with `n` states: (θ0, θ̇0, θ1, θ̇1) hanging at
/// rest, and with n = 5 the motor current i at rest.
pub(super) fn default_state(n: usize) -> Vec<f64> {
    let mut x = vec![0.0, 0.0, std::f64::consts::PI, 0.0];
    x.resize(n, furuta_model::LOOP_INITIAL_CURRENT);
    x
}

/// The calls whose acceptance tells the states apart (each is undone through an FMU state).
fn probe_calls() -> Vec<Call> {
    let wanted = [
        "fmi3GetFloat64",
        "fmi3SetBoolean",
        "fmi3GetContinuousStates",
        "fmi3SetInt32",
        "fmi3UpdateDiscreteStates",
        "fmi3Terminate",
        "fmi3EnterEventMode",
        "fmi3DoStep",
    ];
    calls().into_iter().filter(|c| wanted.contains(&c.name) && c.name != "fmi3GetBoolean").collect()
}

/// Asserts that `inst` is in `state`: each probe call is accepted exactly where the table allows
/// it, and undone (the serialized state is as before every probe).
pub fn probe(inst: &Instance3, state: State, context: &str) {
    let before = inst.serialized();
    for c in probe_calls() {
        let (s, mut saved) = inst.get_state();
        assert_eq!(s, OK);
        let status = (c.call)(inst);
        let expected = if (c.allowed)(state) { OK } else { ERROR };
        assert_eq!(status, expected, "{context}: probe {} in what should be {state:?}", c.name);
        assert_eq!(inst.set_state(saved), OK);
        assert_eq!(inst.free_state(&mut saved), OK);
    }
    assert_eq!(inst.serialized(), before, "{context}: probing changed the state");
}
