//! The fuzz driver's world ([`World`]): the live instances ([`Slot`]), FMU states and
//! serialized bytes of a run, the oracle's check of every status, and [`World::call`], one FMI
//! call decoded from the input onto an instance.

use super::super::fmu::{self, Callbacks, DISCARD, ERROR, FATAL, OK, api};
use super::fmus::{Fmus, N_FMUS, is_limit, n_variables};
use super::input::Input;
use super::known::{Known, Mode, kind_of_bytes, known_of_bytes, mode_of_code};
use super::mutate::mutate;
use furuta_fmu::{Structure, variables_for};
use std::ffi::{CString, c_char, c_int, c_void};

pub(super) struct Slot {
    pub(super) c: *mut c_void,
    /// The structure of the FMU the instance is of.
    pub(super) kind: Structure,
    pub(super) known: Known,
    pub(super) _log: Box<fmu::Log>,
    pub(super) _callbacks: Box<Callbacks>,
}

/// The driver's world: the FMUs, instances, FMU states, serialized bytes.
pub(super) struct World<'f> {
    pub(super) fmus: &'f Fmus,
    pub(super) slots: Vec<Slot>,
    pub(super) states: Vec<(*mut c_void, Known)>,
    pub(super) bytes: Vec<Vec<u8>>,
    pub(super) stats: Stats,
}

/// What one run of [`run_calls`] did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// FMI calls on instances.
    pub calls: usize,
    /// Instances made, of the torque, current-drive and voltage-drive FMU, and of the
    /// current-loop and inductance FMUs (the motor current a state).
    pub instances: [usize; N_FMUS],
    /// FMU states of one drive's FMU that fmi2SetFMUstate of an instance of another drive's refused.
    pub other_drive_refused: usize,
    /// Model Exchange instances run through their own sequence.
    pub model_exchange: usize,
}

impl std::ops::AddAssign for Stats {
    fn add_assign(&mut self, o: Stats) {
        self.calls += o.calls;
        self.other_drive_refused += o.other_drive_refused;
        self.model_exchange += o.model_exchange;
        for (a, b) in self.instances.iter_mut().zip(o.instances) {
            *a += b;
        }
    }
}

pub(super) fn check(s: c_int, what: &str) -> c_int {
    assert!((0..=4).contains(&s), "{what}: status {s} outside fmi2Status");
    assert_ne!(s, FATAL, "{what}: fmi2Fatal, so the FMU caught a panic");
    s
}

/// Values by value reference; `None` unless fmi2OK (and then never NaN).
pub(super) fn get_reals(c: *mut c_void, vrs: &[u32]) -> Option<Vec<f64>> {
    let mut v = vec![0.0; vrs.len()];
    // SAFETY: `c` is live; the arrays have `vrs.len()` elements.
    let s = check(unsafe { (api().get_real)(c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) }, "fmi2GetReal");
    if s != OK {
        return None;
    }
    assert!(v.iter().all(|x| !x.is_nan()), "fmi2GetReal {vrs:?}: fmi2OK with NaN: {v:?}");
    Some(v)
}

pub(super) const TIME: u32 = 0;
/// The value references of the state outputs (θ0, θ̇0, θ1, θ̇1), from the FMU's own table.
fn state_vrs() -> Vec<u32> {
    ["theta0", "omega0", "theta1", "omega1"].into_iter().map(fmu::vr).collect()
}

/// Whether the parameters of instance `c` (of the FMU of `kind`) are a set the model refuses
/// ([`furuta_model::Parameters::validate`]).
fn parameters_refused(c: *mut c_void, kind: Structure) -> bool {
    let params: Vec<_> = variables_for(kind)
        .iter()
        .filter_map(|v| match v.slot {
            furuta_fmu::Slot::Parameter(id) => Some((id, v.value_reference)),
            _ => None,
        })
        .collect();
    let vrs: Vec<u32> = params.iter().map(|&(_, vr)| vr).collect();
    let Some(values) = get_reals(c, &vrs) else { return false };
    let mut p = furuta_model::table1();
    for (&(id, _), v) in params.iter().zip(values) {
        p[id] = v;
    }
    p.validate().is_err()
}

/// Whether `vr` is a state output of the FMU of `kind`: a mechanical state, or the motor
/// current where it is a state.
fn is_state_output(kind: Structure, vr: u32) -> bool {
    state_vrs().contains(&vr)
        || kind.current_state && variables_for(kind).get(vr as usize).is_some_and(|v| v.name == "current")
}

impl<'f> World<'f> {
    pub(super) fn new(fmus: &'f Fmus) -> Self {
        Self { fmus, slots: Vec::new(), states: Vec::new(), bytes: Vec::new(), stats: Stats::default() }
    }

    /// fmi2Instantiate with flags from the input: bits 6-7 the FMU (0 torque, 1 current,
    /// 2 voltage, 3 one with the motor current a state: the next byte's bit 0 picks the current
    /// loop (0) or the inductance (1)), bit 0 a wrong GUID (the torque FMU: a made-up one; a
    /// drive FMU: the next FMU's).
    pub(super) fn instantiate(&mut self, input: &mut Input<'_>) {
        let flags = input.u8();
        let k = match usize::from(flags >> 6) {
            3 => 3 + usize::from(input.u8() & 1),
            k => k,
        };
        let guid = match (flags & 1, k) {
            (0, _) => self.fmus.guid(k).clone(),
            (_, 0) => CString::new("{00000000-0000-8000-8000-000000000000}").unwrap(),
            (_, k) => self.fmus.guid(1 + k % (N_FMUS - 1)).clone(),
        };
        let fmu_type = if flags & 2 == 0 { 1 } else { c_int::from(input.u8()) - 1 };
        let name = if flags & 4 == 0 { c"fuzz" } else { c"" };
        let log = Box::new(fmu::Log::default());
        let callbacks = Box::new(Callbacks {
            logger: (flags & 8 == 0).then_some(fmu::logger as fmu::LoggerFn),
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: (&raw const *log).cast_mut().cast(),
        });
        let cb: *const Callbacks = if flags & 16 == 0 { &*callbacks } else { std::ptr::null() };
        // SAFETY: valid strings; callbacks NULL or boxed and kept with the instance.
        let c = unsafe {
            (api().instantiate)(
                name.as_ptr(),
                fmu_type,
                guid.as_ptr(),
                self.fmus.location(k),
                cb,
                0,
                c_int::from(flags & 32 != 0),
            )
        };
        let valid = flags & 1 == 0 && (fmu_type == 0 || fmu_type == 1) && flags & 4 == 0;
        assert_eq!(c.is_null(), !valid, "fmi2Instantiate, flags {flags:#x}, type {fmu_type}");
        if fmu_type == 0 && !c.is_null() {
            // A Model Exchange instance: its own sequence of calls (the operations below model
            // Co-Simulation's state machine), then freed.
            self.stats.calls += super::model_exchange::run(c, self.fmus.kind(k), input);
            self.stats.model_exchange += 1;
            // SAFETY: live instance, freed once.
            unsafe { (api().free_instance)(c) };
        } else if !c.is_null() {
            self.stats.instances[k] += 1;
            self.slots.push(Slot {
                c,
                kind: self.fmus.kind(k),
                known: Known { mode: Mode::Instantiated, stop: None, kind: self.fmus.kind(k) },
                _log: log,
                _callbacks: callbacks,
            });
        }
    }

    pub(super) fn free_all(&mut self) {
        for slot in self.slots.drain(..) {
            for (s, _) in self.states.iter_mut() {
                // SAFETY: live instance and a live FMU state (or NULL).
                check(unsafe { (api().free_fmu_state)(slot.c, s) }, "fmi2FreeFMUstate");
            }
            // SAFETY: live instance, freed once.
            unsafe { (api().free_instance)(slot.c) };
        }
        assert!(self.states.iter().all(|(s, _)| s.is_null()), "every FMU state freed");
        self.states.clear();
    }

    /// Runs one call decoded from `input` on instance `i`.
    pub(super) fn call(&mut self, i: usize, op: u8, input: &mut Input<'_>) {
        use Mode::*;
        let a = api();
        let c = self.slots[i].c;
        let kind = self.slots[i].kind;
        let n_vars = n_variables(kind);
        let mode = self.slots[i].known.mode;
        self.stats.calls += 1;
        // SAFETY (every call below): `c` is a live instance of this library; every
        // array passed is valid for the length passed with it.
        unsafe {
            match op {
                0 => {
                    let (tol, start, stop) = (input.real(), input.real(), input.real());
                    let flags = input.u8();
                    let s = check(
                        (a.setup_experiment)(c, c_int::from(flags & 1), tol, start, c_int::from(flags & 2 != 0), stop),
                        "fmi2SetupExperiment",
                    );
                    if mode != Instantiated {
                        assert_eq!(s, ERROR, "fmi2SetupExperiment in {mode:?}");
                    }
                    if s == OK {
                        self.slots[i].known.stop = (flags & 2 != 0).then_some(stop);
                    }
                }
                1 => {
                    let s = check((a.enter_initialization_mode)(c), "fmi2EnterInitializationMode");
                    assert_eq!(s == OK, mode == Instantiated, "fmi2EnterInitializationMode in {mode:?}: {s}");
                    if s == OK {
                        self.slots[i].known.mode = Init;
                    }
                }
                2 => {
                    let s = check((a.exit_initialization_mode)(c), "fmi2ExitInitializationMode");
                    // In Init refused only for a parameter set the model refuses (values set one
                    // at a time, each in its range, such as a Stribeck torque below the Coulomb one).
                    let refused_set = mode == Init && s == ERROR && parameters_refused(c, kind);
                    assert_eq!(s == OK || refused_set, mode == Init, "fmi2ExitInitializationMode in {mode:?}: {s}");
                    if s == OK {
                        self.slots[i].known.mode = StepComplete;
                    }
                }
                3..=5 => {
                    // fmi2DoStep, most of the time at the instance's own time.
                    let now = get_reals(c, &[TIME]).map(|v| v[0]);
                    let current = match (input.u8() & 3, now) {
                        (0, _) | (_, None) => input.real(),
                        (_, Some(t)) => t,
                    };
                    let h = input.step();
                    let s = check((a.do_step)(c, current, h, 1), "fmi2DoStep");
                    if mode != StepComplete {
                        assert_eq!(s, ERROR, "fmi2DoStep in {mode:?}");
                    }
                    match s {
                        OK => {
                            let t = get_reals(c, &[TIME]).unwrap()[0];
                            if let Some(stop) = self.slots[i].known.stop {
                                assert!(t <= stop, "time {t} past the stop time {stop}");
                            }
                            let x = get_reals(c, &state_vrs()).unwrap();
                            assert!(x.iter().all(|v| v.is_finite()), "fmi2DoStep fmi2OK with {x:?}");
                        }
                        DISCARD => self.slots[i].known.mode = StepFailed,
                        _ => {}
                    }
                }
                6 => {
                    let n = usize::from(input.u8() % 5);
                    let vrs: Vec<u32> = (0..n).map(|_| u32::from(input.u8() % n_vars)).collect();
                    let got = get_reals(c, &vrs);
                    if mode == Instantiated {
                        assert!(got.is_none() || n == 0, "fmi2GetReal in Instantiated");
                    }
                }
                7 => {
                    let n = usize::from(input.u8() % 4);
                    let vrs: Vec<u32> = (0..n).map(|_| u32::from(input.u8() % n_vars)).collect();
                    let values: Vec<f64> = (0..n).map(|_| input.real()).collect();
                    let s = check((a.set_real)(c, vrs.as_ptr(), n, values.as_ptr()), "fmi2SetReal");
                    // Refused: a value that is not finite, except +inf on a drive's limit (no limit).
                    let legal = |v: f64, vr: u32| v.is_finite() || v == f64::INFINITY && is_limit(kind, vr);
                    let refused = |(v, &vr): (&f64, &u32)| !legal(*v, vr);
                    if values.iter().zip(&vrs).any(refused) || matches!(mode, StepFailed | Terminated) && n > 0 {
                        assert_eq!(s, ERROR, "fmi2SetReal {vrs:?} = {values:?} in {mode:?}");
                    }
                }
                8 => {
                    let n = usize::from(input.u8() % 4);
                    let vrs: Vec<u32> = (0..n).map(|_| u32::from(input.u8() % n_vars)).collect();
                    let mut v = vec![0; n];
                    check((a.get_integer)(c, vrs.as_ptr(), n, v.as_mut_ptr()), "fmi2GetInteger");
                }
                9 => {
                    let n = usize::from(input.u8() % 3);
                    let vrs: Vec<u32> = (0..n).map(|_| u32::from(input.u8() % n_vars)).collect();
                    let v: Vec<c_int> = (0..n).map(|_| input.u32() as c_int).collect();
                    check((a.set_integer)(c, vrs.as_ptr(), n, v.as_ptr()), "fmi2SetInteger");
                }
                10 => {
                    // fmi2GetFMUstate, new or into an existing one.
                    let reuse = input.u8() % 2 == 1 && !self.states.is_empty();
                    let k = if reuse { usize::from(input.u8()) % self.states.len() } else { self.states.len() };
                    if !reuse {
                        if self.states.len() >= 8 {
                            return;
                        }
                        self.states.push((std::ptr::null_mut(), self.slots[i].known));
                    }
                    let s = check((a.get_fmu_state)(c, &mut self.states[k].0), "fmi2GetFMUstate");
                    assert_eq!(s, OK, "fmi2GetFMUstate in {mode:?}");
                    self.states[k].1 = self.slots[i].known;
                }
                11 => {
                    if self.states.is_empty() {
                        assert_eq!(check((a.set_fmu_state)(c, std::ptr::null_mut()), "fmi2SetFMUstate"), ERROR);
                        return;
                    }
                    let k = usize::from(input.u8()) % self.states.len();
                    let (state, known) = self.states[k];
                    let s = check((a.set_fmu_state)(c, state), "fmi2SetFMUstate");
                    let own = !state.is_null() && known.kind == kind;
                    assert_eq!(s == OK, own, "fmi2SetFMUstate of a live state of the {} FMU", known.kind);
                    self.stats.other_drive_refused += usize::from(!state.is_null() && known.kind != kind);
                    if s == OK {
                        self.slots[i].known = known;
                    }
                }
                12 => {
                    if self.states.is_empty() {
                        return;
                    }
                    let k = usize::from(input.u8()) % self.states.len();
                    let s = check((a.free_fmu_state)(c, &mut self.states[k].0), "fmi2FreeFMUstate");
                    assert_eq!(s, OK);
                    self.states.swap_remove(k);
                }
                13 => {
                    if self.states.is_empty() {
                        return;
                    }
                    let k = usize::from(input.u8()) % self.states.len();
                    let mut size = 0;
                    let s = check((a.serialized_size)(c, self.states[k].0, &mut size), "fmi2SerializedFMUstateSize");
                    if s != OK {
                        return;
                    }
                    let mut buf = vec![0u8; size + usize::from(input.u8() % 3)];
                    let s = check(
                        (a.serialize)(c, self.states[k].0, buf.as_mut_ptr().cast(), buf.len()),
                        "fmi2SerializeFMUstate",
                    );
                    assert_eq!(s, OK);
                    if self.bytes.len() < 8 {
                        self.bytes.push(buf);
                    }
                }
                14 => {
                    let mut b =
                        self.bytes.get(usize::from(input.u8()) % self.bytes.len().max(1)).cloned().unwrap_or_default();
                    mutate(&mut b, input);
                    let mut state = std::ptr::null_mut();
                    let s =
                        check((a.deserialize)(c, b.as_ptr().cast(), b.len(), &mut state), "fmi2DeSerializeFMUstate");
                    assert_eq!(s == OK, !state.is_null());
                    if s == OK {
                        assert_eq!(kind_of_bytes(&b), kind, "a state of another drive was read");
                        // A Model Exchange mode (6, 7): a state no Co-Simulation instance accepts.
                        if mode_of_code(b[16]).is_none() {
                            assert_eq!(check((a.set_fmu_state)(c, state), "fmi2SetFMUstate"), ERROR);
                            assert_eq!(check((a.free_fmu_state)(c, &mut state), "fmi2FreeFMUstate"), OK);
                        } else if self.states.len() < 8 {
                            self.states.push((state, known_of_bytes(&b)));
                        } else {
                            assert_eq!(check((a.free_fmu_state)(c, &mut state), "fmi2FreeFMUstate"), OK);
                        }
                    }
                }
                15 => {
                    assert_eq!(check((a.reset)(c), "fmi2Reset"), OK);
                    self.slots[i].known = Known { mode: Instantiated, stop: None, kind };
                }
                16 => {
                    let s = check((a.terminate)(c), "fmi2Terminate");
                    assert_eq!(s == OK, matches!(mode, StepComplete | StepFailed), "fmi2Terminate in {mode:?}");
                    if s == OK {
                        self.slots[i].known.mode = Terminated;
                    }
                }
                17 => {
                    let kind = c_int::from(input.u8() % 6) - 1;
                    let (mut st, mut r, mut n, mut b) = (0, 0.0, 0, 0);
                    let mut text: *const c_char = std::ptr::null();
                    let allowed = matches!(mode, StepComplete | StepFailed | Terminated);
                    for s in [
                        (a.get_status)(c, kind, &mut st),
                        (a.get_real_status)(c, kind, &mut r),
                        (a.get_integer_status)(c, kind, &mut n),
                        (a.get_boolean_status)(c, kind, &mut b),
                        (a.get_string_status)(c, kind, &mut text),
                    ] {
                        let s = check(s, "fmi2Get*Status");
                        assert!(allowed || s == ERROR, "status inquiry in {mode:?}");
                    }
                }
                18 => {
                    let vr = [u32::from(input.u8() % n_vars)];
                    let (order, mut v) = ([1], [0.0]);
                    assert_eq!(check((a.cancel_step)(c), "fmi2CancelStep"), ERROR);
                    assert_eq!(
                        check(
                            (a.get_directional_derivative)(
                                c,
                                vr.as_ptr(),
                                1,
                                vr.as_ptr(),
                                1,
                                v.as_ptr(),
                                v.as_mut_ptr()
                            ),
                            "dd"
                        ),
                        // A state output with respect to itself: defined in these modes (providesDirectionalDerivative).
                        if matches!(mode, Mode::Init | Mode::StepComplete | Mode::StepFailed | Mode::Terminated)
                            && is_state_output(kind, vr[0])
                        {
                            OK
                        } else {
                            ERROR
                        }
                    );
                    assert_eq!(
                        check((a.set_real_input_derivatives)(c, vr.as_ptr(), 1, order.as_ptr(), v.as_ptr()), "sid"),
                        ERROR
                    );
                    assert_eq!(
                        check(
                            (a.get_real_output_derivatives)(c, vr.as_ptr(), 1, order.as_ptr(), v.as_mut_ptr()),
                            "god"
                        ),
                        ERROR
                    );
                }
                _ => {
                    let names =
                        [c"logEvents".as_ptr(), c"logStatusError".as_ptr(), c"logBogus".as_ptr(), c"logAll".as_ptr()];
                    let n = usize::from(input.u8() % 3);
                    let first = usize::from(input.u8() % 2);
                    check(
                        (a.set_debug_logging)(c, c_int::from(input.u8() & 1), n, names[first..].as_ptr()),
                        "fmi2SetDebugLogging",
                    );
                }
            }
        }
    }
}
