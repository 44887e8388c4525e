//! The FMU misuse catalogue: what an importer can do wrong, through the real C ABI.
//!
//! Shared by `tests/fmu/misuse.rs` (one test per group), `tests/fmu/valgrind.rs`
//! (the whole catalogue under memcheck) and `tests/fmu/misuse_memory.rs`; needs
//! the module `fmu` beside it. Every group function runs its cases on each FMU of
//! [`Rig::all`] (the torque FMU and the FMUs of a current and of a voltage drive, whose
//! input at value reference 1 is the drive's command, each without and with the motor
//! current as a fifth state: wc > 0, Lm > 0), asserts the documented status
//! of each and that the instance is still usable where the standard allows, and
//! returns the number of cases it ran; its `_on` variant runs them on one FMU.
//!
//! The states are those of the FMI 2.0 Co-Simulation state machine (FMI 2.0.4
//! §4.2.4, the table of allowed calls per state; the masks of the reference
//! `fmuTemplate.h` encode the same table). This FMU steps synchronously, so
//! stepInProgress and stepCanceled never occur: fmi2CancelStep is refused in
//! every state. An fmi2Error from a rejected call changes nothing (see
//! `fmu/src/instance/`), so "error" is the state the instance was in before;
//! fmi2Fatal is only reached through a caught panic, which no C-ABI input
//! provokes: the unit test `every_export_after_a_panic_returns_fatal` in
//! `fmu/src/boundary.rs` covers it.
#![allow(dead_code, clippy::unwrap_used)]

use super::fmu::{self, Callbacks, DISCARD, ERROR, Instance, InstantiateOptions, OK, api, vr};
use furuta_fmu::{Defaults, Structure, VarType, Variable, serialized_size, variables_for};
use furuta_model::{
    DriveKind, DriveParameterId, Excitation, ParameterFile, Pulse, Tolerances, simulate_with_current,
    simulate_with_drive,
};
use std::ffi::{CStr, CString, c_char, c_int, c_void};

/// The value reference of the input in every FMU of this library: the torque `tau`
/// [N·m], the current command `current_command` [A] or the voltage `voltage` [V].
pub const INPUT: u32 = 1;

/// The parameter file of the current-drive FMU: Table I on a servo drive with
/// km = 0.05 N·m/A and i_max = 2.5 A.
pub const CURRENT_RIG: &str = "drive = \"current\"\nkm = 0.05\ni_max = 2.5\n";
/// The parameter file of the voltage-drive FMU: Table I on a DC motor with
/// km = 0.05 N·m/A, Rm = 2 Ω and v_max = 12 V.
pub const VOLTAGE_RIG: &str = "drive = \"voltage\"\nkm = 0.05\nRm = 2.0\nv_max = 12.0\n";
/// The parameter file of the current-loop FMU (the motor current a state): [`CURRENT_RIG`]
/// with a loop bandwidth wc = 200 rad/s.
pub const CURRENT_LOOP_RIG: &str = "drive = \"current\"\nkm = 0.05\ni_max = 2.5\nwc = 200.0\n";
/// The parameter file of the FMU of a motor with inductance (the motor current a state):
/// [`VOLTAGE_RIG`] with Lm = 1 mH (Lm/Rm = 0.5 ms).
pub const INDUCTANCE_RIG: &str = "drive = \"voltage\"\nkm = 0.05\nRm = 2.0\nLm = 1e-3\nv_max = 12.0\n";

/// An FMU the catalogue runs on: the torque FMU (no resources: Table I), or an FMU packed
/// with a parameter file that names a drive, whose resources folder this owns.
pub struct Rig {
    /// The drive, which sets the FMU's input, variables and state format.
    pub kind: DriveKind,
    /// The drive and whether the motor current is a state: the FMU's variable table, GUID
    /// and state format.
    pub structure: Structure,
    /// The parameter file's text (empty for the torque FMU).
    pub toml: &'static str,
    /// The fmuResourceLocation (a file URI of the folder with parameters.toml), if any.
    pub uri: Option<String>,
    /// The FMU's GUID.
    pub guid: String,
    /// The folder `uri` names, removed on drop.
    _dir: Option<tempfile::TempDir>,
}

impl Rig {
    /// The torque FMU with the Table I defaults.
    pub fn torque() -> Rig {
        let structure = Structure::from(DriveKind::Torque);
        Rig { kind: DriveKind::Torque, structure, toml: "", uri: None, guid: furuta_fmu::guid(), _dir: None }
    }

    /// The FMU packed with the parameter file `toml`.
    pub fn packed(toml: &'static str) -> Rig {
        let file = ParameterFile::with_current_from_toml_str(toml).unwrap();
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join(furuta_fmu::PARAMETER_FILE), toml).unwrap();
        let uri = format!("file://{}/", dir.path().display());
        let guid = furuta_fmu::guid_for(&Defaults::from_file(&file));
        let structure = Structure::from(&file.drive);
        Rig { kind: file.drive.kind, structure, toml, uri: Some(uri), guid, _dir: Some(dir) }
    }

    /// The five FMUs of the catalogue: torque, [`CURRENT_RIG`], [`VOLTAGE_RIG`], and with the
    /// motor current as a state [`CURRENT_LOOP_RIG`], [`INDUCTANCE_RIG`].
    pub fn all() -> [Rig; 5] {
        [
            Rig::torque(),
            Rig::packed(CURRENT_RIG),
            Rig::packed(VOLTAGE_RIG),
            Rig::packed(CURRENT_LOOP_RIG),
            Rig::packed(INDUCTANCE_RIG),
        ]
    }

    /// The folder with this FMU's parameters.toml as a plain path (FMI 3.0's resourcePath),
    /// if it has one.
    pub fn resource_path(&self) -> Option<String> {
        self._dir.as_ref().map(|d| format!("{}/", d.path().display()))
    }

    /// The instantiation options of this FMU (Co-Simulation, logging on).
    pub fn options(&self) -> InstantiateOptions<'static> {
        InstantiateOptions { resource_location: self.uri.clone(), guid: self.guid.clone(), ..Default::default() }
    }

    /// A new Co-Simulation instance of this FMU.
    pub fn instance(&self) -> Instance {
        Instance::with(self.options()).map_err(|log| log.messages()).expect("fmi2Instantiate")
    }

    /// An instance set up (tolerance if given, start 0, stop if given) and initialized.
    pub fn initialized(&self, tolerance: Option<f64>, stop: Option<f64>) -> Instance {
        let inst = self.instance();
        assert_eq!(inst.setup(tolerance, 0.0, stop), OK);
        assert_eq!(inst.enter_init(), OK);
        assert_eq!(inst.exit_init(), OK);
        inst
    }

    /// Every variable of this FMU.
    pub fn variables(&self) -> &'static [Variable] {
        variables_for(self.structure)
    }

    /// The value reference of the variable `name` of this FMU.
    pub fn vr(&self, name: &str) -> u32 {
        let v = self.variables().iter().find(|v| v.name == name);
        v.unwrap_or_else(|| panic!("the {} FMU has no variable {name}", self.structure)).value_reference
    }

    /// Sets the Real variables `names` of `inst` (an instance of this FMU) to `values`.
    pub fn set(&self, inst: &Instance, names: &[&str], values: &[f64]) -> c_int {
        let vrs: Vec<u32> = names.iter().map(|n| self.vr(n)).collect();
        inst.set_real_vr(&vrs, values)
    }

    /// The length of this FMU's serialized state [bytes].
    pub fn size(&self) -> usize {
        serialized_size(self.structure)
    }

    /// An input that moves the arm about as the paper's pulse does: 0.17 N·m, or the
    /// command that gives about 0.1 N·m through the drive (2 A, 6 V).
    pub fn amplitude(&self) -> f64 {
        match self.kind {
            DriveKind::Torque => 0.17,
            DriveKind::Current => 2.0,
            DriveKind::Voltage => 6.0,
        }
    }

    /// Makes the next step of `inst` (an instance of this FMU, before initialization)
    /// fail: an absurd input of 1e300 (for a drive with its limit raised to 1e300, so
    /// that the drive passes it on), so that the integrator gives up.
    pub fn absurd_input(&self, inst: &Instance) {
        let limit = match self.kind {
            DriveKind::Torque => None,
            DriveKind::Current => Some("i_max"),
            DriveKind::Voltage => Some("v_max"),
        };
        if let Some(limit) = limit {
            assert_eq!(self.set(inst, &[limit], &[1e300]), OK);
        }
        assert_eq!(inst.set_real_vr(&[INPUT], &[1e300]), OK);
    }

    /// The model's own solution (furuta-model, tolerance 1e-12) of this FMU's rig driven by
    /// `amplitude` on [0, 0.2 s), then 0, from hanging at rest: the state (θ0, θ̇0, θ1, θ̇1)
    /// at `t` [s].
    pub fn simulated(&self, amplitude: f64, t: f64) -> [f64; 4] {
        let file = ParameterFile::with_current_from_toml_str(self.toml).unwrap();
        let pulse = Excitation::Pulse(Pulse { amplitude, start: 0.0, duration: 0.2 });
        let tol = Tolerances::uniform(1e-12).unwrap();
        let x0 = [0.0, 0.0, std::f64::consts::PI, 0.0];
        if self.structure.current_state {
            // The five-state model, from the motor current at rest.
            let y0 = [x0[0], x0[1], x0[2], x0[3], furuta_model::LOOP_INITIAL_CURRENT];
            let (traj, _) = simulate_with_current(&file.parameters, &file.drive, y0, &pulse, t, t, tol).unwrap();
            return *traj.x.last().unwrap();
        }
        let traj = simulate_with_drive(&file.parameters, &file.drive, x0, &pulse, t, t, tol).unwrap();
        *traj.x.last().unwrap()
    }
}

/// Runs `group` on each FMU of [`Rig::all`]; returns (structure, cases) for each.
pub fn per_rig(group: impl Fn(&Rig) -> usize) -> Vec<(Structure, usize)> {
    Rig::all().iter().map(|rig| (rig.structure, group(rig))).collect()
}

/// The total of [`per_rig`].
fn on_all(group: impl Fn(&Rig) -> usize) -> usize {
    per_rig(group).iter().map(|(_, n)| n).sum()
}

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

/// How heavy the catalogue is: `full` for the test suite, `light` under valgrind.
#[derive(Debug, Clone, Copy)]
pub struct Scale {
    /// fmi2Instantiate/fmi2FreeInstance cycles.
    pub cycles: u32,
    /// Whether to run all three 1e6 s steps (each about a million integrator steps
    /// before the step budget gives up) on every FMU; without, only the one at rest
    /// with its stop time on it, which reaches the same fmi2Discard, on the torque FMU.
    pub long_steps: bool,
    /// Threads in the concurrency case.
    pub threads: usize,
    /// Communication steps per thread.
    pub thread_steps: u32,
}

impl Scale {
    pub const FULL: Scale = Scale { cycles: 10_000, long_steps: true, threads: 8, thread_steps: 1500 };
    pub const LIGHT: Scale = Scale { cycles: 300, long_steps: false, threads: 8, thread_steps: 100 };
}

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

fn get_state(inst: &Instance) -> *mut c_void {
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

/// Instantiates with raw arguments; the returned component (maybe NULL) is the caller's.
///
/// # Safety
/// The pointers must be NULL or valid as fmi2Instantiate requires.
pub unsafe fn instantiate_raw(
    name: *const c_char,
    fmu_type: c_int,
    guid: *const c_char,
    location: *const c_char,
    callbacks: *const Callbacks,
) -> *mut c_void {
    // SAFETY: forwarded from the caller.
    unsafe { (api().instantiate)(name, fmu_type, guid, location, callbacks, 0, 1) }
}

/// Runs a short experiment and provokes an error on a raw component, then frees it.
fn exercise_and_free(c: *mut c_void, context: &str) {
    assert!(!c.is_null(), "{context}: fmi2Instantiate returned NULL");
    let a = api();
    // SAFETY: `c` is a live component; the arrays are valid; freed at the end.
    unsafe {
        assert_eq!((a.setup_experiment)(c, 0, 0.0, 0.0, 1, 0.01), OK, "{context}");
        assert_eq!((a.enter_initialization_mode)(c), OK, "{context}");
        assert_eq!((a.exit_initialization_mode)(c), OK, "{context}");
        assert_eq!((a.do_step)(c, 0.0, 0.01, 1), OK, "{context}");
        assert_eq!((a.do_step)(c, 0.01, 0.01, 1), ERROR, "{context}: past the stop time, logged without a logger");
        let mut t = [0.0];
        assert_eq!((a.get_real)(c, [vr("time")].as_ptr(), 1, t.as_mut_ptr()), OK);
        assert_eq!(t, [0.01], "{context}");
        (a.free_instance)(c);
    }
}

/// fmi2Instantiate with wrong arguments: refused (NULL, with a logged reason
/// where a logger exists) or, where the standard lets the FMU cope, a usable instance.
pub fn instantiate_arguments() -> usize {
    on_all(instantiate_arguments_on)
}

/// [`instantiate_arguments`] on `rig`, and the GUIDs of the other FMUs with `rig`'s resources.
pub fn instantiate_arguments_on(rig: &Rig) -> usize {
    let mut cases = 0;
    let guid = CString::new(rig.guid.as_str()).unwrap();
    let location = rig.uri.as_deref().map(|u| CString::new(u).unwrap());
    let loc = location.as_ref().map_or(std::ptr::null(), |l| l.as_ptr());
    let log = Box::new(fmu::Log::default());
    let env = (&raw const *log).cast_mut().cast::<c_void>();
    let full = Callbacks {
        logger: Some(fmu::logger),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: env,
    };
    // Refused: the GUID of another FMU of this library (another drive's interface) with these resources.
    for other in Rig::all().iter().filter(|o| o.structure != rig.structure) {
        let g = CString::new(other.guid.as_str()).unwrap();
        log.clear();
        // SAFETY: valid strings and callbacks.
        let c = unsafe { instantiate_raw(c"a".as_ptr(), 1, g.as_ptr(), loc, &full) };
        assert!(c.is_null(), "the {} FMU's GUID with the {} FMU's resources", other.structure, rig.structure);
        assert!(log.last().text.contains("fmuGUID"), "{:?}", log.last());
        cases += 1;
    }
    // Refused: another GUID in every spelling an importer could get wrong, another type.
    let upper = guid.to_str().unwrap().to_uppercase();
    let bare = guid.to_str().unwrap().trim_matches(['{', '}']).to_string();
    let spaced = format!("{} ", guid.to_str().unwrap());
    let long = "{".repeat(10_000);
    for g in [upper.as_str(), bare.as_str(), spaced.as_str(), "{}", "x", long.as_str()] {
        let g = CString::new(g).unwrap();
        log.clear();
        // SAFETY: valid strings and callbacks.
        let c = unsafe { instantiate_raw(c"a".as_ptr(), 1, g.as_ptr(), loc, &full) };
        assert!(c.is_null(), "GUID {g:?}");
        assert!(log.last().text.contains("fmuGUID"), "{:?}", log.last());
        cases += 1;
    }
    for t in [-1, 2, c_int::MAX, c_int::MIN] {
        // SAFETY: as above.
        let c = unsafe { instantiate_raw(c"a".as_ptr(), t, guid.as_ptr(), loc, &full) };
        assert!(c.is_null(), "fmuType {t}");
        assert!(log.last().text.contains("fmuType"));
        cases += 1;
    }
    // NULL or empty names, with and without callbacks: refused, never a crash.
    let no_logger = Callbacks { logger: None, ..full };
    for (name, callbacks) in [
        (std::ptr::null(), std::ptr::null()),
        (c"".as_ptr(), std::ptr::null()),
        (std::ptr::null(), &raw const no_logger),
        (c"".as_ptr(), &raw const full),
    ] {
        // SAFETY: NULL or valid strings and callbacks.
        let c = unsafe { instantiate_raw(name, 1, guid.as_ptr(), loc, callbacks) };
        assert!(c.is_null());
        cases += 1;
    }
    // SAFETY: as above; every argument NULL.
    let c = unsafe { instantiate_raw(std::ptr::null(), 1, std::ptr::null(), std::ptr::null(), std::ptr::null()) };
    assert!(c.is_null());
    cases += 1;
    // Usable: a NULL functions pointer, a NULL logger, NULL allocateMemory/freeMemory
    // (the FMU uses neither), a stepFinished it never calls, a NULL environment.
    unsafe extern "C" fn step_finished(_: *mut c_void, _: c_int) {
        panic!("fmi2DoStep is synchronous: stepFinished must never be called");
    }
    unsafe extern "C" fn allocate(_: usize, _: usize) -> *mut c_void {
        std::ptr::null_mut()
    }
    unsafe extern "C" fn free(_: *mut c_void) {}
    for (what, callbacks) in [
        ("NULL functions", std::ptr::null()),
        ("NULL logger", &raw const no_logger),
        ("NULL allocateMemory/freeMemory", &raw const full),
        (
            "an allocator that always fails",
            &Callbacks {
                allocate_memory: Some(allocate),
                free_memory: Some(free),
                step_finished: Some(step_finished),
                ..full
            } as *const _,
        ),
        (
            "logger with NULL environment",
            &Callbacks { component_environment: std::ptr::null_mut(), logger: None, ..full } as *const _,
        ),
    ] {
        // SAFETY: as above.
        let c = unsafe { instantiate_raw(c"raw".as_ptr(), 1, guid.as_ptr(), loc, callbacks) };
        exercise_and_free(c, what);
        cases += 1;
    }
    // The callbacks struct is copied: the caller may drop it right after fmi2Instantiate.
    let temporary = Box::new(Callbacks { logger: Some(fmu::logger), ..full });
    // SAFETY: as above; the struct is freed before the component is used.
    let c = unsafe { instantiate_raw(c"copied".as_ptr(), 1, guid.as_ptr(), loc, &*temporary) };
    drop(temporary);
    log.clear();
    exercise_and_free(c, "callbacks freed after fmi2Instantiate");
    assert!(log.messages().iter().any(|m| m.text.contains("past the stop time")), "the copied logger still works");
    cases += 1;
    // The name is copied too.
    let name = CString::new("short-lived").unwrap();
    // SAFETY: as above; the name is freed before the component is used.
    let c = unsafe { instantiate_raw(name.as_ptr(), 1, guid.as_ptr(), loc, &full) };
    drop(name);
    log.clear();
    exercise_and_free(c, "name freed after fmi2Instantiate");
    assert_eq!(log.last().instance, "short-lived");
    cases += 1;
    cases
}

/// Odd fmuResourceLocation values: every spelling of a local file URI finds the
/// parameter file; anything else falls back to Table I with a note (which a drive
/// FMU's GUID then refuses: Table I is the torque FMU); a location whose file cannot
/// be read is refused with the reason. Never a crash.
pub fn resource_locations() -> usize {
    on_all(resource_locations_on)
}

/// [`resource_locations`] for the FMU of `rig`'s drive, packed with `rig`'s file and m1 = 0.05 kg.
pub fn resource_locations_on(rig: &Rig) -> usize {
    let mut cases = 0;
    let dir = tempfile::tempdir().unwrap();
    let res = dir.path().join("res dir ü");
    std::fs::create_dir(&res).unwrap();
    let toml = format!("{}m1 = 0.05\n", rig.toml);
    std::fs::write(res.join("parameters.toml"), &toml).unwrap();
    let guid = furuta_fmu::guid_for(&Defaults::from_file(&ParameterFile::with_current_from_toml_str(&toml).unwrap()));
    let path = res.to_str().unwrap().to_string();
    let encode_all = |s: &str, upper: bool| -> String {
        // Every byte but the slashes, which would otherwise read as part of a host name.
        s.bytes()
            .map(|b| match (b, upper) {
                (b'/', _) => "/".to_string(),
                (_, true) => format!("%{b:02X}"),
                (_, false) => format!("%{b:02x}"),
            })
            .collect()
    };
    let encode_some = |s: &str| s.replace(' ', "%20").replace('ü', "%C3%BC");
    let m1 = |loc: Option<&str>| -> Result<f64, String> {
        let opts =
            InstantiateOptions { resource_location: loc.map(str::to_string), guid: guid.clone(), ..Default::default() };
        match Instance::with(opts) {
            Ok(inst) => {
                assert_eq!(inst.setup(None, 0.0, None), OK);
                assert_eq!(inst.enter_init(), OK);
                Ok(inst.real(&["m1"])[0])
            }
            Err(log) => Err(log.last().text),
        }
    };
    let finds = [
        format!("file:{path}"),
        format!("file:{path}/"),
        format!("file://{path}"),
        format!("file://{path}/"),
        format!("file://localhost{path}"),
        format!("file://LOCALHOST{path}/"),
        format!("FILE://{path}"),
        format!("file:{}", encode_some(&path)),
        format!("file://{}", encode_all(&path, true)),
        format!("file://{}/", encode_all(&path, false)),
        format!("file://{}/./", path),
        format!("file://{}/../{}", path, res.file_name().unwrap().to_str().unwrap()),
    ];
    for loc in &finds {
        assert_eq!(m1(Some(loc)), Ok(0.05), "{loc}");
        cases += 1;
    }
    let defaults = [
        None,
        Some(String::new()),
        Some("file:".into()),
        Some("file:/".into()),
        Some("file://".into()),
        Some("file:///".into()),
        Some("file:relative/resources".into()),
        Some("file:./resources".into()),
        Some("resources".into()),
        Some(path.clone()),
        Some("https://example.invalid/resources/".into()),
        Some(format!("file://otherhost{path}")),
        Some(format!("file:{path}%")),
        Some(format!("file:{path}%zz")),
        Some(format!("file:{}%FF", path)),
        Some("C:\\Temp\\resources".into()),
        Some("file:///C:/Temp/resources".into()),
        Some("\u{1F600}".into()),
    ];
    for loc in &defaults {
        match rig.kind {
            DriveKind::Torque => assert_eq!(m1(loc.as_deref()), Ok(0.038), "{loc:?}: Table I"),
            _ => {
                let e = m1(loc.as_deref()).expect_err("Table I is not a drive FMU");
                assert!(e.starts_with("fmi2Instantiate") && e.contains("fmuGUID"), "{loc:?}: {e}");
            }
        }
        cases += 1;
    }
    // A location the file system cannot read: refused, naming it.
    let a_file = dir.path().join("not-a-dir");
    std::fs::write(&a_file, "").unwrap();
    for loc in
        [format!("file://{}", a_file.display()), format!("file:{path}%00x"), format!("file:///{}", "d/".repeat(3000))]
    {
        let e = m1(Some(&loc)).expect_err(&loc);
        assert!(e.starts_with("fmi2Instantiate") && e.contains("parameters.toml"), "{loc}: {e}");
        cases += 1;
    }
    cases
}

/// Communication steps of 1e-12 s and 1e6 s, with and without a stop time.
pub fn extreme_steps(scale: Scale) -> usize {
    on_all(|rig| extreme_steps_on(rig, scale))
}

/// [`extreme_steps`] on `rig`.
pub fn extreme_steps_on(rig: &Rig, scale: Scale) -> usize {
    let mut cases = 0;
    let finite = |inst: &Instance, context: &str| {
        let v = inst.real(&["time", "theta0", "omega0", "theta1", "omega1", "energy"]);
        assert!(v.iter().all(|x| x.is_finite()), "{context}: {v:?}");
        v
    };
    // 1e-12 s steps, no stop time: the time is origin + n·h, no drift.
    let inst = rig.initialized(None, None);
    assert_eq!(inst.set_real_vr(&[INPUT], &[rig.amplitude()]), OK);
    for k in 0..1000 {
        assert_eq!(inst.do_step(f64::from(k) * 1e-12, 1e-12), OK, "step {k}");
    }
    assert_eq!(finite(&inst, "1e-12")[0], 1000.0 * 1e-12);
    cases += 1;
    // 1e-12 s steps up to a stop time of 5e-12 s: the fifth lands on it, the sixth is refused.
    let inst = rig.initialized(None, Some(5e-12));
    for k in 0..5 {
        assert_eq!(inst.do_step(f64::from(k) * 1e-12, 1e-12), OK);
    }
    assert_eq!(inst.do_step(5e-12, 1e-12), ERROR);
    assert_eq!(inst.real(&["time"]), [5e-12]);
    cases += 2;
    // A subnormal step.
    let inst = rig.initialized(None, None);
    assert_eq!(inst.do_step(0.0, f64::from_bits(1)), OK);
    assert!(finite(&inst, "subnormal")[0] <= 1e-300);
    cases += 1;
    // 1e6 s in one step, hanging at rest or moving, with and without a stop time on it:
    // the pendulum's period (0.8 s) bounds the integrator's stable step, so one call
    // would need more than its budget of 1e6 steps: fmi2Discard, the step's start kept,
    // stepFailed (from where fmi2SetFMUstate or fmi2Reset go on). Never a hang, never NaN.
    let moving = [false, true];
    for (stop, moving) in [(None, moving[0]), (Some(1e6), moving[0]), (None, moving[1])] {
        if !scale.long_steps && (moving || stop.is_none() || rig.kind != DriveKind::Torque) {
            continue;
        }
        let context = format!("1e6 s, stop {stop:?}, moving {moving}");
        let inst = rig.initialized(None, stop);
        assert_eq!(inst.set_real_vr(&[INPUT], &[if moving { rig.amplitude() } else { 0.0 }]), OK);
        let before = inst.state();
        let (saved_status, mut saved) = inst.get_fmu_state();
        assert_eq!(saved_status, OK);
        match inst.do_step(0.0, 1e6) {
            DISCARD => {
                assert_eq!(inst.state(), before, "{context}");
                probe(&inst, Sf, &context);
                assert_eq!(inst.set_fmu_state(saved), OK);
                assert_eq!(inst.do_step(0.0, 1e-3), OK, "{context}: going on from the saved state");
            }
            s => {
                assert_eq!(s, OK, "{context}");
                assert_eq!(finite(&inst, &context)[0], 1e6);
            }
        }
        assert_eq!(inst.free_fmu_state(&mut saved), OK);
        cases += 1;
    }
    // 1e6 s with a stop time before it: refused, nothing changed.
    let inst = rig.initialized(None, Some(3.0));
    assert_eq!(inst.do_step(0.0, 1e6), ERROR);
    assert_eq!(inst.real(&["time"]), [0.0]);
    cases += 1;
    // 1e-12 s steps at t = 1e6 s, below the resolution of the time there: the time
    // stays representable (t + h rounds to t), nothing is refused, nothing drifts.
    let inst = rig.instance();
    assert_eq!(inst.setup(None, 1e6, Some(1e6 + 1.0)), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    for k in 0..10 {
        assert_eq!(inst.do_step(1e6 + f64::from(k) * 1e-12, 1e-12), OK);
    }
    assert_eq!(finite(&inst, "1e-12 at 1e6")[0], 1e6);
    assert_eq!(inst.do_step(1e6, 0.5), OK);
    assert_eq!(inst.real(&["time"]), [1e6 + 0.5]);
    cases += 2;
    cases
}

/// Communication steps that end exactly on the pulse edge (τ = 0.17 N·m on [0, 0.2 s),
/// for a drive [`Rig::amplitude`] on its input): the state at 1 s matches the reference
/// (for a drive the model's own solution) whatever the step sizes up to the edge.
pub fn pulse_edge() -> usize {
    on_all(pulse_edge_on)
}

/// [`pulse_edge`] on `rig`.
pub fn pulse_edge_on(rig: &Rig) -> usize {
    let mut cases = 0;
    let x_ref = match rig.kind {
        DriveKind::Torque => fmu::REFERENCE[2].1,
        _ => rig.simulated(rig.amplitude(), 1.0),
    };
    let check = |inst: &Instance, context: &str| {
        let t = inst.real(&["time"])[0];
        let mut k = 0;
        while t + f64::from(k) * 1e-3 < 1.0 - 1e-9 {
            assert_eq!(inst.do_step(t + f64::from(k) * 1e-3, 1e-3), OK, "{context}");
            k += 1;
        }
        let [time] = inst.real(&["time"])[..] else { unreachable!() };
        assert!((time - 1.0).abs() < 1e-9, "{context}: {time}");
        let x = inst.state();
        for i in 0..4 {
            assert!((x[i] - x_ref[i]).abs() < 2e-5, "{} FMU, {context}: x[{i}] = {} vs {}", rig.kind, x[i], x_ref[i]);
        }
    };
    for (what, steps) in [
        ("one step of 0.2 s", vec![0.2]),
        ("two of 0.1 s", vec![0.1, 0.1]),
        ("four of 0.05 s", vec![0.05; 4]),
        ("three of 0.2/3 s", vec![0.2 / 3.0; 3]),
        ("0.15 s then 0.05 s", vec![0.15, 0.05]),
        ("1e-12 s then the rest", vec![1e-12, 0.2 - 1e-12]),
    ] {
        let inst = rig.initialized(Some(1e-10), None);
        assert_eq!(inst.set_real_vr(&[INPUT], &[rig.amplitude()]), OK);
        let mut t = 0.0;
        for h in steps {
            assert_eq!(inst.do_step(t, h), OK, "{what}");
            t = inst.real(&["time"])[0];
        }
        assert!((t - 0.2).abs() <= 1e-15, "{what}: ends at {t:e}");
        assert_eq!(inst.set_real_vr(&[INPUT], &[0.0]), OK);
        check(&inst, what);
        cases += 1;
    }
    // A stop time on the edge: the last step lands on it exactly (not 0.2 + an ulp) and the next is refused.
    let inst = rig.initialized(Some(1e-10), Some(0.2));
    assert_eq!(inst.set_real_vr(&[INPUT], &[rig.amplitude()]), OK);
    for k in 0..3 {
        assert_eq!(inst.do_step(f64::from(k) * (0.2 / 3.0), 0.2 / 3.0), OK);
    }
    assert_eq!(inst.real(&["time"]), [0.2]);
    assert_eq!(inst.do_step(0.2, 1e-3), ERROR);
    cases += 2;
    cases
}

/// Whether `name` is a drive's limit (i_max [A], v_max [V]), which may be +inf: no limit.
fn is_limit(name: &str) -> bool {
    matches!(DriveParameterId::from_name(name), Some(DriveParameterId::IMax | DriveParameterId::VMax))
}

/// Every Real variable set to NaN and ±inf, in every state where it could be set (but
/// +inf on a drive's limit, which is legal); out-of-range and extreme parameters
/// (the drive's among them), inputs, states and settings.
pub fn bad_values() -> usize {
    on_all(bad_values_on)
}

/// [`bad_values`] on `rig`.
pub fn bad_values_on(rig: &Rig) -> usize {
    let mut cases = 0;
    let reals: Vec<_> = rig.variables().iter().filter(|v| v.ty == VarType::Real).collect();
    for state in [Inst, Init, Sc] {
        let (inst, _) = reach(rig, state);
        let mut saved = get_state(&inst);
        let before = inst.serialize(saved).1;
        assert_eq!(inst.free_fmu_state(&mut saved), OK);
        for v in &reals {
            for x in [f64::NAN, -f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                if x == f64::INFINITY && is_limit(v.name) {
                    continue;
                }
                assert_eq!(inst.set_real_vr(&[v.value_reference], &[x]), ERROR, "{} = {x} in {state:?}", v.name);
                cases += 1;
            }
        }
        let mut now = get_state(&inst);
        assert_eq!(inst.serialize(now).1, before, "nothing changed in {state:?}");
        assert_eq!(inst.free_fmu_state(&mut now), OK);
        probe(&inst, state, "after non-finite values");
    }
    // Parameters out of their range (each must be > 0, or >= 0 for the frictions; the
    // drive's as its parameter table says).
    let drive: Vec<&str> =
        rig.variables().iter().filter_map(|v| DriveParameterId::from_name(v.name)).map(|d| d.name()).collect();
    let mut positive = vec!["I0", "L0", "m1", "l1", "J1", "g", "eps"];
    let mut nonnegative = vec!["b0", "fc0", "b1", "fc1"];
    for name in &drive {
        let min_inclusive = DriveParameterId::from_name(name).unwrap().info().min_inclusive;
        if min_inclusive { nonnegative.push(name) } else { positive.push(name) }
    }
    let inst = rig.instance();
    for name in positive.iter().chain(&nonnegative) {
        let mut bad = vec![-1.0, -5e-324, f64::MIN];
        if positive.contains(name) {
            bad.extend([0.0, -0.0]);
        }
        for x in bad {
            assert_eq!(rig.set(&inst, &[name], &[x]), ERROR, "{name} = {x}");
            cases += 1;
        }
    }
    for cpr in [0, -1, c_int::MIN] {
        assert_eq!(inst.set_integer(&["cpr0"], &[cpr]), ERROR, "cpr0 = {cpr}");
        cases += 1;
    }
    probe(&inst, Inst, "after out-of-range parameters");
    // Extreme but legal values: accepted; a step then succeeds with finite values or is discarded.
    let step_outcome = |inst: &Instance, context: &str| match inst.do_step(0.0, 0.01) {
        OK => {
            let v = inst.real(&["theta0", "omega0", "theta1", "omega1", "energy"]);
            assert!(v.iter().all(|x| x.is_finite()), "{context}: fmi2OK with {v:?}");
        }
        DISCARD => probe(inst, Sf, context),
        s => panic!("{context}: status {s}"),
    };
    let extremes: Vec<(&str, f64)> = positive
        .iter()
        .chain(&nonnegative)
        .flat_map(|n| [(*n, 1e300), (*n, 5e-324), (*n, f64::MAX)])
        .chain(drive.iter().filter(|n| is_limit(n)).map(|n| (*n, f64::INFINITY)))
        .chain([
            (rig.kind.input_name(), 1e308),
            (rig.kind.input_name(), -f64::MAX),
            ("theta0", 1e300),
            ("omega0", -1e200),
            ("theta1", f64::MAX),
            ("omega1", 1e150),
        ])
        .collect();
    for (name, x) in extremes {
        let inst = rig.instance();
        let context = format!("{name} = {x:e}");
        // Legal by the variable's range; the model may still refuse a combination it cannot compute with.
        let s = rig.set(&inst, &[name], &[x]);
        cases += 1;
        if s == ERROR {
            probe(&inst, Inst, &context);
            continue;
        }
        assert_eq!(s, OK, "{context}");
        assert_eq!(inst.setup(None, 0.0, None), OK);
        assert_eq!(inst.enter_init(), OK);
        assert_eq!(inst.exit_init(), OK);
        // An output that cannot be represented is an error, never a wrong number.
        let (s, counts) = inst.get_integer_vr(&[vr("counts0"), vr("counts1")]);
        assert!(s == OK || s == ERROR, "{context}: {s}");
        if s == OK {
            assert!(counts.iter().all(|&n| n != i32::MIN), "{context}");
        }
        step_outcome(&inst, &context);
    }
    let inst = rig.instance();
    assert_eq!(inst.set_integer(&["cpr0", "cpr1"], &[c_int::MAX, 1]), OK);
    assert_eq!(inst.set_real(&["theta0"], &[1e3]), OK);
    assert_eq!(inst.setup(None, 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.get_integer_vr(&[vr("counts0")]).0, ERROR, "a count past i32 is refused");
    assert_eq!(inst.get_integer_vr(&[vr("counts1")]).0, OK);
    cases += 2;
    // fmi2SetupExperiment settings.
    for (tol, start, stop, expected) in [
        (Some(f64::INFINITY), 0.0, None, ERROR),
        (Some(-1e-6), 0.0, None, ERROR),
        (Some(1.0), 0.0, None, ERROR),
        (Some(5e-324), 0.0, None, OK),
        (None, f64::NAN, None, ERROR),
        (None, f64::NEG_INFINITY, None, ERROR),
        (None, 0.0, Some(f64::NAN), ERROR),
        (None, 0.0, Some(f64::INFINITY), ERROR),
        (None, 1.0, Some(1.0 - 1e-12), ERROR),
        (None, 1.0, Some(1.0), OK),
        (None, -1e300, None, OK),
        (None, 1e300, Some(f64::MAX), OK),
    ] {
        let inst = rig.instance();
        let context = format!("tolerance {tol:?}, start {start}, stop {stop:?}");
        assert_eq!(inst.setup(tol, start, stop), expected, "{context}");
        if expected == OK {
            assert_eq!(inst.enter_init(), OK);
            assert_eq!(inst.exit_init(), OK);
            let s = inst.do_step(start, 1.0);
            let t = inst.real(&["time"])[0];
            assert!([OK, DISCARD, ERROR].contains(&s), "{context}: {s}");
            assert!(stop.is_none_or(|stop| t <= stop), "{context}: time {t} past the stop time");
        } else {
            probe(&inst, Inst, &context);
        }
        cases += 1;
    }
    cases
}

/// `threads` instances, each on its own thread, at once: every result equals the
/// one-thread run bit for bit (each thread has its own parameters, and saves,
/// serializes, deserializes and restores its state on the way).
pub fn threads(scale: Scale) -> usize {
    on_all(|rig| threads_on(rig, scale))
}

/// [`threads`] on `rig`.
pub fn threads_on(rig: &Rig, scale: Scale) -> usize {
    let run = |i: usize| -> (Vec<u8>, [f64; 4]) {
        let inst = rig.instance();
        let theta1 = 3.0 - 0.05 * i as f64;
        let u = 0.1 * rig.amplitude() * i as f64;
        assert_eq!(rig.set(&inst, &["theta1", "b1", rig.kind.input_name()], &[theta1, 1e-5 * i as f64, u]), OK);
        assert_eq!(inst.setup(None, 0.0, None), OK);
        assert_eq!(inst.enter_init(), OK);
        assert_eq!(inst.exit_init(), OK);
        let half = scale.thread_steps / 2;
        for k in 0..half {
            assert_eq!(inst.do_step(f64::from(k) * 1e-3, 1e-3), OK);
        }
        let mut saved = get_state(&inst);
        let (s, bytes) = inst.serialize(saved);
        assert_eq!(s, OK);
        for k in half..scale.thread_steps {
            assert_eq!(inst.do_step(f64::from(k) * 1e-3, 1e-3), OK);
        }
        let end = inst.state();
        let (s, mut back) = inst.deserialize(&bytes);
        assert_eq!(s, OK);
        assert_eq!(inst.set_fmu_state(back), OK);
        for k in half..scale.thread_steps {
            assert_eq!(inst.do_step(f64::from(k) * 1e-3, 1e-3), OK);
        }
        assert_eq!(inst.state(), end, "thread {i}: the replay from the deserialized state");
        assert_eq!(inst.free_fmu_state(&mut back), OK);
        assert_eq!(inst.free_fmu_state(&mut saved), OK);
        (bytes, end)
    };
    let alone: Vec<_> = (0..scale.threads).map(run).collect();
    let barrier = std::sync::Arc::new(std::sync::Barrier::new(scale.threads));
    let together: Vec<_> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..scale.threads)
            .map(|i| {
                let barrier = barrier.clone();
                s.spawn(move || {
                    barrier.wait();
                    run(i)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (i, (a, t)) in alone.iter().zip(&together).enumerate() {
        assert_eq!(a, t, "thread {i}");
    }
    assert_ne!(alone[0].1, alone[1].1, "the threads ran different experiments");
    scale.threads
}

/// 64-bit FNV-1a, the checksum of the serialized state (see `fmu/src/state.rs`).
pub fn fnv1a_64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3))
}

/// Recomputes the checksum (the last 8 bytes) of serialized bytes, so that a test can alter the content.
pub fn reseal(bytes: &mut [u8]) {
    let n = bytes.len() - 8;
    let sum = fnv1a_64(&bytes[..n]);
    bytes[n..n + 8].copy_from_slice(&sum.to_le_bytes());
}

/// Byte offsets of fields in the serialized state: a 17-byte header and mode, then
/// the parameters (8 bytes each), the encoder resolutions (4 bytes per joint), the
/// state (8 bytes per component) and the fixed-size run data; version 2 (a drive FMU's)
/// then has the drive's kind (1 current, 2 voltage) and its six parameters, and version 3
/// (a drive FMU whose motor current is a state) then the current.
pub mod offset {
    use furuta_model::{N_PARAMETERS, N_STATES, state::N_JOINTS};
    pub const VERSION: usize = 8;
    pub const LENGTH: usize = 12;
    pub const MODE: usize = 16;
    pub const PARAMS: usize = 17;
    pub const CPR: usize = PARAMS + 8 * N_PARAMETERS;
    pub const X: usize = CPR + 4 * N_JOINTS;
    pub const TAU: usize = X + 8 * N_STATES;
    pub const TIME: usize = TAU + 8;
    pub const START: usize = TIME + 8;
    pub const STOP_FLAG: usize = START + 8;
    pub const STOP: usize = STOP_FLAG + 1;
    pub const TOL_FLAG: usize = STOP + 8;
    pub const RTOL: usize = TOL_FLAG + 9;
    pub const HINT: usize = RTOL + 16;
    pub const GRID_ORIGIN: usize = HINT + 8;
    pub const GRID_STEPS: usize = GRID_ORIGIN + 8;
    pub const GRID_STEP: usize = GRID_STEPS + 8;
    pub const LAST_TIME: usize = GRID_STEP + 8;
    /// Version 2: the drive's kind, one byte.
    pub const DRIVE: usize = LAST_TIME + 8;
    /// Version 2: km, Rm, Lm, wc, i_max, v_max, 8 bytes each.
    pub const DRIVE_PARAMS: usize = DRIVE + 1;
    /// Version 3: the motor current i [A], 8 bytes.
    pub const CURRENT: usize = DRIVE_PARAMS + 6 * 8;
}

/// Serialized states fed back truncated (every length), with every single bit
/// flipped, from other format versions, from the FMUs of the other drives, with a
/// valid checksum but impossible content, with trailing bytes: refused with fmi2Error
/// and no state handed out (or, for trailing bytes, read), the instance usable throughout.
pub fn corrupted_states() -> usize {
    on_all(corrupted_states_on)
}

/// [`corrupted_states`] on `rig`.
pub fn corrupted_states_on(rig: &Rig) -> usize {
    let mut cases = 0;
    let bytes = valid_bytes(rig);
    let n = bytes.len();
    assert_eq!(n, rig.size());
    let own_version = match (rig.kind, rig.structure.current_state) {
        (DriveKind::Torque, _) => 1u16,
        (_, false) => 2,
        (_, true) => 3,
    };
    assert_eq!(u16::from_le_bytes([bytes[offset::VERSION], bytes[offset::VERSION + 1]]), own_version);
    let (inst, _) = reach(rig, Sc);
    let refused = |b: &[u8], context: &str| {
        let (s, state) = inst.deserialize(b);
        assert_eq!(s, ERROR, "{context}");
        assert!(state.is_null(), "{context}");
    };
    for len in 0..n {
        refused(&bytes[..len], &format!("truncated to {len} bytes"));
        cases += 1;
    }
    for bit in 0..n * 8 {
        let mut b = bytes.clone();
        b[bit / 8] ^= 1 << (bit % 8);
        refused(&b, &format!("bit {bit} flipped"));
        cases += 1;
    }
    // Other versions of the format, with a checksum that matches: the version check refuses them.
    for version in [0u16, 1, 2, 3, 4, 0x0100, u16::MAX].into_iter().filter(|&v| v != own_version) {
        let mut b = bytes.clone();
        b[offset::VERSION..offset::VERSION + 2].copy_from_slice(&version.to_le_bytes());
        reseal(&mut b);
        inst.log.clear();
        refused(&b, &format!("version {version}"));
        assert!(inst.log.last().text.contains(&format!("format version {version}")), "{}", inst.log.last().text);
        cases += 1;
    }
    // A later version with a longer payload.
    let mut longer = bytes[..n - 8].to_vec();
    longer[offset::VERSION] = own_version as u8 + 1;
    longer[offset::LENGTH..offset::LENGTH + 4].copy_from_slice(&((n - 24 + 16) as u32).to_le_bytes());
    longer.extend([0u8; 16]);
    let sum = fnv1a_64(&longer);
    longer.extend(sum.to_le_bytes());
    refused(&longer, "a longer state of the next version");
    cases += 1;
    // The states of the FMUs of the other drives or structures, each valid in its own FMU.
    for other in Rig::all().iter().filter(|o| o.structure != rig.structure) {
        inst.log.clear();
        refused(&valid_bytes(other), &format!("a state of the {} FMU", other.structure));
        assert!(inst.log.last().text.starts_with("fmi2DeSerializeFMUstate"), "{}", inst.log.last().text);
        cases += 1;
    }
    // Consistent bytes whose content no instance can have.
    fn f64_at(at: usize, v: f64) -> impl Fn(&mut Vec<u8>) {
        move |b: &mut Vec<u8>| b[at..at + 8].copy_from_slice(&v.to_le_bytes())
    }
    type Edit = Box<dyn Fn(&mut Vec<u8>)>;
    let edits: Vec<(&str, Edit)> = vec![
        ("mode fatal", Box::new(|b: &mut Vec<u8>| b[offset::MODE] = 5)),
        ("mode 255", Box::new(|b: &mut Vec<u8>| b[offset::MODE] = 255)),
        ("negative inertia", Box::new(f64_at(offset::PARAMS, -1.0))),
        ("NaN parameter", Box::new(f64_at(offset::PARAMS + 8, f64::NAN))),
        ("cpr 0", Box::new(|b: &mut Vec<u8>| b[offset::CPR..offset::CPR + 4].copy_from_slice(&0i32.to_le_bytes()))),
        ("NaN state", Box::new(f64_at(offset::X + 8, f64::NAN))),
        ("infinite torque", Box::new(f64_at(offset::TAU, f64::INFINITY))),
        ("NaN time", Box::new(f64_at(offset::TIME, f64::NAN))),
        ("option flag 2", Box::new(|b: &mut Vec<u8>| b[offset::STOP_FLAG] = 2)),
        (
            "infinite stop time",
            Box::new(|b: &mut Vec<u8>| {
                b[offset::STOP_FLAG] = 1;
                f64_at(offset::STOP, f64::INFINITY)(b);
            }),
        ),
        ("tolerance flag 7", Box::new(|b: &mut Vec<u8>| b[offset::TOL_FLAG] = 7)),
        ("zero rtol", Box::new(f64_at(offset::RTOL, 0.0))),
        ("negative step hint", Box::new(f64_at(offset::HINT, -1.0))),
        ("NaN grid step", Box::new(f64_at(offset::GRID_STEP, f64::NAN))),
        (
            "time past the stop time",
            Box::new(|b: &mut Vec<u8>| {
                b[offset::STOP_FLAG] = 1;
                f64_at(offset::STOP, 1e-4)(b);
            }),
        ),
        (
            "start after the stop time",
            Box::new(|b: &mut Vec<u8>| {
                b[offset::STOP_FLAG] = 1;
                f64_at(offset::STOP, 1.0)(b);
                f64_at(offset::START, 2.0)(b);
            }),
        ),
    ];
    // The drive's byte and the parameters its drive uses (km and i_max for a current
    // drive, km, Rm and v_max for a voltage drive; wc and Lm must be 0).
    let p = |k: usize| offset::DRIVE_PARAMS + 8 * k;
    let (km, rm, lm, wc, i_max, v_max) = (p(0), p(1), p(2), p(3), p(4), p(5));
    let drive_edits: Vec<(&str, Edit)> = match (rig.kind, rig.structure.current_state) {
        (DriveKind::Torque, _) => vec![],
        // With the motor current a state (version 3): wc or Lm must stay > 0, the current finite.
        (DriveKind::Current, true) => vec![
            ("negative km", Box::new(f64_at(km, -0.05))),
            ("wc = 0 (no current state) in a version-3 state", Box::new(f64_at(wc, 0.0))),
            ("negative wc", Box::new(f64_at(wc, -200.0))),
            ("NaN wc", Box::new(f64_at(wc, f64::NAN))),
            ("NaN current", Box::new(f64_at(offset::CURRENT, f64::NAN))),
            ("infinite current", Box::new(f64_at(offset::CURRENT, f64::INFINITY))),
        ],
        (DriveKind::Voltage, true) => vec![
            ("zero Rm", Box::new(f64_at(rm, 0.0))),
            ("Lm = 0 (no current state) in a version-3 state", Box::new(f64_at(lm, 0.0))),
            ("negative Lm", Box::new(f64_at(lm, -1e-3))),
            ("infinite Lm", Box::new(f64_at(lm, f64::INFINITY))),
            ("NaN current", Box::new(f64_at(offset::CURRENT, f64::NAN))),
        ],
        (DriveKind::Current, false) => vec![
            ("negative km", Box::new(f64_at(km, -0.05))),
            ("NaN km", Box::new(f64_at(km, f64::NAN))),
            ("wc > 0 (a current state this FMU does not have)", Box::new(f64_at(wc, 100.0))),
            ("negative i_max", Box::new(f64_at(i_max, -1.0))),
            ("NaN i_max", Box::new(f64_at(i_max, f64::NAN))),
        ],
        (DriveKind::Voltage, false) => vec![
            ("zero km", Box::new(f64_at(km, 0.0))),
            ("zero Rm", Box::new(f64_at(rm, 0.0))),
            ("NaN Rm", Box::new(f64_at(rm, f64::NAN))),
            ("Lm > 0 (a current state this FMU does not have)", Box::new(f64_at(lm, 1e-3))),
            ("negative v_max", Box::new(f64_at(v_max, -1.0))),
            ("NaN v_max", Box::new(f64_at(v_max, f64::NAN))),
        ],
    };
    let kind_edits: Vec<(&str, Edit)> = match rig.kind {
        DriveKind::Torque => vec![],
        kind => vec![
            ("drive kind 0 (torque) in a version-2 state", Box::new(|b: &mut Vec<u8>| b[offset::DRIVE] = 0)),
            ("drive kind 3", Box::new(|b: &mut Vec<u8>| b[offset::DRIVE] = 3)),
            ("drive kind 255", Box::new(|b: &mut Vec<u8>| b[offset::DRIVE] = 255)),
            (
                "the other drive's kind",
                Box::new(move |b: &mut Vec<u8>| b[offset::DRIVE] = if kind == DriveKind::Current { 2 } else { 1 }),
            ),
        ],
    };
    for (what, edit) in edits.iter().chain(&kind_edits).chain(&drive_edits) {
        let mut b = bytes.clone();
        edit(&mut b);
        reseal(&mut b);
        refused(&b, what);
        cases += 1;
    }
    // Trailing bytes after the checksum are ignored (the importer may pass a larger buffer).
    let mut padded = bytes.clone();
    padded.extend([0xee; 64]);
    let (s, mut state) = inst.deserialize(&padded);
    assert_eq!(s, OK);
    assert_eq!(inst.set_fmu_state(state), OK);
    assert_eq!(inst.free_fmu_state(&mut state), OK);
    cases += 1;
    probe(&inst, Sc, "after the corrupted states");
    assert_eq!(inst.do_step(1e-3, 1e-3), OK);
    cases
}

/// Regression: a serialized state with a valid checksum whose communication-step
/// counter is at its maximum made the next fmi2DoStep overflow that counter (a
/// panic, so fmi2Fatal, in a build with overflow checks; a wrapped counter and an
/// end time before the start, so fmi2Discard, without). Now refused when read, and
/// a run of equal steps that long starts a new one instead of overflowing.
pub fn grid_counter_overflow() -> usize {
    on_all(grid_counter_overflow_on)
}

/// [`grid_counter_overflow`] on `rig`.
pub fn grid_counter_overflow_on(rig: &Rig) -> usize {
    let mut b = valid_bytes(rig);
    b[offset::GRID_STEPS..offset::GRID_STEPS + 8].copy_from_slice(&u64::MAX.to_le_bytes());
    reseal(&mut b);
    let (inst, _) = reach(rig, Sc);
    let (s, state) = inst.deserialize(&b);
    assert_eq!(s, ERROR, "an inconsistent step grid is refused: {:?}", inst.log.messages().last());
    assert!(state.is_null());
    assert_eq!(inst.do_step(1e-3, 1e-3), OK);
    probe(&inst, Sc, "after the refused state");
    1
}

/// The file the child of [`from_another_process`] writes `rig`'s state into, beside `file`.
fn state_file(file: &std::path::Path, rig: &Rig) -> std::path::PathBuf {
    let suffix = if rig.structure.current_state { "5" } else { "" };
    file.with_extension(format!("{}{suffix}", rig.kind.name()))
}

/// A state serialized by another process (`child` runs in it) restores here and
/// continues exactly like this process's own run, for each FMU of [`Rig::all`].
pub fn from_another_process(child: impl FnOnce(&std::path::Path) -> std::process::ExitStatus) -> usize {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("state.bin");
    let status = child(&file);
    assert!(status.success(), "the child process failed: {status}");
    on_all(|rig| {
        let bytes = std::fs::read(state_file(&file, rig)).unwrap();
        let ours = rig.instance();
        run_to(rig, &ours, 250);
        let (_, mut mine) = ours.get_fmu_state();
        assert_eq!(ours.serialize(mine).1, bytes, "the other process wrote the same bytes ({} FMU)", rig.kind);
        assert_eq!(ours.free_fmu_state(&mut mine), OK);
        let expected = continue_to(&ours, 250, 600);
        let fresh = rig.instance();
        let (s, mut state) = fresh.deserialize(&bytes);
        assert_eq!(s, OK, "{:?}", fresh.log.messages());
        assert_eq!(fresh.set_fmu_state(state), OK);
        assert_eq!(continue_to(&fresh, 250, 600), expected, "{} FMU", rig.kind);
        assert_eq!(fresh.free_fmu_state(&mut state), OK);
        1
    })
}

/// The child's half of [`from_another_process`]: for each FMU of [`Rig::all`], 250 steps
/// of 1 ms, then the serialized state into a file beside `file` named for the drive.
pub fn serialize_for_another_process(file: &std::path::Path) {
    for rig in Rig::all() {
        let inst = rig.instance();
        run_to(&rig, &inst, 250);
        let (_, mut state) = inst.get_fmu_state();
        let (s, bytes) = inst.serialize(state);
        assert_eq!(s, OK);
        assert_eq!(inst.free_fmu_state(&mut state), OK);
        std::fs::write(state_file(file, &rig), bytes).unwrap();
    }
}

fn run_to(rig: &Rig, inst: &Instance, steps: u32) {
    assert_eq!(rig.set(inst, &[rig.kind.input_name(), "b0"], &[rig.amplitude(), 1e-4]), OK);
    assert_eq!(inst.setup(Some(1e-9), 0.0, Some(1.0)), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    continue_to(inst, 0, steps);
}

fn continue_to(inst: &Instance, from: u32, to: u32) -> [f64; 4] {
    for k in from..to {
        assert_eq!(inst.do_step(f64::from(k) * 1e-3, 1e-3), OK);
    }
    inst.state()
}

/// `cycles` cycles of fmi2Instantiate/fmi2FreeInstance of each FMU of [`Rig::all`] (with
/// logging on and an FMU state taken and freed each time); returns the growth of the
/// resident set in bytes (from /proc/self/statm) over them, after a warm-up.
pub fn instantiate_free_cycles(cycles: u32) -> i64 {
    let rigs = Rig::all();
    let cycle = || {
        for rig in &rigs {
            let inst = rig.instance();
            assert_eq!(inst.set_real_vr(&[INPUT], &[0.1]), OK);
            let (_, mut s) = inst.get_fmu_state();
            assert_eq!(inst.free_fmu_state(&mut s), OK);
            assert_eq!(inst.get_real_vr(&[9999]).0, ERROR, "an error, so a logged message");
        }
    };
    for _ in 0..cycles / 10 {
        cycle();
    }
    let before = resident_bytes();
    for _ in 0..cycles {
        cycle();
    }
    resident_bytes() - before
}

/// The resident set size of this process in bytes.
pub fn resident_bytes() -> i64 {
    let statm = std::fs::read_to_string("/proc/self/statm").unwrap();
    let pages: i64 = statm.split_whitespace().nth(1).unwrap().parse().unwrap();
    // SAFETY: sysconf has no preconditions.
    let page = unsafe {
        sysconf(30 /* _SC_PAGESIZE on Linux */)
    };
    pages * page
}

unsafe extern "C" {
    fn sysconf(name: c_int) -> i64;
}
