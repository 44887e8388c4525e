//! Every fmi3 function in every state of both interfaces ([`state_table`]), and the instance
//! after an fmi3Error in each state ([`after_error`]).

use super::super::fmi3::{Instance3, api3};
use super::super::fmu::{ERROR, OK, vr};
use super::super::misuse::{INPUT, Rig};
use super::functions::{calls, probe};
use super::machine::{STATES, on_all, reach};
use std::ffi::c_int;

/// [`state_table_on`] on every FMU of [`Rig::all`]: (structure, cases) for each.
pub fn state_table() -> usize {
    on_all(state_table_on)
}

/// Every function in every state: fmi3OK and the next state where allowed, otherwise fmi3Error,
/// a logged reason naming the function, and nothing changed.
pub fn state_table_on(rig: &Rig) -> usize {
    let mut cases = 0;
    for call in calls() {
        for state in STATES {
            let inst = reach(rig, state);
            let before = inst.serialized();
            inst.log.clear();
            let s = (call.call)(&inst);
            let context = format!("{} in {state:?}", call.name);
            if (call.allowed)(state) {
                assert_eq!(s, OK, "{context}: {:?}", inst.log.messages());
                probe(&inst, (call.leads_to)(state), &context);
            } else {
                assert_eq!(s, ERROR, "{context} is not allowed");
                let m = inst.log.last();
                assert_eq!((m.status, m.category.as_str()), (ERROR, "logStatusError"), "{context}");
                assert!(m.text.starts_with(call.name), "{context}: {}", m.text);
                assert_eq!(inst.serialized(), before, "{context}: a refused call changed the state");
                probe(&inst, state, &context);
            }
            cases += 1;
        }
    }
    // fmi3FreeInstance in every state.
    for state in STATES {
        drop(reach(rig, state));
        cases += 1;
    }
    cases
}

/// A call on an instance that returns an FMI status, named for the report.
type NamedCall = (&'static str, fn(&Instance3) -> c_int);

/// Calls that return fmi3Error, each for a different reason, in any state.
fn error_provokers() -> Vec<NamedCall> {
    vec![
        ("unknown value reference", |i| i.get_f64_vr(&[9999]).0.max(i.set_f64(&[], &[]).max(ERROR))),
        // SAFETY: a NULL array with n = 1 is what is being refused; nothing is read.
        ("NULL array", |i| unsafe { (api3().get_float64)(i.c, std::ptr::null(), 1, std::ptr::null_mut(), 1) }),
        ("nValues not nValueReferences", |i| {
            let v = [vr("tau")];
            // SAFETY: live instance; the arrays hold one element, two are never read.
            unsafe { (api3().set_float64)(i.c, v.as_ptr(), 1, [0.0].as_ptr(), 2) }
        }),
        ("NaN value", |i| i.set_f64_vr(&[INPUT], &[f64::NAN])),
        ("bad step", |i| i.do_step(-1.0, -1.0).status),
        ("unsupported function", |i| {
            // SAFETY: live instance.
            unsafe { (api3().enter_configuration_mode)(i.c) }
        }),
    ]
}

/// [`after_error_on`] on every FMU of [`Rig::all`].
pub fn after_error() -> usize {
    on_all(after_error_on)
}

/// After an fmi3Error in each state: the state is as it was (byte for byte), the instance
/// still answers as in that state, and after fmi3Reset a whole run works again.
pub fn after_error_on(rig: &Rig) -> usize {
    let mut cases = 0;
    for state in STATES {
        for (what, provoke) in error_provokers() {
            let inst = reach(rig, state);
            let context = format!("{what} in {state:?}");
            let before = inst.serialized();
            assert_eq!(provoke(&inst), ERROR, "{context}");
            assert_eq!(inst.serialized(), before, "{context}");
            probe(&inst, state, &context);
            assert_eq!(inst.reset(), OK, "{context}");
            assert_eq!(inst.enter_init(None, 0.0, Some(0.01)), OK, "{context}");
            assert_eq!(inst.exit_init(), OK, "{context}");
            if state.is_cs() {
                for k in 0..10 {
                    assert_eq!(inst.do_step(f64::from(k) * 1e-3, 1e-3).status, OK, "{context}");
                }
                assert_eq!(inst.f64s(&["time"]), [0.01], "{context}");
            } else {
                assert_eq!(inst.enter_continuous_time_mode(), OK, "{context}");
                assert_eq!(inst.set_time(0.01), OK, "{context}");
                assert_eq!(inst.derivatives_n().0, OK, "{context}");
            }
            cases += 1;
        }
    }
    cases
}
