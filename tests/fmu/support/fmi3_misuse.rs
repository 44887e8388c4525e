//! The FMI 3.0 misuse catalogue: every fmi3 function in every state of both interfaces, NULL
//! and foreign pointers, calls after an error, bad values and lengths. Each group function
//! runs its cases on each FMU of [`Rig::all`] (the torque FMU, the current- and voltage-drive
//! FMUs, and those two with the motor current as a fifth state: a current loop wc > 0, a
//! motor inductance Lm > 0) and returns the number of cases it ran; its `_on` variant runs
//! them on one FMU. `tests/fmu/fmi3_misuse.rs` runs them one test per group and
//! `tests/fmu/valgrind.rs` under valgrind.
//!
//! A refused call must return fmi3Error, log an error that names the function, and leave the
//! instance's serialized state byte for byte as it was; an allowed one must return fmi3OK and
//! lead to the state the FMI 3.0 state machine says. The state is recognised by
//! [`probe`]: which of a few calls the instance accepts, each undone through an FMU state.
#![allow(dead_code, clippy::unwrap_used)]

use super::fmi3::{Instance3, Kind, Options3, api3};
use super::fmu::{ERROR, OK, vr};
use super::misuse::{INPUT, Rig, per_rig};
use std::ffi::{c_char, c_int, c_void};

/// The states of the FMI 3.0 state machines this FMU has (Co-Simulation without event mode).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    CsInstantiated,
    CsInitialization,
    CsStep,
    /// Step mode after an fmi3DoStep that returned fmi3Discard.
    CsStepFailed,
    CsTerminated,
    MeInstantiated,
    MeInitialization,
    MeEvent,
    MeContinuousTime,
    MeTerminated,
}

use State::*;

/// Every state.
pub const STATES: [State; 10] = [
    CsInstantiated,
    CsInitialization,
    CsStep,
    CsStepFailed,
    CsTerminated,
    MeInstantiated,
    MeInitialization,
    MeEvent,
    MeContinuousTime,
    MeTerminated,
];

impl State {
    fn is_cs(self) -> bool {
        matches!(self, CsInstantiated | CsInitialization | CsStep | CsStepFailed | CsTerminated)
    }
    fn instantiated(self) -> bool {
        matches!(self, CsInstantiated | MeInstantiated)
    }
    fn initialization(self) -> bool {
        matches!(self, CsInitialization | MeInitialization)
    }
    fn terminated(self) -> bool {
        matches!(self, CsTerminated | MeTerminated)
    }
    /// fmi3Get* is allowed.
    fn get(self) -> bool {
        !self.instantiated()
    }
    /// fmi3Set* of an input is allowed.
    fn set(self) -> bool {
        !matches!(self, CsStepFailed | CsTerminated | MeTerminated)
    }
    /// The Model Exchange reads (states, derivatives, event indicators).
    fn me_read(self) -> bool {
        matches!(self, MeInitialization | MeEvent | MeContinuousTime | MeTerminated)
    }
}

/// The fmi3 instantiation options of the FMU `rig` (its token and resources, logging on).
pub fn options(rig: &Rig, kind: Kind) -> Options3 {
    Options3 {
        token: Some(rig.guid.clone()),
        resource_path: rig.resource_path(),
        n_states: rig.structure.n_states(),
        ..Options3::new(kind)
    }
}

/// The cases `group` ran on all the FMUs of [`Rig::all`].
fn on_all(group: impl Fn(&Rig) -> usize) -> usize {
    per_rig(group).iter().map(|(_, n)| n).sum()
}

/// A new instance of the FMU `rig`.
pub fn instance(rig: &Rig, kind: Kind) -> Instance3 {
    Instance3::with(options(rig, kind)).map_err(|l| l.messages()).expect("fmi3 instantiation")
}

/// A new instance of the FMU `rig` in `state` (at t = 0).
pub fn reach(rig: &Rig, state: State) -> Instance3 {
    let kind = if state.is_cs() { Kind::CoSimulation } else { Kind::ModelExchange };
    let inst = instance(rig, kind);
    if state == CsStepFailed {
        // An absurd input (through a drive whose limit is raised to pass it on): the
        // integrator gives up.
        let limit = match rig.kind {
            furuta_model::DriveKind::Torque => None,
            furuta_model::DriveKind::Current => Some("i_max"),
            furuta_model::DriveKind::Voltage => Some("v_max"),
        };
        if let Some(limit) = limit {
            assert_eq!(inst.set_f64_vr(&[rig.vr(limit)], &[1e300]), OK);
        }
        assert_eq!(inst.set_f64_vr(&[INPUT], &[1e300]), OK);
    }
    if state.instantiated() {
        return inst;
    }
    assert_eq!(inst.enter_init(None, 0.0, None), OK);
    if state.initialization() {
        return inst;
    }
    assert_eq!(inst.exit_init(), OK);
    match state {
        CsStepFailed => assert_eq!(inst.do_step(0.0, 1.0).status, super::fmu::DISCARD),
        MeContinuousTime => assert_eq!(inst.enter_continuous_time_mode(), OK),
        CsTerminated | MeTerminated => assert_eq!(inst.terminate(), OK),
        _ => {}
    }
    inst
}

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
fn default_state(n: usize) -> Vec<f64> {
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
        super::fmi3::assert_logged_error(&inst, s, name);
        assert_eq!(inst.serialized(), before, "{name} in {state:?}");
    }
    // The serialized states of every other FMU of this library (another drive, or the motor
    // current a state in one and not in the other): refused, naming what they are.
    let inst = reach(rig, CsStep);
    let before = inst.serialized();
    for other in Rig::all().iter().filter(|o| o.structure != rig.structure) {
        let bytes = reach(other, CsStep).serialized();
        super::fmi3::assert_logged_error(&inst, inst.restore(&bytes), "fmi3DeserializeFMUState");
        assert_eq!(inst.serialized(), before, "the {} FMU's state in the {} FMU", other.structure, rig.structure);
        n += 1;
    }
    n
}

/// fmi3InstantiateCoSimulation / ModelExchange with each argument wrong (NULL, empty, another
/// token, the token of another FMU of this library, eventModeUsed, a resource path with a bad
/// parameter file): NULL and a logged reason; [`instantiate_arguments_on`] on every FMU of
/// [`Rig::all`].
pub fn instantiate_arguments() -> usize {
    on_all(instantiate_arguments_on)
}

/// [`instantiate_arguments`] on the FMU `rig`: its token and resources with one argument wrong;
/// the token of every other FMU of this library with these resources; without resources the
/// torque FMU is Table I's and every other FMU's token is refused.
pub fn instantiate_arguments_on(rig: &Rig) -> usize {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join(furuta_fmu::PARAMETER_FILE), format!("{}m1 = -1\n", rig.toml)).unwrap();
    let bad_dir = format!("{}/", dir.path().display());
    let mut cases = 0;
    for kind in [Kind::CoSimulation, Kind::ModelExchange] {
        let base = || options(rig, kind);
        let mut wrong: Vec<Options3> = vec![
            Options3 { name: None, ..base() },
            Options3 { name: Some(String::new()), ..base() },
            Options3 { token: None, ..base() },
            Options3 { token: Some(String::new()), ..base() },
            Options3 { token: Some(rig.guid.to_uppercase()), ..base() },
            Options3 { resource_path: Some(bad_dir.clone()), ..base() },
            Options3 { event_mode_used: kind == Kind::CoSimulation, token: None, ..base() },
        ];
        for other in Rig::all().iter().filter(|o| o.structure != rig.structure) {
            wrong.push(Options3 { token: Some(other.guid.clone()), ..base() });
        }
        for o in wrong {
            let log = Instance3::with(o).err().expect("refused");
            let m = log.last();
            assert_eq!(m.status, ERROR);
            assert!(m.text.starts_with("fmi3Instantiate"), "{m:?}");
            cases += 1;
        }
        // Without a logger the refusal is silent, and nothing crashes.
        assert!(Instance3::with(Options3 { with_logger: false, token: None, ..base() }).is_err());
        // A missing or empty resource path and an unreadable URI-like one: Table I for the
        // torque FMU; the token of an FMU packed with a drive names parameters not found there.
        for path in [None, Some(String::new()), Some("file:///nonexistent/".to_string())] {
            let made = Instance3::with(Options3 { resource_path: path.clone(), ..base() });
            if rig.toml.is_empty() {
                let inst = made.map_err(|l| l.messages()).unwrap();
                assert_eq!(inst.enter_init(None, 0.0, None), OK);
                assert_eq!(inst.f64s(&["m1"]), [furuta_model::table1().m1]);
            } else {
                let log =
                    made.err().unwrap_or_else(|| panic!("the {} FMU without its resources {path:?}", rig.structure));
                assert!(log.last().text.starts_with("fmi3Instantiate"), "{:?}", log.last());
            }
            cases += 1;
        }
        cases += 1;
    }
    cases
}

/// Instances created and freed `cycles` times in both interfaces, each stepped or evaluated
/// once, taking the FMUs of [`Rig::all`] in turn.
pub fn instantiate_free_cycles(cycles: usize) {
    let rigs = Rig::all();
    for k in 0..cycles {
        let kind = if k % 2 == 0 { Kind::CoSimulation } else { Kind::ModelExchange };
        let inst = instance(&rigs[(k / 2) % rigs.len()], kind);
        assert_eq!(inst.enter_init(None, 0.0, None), OK);
        assert_eq!(inst.exit_init(), OK);
        if kind == Kind::CoSimulation {
            assert_eq!(inst.do_step(0.0, 1e-3).status, OK);
        } else {
            assert_eq!(inst.derivatives_n().0, OK);
        }
    }
}
