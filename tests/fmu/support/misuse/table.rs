//! Every function that takes a component in every state ([`state_table`]: refused with
//! fmi2Error where FMI 2.0 does not allow it, its documented status where it does), and the
//! instance after an fmi2Error in each state ([`after_error`]).

use super::super::fmu::{DISCARD, ERROR, Instance, OK, api, vr};
use super::machine::{STATES, State, get_state, probe, reach, valid_bytes};
use super::rig::{INPUT, Rig, on_all};
use std::ffi::{CStr, c_char, c_int};

use super::machine::State::{
    InitializationMode as Init, Instantiated as Inst, StepComplete as Sc, StepFailed as Sf, Terminated as Term,
};

/// A call with valid arguments, as the state table needs it.
pub struct Call {
    pub name: &'static str,
    /// The states FMI 2.0 allows it in (of those this FMU has).
    pub allowed: &'static [State],
    /// Its status when allowed (fmi2Error for what this FMU does not support).
    pub status: c_int,
    /// The state it leads to when allowed, if it changes it.
    pub leads_to: Option<State>,
    /// The call on an instance of the rig at its time.
    pub call: fn(&Rig, &Instance, f64) -> c_int,
}

const ALL: &[State] = &STATES;
const GET: &[State] = &[Init, Sc, Sf, Term];
const SET: &[State] = &[Inst, Init, Sc];
const STATUS: &[State] = &[Sc, Sf, Term];

/// Every function that takes a component, with valid arguments (fmi2FreeInstance is its own case).
pub fn calls() -> Vec<Call> {
    let c = |name, allowed, status, leads_to, call| Call { name, allowed, status, leads_to, call };
    // SAFETY (all closures): the component is live and every pointer passed is valid for its length.
    vec![
        c("fmi2SetDebugLogging", ALL, OK, None, |_, i, _| unsafe {
            (api().set_debug_logging)(i.c, 1, 0, std::ptr::null())
        }),
        c("fmi2SetupExperiment", &[Inst], OK, None, |_, i, _| i.setup(None, 0.0, None)),
        c("fmi2EnterInitializationMode", &[Inst], OK, Some(Init), |_, i, _| i.enter_init()),
        c("fmi2ExitInitializationMode", &[Init], OK, Some(Sc), |_, i, _| i.exit_init()),
        c("fmi2Terminate", &[Sc, Sf], OK, Some(Term), |_, i, _| i.terminate()),
        c("fmi2Reset", ALL, OK, Some(Inst), |_, i, _| i.reset()),
        c("fmi2GetReal", GET, OK, None, |_, i, _| i.get_real_vr(&[vr("time"), vr("energy")]).0),
        c("fmi2GetInteger", GET, OK, None, |_, i, _| i.get_integer_vr(&[vr("cpr0"), vr("counts1")]).0),
        c("fmi2GetBoolean", GET, OK, None, |_, i, _| unsafe {
            (api().get_boolean)(i.c, std::ptr::null(), 0, std::ptr::null_mut())
        }),
        c("fmi2GetString", GET, OK, None, |_, i, _| unsafe {
            (api().get_string)(i.c, std::ptr::null(), 0, std::ptr::null_mut())
        }),
        c("fmi2SetReal", SET, OK, None, |_, i, _| i.set_real_vr(&[INPUT], &[0.0])),
        c("fmi2SetInteger", SET, OK, None, |_, i, _| unsafe {
            (api().set_integer)(i.c, std::ptr::null(), 0, std::ptr::null())
        }),
        c("fmi2SetBoolean", SET, OK, None, |_, i, _| unsafe {
            (api().set_boolean)(i.c, std::ptr::null(), 0, std::ptr::null())
        }),
        c("fmi2SetString", SET, OK, None, |_, i, _| unsafe {
            (api().set_string)(i.c, std::ptr::null(), 0, std::ptr::null())
        }),
        c("fmi2GetFMUstate", ALL, OK, None, |_, i, _| {
            let (s, mut state) = i.get_fmu_state();
            if !state.is_null() {
                assert_eq!(i.free_fmu_state(&mut state), OK);
            }
            s
        }),
        c("fmi2SetFMUstate", ALL, OK, None, |_, i, _| {
            let mut state = get_state(i);
            let s = i.set_fmu_state(state);
            assert_eq!(i.free_fmu_state(&mut state), OK);
            s
        }),
        c("fmi2FreeFMUstate", ALL, OK, None, |_, i, _| {
            let mut state = get_state(i);
            i.free_fmu_state(&mut state)
        }),
        c("fmi2SerializedFMUstateSize", ALL, OK, None, |_, i, _| {
            let mut state = get_state(i);
            let mut size = 0;
            let s = unsafe { (api().serialized_size)(i.c, state, &mut size) };
            assert_eq!(i.free_fmu_state(&mut state), OK);
            s
        }),
        c("fmi2SerializeFMUstate", ALL, OK, None, |r, i, _| {
            let mut state = get_state(i);
            let mut bytes = vec![0u8; r.size()];
            let s = unsafe { (api().serialize)(i.c, state, bytes.as_mut_ptr().cast(), bytes.len()) };
            assert_eq!(i.free_fmu_state(&mut state), OK);
            s
        }),
        c("fmi2DeSerializeFMUstate", ALL, OK, None, |r, i, _| {
            let (s, mut state) = i.deserialize(&valid_bytes(r));
            if !state.is_null() {
                assert_eq!(i.free_fmu_state(&mut state), OK);
            }
            s
        }),
        c("fmi2GetDirectionalDerivative", GET, OK, None, |_, i, _| {
            let (u, k, dv, mut out) = ([vr("theta0")], [INPUT], [1.0], [0.0]);
            unsafe {
                (api().get_directional_derivative)(i.c, u.as_ptr(), 1, k.as_ptr(), 1, dv.as_ptr(), out.as_mut_ptr())
            }
        }),
        c("fmi2SetRealInputDerivatives", SET, ERROR, None, |_, i, _| {
            let (v, order, value) = ([INPUT], [1], [0.0]);
            unsafe { (api().set_real_input_derivatives)(i.c, v.as_ptr(), 1, order.as_ptr(), value.as_ptr()) }
        }),
        c("fmi2GetRealOutputDerivatives", STATUS, ERROR, None, |_, i, _| {
            let (v, order, mut value) = ([vr("theta0")], [1], [0.0]);
            unsafe { (api().get_real_output_derivatives)(i.c, v.as_ptr(), 1, order.as_ptr(), value.as_mut_ptr()) }
        }),
        c("fmi2DoStep", &[Sc], OK, None, |_, i, t| i.do_step(t, 1e-3)),
        // Allowed only in stepInProgress, which a synchronous FMU never enters.
        c("fmi2CancelStep", &[], ERROR, None, |_, i, _| unsafe { (api().cancel_step)(i.c) }),
        // fmi2DoStepStatus and fmi2PendingStatus exist only after fmi2Pending: fmi2Discard.
        c("fmi2GetStatus", STATUS, DISCARD, None, |_, i, _| unsafe { (api().get_status)(i.c, 0, &mut 0) }),
        c("fmi2GetRealStatus", STATUS, OK, None, |_, i, _| unsafe { (api().get_real_status)(i.c, 2, &mut 0.0) }),
        c("fmi2GetIntegerStatus", STATUS, DISCARD, None, |_, i, _| unsafe {
            (api().get_integer_status)(i.c, 0, &mut 0)
        }),
        c("fmi2GetBooleanStatus", STATUS, OK, None, |_, i, _| unsafe { (api().get_boolean_status)(i.c, 3, &mut 0) }),
        c("fmi2GetStringStatus", STATUS, DISCARD, None, |_, i, _| {
            let mut s: *const c_char = std::ptr::null();
            unsafe { (api().get_string_status)(i.c, 1, &mut s) }
        }),
    ]
}

/// Every function in every state: refused with fmi2Error (and nothing changed)
/// where the standard does not allow it, its documented status where it does.
pub fn state_table() -> usize {
    on_all(state_table_on)
}

/// [`state_table`] on `rig`.
pub fn state_table_on(rig: &Rig) -> usize {
    let mut cases = 0;
    for call in calls() {
        for state in STATES {
            let (inst, t) = reach(rig, state);
            inst.log.clear();
            let s = (call.call)(rig, &inst, t);
            let context = format!("{} in {state:?}", call.name);
            if call.allowed.contains(&state) {
                assert_eq!(s, call.status, "{context}: {:?}", inst.log.messages());
                probe(&inst, call.leads_to.unwrap_or(state), &context);
            } else {
                assert_eq!(s, ERROR, "{context} is not allowed");
                let m = inst.log.last();
                assert_eq!((m.status, m.category.as_str()), (ERROR, "logStatusError"), "{context}");
                assert!(m.text.starts_with(call.name), "{context}: {}", m.text);
                probe(&inst, state, &context);
            }
            cases += 1;
        }
    }
    // The functions without a component, and fmi2FreeInstance, in every state.
    for state in STATES {
        let (inst, _) = reach(rig, state);
        // SAFETY: static strings returned by the library.
        unsafe {
            assert_eq!(CStr::from_ptr((api().get_types_platform)()).to_bytes(), b"default");
            assert_eq!(CStr::from_ptr((api().get_version)()).to_bytes(), b"2.0");
        }
        drop(inst); // fmi2FreeInstance
        cases += 3;
    }
    cases
}

/// A call on an instance that returns an FMI status, named for the report.
type NamedCall = (&'static str, fn(&Instance) -> c_int);

/// Calls that return fmi2Error, each for a different reason, in `state`.
fn error_provokers() -> Vec<NamedCall> {
    vec![
        ("unknown value reference", |i| i.get_real_vr(&[9999]).0 | i.set_real_vr(&[9999], &[0.0])),
        // SAFETY: a NULL array with n = 1 is what is being refused; nothing is read.
        ("NULL array", |i| unsafe { (api().get_real)(i.c, std::ptr::null(), 1, std::ptr::null_mut()) }),
        ("NaN value", |i| i.set_real_vr(&[INPUT], &[f64::NAN])),
        ("bad step", |i| i.do_step(-1.0, -1.0)),
        // SAFETY: the component is live.
        ("call in the wrong state", |i| unsafe { (api().cancel_step)(i.c) }),
        ("unsupported function", |i| {
            let (v, order, mut value) = ([0], [1], [0.0]);
            // SAFETY: valid arrays of one element.
            unsafe { (api().get_real_output_derivatives)(i.c, v.as_ptr(), 1, order.as_ptr(), value.as_mut_ptr()) }
        }),
    ]
}

/// After an fmi2Error in each state: the instance is still in that state, the
/// calls FMI 2.0 allows in its error state (get values and FMU states, reset,
/// free) work, and after fmi2Reset a whole run works again.
pub fn after_error() -> usize {
    on_all(after_error_on)
}

/// [`after_error`] on `rig`.
pub fn after_error_on(rig: &Rig) -> usize {
    let mut cases = 0;
    for state in STATES {
        for (what, provoke) in error_provokers() {
            let (inst, _) = reach(rig, state);
            let context = format!("{what} in {state:?}");
            let s = provoke(&inst);
            assert_eq!(s, ERROR, "{context}");
            probe(&inst, state, &context);
            let mut saved = get_state(&inst);
            let (st, bytes) = inst.serialize(saved);
            assert_eq!((st, bytes.len()), (OK, rig.size()), "{context}");
            if state != Inst {
                assert_eq!(inst.get_real_vr(&[vr("theta1")]).0, OK, "{context}");
            }
            assert_eq!(inst.set_fmu_state(saved), OK, "{context}");
            probe(&inst, state, &context);
            assert_eq!(inst.free_fmu_state(&mut saved), OK);
            assert_eq!(inst.reset(), OK, "{context}");
            probe(&inst, Inst, &context);
            assert_eq!(inst.setup(None, 0.0, Some(0.01)), OK);
            assert_eq!(inst.enter_init(), OK);
            assert_eq!(inst.exit_init(), OK);
            for k in 0..10 {
                assert_eq!(inst.do_step(f64::from(k) * 1e-3, 1e-3), OK, "{context}");
            }
            assert_eq!(inst.real(&["time"]), [0.01], "{context}");
            cases += 1;
        }
    }
    cases
}
