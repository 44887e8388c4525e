//! Fuzz drivers of the FMU: bytes → a sequence of FMI calls on the exported
//! functions, and bytes → mutations of a serialized FMU state fed to
//! fmi2DeSerializeFMUstate. Shared by `tests/fmu/fuzz.rs` (seeded random
//! inputs, bounded, part of `cargo test`) and `fuzz-fmu/` (cargo fuzz,
//! coverage-guided, by hand); needs the module `fmu` beside it.
//!
//! The instances are of the torque FMU and of the FMUs of a current and of a voltage
//! drive, each also with the motor current as a fifth state ([`DRIVE_RIGS`], packed into a
//! resources folder of the run), whose input at value reference 1 is the drive's command.
//!
//! The oracle: no call returns fmi2Fatal (this FMU only returns it for a caught
//! panic, which is a bug) or a status outside 0..=4; a call the FMI 2.0 state
//! machine forbids in the instance's state (tracked here from the statuses seen)
//! is fmi2Error; fmi2GetReal never answers fmi2OK with a NaN; after fmi2OK from
//! fmi2DoStep the time has not passed the stop time and the state is finite; a
//! non-finite value is refused (but +inf on a drive's limit, which means no limit);
//! a serialized state is only read by an FMU of the drive that wrote it.
#![allow(dead_code, clippy::unwrap_used)]

use super::fmu::{self, Callbacks, DISCARD, ERROR, FATAL, InstantiateOptions, OK, api};
use furuta_fmu::{Defaults, Structure, serialized_size, variables_for};
use furuta_model::{DriveKind, ParameterFile};
use std::ffi::{CString, c_char, c_int, c_void};

/// The parameter files of the drive FMUs besides the torque FMU: Table I on a servo drive
/// (km = 0.05 N·m/A, i_max = 2.5 A) and on a DC motor (km = 0.05 N·m/A, Rm = 2 Ω, v_max = 12 V),
/// then the same with the motor current as a state: a current loop of wc = 200 rad/s and a
/// winding inductance Lm = 1 mH.
pub const DRIVE_RIGS: [&str; 4] = [
    "drive = \"current\"\nkm = 0.05\ni_max = 2.5\n",
    "drive = \"voltage\"\nkm = 0.05\nRm = 2.0\nv_max = 12.0\n",
    "drive = \"current\"\nkm = 0.05\ni_max = 2.5\nwc = 200.0\n",
    "drive = \"voltage\"\nkm = 0.05\nRm = 2.0\nLm = 1e-3\nv_max = 12.0\n",
];

/// How many FMUs an instance can be of: the torque FMU and those of [`DRIVE_RIGS`], in the
/// order of [`Structure::ALL`].
pub const N_FMUS: usize = 1 + DRIVE_RIGS.len();

/// The FMUs an instance can be of: the torque FMU, then those of [`DRIVE_RIGS`].
pub struct Fmus {
    /// (structure, fmuResourceLocation, GUID) of each.
    fmus: Vec<(Structure, Option<CString>, CString)>,
    /// The resources folders of the drive FMUs, removed on drop.
    _dirs: Vec<tempfile::TempDir>,
}

impl Fmus {
    /// The torque FMU (no resources) and the drive FMUs, each drive's parameters.toml
    /// written into a new folder.
    pub fn new() -> Fmus {
        let mut fmus = vec![(Structure::from(DriveKind::Torque), None, CString::new(furuta_fmu::guid()).unwrap())];
        let mut dirs = Vec::new();
        for toml in DRIVE_RIGS {
            let file = ParameterFile::with_current_from_toml_str(toml).unwrap();
            let dir = tempfile::tempdir().unwrap();
            std::fs::write(dir.path().join(furuta_fmu::PARAMETER_FILE), toml).unwrap();
            let uri = CString::new(format!("file://{}/", dir.path().display())).unwrap();
            let guid = CString::new(furuta_fmu::guid_for(&Defaults::from_file(&file))).unwrap();
            fmus.push((Structure::from(&file.drive), Some(uri), guid));
            dirs.push(dir);
        }
        Fmus { fmus, _dirs: dirs }
    }

    /// The structure of FMU `k` (0 torque, 1 current, 2 voltage, 3 current loop, 4 inductance).
    fn kind(&self, k: usize) -> Structure {
        self.fmus[k].0
    }

    /// The fmuResourceLocation of FMU `k`, or NULL.
    fn location(&self, k: usize) -> *const c_char {
        self.fmus[k].1.as_ref().map_or(std::ptr::null(), |u| u.as_ptr())
    }

    /// The GUID of FMU `k`.
    fn guid(&self, k: usize) -> &CString {
        &self.fmus[k].2
    }

    /// A Co-Simulation instance of FMU `k`, with a logger.
    fn instance(&self, k: usize) -> fmu::Instance {
        let (_, uri, guid) = &self.fmus[k];
        let opts = InstantiateOptions {
            resource_location: uri.as_ref().map(|u| u.to_str().unwrap().to_string()),
            guid: guid.to_str().unwrap().to_string(),
            ..Default::default()
        };
        fmu::Instance::with(opts).map_err(|log| log.messages()).expect("fmi2Instantiate")
    }
}

impl Default for Fmus {
    fn default() -> Self {
        Fmus::new()
    }
}

/// The number of variables of the FMU of `kind` (value references 0 up to it).
fn n_variables(kind: Structure) -> u8 {
    variables_for(kind).len() as u8
}

/// Whether value reference `vr` of the FMU of drive `kind` is a drive's limit (i_max, v_max),
/// for which +inf is legal.
fn is_limit(kind: Structure, vr: u32) -> bool {
    variables_for(kind).get(vr as usize).is_some_and(|v| matches!(v.name, "i_max" | "v_max"))
}

/// The structure of the FMU that serialized `b` (a state that was read): version 1 is the
/// torque FMU's, version 2 (four states) and 3 (the motor current a state) name the drive
/// after the core's fields.
fn kind_of_bytes(b: &[u8]) -> Structure {
    let drive = match (b[8], b.get(PAYLOAD_END)) {
        (1, _) => return Structure::from(DriveKind::Torque),
        (_, Some(1)) => DriveKind::Current,
        (_, Some(2)) => DriveKind::Voltage,
        other => panic!("a state that was read has version and drive bytes {other:?}"),
    };
    Structure { drive, current_state: b[8] == 3 }
}

/// Reads the fuzz input; past its end every read is 0.
pub struct Input<'a> {
    data: &'a [u8],
    at: usize,
}

impl<'a> Input<'a> {
    pub fn new(data: &'a [u8]) -> Self {
        Self { data, at: 0 }
    }
    pub fn done(&self) -> bool {
        self.at >= self.data.len()
    }
    pub fn u8(&mut self) -> u8 {
        let b = self.data.get(self.at).copied().unwrap_or(0);
        self.at += 1;
        b
    }
    pub fn u32(&mut self) -> u32 {
        u32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
    }
    /// A real: mostly one of the values that matter to this FMU, sometimes raw bits.
    pub fn real(&mut self) -> f64 {
        const SPECIAL: [f64; 24] = [
            0.0,
            -0.0,
            1e-12,
            1e-3,
            0.01,
            0.1,
            0.17,
            0.2,
            1.0,
            3.0,
            std::f64::consts::PI,
            -1.0,
            1e6,
            1e300,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            2.0 / 3.0,
            1e-9,
            0.2 / 3.0,
            -1e300,
        ];
        match self.u8() {
            b @ 0..=191 => SPECIAL[usize::from(b) % SPECIAL.len()],
            _ => f64::from_bits(u64::from(self.u32()) << 32 | u64::from(self.u32())),
        }
    }
    /// A communication step size: as [`Input::real`] but at most 10 s when positive, so
    /// that one execution stays short (the catalogue has the 1e6 s steps).
    pub fn step(&mut self) -> f64 {
        let h = self.real();
        if h > 10.0 { 10.0 } else { h }
    }
}

/// The FMI 2.0 Co-Simulation states this FMU has.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    Instantiated,
    Init,
    StepComplete,
    StepFailed,
    Terminated,
}

/// What the driver knows of an FMU state.
#[derive(Debug, Clone, Copy)]
struct Known {
    mode: Mode,
    stop: Option<f64>,
    /// The structure of the FMU it is a state of.
    kind: Structure,
}

fn mode_of_code(code: u8) -> Option<Mode> {
    [Mode::Instantiated, Mode::Init, Mode::StepComplete, Mode::StepFailed, Mode::Terminated]
        .get(usize::from(code))
        .copied()
}

/// End of the torque FMU's serialized payload (the core's fields): its 8-byte checksum
/// follows; a drive FMU's state (version 2) has its drive there, then the checksum.
const PAYLOAD_END: usize = furuta_fmu::SERIALIZED_SIZE - 8;
/// Offset of the stop-time flag: the run data after the parameters and the state
/// have a fixed size (stop flag 1, stop 8, tolerance flag and value 9 + 16,
/// step hint 8, grid origin, steps and step 3 · 8, last time 8 bytes).
const STOP_FLAG: usize = PAYLOAD_END - (1 + 8 + 9 + 16 + 8 + 3 * 8 + 8);

/// What the serialized bytes say (valid ones only reach here).
fn known_of_bytes(b: &[u8]) -> Known {
    let stop = (b[STOP_FLAG] == 1).then(|| f64::from_le_bytes(b[STOP_FLAG + 1..STOP_FLAG + 9].try_into().unwrap()));
    Known { mode: mode_of_code(b[16]).unwrap(), stop, kind: kind_of_bytes(b) }
}

struct Slot {
    c: *mut c_void,
    /// The structure of the FMU the instance is of.
    kind: Structure,
    known: Known,
    _log: Box<fmu::Log>,
    _callbacks: Box<Callbacks>,
}

/// The driver's world: the FMUs, instances, FMU states, serialized bytes.
struct World<'f> {
    fmus: &'f Fmus,
    slots: Vec<Slot>,
    states: Vec<(*mut c_void, Known)>,
    bytes: Vec<Vec<u8>>,
    stats: Stats,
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
}

impl std::ops::AddAssign for Stats {
    fn add_assign(&mut self, o: Stats) {
        self.calls += o.calls;
        self.other_drive_refused += o.other_drive_refused;
        for (a, b) in self.instances.iter_mut().zip(o.instances) {
            *a += b;
        }
    }
}

fn check(s: c_int, what: &str) -> c_int {
    assert!((0..=4).contains(&s), "{what}: status {s} outside fmi2Status");
    assert_ne!(s, FATAL, "{what}: fmi2Fatal, so the FMU caught a panic");
    s
}

/// Values by value reference; `None` unless fmi2OK (and then never NaN).
fn get_reals(c: *mut c_void, vrs: &[u32]) -> Option<Vec<f64>> {
    let mut v = vec![0.0; vrs.len()];
    // SAFETY: `c` is live; the arrays have `vrs.len()` elements.
    let s = check(unsafe { (api().get_real)(c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) }, "fmi2GetReal");
    if s != OK {
        return None;
    }
    assert!(v.iter().all(|x| !x.is_nan()), "fmi2GetReal {vrs:?}: fmi2OK with NaN: {v:?}");
    Some(v)
}

const TIME: u32 = 0;
/// The value references of the state outputs (θ0, θ̇0, θ1, θ̇1), from the FMU's own table.
fn state_vrs() -> Vec<u32> {
    ["theta0", "omega0", "theta1", "omega1"].into_iter().map(fmu::vr).collect()
}

/// Whether `vr` is a state output of the FMU of `kind`: a mechanical state, or the motor
/// current where it is a state.
fn is_state_output(kind: Structure, vr: u32) -> bool {
    state_vrs().contains(&vr)
        || kind.current_state && variables_for(kind).get(vr as usize).is_some_and(|v| v.name == "current")
}

impl<'f> World<'f> {
    fn new(fmus: &'f Fmus) -> Self {
        Self { fmus, slots: Vec::new(), states: Vec::new(), bytes: Vec::new(), stats: Stats::default() }
    }

    /// fmi2Instantiate with flags from the input: bits 6-7 the FMU (0 torque, 1 current,
    /// 2 voltage, 3 one with the motor current a state: the next byte's bit 0 picks the current
    /// loop (0) or the inductance (1)), bit 0 a wrong GUID (the torque FMU: a made-up one; a
    /// drive FMU: the next FMU's).
    fn instantiate(&mut self, input: &mut Input<'_>) {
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
            // A Model Exchange instance: the operations below model Co-Simulation's state machine.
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

    fn free_all(&mut self) {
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
    fn call(&mut self, i: usize, op: u8, input: &mut Input<'_>) {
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
                    assert_eq!(s == OK, mode == Init, "fmi2ExitInitializationMode in {mode:?}: {s}");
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

/// The length of a drive FMU's serialized state (format version 2) [bytes].
fn drive_size() -> usize {
    serialized_size(DriveKind::Current)
}

/// Where the checksum of `b` is, by its version field (2: a drive FMU's state, 3: with the
/// motor current), if `b` is long enough.
fn checksum_at(b: &[u8]) -> Option<usize> {
    let size = match b.get(8) {
        Some(&2) => drive_size(),
        Some(&3) => serialized_size(Structure { drive: DriveKind::Current, current_state: true }),
        _ => furuta_fmu::SERIALIZED_SIZE,
    };
    (b.len() >= size).then_some(size - 8)
}

/// Mutations of serialized bytes decoded from the input: flips, overwrites,
/// truncation, extension, a field set to a chosen real (a drive's parameter in a
/// drive FMU's state), a resealed checksum.
pub fn mutate(b: &mut Vec<u8>, input: &mut Input<'_>) {
    let n = input.u8() % 4;
    for _ in 0..n {
        match input.u8() % 6 {
            0 if !b.is_empty() => {
                let i = input.u32() as usize % b.len();
                b[i] ^= 1 << (input.u8() % 8);
            }
            1 if !b.is_empty() => {
                let i = input.u32() as usize % b.len();
                b[i] = input.u8();
            }
            2 => b.truncate(input.u32() as usize % (b.len() + 1)),
            3 => {
                let k = usize::from(input.u8() % 16);
                b.extend((0..k).map(|_| input.u8()));
            }
            4 if b.len() >= PAYLOAD_END => {
                // A real field of the payload (offsets 17 + 8k up to the checksum, roughly aligned).
                let at = 17 + 8 * (usize::from(input.u8()) % ((PAYLOAD_END - 17) / 8));
                let v = input.real();
                if at + 8 <= PAYLOAD_END {
                    b[at..at + 8].copy_from_slice(&v.to_le_bytes());
                }
            }
            5 if b.len() >= drive_size() => {
                // One of the six drive parameters (km, Rm, Lm, wc, i_max, v_max) after the drive's byte.
                let at = PAYLOAD_END + 1 + 8 * usize::from(input.u8() % 6);
                b[at..at + 8].copy_from_slice(&input.real().to_le_bytes());
            }
            _ => {}
        }
    }
    if let Some(k) = checksum_at(b).filter(|_| input.u8() % 2 == 0) {
        let sum = b[..k]
            .iter()
            .fold(0xcbf2_9ce4_8422_2325u64, |h, &x| (h ^ u64::from(x)).wrapping_mul(0x0000_0100_0000_01b3));
        b[k..k + 8].copy_from_slice(&sum.to_le_bytes());
    }
}

thread_local! {
    /// The FMUs of this thread's runs, their resources folders removed when the thread ends.
    static FMUS: Fmus = Fmus::new();
}

/// Decodes `data` into FMI calls on up to three instances and runs them; returns what ran.
pub fn run_calls(data: &[u8]) -> Stats {
    FMUS.with(|fmus| run_calls_on(fmus, data))
}

/// [`run_calls`] with the FMUs `fmus`.
fn run_calls_on(fmus: &Fmus, data: &[u8]) -> Stats {
    let mut input = Input::new(data);
    let mut world = World::new(fmus);
    let mut guard = 0;
    while !input.done() && guard < 400 {
        guard += 1;
        let op = input.u8();
        match op % 32 {
            30 if world.slots.len() < 3 => world.instantiate(&mut input),
            31 if !world.slots.is_empty() => {
                let i = usize::from(input.u8()) % world.slots.len();
                let slot = world.slots.swap_remove(i);
                // FMU states outlive the instance that made them: free them with another one, or now.
                if world.slots.is_empty() {
                    for (s, _) in world.states.iter_mut() {
                        // SAFETY: live instance and FMU state.
                        check(unsafe { (api().free_fmu_state)(slot.c, s) }, "fmi2FreeFMUstate");
                    }
                    world.states.clear();
                }
                // SAFETY: live instance, freed once.
                unsafe { (api().free_instance)(slot.c) };
            }
            code => {
                if world.slots.is_empty() {
                    world.instantiate(&mut Input::new(&[0]));
                }
                let i = usize::from(op >> 5) % world.slots.len();
                world.call(i, code % 20, &mut input);
            }
        }
    }
    let stats = world.stats;
    world.free_all();
    stats
}

/// Serialized states of an instance of each FMU of `fmus` in each state, for
/// [`run_state`] to mutate, with the index of the FMU.
fn state_seeds(fmus: &Fmus) -> Vec<(usize, Vec<u8>)> {
    let mut seeds = Vec::new();
    let script: [&[u8]; 5] = [&[], &[0, 1], &[0, 1, 2, 3], &[0, 1, 2, 3, 16], &[7, 0, 1, 2, 4]];
    for (k, ops) in (0..N_FMUS).flat_map(|k| script.map(|ops| (k, ops))) {
        let inst = fmus.instance(k);
        let kind = fmus.kind(k);
        for &op in ops {
            match op {
                0 => assert_eq!(inst.setup(None, 0.0, Some(10.0)), OK),
                1 => assert_eq!(inst.enter_init(), OK),
                2 => assert_eq!(inst.exit_init(), OK),
                3 => assert_eq!(inst.do_step(0.0, 0.25), OK),
                4 => assert_eq!(inst.do_step(0.0, 1.0), DISCARD),
                7 => {
                    // An absurd input (through a drive with its limit raised), for a failed step.
                    let limits = (0..u32::from(n_variables(kind))).filter(|&vr| is_limit(kind, vr));
                    for vr in limits.chain([1]) {
                        assert_eq!(inst.set_real_vr(&[vr], &[1e300]), OK);
                    }
                }
                16 => assert_eq!(inst.terminate(), OK),
                _ => {}
            }
        }
        let (_, mut s) = inst.get_fmu_state();
        seeds.push((k, inst.serialize(s).1));
        assert_eq!(inst.free_fmu_state(&mut s), OK);
    }
    seeds
}

/// Mutates a serialized state chosen by `data` and feeds it to fmi2DeSerializeFMUstate of
/// an instance of the FMU that wrote it (one time in four of the next FMU, which must
/// refuse it); a state that is read is then set and stepped. Returns whether it was read.
pub fn run_state(data: &[u8]) -> bool {
    run_state_of(data).1
}

/// [`run_state`], and the structure of the FMU whose instance the state was fed to.
pub fn run_state_of(data: &[u8]) -> (Structure, bool) {
    FMUS.with(|fmus| run_state_on(fmus, data))
}

/// [`run_state_of`] with the FMUs `fmus`.
fn run_state_on(fmus: &Fmus, data: &[u8]) -> (Structure, bool) {
    thread_local! {
        static SEEDS: Vec<(usize, Vec<u8>)> = FMUS.with(state_seeds);
    }
    let mut input = Input::new(data);
    let (own, mut b) = match input.u8() {
        k @ 0..=249 => SEEDS.with(|seeds| seeds[usize::from(k) % seeds.len()].clone()),
        k => (usize::from(k) % N_FMUS, data.to_vec()),
    };
    let k = if input.u8() % 4 == 3 { (own + 1) % N_FMUS } else { own };
    let kind = fmus.kind(k);
    mutate(&mut b, &mut input);
    let inst = fmus.instance(k);
    let (s, mut state) = inst.deserialize(&b);
    check(s, "fmi2DeSerializeFMUstate");
    assert_eq!(s == OK, !state.is_null());
    if s != OK {
        assert_eq!(s, ERROR);
        return (kind, false);
    }
    assert_eq!(kind_of_bytes(&b), kind, "a state of another drive was read");
    if mode_of_code(b[16]).is_none() {
        // A Model Exchange mode (6, 7): a state no Co-Simulation instance accepts.
        assert_eq!(check(inst.set_fmu_state(state), "fmi2SetFMUstate"), ERROR);
        assert_eq!(inst.free_fmu_state(&mut state), OK);
        return (kind, true);
    }
    let known = known_of_bytes(&b);
    assert_eq!(check(inst.set_fmu_state(state), "fmi2SetFMUstate"), OK);
    assert_eq!(inst.free_fmu_state(&mut state), OK);
    let mut world = World::new(fmus);
    world.slots.push(Slot {
        c: inst.c,
        kind,
        known,
        _log: Box::new(fmu::Log::default()),
        _callbacks: Box::new(Callbacks {
            logger: None,
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: std::ptr::null_mut(),
        }),
    });
    if known.mode != Mode::Instantiated {
        let v = get_reals(inst.c, &[TIME]).unwrap();
        if let Some(stop) = known.stop {
            assert!(
                v[0] <= stop || v[0] - stop <= 1e-9 * stop.abs(),
                "a state at {} past its stop time {stop} was read",
                v[0]
            );
        }
    }
    for op in [3u8, 6, 10, 13, 14, 11, 3, 16, 15] {
        world.call(0, op, &mut input);
    }
    // The instance belongs to `inst`; only forget the slot.
    world.slots.clear();
    for (s, _) in world.states.iter_mut() {
        assert_eq!(inst.free_fmu_state(s), OK);
    }
    (kind, true)
}

/// Inputs that replay the misuse catalogue's sequences, to start the fuzzers from.
pub fn seeds() -> Vec<Vec<u8>> {
    // Op bytes: low 5 bits the call (see `World::call`, 30 instantiate, 31 free), high 3 bits the instance.
    const SETUP: u8 = 0;
    const ENTER: u8 = 1;
    const EXIT: u8 = 2;
    const STEP: u8 = 3;
    const SET: u8 = 7;
    const GET_STATE: u8 = 10;
    const SET_STATE: u8 = 11;
    const SERIALIZE: u8 = 13;
    const DESERIALIZE: u8 = 14;
    const TERMINATE: u8 = 16;
    const RESET: u8 = 15;
    // fmi2Instantiate's flags for the FMUs of the drives.
    const CURRENT: u8 = 64;
    const VOLTAGE: u8 = 128;
    const FIVE: u8 = 192;
    vec![
        // The standard sequence: setup (stop 3 s), enter, exit, steps of 1 ms at the instance's time, terminate.
        vec![30, 0, SETUP, 0, 0, 9, 2, ENTER, EXIT, STEP, 1, 3, STEP, 1, 3, STEP, 1, 3, TERMINATE, 31, 0],
        // Every call in the wrong state.
        vec![
            30, 0, STEP, 1, 3, 1, EXIT, TERMINATE, 6, 1, 0, 17, 0, SETUP, 0, 0, 0, 0, ENTER, SETUP, 0, 0, 0, 0, ENTER,
            STEP, 1, 3, 1,
        ],
        // The pulse: τ = 0.17 N·m, steps of 0.2/3 s onto the edge with the stop time on it.
        vec![30, 0, SET, 1, 1, 6, SETUP, 0, 0, 7, 2, ENTER, EXIT, STEP, 1, 22, STEP, 1, 22, STEP, 1, 22, STEP, 1, 22],
        // Non-finite and huge values.
        vec![
            30, 0, SET, 3, 1, 17, 2, 18, 3, 13, SET, 1, 1, 14, SETUP, 0, 0, 0, 0, ENTER, EXIT, STEP, 1, 9, STEP, 1, 12,
        ],
        // 1e-12 s steps against a stop time.
        vec![30, 0, SETUP, 0, 0, 2, 2, ENTER, EXIT, STEP, 1, 2, STEP, 1, 2, STEP, 1, 2],
        // Save, step, serialize, deserialize (corrupted and resealed), restore, reset.
        vec![
            30,
            0,
            SETUP,
            0,
            0,
            0,
            0,
            ENTER,
            EXIT,
            STEP,
            1,
            5,
            GET_STATE,
            0,
            STEP,
            1,
            5,
            SERIALIZE,
            0,
            0,
            DESERIALIZE,
            0,
            1,
            0,
            0,
            0,
            0,
            0,
            1,
            SET_STATE,
            1,
            DESERIALIZE,
            0,
            0,
            1,
            SET_STATE,
            0,
            RESET,
        ],
        // Two instances, one failed step, states across instances, a free in between.
        vec![
            30,
            0,
            30,
            0,
            SET,
            1,
            1,
            13,
            SETUP,
            0,
            0,
            0,
            0,
            ENTER,
            EXIT,
            STEP,
            1,
            10,
            GET_STATE | 32,
            0,
            GET_STATE,
            0,
            SET_STATE | 32,
            1,
            31,
            0,
            TERMINATE,
            RESET,
        ],
        // Refused instantiations.
        vec![30, 1, 30, 2, 0, 30, 4, 30, 8, 30, 16, 30, 32],
        // The standard sequence on the current-drive FMU (flags 64) and on the voltage-drive FMU (128).
        vec![30, CURRENT, SETUP, 0, 0, 9, 2, ENTER, EXIT, STEP, 1, 3, STEP, 1, 3, STEP, 1, 3, TERMINATE, 31, 0],
        vec![30, VOLTAGE, SETUP, 0, 0, 9, 2, ENTER, EXIT, STEP, 1, 3, STEP, 1, 3, STEP, 1, 3, TERMINATE, 31, 0],
        // The same on the FMUs with the motor current as a state (flags 192, then 0 the loop, 1 the inductance).
        vec![30, FIVE, 0, SETUP, 0, 0, 9, 2, ENTER, EXIT, STEP, 1, 3, STEP, 1, 3, STEP, 1, 3, TERMINATE, 31, 0],
        vec![30, FIVE, 1, SETUP, 0, 0, 9, 2, ENTER, EXIT, STEP, 1, 3, STEP, 1, 3, STEP, 1, 3, TERMINATE, 31, 0],
        // A state of the inductance FMU set into the quasi-static voltage FMU's instance (refused).
        vec![30, FIVE, 1, 30, VOLTAGE, SETUP, 0, 0, 0, 0, ENTER, EXIT, STEP, 1, 5, GET_STATE, 0, SET_STATE | 32, 0],
        // A drive FMU's command (0.17, then 1e300), its limit set to +inf (legal) and NaN (refused).
        vec![
            30, VOLTAGE, SET, 1, 1, 6, SETUP, 0, 0, 0, 0, ENTER, EXIT, STEP, 1, 5, SET, 1, 28, 18, SET, 1, 28, 17, SET,
            1, 1, 13, STEP, 1, 9,
        ],
        vec![30, CURRENT, SET, 1, 27, 18, SET, 1, 1, 13, SETUP, 0, 0, 0, 0, ENTER, EXIT, STEP, 1, 9, STEP, 1, 12],
        // The GUID of another drive's FMU (refused); states across the FMUs of two drives (refused).
        vec![30, CURRENT | 1, 30, VOLTAGE | 1],
        vec![
            30,
            0,
            30,
            CURRENT,
            SETUP | 32,
            0,
            0,
            0,
            0,
            ENTER | 32,
            EXIT | 32,
            STEP | 32,
            1,
            5,
            GET_STATE | 32,
            0,
            SET_STATE,
            0,
            SERIALIZE | 32,
            0,
            0,
            DESERIALIZE,
            0,
            0,
            1,
            SET_STATE | 32,
            1,
        ],
    ]
}
