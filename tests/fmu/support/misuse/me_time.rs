//! Model Exchange's time that only moves forward ([`backward_times`]): fmi2SetTime to a time
//! before the start time, the second-last fmi2CompletedIntegratorStep or the last event mode
//! (the bounds FMI 3.0 §3.2.1 gives fmi3SetTime, applied to FMI 2.0 too) is refused with
//! fmi2Error and a logged reason naming fmi2SetTime, and changes nothing: the serialized state
//! is byte for byte what it was, and a time at a bound is still accepted.

use super::super::fmu::{ERROR, Instance, InstantiateOptions, MODEL_EXCHANGE, OK};
use super::rig::{Rig, on_all};
use crate::model_exchange::{EventInfo, me};

/// [`backward_times_on`] on every FMU of [`Rig::all`].
pub fn backward_times() -> usize {
    on_all(backward_times_on)
}

/// The serialized state of `inst`.
fn bytes(inst: &Instance) -> Vec<u8> {
    let (s, mut state) = inst.get_fmu_state();
    assert_eq!(s, OK);
    let (s, b) = inst.serialize(state);
    assert_eq!(s, OK);
    assert_eq!(inst.free_fmu_state(&mut state), OK);
    b
}

/// fmi2SetTime(`t`) on `inst` is refused naming `bound`, and changes nothing.
fn refused(inst: &Instance, t: f64, bound: &str) {
    let before = bytes(inst);
    inst.log.clear();
    // SAFETY: live Model Exchange instance.
    assert_eq!(unsafe { (me().set_time)(inst.c, t) }, ERROR, "fmi2SetTime({t})");
    let m = inst.log.last();
    assert!(m.text.starts_with("fmi2SetTime") && m.text.contains(bound), "fmi2SetTime({t}): {}", m.text);
    assert_eq!(bytes(inst), before, "fmi2SetTime({t}) changed the state");
}

/// [`backward_times`] on `rig`: from the start time 0.5 s, integrator steps completed at 0.6,
/// 0.7, 0.8 s and an event at 0.9 s; returns the number of refusals checked.
pub fn backward_times_on(rig: &Rig) -> usize {
    let m = me();
    let opts = InstantiateOptions { fmu_type: MODEL_EXCHANGE, ..rig.options() };
    let inst = Instance::with(opts).map_err(|l| l.messages()).expect("fmi2Instantiate");
    assert_eq!(inst.setup(None, 0.5, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    let mut cases = 0;
    // In the first event mode: before the start time (and initialization's event).
    for t in [-1.0, 0.0, 0.5 - 1e-6] {
        refused(&inst, t, "the start time");
        cases += 1;
    }
    let (mut enter, mut stop) = (0, 0);
    // SAFETY: live Model Exchange instance, valid out-pointers.
    unsafe {
        assert_eq!((m.new_discrete_states)(inst.c, &mut EventInfo::default()), OK);
        assert_eq!((m.enter_continuous_time_mode)(inst.c), OK);
        for t in [0.6, 0.7, 0.8] {
            assert_eq!((m.set_time)(inst.c, t), OK);
            assert_eq!((m.completed_integrator_step)(inst.c, 1, &mut enter, &mut stop), OK);
        }
    }
    refused(&inst, -1.0, "the start time");
    refused(&inst, 0.65, "the second-last completed integrator step");
    cases += 2;
    // SAFETY: as above.
    unsafe {
        assert_eq!((m.set_time)(inst.c, 0.7), OK, "the second-last step itself");
        assert_eq!((m.set_time)(inst.c, 0.9), OK);
        assert_eq!((m.enter_event_mode)(inst.c), OK);
    }
    refused(&inst, 0.85, "the last event mode");
    refused(&inst, f64::NAN, "finite");
    cases += 2;
    // SAFETY: as above.
    assert_eq!(unsafe { (m.set_time)(inst.c, 0.9) }, OK, "the last event's time itself");
    cases
}
