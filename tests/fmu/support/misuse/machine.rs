//! The states of the FMI 2.0 Co-Simulation state machine this FMU has ([`State`]): an instance
//! of a rig brought into one by the standard calls ([`reach`]), the check that it is in one
//! ([`probe`]), and its FMU state taken and serialized.

use super::super::fmu::{DISCARD, ERROR, Instance, OK, api, vr};
use super::rig::Rig;
use std::ffi::c_void;

/// The states a Co-Simulation instance of this FMU can be in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
}

use State::{
    InitializationMode as Init, Instantiated as Inst, StepComplete as Sc, StepFailed as Sf, Terminated as Term,
};

pub const STATES: [State; 5] = [Inst, Init, Sc, Sf, Term];

/// An instance of `rig` brought into `state` by the standard calls, and its time.
pub fn reach(rig: &Rig, state: State) -> (Instance, f64) {
    let inst = rig.instance();
    if state == Inst {
        return (inst, 0.0);
    }
    if state == Sf {
        // An absurd input: the integrator gives up, fmi2Discard, stepFailed.
        rig.absurd_input(&inst);
    }
    assert_eq!(inst.setup(None, 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    if state == Init {
        return (inst, 0.0);
    }
    assert_eq!(inst.exit_init(), OK);
    if state == Sf {
        assert_eq!(inst.do_step(0.0, 1.0), DISCARD);
        return (inst, 0.0);
    }
    assert_eq!(inst.do_step(0.0, 1e-3), OK);
    if state == Term {
        assert_eq!(inst.terminate(), OK);
    }
    (inst, 1e-3)
}

/// Asserts, without changing anything, that `inst` is in `state`: each state
/// answers these three calls differently.
pub fn probe(inst: &Instance, state: State, context: &str) {
    let (get, _) = inst.get_real_vr(&[vr("time")]);
    // SAFETY: n = 0, so no array is read; the component is live.
    let set = unsafe { (api().set_real)(inst.c, std::ptr::null(), 0, std::ptr::null()) };
    let mut terminated = -1;
    // SAFETY: the out-pointer is valid; the component is live.
    let status = unsafe { (api().get_boolean_status)(inst.c, 3, &mut terminated) };
    let expected = match state {
        Inst => (ERROR, OK, ERROR, -1),
        Init => (OK, OK, ERROR, -1),
        Sc => (OK, OK, OK, 0),
        Sf => (OK, ERROR, OK, 1),
        Term => (OK, ERROR, OK, 0),
    };
    assert_eq!((get, set, status, terminated), expected, "{context}: the instance should still be in {state:?}");
}

pub(super) fn get_state(inst: &Instance) -> *mut c_void {
    let (s, state) = inst.get_fmu_state();
    assert_eq!(s, OK);
    state
}

/// A valid serialized state (of a stepped instance of `rig`).
pub fn valid_bytes(rig: &Rig) -> Vec<u8> {
    let (inst, _) = reach(rig, Sc);
    let mut s = get_state(&inst);
    let (st, bytes) = inst.serialize(s);
    assert_eq!(st, OK);
    assert_eq!(inst.free_fmu_state(&mut s), OK);
    bytes
}
