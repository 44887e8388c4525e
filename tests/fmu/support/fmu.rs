//! Loads the built FMU library with libloading and drives its C ABI.
//!
//! Shared by the FMU test binaries (`tests/fmu/`) and `fuzz-fmu/`.
//! The library is `libfuruta_fmu.so` next to the test executable (cargo puts
//! the cdylib of the `furuta-fmu` dependency in `target/<profile>/deps/`), or
//! the file named by `FURUTA_FMU_LIBRARY`.
//!
//! The logger callback: FMI's logger is variadic, and Rust cannot define a
//! variadic function on stable. The FMU always calls it with the format `"%s"`
//! and exactly one variadic argument, the message. On x86_64 System V a
//! variadic call passes that argument in the same register (r9) as a sixth
//! fixed pointer argument, so a callback declared with six fixed parameters
//! receives it correctly. That holds for this test on this platform only.
#![allow(dead_code, clippy::unwrap_used)]

use libloading::Library;
use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::path::PathBuf;
use std::sync::{Mutex, OnceLock};

pub const OK: c_int = 0;
pub const WARNING: c_int = 1;
pub const DISCARD: c_int = 2;
pub const ERROR: c_int = 3;
pub const FATAL: c_int = 4;
pub const CO_SIMULATION: c_int = 1;
pub const MODEL_EXCHANGE: c_int = 0;

/// The test's logger signature: the variadic message read as a sixth fixed argument (see the module doc).
pub type LoggerFn =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, *const c_char);

#[repr(C)]
pub struct Callbacks {
    pub logger: Option<LoggerFn>,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    pub component_environment: *mut c_void,
}

type Comp = *mut c_void;

/// The FMI 2.0 functions, resolved by name from the library.
pub struct Api {
    /// The loaded library (`None` when the functions are the ones linked into this executable).
    _lib: Option<Library>,
    pub get_types_platform: unsafe extern "C" fn() -> *const c_char,
    pub get_version: unsafe extern "C" fn() -> *const c_char,
    pub set_debug_logging: unsafe extern "C" fn(Comp, c_int, usize, *const *const c_char) -> c_int,
    pub instantiate: unsafe extern "C" fn(
        *const c_char,
        c_int,
        *const c_char,
        *const c_char,
        *const Callbacks,
        c_int,
        c_int,
    ) -> Comp,
    pub free_instance: unsafe extern "C" fn(Comp),
    pub setup_experiment: unsafe extern "C" fn(Comp, c_int, f64, f64, c_int, f64) -> c_int,
    pub enter_initialization_mode: unsafe extern "C" fn(Comp) -> c_int,
    pub exit_initialization_mode: unsafe extern "C" fn(Comp) -> c_int,
    pub terminate: unsafe extern "C" fn(Comp) -> c_int,
    pub reset: unsafe extern "C" fn(Comp) -> c_int,
    pub get_real: unsafe extern "C" fn(Comp, *const u32, usize, *mut f64) -> c_int,
    pub get_integer: unsafe extern "C" fn(Comp, *const u32, usize, *mut c_int) -> c_int,
    pub get_boolean: unsafe extern "C" fn(Comp, *const u32, usize, *mut c_int) -> c_int,
    pub get_string: unsafe extern "C" fn(Comp, *const u32, usize, *mut *const c_char) -> c_int,
    pub set_real: unsafe extern "C" fn(Comp, *const u32, usize, *const f64) -> c_int,
    pub set_integer: unsafe extern "C" fn(Comp, *const u32, usize, *const c_int) -> c_int,
    pub set_boolean: unsafe extern "C" fn(Comp, *const u32, usize, *const c_int) -> c_int,
    pub set_string: unsafe extern "C" fn(Comp, *const u32, usize, *const *const c_char) -> c_int,
    pub get_fmu_state: unsafe extern "C" fn(Comp, *mut *mut c_void) -> c_int,
    pub set_fmu_state: unsafe extern "C" fn(Comp, *mut c_void) -> c_int,
    pub free_fmu_state: unsafe extern "C" fn(Comp, *mut *mut c_void) -> c_int,
    pub serialized_size: unsafe extern "C" fn(Comp, *mut c_void, *mut usize) -> c_int,
    pub serialize: unsafe extern "C" fn(Comp, *mut c_void, *mut c_char, usize) -> c_int,
    pub deserialize: unsafe extern "C" fn(Comp, *const c_char, usize, *mut *mut c_void) -> c_int,
    pub get_directional_derivative:
        unsafe extern "C" fn(Comp, *const u32, usize, *const u32, usize, *const f64, *mut f64) -> c_int,
    pub set_real_input_derivatives: unsafe extern "C" fn(Comp, *const u32, usize, *const c_int, *const f64) -> c_int,
    pub get_real_output_derivatives: unsafe extern "C" fn(Comp, *const u32, usize, *const c_int, *mut f64) -> c_int,
    pub do_step: unsafe extern "C" fn(Comp, f64, f64, c_int) -> c_int,
    pub cancel_step: unsafe extern "C" fn(Comp) -> c_int,
    pub get_status: unsafe extern "C" fn(Comp, c_int, *mut c_int) -> c_int,
    pub get_real_status: unsafe extern "C" fn(Comp, c_int, *mut f64) -> c_int,
    pub get_integer_status: unsafe extern "C" fn(Comp, c_int, *mut c_int) -> c_int,
    pub get_boolean_status: unsafe extern "C" fn(Comp, c_int, *mut c_int) -> c_int,
    pub get_string_status: unsafe extern "C" fn(Comp, c_int, *mut *const c_char) -> c_int,
    pub enter_event_mode: unsafe extern "C" fn(Comp) -> c_int,
    pub new_discrete_states: unsafe extern "C" fn(Comp, *mut EventInfo) -> c_int,
    pub enter_continuous_time_mode: unsafe extern "C" fn(Comp) -> c_int,
    pub completed_integrator_step: unsafe extern "C" fn(Comp, c_int, *mut c_int, *mut c_int) -> c_int,
    pub set_time: unsafe extern "C" fn(Comp, f64) -> c_int,
    pub set_continuous_states: unsafe extern "C" fn(Comp, *const f64, usize) -> c_int,
}

/// `fmi2EventInfo`: newDiscreteStatesNeeded, terminateSimulation,
/// nominalsOfContinuousStatesChanged, valuesOfContinuousStatesChanged, nextEventTimeDefined
/// (fmi2Boolean each), and nextEventTime [s].
#[repr(C)]
#[derive(Debug, Default, Clone, Copy, PartialEq)]
pub struct EventInfo {
    pub flags: [c_int; 5],
    pub next_event_time: f64,
}

/// Every function of FMI 2.0's common, Co-Simulation and Model Exchange interfaces.
pub const FUNCTIONS: [&str; 44] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
    "fmi2EnterEventMode",
    "fmi2NewDiscreteStates",
    "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep",
    "fmi2SetTime",
    "fmi2SetContinuousStates",
    "fmi2GetDerivatives",
    "fmi2GetEventIndicators",
    "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates",
];

/// Path of the built FMU library.
pub fn library_path() -> PathBuf {
    let next_to_exe = std::env::current_exe()
        .ok()
        .and_then(|exe| exe.parent().map(|d| d.join("libfuruta_fmu.so")))
        .filter(|p| p.exists());
    next_to_exe
        .or_else(|| std::env::var_os("FURUTA_FMU_LIBRARY").map(PathBuf::from))
        .expect("libfuruta_fmu.so not found next to the test executable; set FURUTA_FMU_LIBRARY")
}

static API: OnceLock<Api> = OnceLock::new();

/// The library, loaded once per test process (or the linked functions, see [`use_linked_api`]).
pub fn api() -> &'static Api {
    API.get_or_init(|| {
        let path = library_path();
        // SAFETY: loading the FMU library runs no initialisers beyond Rust's std.
        let lib = unsafe { Library::new(&path) }.unwrap_or_else(|e| panic!("loading {}: {e}", path.display()));
        macro_rules! f {
            ($name:literal) => {
                // SAFETY: the symbol has the FMI 2.0 signature declared in the field's type.
                *unsafe { lib.get(concat!($name, "\0").as_bytes()) }.unwrap_or_else(|e| panic!("{}: {e}", $name))
            };
        }
        Api {
            get_types_platform: f!("fmi2GetTypesPlatform"),
            get_version: f!("fmi2GetVersion"),
            set_debug_logging: f!("fmi2SetDebugLogging"),
            instantiate: f!("fmi2Instantiate"),
            free_instance: f!("fmi2FreeInstance"),
            setup_experiment: f!("fmi2SetupExperiment"),
            enter_initialization_mode: f!("fmi2EnterInitializationMode"),
            exit_initialization_mode: f!("fmi2ExitInitializationMode"),
            terminate: f!("fmi2Terminate"),
            reset: f!("fmi2Reset"),
            get_real: f!("fmi2GetReal"),
            get_integer: f!("fmi2GetInteger"),
            get_boolean: f!("fmi2GetBoolean"),
            get_string: f!("fmi2GetString"),
            set_real: f!("fmi2SetReal"),
            set_integer: f!("fmi2SetInteger"),
            set_boolean: f!("fmi2SetBoolean"),
            set_string: f!("fmi2SetString"),
            get_fmu_state: f!("fmi2GetFMUstate"),
            set_fmu_state: f!("fmi2SetFMUstate"),
            free_fmu_state: f!("fmi2FreeFMUstate"),
            serialized_size: f!("fmi2SerializedFMUstateSize"),
            serialize: f!("fmi2SerializeFMUstate"),
            deserialize: f!("fmi2DeSerializeFMUstate"),
            get_directional_derivative: f!("fmi2GetDirectionalDerivative"),
            set_real_input_derivatives: f!("fmi2SetRealInputDerivatives"),
            get_real_output_derivatives: f!("fmi2GetRealOutputDerivatives"),
            do_step: f!("fmi2DoStep"),
            cancel_step: f!("fmi2CancelStep"),
            get_status: f!("fmi2GetStatus"),
            get_real_status: f!("fmi2GetRealStatus"),
            get_integer_status: f!("fmi2GetIntegerStatus"),
            get_boolean_status: f!("fmi2GetBooleanStatus"),
            get_string_status: f!("fmi2GetStringStatus"),
            enter_event_mode: f!("fmi2EnterEventMode"),
            new_discrete_states: f!("fmi2NewDiscreteStates"),
            enter_continuous_time_mode: f!("fmi2EnterContinuousTimeMode"),
            completed_integrator_step: f!("fmi2CompletedIntegratorStep"),
            set_time: f!("fmi2SetTime"),
            set_continuous_states: f!("fmi2SetContinuousStates"),
            _lib: Some(lib),
        }
    })
}

/// Makes [`api`] use the functions of the `furuta-fmu` crate linked into this
/// executable instead of loading the library (for drivers that need the FMU's
/// code instrumented in-process, such as a coverage-guided fuzzer). Returns
/// `false` if [`api`] was already initialised with the loaded library.
pub fn use_linked_api() -> bool {
    use furuta_fmu::fmi2_c as f;
    type Instantiate = unsafe extern "C" fn(
        *const c_char,
        c_int,
        *const c_char,
        *const c_char,
        *const Callbacks,
        c_int,
        c_int,
    ) -> Comp;
    // SAFETY: `Callbacks` is laid out as `Fmi2CallbackFunctions` (#[repr(C)], five
    // pointer-sized fields in the same order), so the two signatures have the same ABI.
    let instantiate = unsafe {
        std::mem::transmute::<
            unsafe extern "C" fn(
                *const c_char,
                c_int,
                *const c_char,
                *const c_char,
                *const f::Fmi2CallbackFunctions,
                c_int,
                c_int,
            ) -> Comp,
            Instantiate,
        >(f::fmi2Instantiate)
    };
    let linked = Api {
        _lib: None,
        get_types_platform: f::fmi2GetTypesPlatform,
        get_version: f::fmi2GetVersion,
        set_debug_logging: f::fmi2SetDebugLogging,
        instantiate,
        free_instance: f::fmi2FreeInstance,
        setup_experiment: f::fmi2SetupExperiment,
        enter_initialization_mode: f::fmi2EnterInitializationMode,
        exit_initialization_mode: f::fmi2ExitInitializationMode,
        terminate: f::fmi2Terminate,
        reset: f::fmi2Reset,
        get_real: f::fmi2GetReal,
        get_integer: f::fmi2GetInteger,
        get_boolean: f::fmi2GetBoolean,
        get_string: f::fmi2GetString,
        set_real: f::fmi2SetReal,
        set_integer: f::fmi2SetInteger,
        set_boolean: f::fmi2SetBoolean,
        set_string: f::fmi2SetString,
        get_fmu_state: f::fmi2GetFMUstate,
        set_fmu_state: f::fmi2SetFMUstate,
        free_fmu_state: f::fmi2FreeFMUstate,
        serialized_size: f::fmi2SerializedFMUstateSize,
        serialize: f::fmi2SerializeFMUstate,
        deserialize: f::fmi2DeSerializeFMUstate,
        get_directional_derivative: f::fmi2GetDirectionalDerivative,
        set_real_input_derivatives: f::fmi2SetRealInputDerivatives,
        get_real_output_derivatives: f::fmi2GetRealOutputDerivatives,
        do_step: f::fmi2DoStep,
        cancel_step: f::fmi2CancelStep,
        get_status: f::fmi2GetStatus,
        get_real_status: f::fmi2GetRealStatus,
        get_integer_status: f::fmi2GetIntegerStatus,
        get_boolean_status: f::fmi2GetBooleanStatus,
        get_string_status: f::fmi2GetStringStatus,
        enter_event_mode: f::fmi2EnterEventMode,
        // SAFETY: `EventInfo` is laid out as `Fmi2EventInfo` (#[repr(C)], five fmi2Boolean and an
        // fmi2Real in the same order), so the two signatures have the same ABI.
        new_discrete_states: unsafe {
            std::mem::transmute::<
                unsafe extern "C" fn(Comp, *mut f::Fmi2EventInfo) -> c_int,
                unsafe extern "C" fn(Comp, *mut EventInfo) -> c_int,
            >(f::fmi2NewDiscreteStates)
        },
        enter_continuous_time_mode: f::fmi2EnterContinuousTimeMode,
        completed_integrator_step: f::fmi2CompletedIntegratorStep,
        set_time: f::fmi2SetTime,
        set_continuous_states: f::fmi2SetContinuousStates,
    };
    API.set(linked).is_ok()
}

/// One logged message.
#[derive(Debug, Clone, PartialEq)]
pub struct Message {
    pub instance: String,
    pub status: c_int,
    pub category: String,
    pub format: String,
    pub text: String,
}

/// Where the test logger puts messages (the component environment points here).
#[derive(Debug, Default)]
pub struct Log(pub Mutex<Vec<Message>>);

impl Log {
    pub fn messages(&self) -> Vec<Message> {
        self.0.lock().unwrap().clone()
    }
    pub fn clear(&self) {
        self.0.lock().unwrap().clear();
    }
    /// The last message, or panics.
    pub fn last(&self) -> Message {
        self.messages().last().cloned().expect("a logged message")
    }
}

unsafe fn string(p: *const c_char) -> String {
    if p.is_null() { "<NULL>".into() } else { unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned() }
}

/// The test's logger callback (see the module doc for why six fixed parameters).
pub unsafe extern "C" fn logger(
    env: *mut c_void,
    name: *const c_char,
    status: c_int,
    category: *const c_char,
    format: *const c_char,
    message: *const c_char,
) {
    // SAFETY: env is the Log of the Instance that registered this callback; the strings are the FMU's.
    unsafe {
        let log = &*(env as *const Log);
        let m = Message {
            instance: string(name),
            status,
            category: string(category),
            format: string(format),
            text: string(message),
        };
        log.0.lock().unwrap().push(m);
    }
}

/// The value reference of a variable, by name (from the FMU crate's own table).
pub fn vr(name: &str) -> u32 {
    furuta_fmu::variables()
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .value_reference
}

/// An instance with its log; freed on drop.
pub struct Instance {
    pub c: *mut c_void,
    pub log: Box<Log>,
    _callbacks: Box<Callbacks>,
}

// The instance is only ever used by one thread at a time.
unsafe impl Send for Instance {}

pub struct InstantiateOptions<'a> {
    pub name: &'a str,
    pub fmu_type: c_int,
    pub guid: String,
    pub resource_location: Option<String>,
    pub with_logger: bool,
    pub logging_on: bool,
}

impl Default for InstantiateOptions<'_> {
    fn default() -> Self {
        Self {
            name: "furuta",
            fmu_type: CO_SIMULATION,
            guid: furuta_fmu::guid(),
            resource_location: None,
            with_logger: true,
            logging_on: true,
        }
    }
}

impl Instance {
    /// Instantiates; `Err(log)` if fmi2Instantiate returned NULL.
    pub fn with(opts: InstantiateOptions<'_>) -> Result<Instance, Box<Log>> {
        let api = api();
        let log = Box::new(Log::default());
        let callbacks = Box::new(Callbacks {
            logger: opts.with_logger.then_some(logger as LoggerFn),
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: &*log as *const Log as *mut c_void,
        });
        let name = CString::new(opts.name).unwrap();
        let guid = CString::new(opts.guid).unwrap();
        let loc = opts.resource_location.map(|s| CString::new(s).unwrap());
        // SAFETY: valid strings and callbacks that outlive the instance (boxed, kept in it).
        let c = unsafe {
            (api.instantiate)(
                name.as_ptr(),
                opts.fmu_type,
                guid.as_ptr(),
                loc.as_ref().map_or(std::ptr::null(), |s| s.as_ptr()),
                &*callbacks,
                0,
                c_int::from(opts.logging_on),
            )
        };
        if c.is_null() { Err(log) } else { Ok(Instance { c, log, _callbacks: callbacks }) }
    }

    pub fn new() -> Instance {
        Instance::with(InstantiateOptions::default()).map_err(|log| log.messages()).expect("fmi2Instantiate")
    }

    /// Set up (default tolerance unless given, start 0, stop if given) and initialize.
    pub fn initialized(tolerance: Option<f64>, stop: Option<f64>) -> Instance {
        let inst = Instance::new();
        assert_eq!(inst.setup(tolerance, 0.0, stop), OK);
        assert_eq!(inst.enter_init(), OK);
        assert_eq!(inst.exit_init(), OK);
        inst
    }

    pub fn setup(&self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> c_int {
        unsafe {
            (api().setup_experiment)(
                self.c,
                c_int::from(tolerance.is_some()),
                tolerance.unwrap_or(0.0),
                start,
                c_int::from(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        }
    }
    pub fn enter_init(&self) -> c_int {
        unsafe { (api().enter_initialization_mode)(self.c) }
    }
    pub fn exit_init(&self) -> c_int {
        unsafe { (api().exit_initialization_mode)(self.c) }
    }
    pub fn terminate(&self) -> c_int {
        unsafe { (api().terminate)(self.c) }
    }
    pub fn reset(&self) -> c_int {
        unsafe { (api().reset)(self.c) }
    }
    pub fn do_step(&self, t: f64, h: f64) -> c_int {
        unsafe { (api().do_step)(self.c, t, h, 1) }
    }
    pub fn set_real(&self, names: &[&str], values: &[f64]) -> c_int {
        let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
        self.set_real_vr(&vrs, values)
    }
    pub fn set_real_vr(&self, vrs: &[u32], values: &[f64]) -> c_int {
        assert_eq!(vrs.len(), values.len());
        unsafe { (api().set_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }
    pub fn get_real_vr(&self, vrs: &[u32]) -> (c_int, Vec<f64>) {
        let mut v = vec![f64::NAN; vrs.len()];
        let s = unsafe { (api().get_real)(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) };
        (s, v)
    }
    /// Values by name; panics unless fmi2OK.
    pub fn real(&self, names: &[&str]) -> Vec<f64> {
        let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
        let (s, v) = self.get_real_vr(&vrs);
        assert_eq!(s, OK, "fmi2GetReal {names:?}: {:?}", self.log.messages().last());
        v
    }
    pub fn set_integer(&self, names: &[&str], values: &[c_int]) -> c_int {
        let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
        unsafe { (api().set_integer)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }
    pub fn get_integer_vr(&self, vrs: &[u32]) -> (c_int, Vec<c_int>) {
        let mut v = vec![i32::MIN; vrs.len()];
        let s = unsafe { (api().get_integer)(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) };
        (s, v)
    }
    pub fn integer(&self, names: &[&str]) -> Vec<c_int> {
        let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
        let (s, v) = self.get_integer_vr(&vrs);
        assert_eq!(s, OK, "fmi2GetInteger {names:?}: {:?}", self.log.messages().last());
        v
    }
    /// The state (θ0, θ̇0, θ1, θ̇1).
    pub fn state(&self) -> [f64; 4] {
        let v = self.real(&["theta0", "omega0", "theta1", "omega1"]);
        [v[0], v[1], v[2], v[3]]
    }
    pub fn get_fmu_state(&self) -> (c_int, *mut c_void) {
        let mut s = std::ptr::null_mut();
        let st = unsafe { (api().get_fmu_state)(self.c, &mut s) };
        (st, s)
    }
    pub fn set_fmu_state(&self, s: *mut c_void) -> c_int {
        unsafe { (api().set_fmu_state)(self.c, s) }
    }
    pub fn free_fmu_state(&self, s: &mut *mut c_void) -> c_int {
        unsafe { (api().free_fmu_state)(self.c, s) }
    }
    pub fn serialize(&self, s: *mut c_void) -> (c_int, Vec<u8>) {
        let mut size = 0usize;
        let st = unsafe { (api().serialized_size)(self.c, s, &mut size) };
        if st != OK {
            return (st, vec![]);
        }
        let mut bytes = vec![0u8; size];
        let st = unsafe { (api().serialize)(self.c, s, bytes.as_mut_ptr().cast(), size) };
        (st, bytes)
    }
    pub fn deserialize(&self, bytes: &[u8]) -> (c_int, *mut c_void) {
        let mut s = std::ptr::null_mut();
        let st = unsafe { (api().deserialize)(self.c, bytes.as_ptr().cast(), bytes.len(), &mut s) };
        (st, s)
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        unsafe { (api().free_instance)(self.c) }
    }
}

/// SEED.md: independent DOP853 solution (tolerance 1e-13) of the paper's experiment,
/// (t [s], (θ0 [rad], θ̇0 [rad/s], θ1 [rad], θ̇1 [rad/s])); shared with the model's tests.
pub const REFERENCE: [(f64, [f64; 4]); 5] = furuta_model::reference::PAPER_EXPERIMENT;

/// Runs the paper's experiment (τ = 0.17 N·m on [0, 0.2 s), then 0; 1 ms steps to 3 s)
/// and returns the state at each reference time.
pub fn paper_experiment(inst: &Instance) -> Vec<(f64, [f64; 4])> {
    paper_experiment_with_step(inst, 1000)
}

/// The paper's experiment with `per_second` communication steps per second
/// (a divisor of 1000, so that 0.2 s and the reference times are communication points).
pub fn paper_experiment_with_step(inst: &Instance, per_second: u32) -> Vec<(f64, [f64; 4])> {
    let h = 1.0 / f64::from(per_second);
    let mut out = Vec::new();
    assert_eq!(inst.set_real(&["tau"], &[0.17]), OK);
    for k in 0..3 * per_second {
        if k * 5 == per_second {
            assert_eq!(inst.set_real(&["tau"], &[0.0]), OK);
        }
        let s = inst.do_step(f64::from(k) * h, h);
        assert_eq!(s, OK, "step {k}: {:?}", inst.log.messages().last());
        let n = k + 1;
        if REFERENCE.iter().any(|(t, _)| (t * f64::from(per_second)).round() as u32 == n) {
            out.push((f64::from(n) * h, inst.state()));
        }
    }
    out
}
