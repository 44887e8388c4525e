//! Values and lengths the FMU refuses ([`bad_values`]), each with fmi3Error, a logged reason and
//! nothing changed; also the serialized states of the other FMUs of this library.

use super::super::fmi3::{Instance3, api3, assert_logged_error};
use super::super::fmu::{OK, vr};
use super::super::misuse::{INPUT, Rig};
use super::functions::default_state;
use super::machine::State::{self, *};
use super::machine::{on_all, reach};
use std::ffi::c_int;

/// [`bad_values_on`] on every FMU of [`Rig::all`].
pub fn bad_values() -> usize {
    on_all(bad_values_on)
}

/// The drive parameter that makes the motor current a state of the FMU `rig` (wc for the
/// current loop, Lm for the motor with inductance; > 0 there).
fn state_parameter(rig: &Rig) -> &'static str {
    if rig.kind == furuta_model::DriveKind::Current { "wc" } else { "Lm" }
}

/// Values and lengths the FMU refuses, each with fmi3Error, a logged reason and nothing
/// changed; on an FMU with the motor current as a state also the refusals of its current and
/// of the parameter that makes it a state; on every FMU the serialized states of the others.
pub fn bad_values_on(rig: &Rig) -> usize {
    type Bad = (&'static str, State, fn(&Rig, &Instance3) -> c_int);
    let mut cases: Vec<Bad> = vec![
        ("fmi3SetFloat64", CsStep, |_, i| i.set_f64_vr(&[INPUT], &[f64::INFINITY])),
        ("fmi3SetFloat64", CsInstantiated, |_, i| i.set_f64(&["m1"], &[-1.0])),
        ("fmi3SetFloat64", CsInstantiated, |_, i| i.set_f64(&["b0", "l1"], &[1e-4, 0.0])),
        ("fmi3SetFloat64", CsStep, |_, i| i.set_f64(&["theta0"], &[1.0])),
        ("fmi3SetFloat64", CsStep, |_, i| i.set_f64(&["energy"], &[1.0])),
        ("fmi3SetInt32", CsInstantiated, |_, i| i.set_i32(&["cpr0"], &[-5])),
        ("fmi3EnterInitializationMode", CsInstantiated, |_, i| i.enter_init(Some(0.0), 0.0, None)),
        ("fmi3EnterInitializationMode", CsInstantiated, |_, i| i.enter_init(Some(2.0), 0.0, None)),
        ("fmi3EnterInitializationMode", MeInstantiated, |_, i| i.enter_init(None, f64::NAN, None)),
        ("fmi3EnterInitializationMode", MeInstantiated, |_, i| i.enter_init(None, 1.0, Some(0.5))),
        ("fmi3DoStep", CsStep, |_, i| i.do_step(0.0, 0.0).status),
        ("fmi3DoStep", CsStep, |_, i| i.do_step(0.0, f64::NAN).status),
        ("fmi3DoStep", CsStep, |_, i| i.do_step(0.5, 1e-3).status),
        ("fmi3DoStep", CsStep, |_, i| i.do_step(f64::INFINITY, 1e-3).status),
        ("fmi3SetTime", MeContinuousTime, |_, i| i.set_time(f64::NAN)),
        ("fmi3SetContinuousStates", MeContinuousTime, |_, i| {
            let mut x = default_state(i.n_states);
            x[1] = f64::NAN;
            i.set_states(&x)
        }),
        ("fmi3SetContinuousStates", MeContinuousTime, |_, i| i.set_states(&vec![0.0; i.n_states - 1])),
        ("fmi3SetContinuousStates", MeContinuousTime, |_, i| i.set_states(&vec![0.0; i.n_states + 1])),
        ("fmi3GetContinuousStates", MeContinuousTime, |_, i| {
            let mut x = vec![0.0; i.n_states + 1];
            // SAFETY: live instance, n_states + 1 elements.
            unsafe { (api3().get_continuous_states)(i.c, x.as_mut_ptr(), x.len()) }
        }),
        ("fmi3GetEventIndicators", MeContinuousTime, |_, i| {
            let mut z = [0.0; 1];
            // SAFETY: live instance, 1 element.
            unsafe { (api3().get_event_indicators)(i.c, z.as_mut_ptr(), 1) }
        }),
        ("fmi3GetFloat64", CsStep, |_, i| {
            let v = [vr("theta0"), vr("theta1")];
            let mut out = [0.0; 2];
            // SAFETY: live instance; two elements each, one given as nValues.
            unsafe { (api3().get_float64)(i.c, v.as_ptr(), 2, out.as_mut_ptr(), 1) }
        }),
        ("fmi3GetInt32", CsStep, |_, i| {
            let v = [vr("theta0")];
            let mut out = [0];
            // SAFETY: live instance, one element.
            unsafe { (api3().get_int32)(i.c, v.as_ptr(), 1, out.as_mut_ptr(), 1) }
        }),
        ("fmi3GetDirectionalDerivative", CsStep, |_, i| i.directional(&["energy"], &["omega1"], &[f64::NAN]).0),
        ("fmi3GetAdjointDerivative", CsStep, |_, i| i.adjoint(&["energy"], &["omega1"], &[f64::INFINITY]).0),
        ("fmi3GetDirectionalDerivative", CsStep, |_, i| i.directional_vr(&[INPUT], &[vr("omega1")], &[1.0]).0),
        ("fmi3DeserializeFMUState", CsStep, |_, i| i.restore(&[0u8; 64])),
        ("fmi3DeserializeFMUState", CsStep, |_, i| {
            let mut b = i.serialized();
            b.truncate(b.len() - 1);
            i.restore(&b)
        }),
    ];
    if rig.structure.current_state {
        let five: Vec<Bad> = vec![
            ("fmi3SetFloat64", CsInstantiated, |r, i| i.set_f64_vr(&[r.vr(state_parameter(r))], &[0.0])),
            ("fmi3SetFloat64", MeInstantiated, |r, i| i.set_f64_vr(&[r.vr(state_parameter(r))], &[0.0])),
            ("fmi3SetFloat64", CsInstantiated, |r, i| i.set_f64_vr(&[r.vr(state_parameter(r))], &[-1.0])),
            ("fmi3SetFloat64", CsInstantiated, |r, i| i.set_f64_vr(&[r.vr(state_parameter(r))], &[f64::NAN])),
            ("fmi3SetFloat64", CsStep, |r, i| i.set_f64_vr(&[r.vr(state_parameter(r))], &[0.0])),
            ("fmi3SetFloat64", CsInstantiated, |r, i| i.set_f64_vr(&[r.vr("current")], &[f64::NAN])),
            ("fmi3SetFloat64", CsStep, |r, i| i.set_f64_vr(&[r.vr("current")], &[0.5])),
            ("fmi3SetFloat64", MeContinuousTime, |r, i| i.set_f64_vr(&[r.vr("current")], &[0.5])),
            ("fmi3SetFloat64", CsStep, |r, i| i.set_f64_vr(&[r.vr("der(current)")], &[1.0])),
            ("fmi3SetContinuousStates", MeContinuousTime, |_, i| {
                let mut x = default_state(i.n_states);
                x[furuta_model::CURRENT] = f64::INFINITY;
                i.set_states(&x)
            }),
            ("fmi3GetDirectionalDerivative", CsStep, |r, i| {
                i.directional_vr(&[r.vr("der(current)")], &[r.vr("current")], &[f64::NAN]).0
            }),
        ];
        cases.extend(five);
    }
    let mut n = cases.len();
    for (name, state, call) in cases {
        let inst = reach(rig, state);
        let before = inst.serialized();
        let s = call(rig, &inst);
        assert_logged_error(&inst, s, name);
        assert_eq!(inst.serialized(), before, "{name} in {state:?}");
    }
    // Time that only moves forward (FMI 3.0 §3.2.1): fmi3SetTime before the start time, the
    // second-last fmi3CompletedIntegratorStep or the last event mode is refused.
    let backward = |inst: &Instance3, t: f64, bound: &str| {
        let before = inst.serialized();
        assert_logged_error(inst, inst.set_time(t), "fmi3SetTime");
        assert!(inst.log.last().text.contains(bound), "fmi3SetTime({t}): {}", inst.log.last().text);
        assert_eq!(inst.serialized(), before, "fmi3SetTime({t})");
    };
    backward(&reach(rig, MeEvent), -1.0, "the start time");
    let inst = reach(rig, MeContinuousTime);
    backward(&inst, -1.0, "the start time");
    for t in [0.1, 0.2, 0.3] {
        assert_eq!(inst.set_time(t), OK);
        assert_eq!(inst.completed_integrator_step().0, OK);
    }
    backward(&inst, 0.15, "the second-last completed integrator step");
    assert_eq!(inst.set_time(0.4), OK);
    assert_eq!(inst.enter_event_mode(), OK);
    backward(&inst, 0.35, "the last event mode");
    assert_eq!(inst.set_time(0.4), OK, "the last event's time itself");
    n += 4;
    // The serialized states of every other FMU of this library (another drive, or the motor
    // current a state in one and not in the other): refused, naming what they are.
    let inst = reach(rig, CsStep);
    let before = inst.serialized();
    for other in Rig::all().iter().filter(|o| o.structure != rig.structure) {
        let bytes = reach(other, CsStep).serialized();
        assert_logged_error(&inst, inst.restore(&bytes), "fmi3DeserializeFMUState");
        assert_eq!(inst.serialized(), before, "the {} FMU's state in the {} FMU", other.structure, rig.structure);
        n += 1;
    }
    n
}
