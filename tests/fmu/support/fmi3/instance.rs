//! An FMI 3.0 instance of either interface with its log ([`Instance3`]), how to instantiate it
//! ([`Options3`]), its calls, and the paper's experiment run through it.

use super::super::fmu::{ERROR, OK, vr};
use super::api::{Log3Fn, api3};
use super::log::{Log3, logger3};
use std::ffi::{CString, c_char, c_int, c_void};

/// The interface of an instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// fmi3InstantiateCoSimulation.
    CoSimulation,
    /// fmi3InstantiateModelExchange.
    ModelExchange,
}

/// How to instantiate.
pub struct Options3 {
    pub kind: Kind,
    pub name: Option<String>,
    pub token: Option<String>,
    pub resource_path: Option<String>,
    pub with_logger: bool,
    pub logging_on: bool,
    pub event_mode_used: bool,
    /// The number of continuous states of the FMU the token names (4, or 5 with the motor
    /// current as a state): the length the instance's state and derivative arrays have.
    pub n_states: usize,
}

impl Options3 {
    /// The defaults: instance "furuta3", the torque FMU's token, no resources, logging on.
    pub fn new(kind: Kind) -> Self {
        Self {
            kind,
            name: Some("furuta3".into()),
            token: Some(furuta_fmu::guid()),
            resource_path: None,
            with_logger: true,
            logging_on: true,
            event_mode_used: false,
            n_states: furuta_model::N_STATES,
        }
    }
}

/// What fmi3DoStep reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step3 {
    pub status: c_int,
    pub event_handling_needed: bool,
    pub terminate_simulation: bool,
    pub early_return: bool,
    pub last_successful_time: f64,
}

/// An FMI 3.0 instance with its log; freed on drop.
pub struct Instance3 {
    pub c: *mut c_void,
    pub kind: Kind,
    pub log: Box<Log3>,
    /// Its FMU's number of continuous states ([`Options3::n_states`]).
    pub n_states: usize,
}

// The instance is only ever used by one thread at a time.
unsafe impl Send for Instance3 {}

fn c_string(s: &Option<String>) -> Option<CString> {
    s.as_ref().map(|s| CString::new(s.as_str()).unwrap())
}

fn ptr(s: &Option<CString>) -> *const c_char {
    s.as_ref().map_or(std::ptr::null(), |s| s.as_ptr())
}

impl Instance3 {
    /// Instantiates; `Err(log)` if the FMU returned NULL.
    pub fn with(o: Options3) -> Result<Instance3, Box<Log3>> {
        let a = api3();
        let log = Box::new(Log3::default());
        let env = &*log as *const Log3 as *mut c_void;
        let cb = o.with_logger.then_some(logger3 as Log3Fn);
        let (name, token, path) = (c_string(&o.name), c_string(&o.token), c_string(&o.resource_path));
        // SAFETY: valid strings; the log outlives the instance (boxed, kept in it).
        let c = unsafe {
            match o.kind {
                Kind::ModelExchange => {
                    (a.instantiate_me)(ptr(&name), ptr(&token), ptr(&path), false, o.logging_on, env, cb)
                }
                Kind::CoSimulation => (a.instantiate_cs)(
                    ptr(&name),
                    ptr(&token),
                    ptr(&path),
                    false,
                    o.logging_on,
                    o.event_mode_used,
                    false,
                    std::ptr::null(),
                    0,
                    env,
                    cb,
                    None,
                ),
            }
        };
        if c.is_null() { Err(log) } else { Ok(Instance3 { c, kind: o.kind, log, n_states: o.n_states }) }
    }

    /// A new instance of `kind` with the default options.
    pub fn new(kind: Kind) -> Instance3 {
        Instance3::with(Options3::new(kind)).map_err(|l| l.messages()).expect("fmi3 instantiation")
    }

    /// Initialized at t = 0 (default tolerance, stop time `stop` if given): in step mode
    /// (Co-Simulation) or event mode (Model Exchange).
    pub fn initialized(kind: Kind, stop: Option<f64>) -> Instance3 {
        let inst = Instance3::new(kind);
        assert_eq!(inst.enter_init(None, 0.0, stop), OK);
        assert_eq!(inst.exit_init(), OK);
        inst
    }

    /// A Model Exchange instance in continuous-time mode at t = 0.
    pub fn continuous_time() -> Instance3 {
        let inst = Instance3::initialized(Kind::ModelExchange, None);
        assert_eq!(inst.update_discrete_states().0, OK);
        assert_eq!(inst.enter_continuous_time_mode(), OK);
        inst
    }

    pub fn enter_init(&self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> c_int {
        // SAFETY: live instance.
        unsafe {
            (api3().enter_initialization_mode)(
                self.c,
                tolerance.is_some(),
                tolerance.unwrap_or(0.0),
                start,
                stop.is_some(),
                stop.unwrap_or(0.0),
            )
        }
    }

    pub fn exit_init(&self) -> c_int {
        // SAFETY: live instance.
        unsafe { (api3().exit_initialization_mode)(self.c) }
    }

    pub fn terminate(&self) -> c_int {
        // SAFETY: live instance.
        unsafe { (api3().terminate)(self.c) }
    }

    pub fn reset(&self) -> c_int {
        // SAFETY: live instance.
        unsafe { (api3().reset)(self.c) }
    }

    pub fn enter_event_mode(&self) -> c_int {
        // SAFETY: live instance.
        unsafe { (api3().enter_event_mode)(self.c) }
    }

    pub fn enter_continuous_time_mode(&self) -> c_int {
        // SAFETY: live instance.
        unsafe { (api3().enter_continuous_time_mode)(self.c) }
    }

    /// fmi3UpdateDiscreteStates: the status and the six flags/values it writes (flags first, then nextEventTime).
    pub fn update_discrete_states(&self) -> (c_int, [bool; 5], f64) {
        let mut f = [true; 5];
        let mut t = -1.0;
        let [a, b, c, d, e] = &mut f;
        // SAFETY: live instance, valid out-pointers.
        let s = unsafe { (api3().update_discrete_states)(self.c, a, b, c, d, e, &mut t) };
        (s, f, t)
    }

    pub fn completed_integrator_step(&self) -> (c_int, bool, bool) {
        let (mut e, mut t) = (true, true);
        // SAFETY: live instance, valid out-pointers.
        let s = unsafe { (api3().completed_integrator_step)(self.c, true, &mut e, &mut t) };
        (s, e, t)
    }

    pub fn set_time(&self, t: f64) -> c_int {
        // SAFETY: live instance.
        unsafe { (api3().set_time)(self.c, t) }
    }

    pub fn set_states(&self, x: &[f64]) -> c_int {
        // SAFETY: live instance, `x` valid for its length.
        unsafe { (api3().set_continuous_states)(self.c, x.as_ptr(), x.len()) }
    }

    pub fn states(&self) -> (c_int, [f64; 4]) {
        let mut x = [0.0; 4];
        // SAFETY: live instance, 4 elements.
        let s = unsafe { (api3().get_continuous_states)(self.c, x.as_mut_ptr(), 4) };
        (s, x)
    }

    /// fmi3GetContinuousStates of this instance's [`Instance3::n_states`] states.
    pub fn states_n(&self) -> (c_int, Vec<f64>) {
        let mut x = vec![0.0; self.n_states];
        // SAFETY: live instance, n_states elements.
        let s = unsafe { (api3().get_continuous_states)(self.c, x.as_mut_ptr(), x.len()) };
        (s, x)
    }

    /// fmi3GetContinuousStateDerivatives of this instance's [`Instance3::n_states`] states.
    pub fn derivatives_n(&self) -> (c_int, Vec<f64>) {
        let mut dx = vec![0.0; self.n_states];
        // SAFETY: live instance, n_states elements.
        let s = unsafe { (api3().get_continuous_state_derivatives)(self.c, dx.as_mut_ptr(), dx.len()) };
        (s, dx)
    }

    pub fn derivatives(&self) -> (c_int, [f64; 4]) {
        let mut dx = [0.0; 4];
        // SAFETY: live instance, 4 elements.
        let s = unsafe { (api3().get_continuous_state_derivatives)(self.c, dx.as_mut_ptr(), 4) };
        (s, dx)
    }

    /// fmi3DoStep from `t` over `h` \[s\].
    pub fn do_step(&self, t: f64, h: f64) -> Step3 {
        let mut r = Step3 {
            status: -1,
            event_handling_needed: true,
            terminate_simulation: true,
            early_return: true,
            last_successful_time: f64::NAN,
        };
        // SAFETY: live instance, valid out-pointers.
        r.status = unsafe {
            (api3().do_step)(
                self.c,
                t,
                h,
                false,
                &mut r.event_handling_needed,
                &mut r.terminate_simulation,
                &mut r.early_return,
                &mut r.last_successful_time,
            )
        };
        r
    }

    pub fn get_f64_vr(&self, vrs: &[u32]) -> (c_int, Vec<f64>) {
        let mut v = vec![0.0; vrs.len()];
        // SAFETY: live instance, arrays of the same length.
        let s = unsafe { (api3().get_float64)(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr(), v.len()) };
        (s, v)
    }

    /// The Float64 values of `names`; asserts fmi3OK.
    pub fn f64s(&self, names: &[&str]) -> Vec<f64> {
        let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
        let (s, v) = self.get_f64_vr(&vrs);
        assert_eq!(s, OK, "fmi3GetFloat64 {names:?}: {:?}", self.log.messages());
        v
    }

    pub fn set_f64(&self, names: &[&str], values: &[f64]) -> c_int {
        let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
        self.set_f64_vr(&vrs, values)
    }

    /// fmi3SetFloat64 of the value references `vrs`.
    pub fn set_f64_vr(&self, vrs: &[u32], values: &[f64]) -> c_int {
        // SAFETY: live instance, arrays of their lengths.
        unsafe { (api3().set_float64)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr(), values.len()) }
    }

    pub fn get_i32(&self, names: &[&str]) -> (c_int, Vec<i32>) {
        let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
        let mut v = vec![0; vrs.len()];
        // SAFETY: live instance, arrays of the same length.
        let s = unsafe { (api3().get_int32)(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr(), v.len()) };
        (s, v)
    }

    pub fn set_i32(&self, names: &[&str], values: &[i32]) -> c_int {
        let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
        // SAFETY: live instance, arrays of their lengths.
        unsafe { (api3().set_int32)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr(), values.len()) }
    }

    /// fmi3GetDirectionalDerivative of `unknowns` along `seed` over `knowns` (by name).
    pub fn directional(&self, unknowns: &[&str], knowns: &[&str], seed: &[f64]) -> (c_int, Vec<f64>) {
        let u: Vec<u32> = unknowns.iter().map(|n| vr(n)).collect();
        let k: Vec<u32> = knowns.iter().map(|n| vr(n)).collect();
        self.directional_vr(&u, &k, seed)
    }

    /// [`Instance3::directional`] by value references.
    pub fn directional_vr(&self, u: &[u32], k: &[u32], seed: &[f64]) -> (c_int, Vec<f64>) {
        let mut out = vec![0.0; u.len()];
        // SAFETY: live instance, arrays of their lengths.
        let s = unsafe {
            (api3().get_directional_derivative)(
                self.c,
                u.as_ptr(),
                u.len(),
                k.as_ptr(),
                k.len(),
                seed.as_ptr(),
                seed.len(),
                out.as_mut_ptr(),
                out.len(),
            )
        };
        (s, out)
    }

    /// fmi3GetAdjointDerivative: `seed` one per unknown, the result one per known.
    pub fn adjoint(&self, unknowns: &[&str], knowns: &[&str], seed: &[f64]) -> (c_int, Vec<f64>) {
        let u: Vec<u32> = unknowns.iter().map(|n| vr(n)).collect();
        let k: Vec<u32> = knowns.iter().map(|n| vr(n)).collect();
        self.adjoint_vr(&u, &k, seed)
    }

    /// [`Instance3::adjoint`] by value references.
    pub fn adjoint_vr(&self, u: &[u32], k: &[u32], seed: &[f64]) -> (c_int, Vec<f64>) {
        let mut out = vec![0.0; k.len()];
        // SAFETY: live instance, arrays of their lengths.
        let s = unsafe {
            (api3().get_adjoint_derivative)(
                self.c,
                u.as_ptr(),
                u.len(),
                k.as_ptr(),
                k.len(),
                seed.as_ptr(),
                seed.len(),
                out.as_mut_ptr(),
                out.len(),
            )
        };
        (s, out)
    }

    /// A new FMU state (NULL and the status if the FMU refuses).
    pub fn get_state(&self) -> (c_int, *mut c_void) {
        let mut p = std::ptr::null_mut();
        // SAFETY: live instance, valid out-pointer.
        let s = unsafe { (api3().get_fmu_state)(self.c, &mut p) };
        (s, p)
    }

    pub fn set_state(&self, p: *mut c_void) -> c_int {
        // SAFETY: live instance; `p` one of its states or what is being refused.
        unsafe { (api3().set_fmu_state)(self.c, p) }
    }

    pub fn free_state(&self, p: &mut *mut c_void) -> c_int {
        // SAFETY: live instance and state.
        unsafe { (api3().free_fmu_state)(self.c, p) }
    }

    /// The serialized bytes of the current state (via a temporary FMU state).
    pub fn serialized(&self) -> Vec<u8> {
        let (s, mut p) = self.get_state();
        assert_eq!(s, OK, "{:?}", self.log.messages());
        let mut size = 0;
        // SAFETY: live instance and state, valid buffers.
        unsafe {
            assert_eq!((api3().serialized_size)(self.c, p, &mut size), OK);
            let mut buf = vec![0u8; size];
            assert_eq!((api3().serialize)(self.c, p, buf.as_mut_ptr(), size), OK);
            assert_eq!(self.free_state(&mut p), OK);
            buf
        }
    }

    /// Restores serialized bytes (deserialize, set, free); the status of the first call that fails.
    pub fn restore(&self, bytes: &[u8]) -> c_int {
        let mut p = std::ptr::null_mut();
        // SAFETY: live instance, valid buffers.
        unsafe {
            let s = (api3().deserialize)(self.c, bytes.as_ptr(), bytes.len(), &mut p);
            if s != OK {
                return s;
            }
            let s = self.set_state(p);
            assert_eq!(self.free_state(&mut p), OK);
            s
        }
    }
}

impl Drop for Instance3 {
    fn drop(&mut self) {
        // SAFETY: the instance is live and not used afterwards.
        unsafe { (api3().free_instance)(self.c) }
    }
}

/// The paper's experiment through fmi3DoStep (1 ms steps, τ = 0.17 N·m on [0, 0.2 s)): the
/// state at each time of the reference table, and every fmi3DoStep report.
pub fn paper_experiment3(inst: &Instance3) -> (Vec<(f64, [f64; 4])>, Vec<Step3>) {
    let mut rows = Vec::new();
    let mut steps = Vec::new();
    let h = 1e-3;
    for k in 0..3000u32 {
        if k == 0 || k == 200 {
            assert_eq!(inst.set_f64(&["tau"], &[if k == 0 { 0.17 } else { 0.0 }]), OK);
        }
        let r = inst.do_step(f64::from(k) * h, h);
        assert_eq!(r.status, OK, "step {k}: {:?}", inst.log.messages());
        steps.push(r);
        let t = f64::from(k + 1) * h;
        if [200, 500, 1000, 2000, 3000].contains(&(k + 1)) {
            let x = inst.f64s(&["theta0", "omega0", "theta1", "omega1"]);
            rows.push((t, [x[0], x[1], x[2], x[3]]));
        }
    }
    (rows, steps)
}

/// `status` is fmi3Error and the instance's last message is an error from `function`.
pub fn assert_logged_error(inst: &Instance3, status: c_int, function: &str) {
    assert_eq!(status, ERROR, "{function}: {:?}", inst.log.messages());
    let m = inst.log.last();
    assert_eq!((m.status, m.category.as_str()), (ERROR, "logStatusError"), "{function}: {m:?}");
    assert!(m.text.starts_with(function), "{function}: {}", m.text);
}
