//! The FMI 2.0 exports' test that spans the front end: after a caught panic, every export
//! of an instance returns fmi2Fatal and other instances go on.

use super::boundary::call;
use super::boundary::tests::new_component;
use super::fmi2_c::*;
use crate::instance::SERIALIZED_SIZE;
use std::ffi::{CStr, c_char};

#[test]
fn every_export_after_a_panic_returns_fatal() {
    let c = new_component();
    let other = new_component();
    let null = std::ptr::null_mut();
    // SAFETY: `c` and `other` are live instances until freed at the end; every
    // array is valid for its length.
    unsafe {
        assert_eq!(call(c, "fmi2Test", |_| panic!("boom")), Status::Fatal as Fmi2Status);
        let (vr, mut v, mut n, mut t) = ([0u32], [0.0], [0], std::ptr::null());
        let mut state: Fmi2FMUstate = null;
        let mut buf = [0 as c_char; SERIALIZED_SIZE];
        let mut x = [0.0; furuta_model::N_STATES];
        let statuses = [
            fmi2SetDebugLogging(c, 1, 0, std::ptr::null()),
            fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0),
            fmi2EnterInitializationMode(c),
            fmi2ExitInitializationMode(c),
            fmi2Terminate(c),
            fmi2Reset(c),
            fmi2GetReal(c, vr.as_ptr(), 1, v.as_mut_ptr()),
            fmi2GetInteger(c, vr.as_ptr(), 1, n.as_mut_ptr()),
            fmi2GetBoolean(c, vr.as_ptr(), 0, n.as_mut_ptr()),
            fmi2GetString(c, vr.as_ptr(), 0, &mut t),
            fmi2SetReal(c, vr.as_ptr(), 1, v.as_ptr()),
            fmi2SetInteger(c, vr.as_ptr(), 0, n.as_ptr()),
            fmi2SetBoolean(c, vr.as_ptr(), 0, n.as_ptr()),
            fmi2SetString(c, vr.as_ptr(), 0, &t),
            fmi2GetFMUstate(c, &mut state),
            fmi2SetFMUstate(c, state),
            fmi2FreeFMUstate(c, &mut state),
            fmi2SerializedFMUstateSize(c, state, &mut 0),
            fmi2SerializeFMUstate(c, state, buf.as_mut_ptr(), buf.len()),
            fmi2DeSerializeFMUstate(c, buf.as_ptr(), buf.len(), &mut state),
            fmi2GetDirectionalDerivative(c, vr.as_ptr(), 1, vr.as_ptr(), 1, v.as_ptr(), v.as_mut_ptr()),
            fmi2SetRealInputDerivatives(c, vr.as_ptr(), 1, n.as_ptr(), v.as_ptr()),
            fmi2GetRealOutputDerivatives(c, vr.as_ptr(), 1, n.as_ptr(), v.as_mut_ptr()),
            fmi2DoStep(c, 0.0, 1e-3, 0),
            fmi2CancelStep(c),
            fmi2GetStatus(c, 0, &mut n[0]),
            fmi2GetRealStatus(c, 2, &mut v[0]),
            fmi2GetIntegerStatus(c, 0, &mut n[0]),
            fmi2GetBooleanStatus(c, 3, &mut n[0]),
            fmi2GetStringStatus(c, 1, &mut t),
            fmi2EnterEventMode(c),
            fmi2NewDiscreteStates(c, &mut Fmi2EventInfo::default()),
            fmi2EnterContinuousTimeMode(c),
            fmi2CompletedIntegratorStep(c, 1, &mut n[0], &mut 0),
            fmi2SetTime(c, 0.0),
            fmi2SetContinuousStates(c, x.as_ptr(), 4),
            fmi2GetDerivatives(c, x.as_mut_ptr(), 4),
            fmi2GetEventIndicators(c, x.as_mut_ptr(), 0),
            fmi2GetContinuousStates(c, x.as_mut_ptr(), 4),
            fmi2GetNominalsOfContinuousStates(c, x.as_mut_ptr(), 4),
        ];
        for (i, s) in statuses.iter().enumerate() {
            assert_eq!(*s, Status::Fatal as Fmi2Status, "export {i} after a panic");
        }
        assert!(state.is_null(), "no FMU state handed out by a fatal instance");
        assert_eq!(CStr::from_ptr(fmi2GetVersion()).to_bytes(), b"2.0");
        assert_eq!(fmi2Reset(other), Status::Ok as Fmi2Status, "other instances are unaffected");
        fmi2FreeInstance(c);
        fmi2FreeInstance(other);
    }
}
