//! Fuzz driver of the FMU's FMI 3.0 functions: bytes → a sequence of fmi3 calls on
//! Co-Simulation and Model Exchange instances of the torque FMU and of the drive FMUs (a
//! current and a voltage drive, each also with the motor current as a fifth state). Shared by `tests/fmu/fmi3_fuzz.rs` (seeded
//! random inputs, bounded, part of `cargo test`) and `fuzz-fmu/fuzz_targets/fmi3_calls.rs`
//! (cargo fuzz, coverage-guided); needs the modules `fmu` and `fmi3` beside it.
//!
//! The oracle: every status lies in fmi3OK..fmi3Fatal and is never fmi3Fatal (this FMU only
//! returns it for a caught panic, a bug); a call that changes the mode and that the state
//! machine (tracked here from the statuses seen) forbids is fmi3Error; an fmi3Error leaves the
//! serialized state byte for byte as it was; fmi3GetFloat64 never answers fmi3OK with a NaN;
//! fmi3DoStep's out-arguments are those of a step without events (and after fmi3OK
//! lastSuccessfulTime is the instance's time); fmi3UpdateDiscreteStates asks for nothing but
//! announces the encoders' next sample, after the instance's time; Model Exchange's
//! fmi3SetTime to a finite time is refused exactly when it lies before the start time, the
//! second-last fmi3CompletedIntegratorStep or the last event mode ([`TimeBounds`], tracked
//! from the calls that succeeded).
#![allow(dead_code, clippy::unwrap_used)]

use super::fmi3::{Instance3, Kind, Options3, api3};
use super::fmu::{DISCARD, ERROR, FATAL, OK};

/// Reads the fuzz input; past its end every read is 0.
pub struct Bytes<'a> {
    data: &'a [u8],
    at: usize,
}

impl<'a> Bytes<'a> {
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
    /// A real: mostly one of the values that matter to this FMU, sometimes raw bits.
    pub fn real(&mut self) -> f64 {
        const SPECIAL: [f64; 20] = [
            0.0,
            -0.0,
            1e-12,
            1e-3,
            0.01,
            0.17,
            0.2,
            1.0,
            3.0,
            std::f64::consts::PI,
            -1.0,
            1e6,
            1e300,
            f64::MAX,
            5e-324,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            2.0 / 3.0,
            -1e300,
        ];
        match self.u8() {
            b @ 0..=191 => SPECIAL[usize::from(b) % SPECIAL.len()],
            _ => f64::from_bits(u64::from_le_bytes(std::array::from_fn(|_| self.u8()))),
        }
    }
    /// A step size: as [`Bytes::real`] but at most 10 s, so that one execution stays short.
    pub fn step(&mut self) -> f64 {
        self.real().min(10.0)
    }
    /// A value reference: mostly one of the tables' (0..=40) or just past the largest, sometimes any.
    pub fn vr(&mut self) -> u32 {
        match self.u8() {
            b @ 0..=223 => u32::from(b) % 42,
            b => u32::from(b) << 20,
        }
    }
}

/// The FMI 3.0 states the driver tracks (`None` in [`World::mode`]: not known, after restoring
/// bytes the fuzzer mutated).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    Instantiated,
    Init,
    Step,
    StepFailed,
    Event,
    ContinuousTime,
    Terminated,
}

/// What bounds Model Exchange's time from below (FMI 3.0 §3.2.1), as the driver saw it.
#[derive(Debug, Clone, Copy)]
struct TimeBounds {
    /// The start time of fmi3EnterInitializationMode [s].
    start: f64,
    /// The second-last and last fmi3CompletedIntegratorStep's times [s].
    steps: [f64; 2],
    /// The last event mode's time, initialization's included [s].
    event: f64,
    /// The instance's time [s].
    time: f64,
}

impl TimeBounds {
    fn at_start(start: f64) -> Self {
        TimeBounds { start, steps: [start; 2], event: start, time: start }
    }

    /// Whether the FMU must refuse the finite time `t`: before a bound by more than
    /// 1e-9·|t| (the FMU's tolerance for equal times).
    fn refuses(&self, t: f64) -> bool {
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(b.abs());
        [self.start, self.steps[0], self.event].iter().any(|&b| t < b && !close(t, b))
    }
}

struct World {
    inst: Instance3,
    /// Model Exchange's time bounds (`None`: not known, before initialization or after a
    /// state was restored).
    time: Option<TimeBounds>,
    /// The start time of the last fmi3EnterInitializationMode that succeeded [s].
    start: f64,
    /// Which FMU of [`DRIVE_RIGS3`] the instances are of (0 the torque FMU).
    fmu: usize,
    /// Its number of continuous states (4, or 5 with the motor current).
    n_states: usize,
    mode: Option<Mode>,
    states: Vec<(*mut std::ffi::c_void, Option<Mode>)>,
    calls: usize,
}

fn check(s: i32, what: &str) -> i32 {
    assert!((0..=4).contains(&s), "{what}: status {s} outside fmi3Status");
    assert_ne!(s, FATAL, "{what}: fmi3Fatal, so the FMU caught a panic");
    s
}

/// The parameter files of the drive FMUs the driver instantiates besides the torque FMU: Table I
/// on a servo drive (km = 0.05 N·m/A, i_max = 2.5 A), on a DC motor (km = 0.05 N·m/A,
/// Rm = 2 Ω, v_max = 12 V), and the same with the motor current as a state (a current loop of
/// wc = 200 rad/s, an inductance Lm = 1 mH).
pub const DRIVE_RIGS3: [&str; 4] = [
    "drive = \"current\"\nkm = 0.05\ni_max = 2.5\n",
    "drive = \"voltage\"\nkm = 0.05\nRm = 2.0\nv_max = 12.0\n",
    "drive = \"current\"\nkm = 0.05\ni_max = 2.5\nwc = 200.0\n",
    "drive = \"voltage\"\nkm = 0.05\nRm = 2.0\nLm = 1e-3\nv_max = 12.0\n",
];

/// A drive FMU's resources folder (removed with it), instantiation token and number of states.
struct Packed3 {
    dir: tempfile::TempDir,
    token: String,
    n_states: usize,
}

thread_local! {
    static PACKED3: Vec<Packed3> = DRIVE_RIGS3
        .iter()
        .map(|toml| {
            let dir = tempfile::tempdir().unwrap();
            std::fs::write(dir.path().join(furuta_fmu::PARAMETER_FILE), toml).unwrap();
            let file = furuta_model::ParameterFile::with_current_from_toml_str(toml).unwrap();
            let token = furuta_fmu::guid_for(&furuta_fmu::Defaults::from_file(&file));
            Packed3 { dir, token, n_states: furuta_fmu::Structure::from(&file.drive).n_states() }
        })
        .collect();
}

/// A new instance of `kind` of FMU `fmu` (0 the torque FMU, k > 0 that of `DRIVE_RIGS3[k - 1]`)
/// and its number of continuous states.
fn new_instance(kind: Kind, fmu: usize) -> (Instance3, usize) {
    let base = Options3 { logging_on: false, ..Options3::new(kind) };
    let (options, n) = match fmu {
        0 => (base, furuta_model::N_STATES),
        k => PACKED3.with(|p| {
            let p = &p[k - 1];
            let path = Some(p.dir.path().display().to_string());
            (Options3 { token: Some(p.token.clone()), resource_path: path, ..base }, p.n_states)
        }),
    };
    (Instance3::with(options).map_err(|l| l.messages()).unwrap(), n)
}

impl World {
    /// Runs `call`, checks its status and, for fmi3Error, that nothing changed; returns the status.
    fn call(&mut self, what: &str, call: impl FnOnce(&Instance3) -> i32) -> i32 {
        let before = self.inst.serialized();
        let s = check(call(&self.inst), what);
        if s == ERROR {
            assert_eq!(self.inst.serialized(), before, "{what}: fmi3Error changed the state");
        }
        self.calls += 1;
        s
    }

    /// A mode-changing call: allowed only `from` the given modes (when the mode is known), and
    /// then in mode `to`.
    fn transition(&mut self, what: &str, from: &[Mode], to: Mode, call: impl FnOnce(&Instance3) -> i32) {
        let s = self.call(what, call);
        match self.mode {
            Some(m) if !from.contains(&m) => assert_eq!(s, ERROR, "{what} in {m:?}"),
            _ if s == OK => self.mode = Some(to),
            _ => {}
        }
    }

    fn cs(&self) -> bool {
        self.inst.kind == Kind::CoSimulation
    }

    fn op(&mut self, b: &mut Bytes<'_>) {
        use Mode::*;
        match b.u8() % 22 {
            0 => {
                let (tol, start, stop) = (b.real(), b.real(), b.real());
                let (t, s) = (b.u8() & 1 == 1, b.u8() & 1 == 1);
                let was = self.mode;
                self.transition("fmi3EnterInitializationMode", &[Instantiated], Init, |i| {
                    i.enter_init(t.then_some(tol), start, s.then_some(stop))
                });
                if was != self.mode {
                    self.start = start;
                }
            }
            1 => {
                let to = if self.cs() { Step } else { Event };
                let was = self.mode;
                self.transition("fmi3ExitInitializationMode", &[Init], to, Instance3::exit_init);
                if was == Some(Init) && self.mode == Some(Event) {
                    self.time = Some(TimeBounds::at_start(self.start));
                }
            }
            2 => {
                let t = if b.u8() < 224 { self.inst.get_f64_vr(&[0]).1[0] } else { b.real() };
                let h = b.step();
                let before = self.inst.serialized();
                let r = self.inst.do_step(t, h);
                self.calls += 1;
                check(r.status, "fmi3DoStep");
                match r.status {
                    OK => {
                        assert_eq!(self.mode.unwrap_or(Step), Step, "fmi3DoStep OK");
                        assert!(!r.event_handling_needed && !r.terminate_simulation && !r.early_return, "{r:?}");
                        assert_eq!([r.last_successful_time], self.inst.f64s(&["time"])[..], "{r:?}");
                    }
                    DISCARD => {
                        assert!(r.terminate_simulation && !r.early_return, "{r:?}");
                        self.mode = Some(StepFailed);
                    }
                    ERROR => assert_eq!(self.inst.serialized(), before, "fmi3DoStep: fmi3Error changed the state"),
                    s => panic!("fmi3DoStep: status {s}"),
                }
            }
            3 => {
                let (vr, v) = (b.vr(), b.real());
                // SAFETY: live instance; one element each.
                self.call("fmi3SetFloat64", |i| unsafe { (api3().set_float64)(i.c, &vr, 1, &v, 1) });
            }
            4 => {
                let vrs: Vec<u32> = (0..b.u8() % 6).map(|_| b.vr()).collect();
                let mut got = (0, Vec::new());
                self.call("fmi3GetFloat64", |i| {
                    got = i.get_f64_vr(&vrs);
                    got.0
                });
                if got.0 == OK {
                    assert!(got.1.iter().all(|x| !x.is_nan()), "fmi3GetFloat64 {vrs:?}: fmi3OK with NaN {:?}", got.1);
                }
            }
            5 => {
                let (vr, v) = (b.vr(), i32::from(b.u8()) - 8);
                // SAFETY: live instance; one element each.
                self.call("fmi3SetInt32", |i| unsafe { (api3().set_int32)(i.c, &vr, 1, &v, 1) });
                let mut out = 0;
                // SAFETY: live instance; one element each.
                self.call("fmi3GetInt32", |i| unsafe { (api3().get_int32)(i.c, &vr, 1, &mut out, 1) });
            }
            6 => {
                let to = Terminated;
                self.transition("fmi3Terminate", &[Step, StepFailed, Event, ContinuousTime], to, Instance3::terminate)
            }
            7 => {
                let s = self.call("fmi3Reset", Instance3::reset);
                assert_eq!(s, OK, "fmi3Reset");
                self.mode = Some(Instantiated);
                self.time = None;
            }
            8 => {
                let (s, p) = self.inst.get_state();
                self.calls += 1;
                assert_eq!(check(s, "fmi3GetFMUState"), OK);
                self.states.push((p, self.mode));
            }
            9 if !self.states.is_empty() => {
                let k = usize::from(b.u8()) % self.states.len();
                let (p, mode) = self.states[k];
                let s = self.call("fmi3SetFMUState", |i| i.set_state(p));
                if s == OK {
                    self.mode = mode;
                    self.time = None;
                }
            }
            10 => {
                let mut bytes = self.inst.serialized();
                let (at, bit) = (usize::from(b.u8()) * 7 % bytes.len(), b.u8() % 8);
                if b.u8() & 1 == 1 {
                    bytes[at] ^= 1 << bit;
                }
                let s = self.call("fmi3DeserializeFMUState", |i| i.restore(&bytes));
                if s == OK {
                    self.mode = None;
                    self.time = None;
                }
            }
            11 => {
                let was = self.mode;
                self.transition("fmi3EnterEventMode", &[ContinuousTime], Event, Instance3::enter_event_mode);
                if let (Some(ContinuousTime), Some(Event), Some(tb)) = (was, self.mode, self.time.as_mut()) {
                    tb.event = tb.time;
                }
            }
            12 => {
                let s = self.call("fmi3UpdateDiscreteStates", |i| {
                    let (s, flags, next) = i.update_discrete_states();
                    if s == OK {
                        assert_eq!(flags[..4], [false; 4], "{flags:?}");
                        // The encoders' next sample, strictly after the instance's time.
                        let t = i.get_f64_vr(&[0]).1[0];
                        assert!(!flags[4] || (next.is_finite() && next > t), "next event {next} at t = {t}");
                    }
                    s
                });
                if self.mode.is_some_and(|m| m != Event) {
                    assert_eq!(s, ERROR);
                }
            }
            13 => self.transition(
                "fmi3EnterContinuousTimeMode",
                &[Event],
                ContinuousTime,
                Instance3::enter_continuous_time_mode,
            ),
            14 => {
                let t = b.real();
                let s = self.call("fmi3SetTime", |i| i.set_time(t));
                let running = matches!(self.mode, Some(Event | ContinuousTime));
                if let (true, true, Some(tb)) = (running, t.is_finite(), self.time.as_mut()) {
                    let expected = if tb.refuses(t) { ERROR } else { OK };
                    assert_eq!(s, expected, "fmi3SetTime({t}) with {tb:?}");
                    if s == OK {
                        tb.time = t;
                    }
                }
            }
            15 => {
                let n = self.n_states;
                let x: Vec<f64> =
                    (0..if b.u8() < 240 { n } else { usize::from(b.u8() % 7) }).map(|_| b.real()).collect();
                self.call("fmi3SetContinuousStates", |i| i.set_states(&x));
            }
            16 => {
                let n = self.n_states;
                self.call("fmi3GetContinuousStateDerivatives", |i| {
                    let mut dx = vec![f64::NAN; n];
                    // SAFETY: live instance, `dx` of n elements.
                    let s = unsafe { (api3().get_continuous_state_derivatives)(i.c, dx.as_mut_ptr(), n) };
                    if s == OK {
                        assert!(dx.iter().all(|d| d.is_finite()), "{dx:?}");
                    }
                    s
                });
                let s = self.call("fmi3CompletedIntegratorStep", |i| i.completed_integrator_step().0);
                if let (OK, Some(ContinuousTime), Some(tb)) = (s, self.mode, self.time.as_mut()) {
                    tb.steps = [tb.steps[1], tb.time];
                }
            }
            17 | 18 => {
                let adjoint = b.u8() & 1 == 1;
                let u: Vec<u32> = (0..1 + b.u8() % 4).map(|_| b.vr()).collect();
                let k: Vec<u32> = (0..1 + b.u8() % 4).map(|_| b.vr()).collect();
                let (n_seed, n_out) = if adjoint { (u.len(), k.len()) } else { (k.len(), u.len()) };
                let seed: Vec<f64> = (0..n_seed).map(|_| b.real()).collect();
                let mut out = vec![0.0; n_out];
                let f = if adjoint { api3().get_adjoint_derivative } else { api3().get_directional_derivative };
                let name = if adjoint { "fmi3GetAdjointDerivative" } else { "fmi3GetDirectionalDerivative" };
                // SAFETY: live instance; every array valid for the length given.
                let s = self.call(name, |i| unsafe {
                    f(i.c, u.as_ptr(), u.len(), k.as_ptr(), k.len(), seed.as_ptr(), n_seed, out.as_mut_ptr(), n_out)
                });
                if s == OK {
                    assert!(out.iter().all(|x| x.is_finite()), "{name}: {out:?}");
                }
            }
            19 => {
                // SAFETY: live instance.
                let s = self.call("fmi3EnterConfigurationMode", |i| unsafe { (api3().enter_configuration_mode)(i.c) });
                assert_eq!(s, ERROR);
            }
            20 => {
                let on = b.u8() & 1 == 1;
                // SAFETY: live instance; no categories.
                let s = self.call("fmi3SetDebugLogging", |i| unsafe {
                    (api3().set_debug_logging)(i.c, on, 0, std::ptr::null())
                });
                assert_eq!(s, OK);
            }
            _ => {
                self.free_states();
                let kind = if b.u8() & 1 == 0 { Kind::CoSimulation } else { Kind::ModelExchange };
                (self.inst, self.n_states) = new_instance(kind, self.fmu);
                self.mode = Some(Mode::Instantiated);
                self.time = None;
            }
        }
    }

    fn free_states(&mut self) {
        for (mut p, _) in self.states.drain(..) {
            assert_eq!(self.inst.free_state(&mut p), OK);
        }
    }
}

/// Decodes `data` into fmi3 calls (the first byte picks the interface with bit 0 and the FMU
/// with the rest: 0 the torque FMU, k = 1..=4 that of `DRIVE_RIGS3[k - 1]`, modulo 5) and runs
/// them with the oracle of the module doc; returns the number of calls made.
pub fn run_calls3(data: &[u8]) -> usize {
    run_calls3_of(data).1
}

/// [`run_calls3`], and the FMU its instances were of (0 torque, 1..=4 those of `DRIVE_RIGS3`).
pub fn run_calls3_of(data: &[u8]) -> (usize, usize) {
    let mut b = Bytes::new(data);
    let first = b.u8();
    let kind = if first & 1 == 0 { Kind::CoSimulation } else { Kind::ModelExchange };
    let fmu = usize::from(first >> 1) % (1 + DRIVE_RIGS3.len());
    let (inst, n_states) = new_instance(kind, fmu);
    let mut w = World {
        inst,
        time: None,
        start: 0.0,
        fmu,
        n_states,
        mode: Some(Mode::Instantiated),
        states: Vec::new(),
        calls: 0,
    };
    let mut ops = 0;
    while !b.done() && ops < 400 {
        w.op(&mut b);
        ops += 1;
    }
    w.free_states();
    (fmu, w.calls)
}

/// Inputs that walk the standard sequences: a Co-Simulation run, a Model Exchange run with an
/// event, one with times that go back, states saved and restored, and a failed step.
pub fn seeds3() -> Vec<Vec<u8>> {
    vec![
        // CS: init, exit, set tau, steps, get, terminate, reset.
        vec![0, 0, 3, 0, 0, 0, 0, 1, 3, 1, 5, 2, 0, 3, 2, 0, 3, 4, 3, 18, 20, 0, 6, 7],
        // ME: init, exit, update, continuous time, set time and states, derivatives, event, terminate.
        vec![1, 0, 3, 0, 0, 0, 0, 1, 12, 13, 14, 7, 15, 0, 0, 9, 0, 16, 11, 12, 13, 17, 0, 1, 2, 1, 6],
        // ME: steps completed at 1, 0.2 and 3 s, then times before the start, the second-last
        // step and the last event mode (all refused), an event, terminate.
        vec![1, 0, 3, 0, 0, 0, 0, 1, 12, 13, 14, 7, 16, 14, 6, 16, 14, 8, 16, 14, 10, 14, 4, 11, 12, 14, 7, 13, 6],
        // CS with a state saved, steps, restored, serialized and mutated.
        vec![0, 0, 3, 0, 0, 0, 0, 1, 8, 2, 0, 3, 2, 0, 3, 9, 0, 10, 5, 3, 1, 10, 0, 0, 0],
        // CS: a huge input, then a step that fails, and what follows.
        vec![0, 3, 1, 13, 0, 3, 0, 0, 0, 0, 1, 2, 0, 7, 2, 0, 3, 6, 7, 21, 1],
    ]
    .into_iter()
    // The same on each drive FMU (first byte + 2k: FMU k).
    .flat_map(|s| {
        (0..=DRIVE_RIGS3.len() as u8).map(move |k| {
            let mut t = s.clone();
            t[0] += 2 * k;
            t
        })
    })
    .collect()
}
