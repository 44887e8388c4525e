//! Loads the FMI 3.0 functions of the built FMU library (the same `libfuruta_fmu.so` as the
//! FMI 2.0 tests, found by [`super::fmu::library_path`]) and drives an instance through them.
//!
//! FMI 3.0's logger callback is not variadic (status, category, message), so the test's
//! logger is an ordinary `extern "C"` function.
#![allow(dead_code, clippy::unwrap_used)]

use super::fmu::{ERROR, OK, library_path, vr};
use libloading::Library;
use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::sync::{Mutex, OnceLock};

type Inst = *mut c_void;
type Vr = *const u32;
/// `fmi3LogMessageCallback`.
pub type Log3Fn = unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);

/// Every function of FMI 3.0 (fmi3FunctionTypes.h), which the library must export.
pub const FUNCTIONS: [&str; 75] = [
    "fmi3GetVersion",
    "fmi3SetDebugLogging",
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateScheduledExecution",
    "fmi3FreeInstance",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3EnterEventMode",
    "fmi3Terminate",
    "fmi3Reset",
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt8",
    "fmi3GetUInt8",
    "fmi3GetInt16",
    "fmi3GetUInt16",
    "fmi3GetInt32",
    "fmi3GetUInt32",
    "fmi3GetInt64",
    "fmi3GetUInt64",
    "fmi3GetBoolean",
    "fmi3GetString",
    "fmi3GetBinary",
    "fmi3GetClock",
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt8",
    "fmi3SetUInt8",
    "fmi3SetInt16",
    "fmi3SetUInt16",
    "fmi3SetInt32",
    "fmi3SetUInt32",
    "fmi3SetInt64",
    "fmi3SetUInt64",
    "fmi3SetBoolean",
    "fmi3SetString",
    "fmi3SetBinary",
    "fmi3SetClock",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfContinuousStates",
    "fmi3EnterStepMode",
    "fmi3GetOutputDerivatives",
    "fmi3DoStep",
    "fmi3ActivateModelPartition",
];

/// `fmi3InstantiateCoSimulation` (the intermediate-update callback, never set here, as `fn()`).
pub type InstantiateCs = unsafe extern "C" fn(
    *const c_char,
    *const c_char,
    *const c_char,
    bool,
    bool,
    bool,
    bool,
    Vr,
    usize,
    *mut c_void,
    Option<Log3Fn>,
    Option<unsafe extern "C" fn()>,
) -> Inst;

/// `fmi3InstantiateScheduledExecution`.
pub type InstantiateSe = unsafe extern "C" fn(
    *const c_char,
    *const c_char,
    *const c_char,
    bool,
    bool,
    *mut c_void,
    Option<Log3Fn>,
    Option<unsafe extern "C" fn(*mut c_void)>,
    Option<unsafe extern "C" fn()>,
    Option<unsafe extern "C" fn()>,
) -> Inst;

/// The FMI 3.0 functions the tests call, resolved by name.
pub struct Api3 {
    /// The loaded library (`None` when the functions are the ones linked into this executable).
    _lib: Option<Library>,
    pub get_version: unsafe extern "C" fn() -> *const c_char,
    pub set_debug_logging: unsafe extern "C" fn(Inst, bool, usize, *const *const c_char) -> c_int,
    pub instantiate_me: unsafe extern "C" fn(
        *const c_char,
        *const c_char,
        *const c_char,
        bool,
        bool,
        *mut c_void,
        Option<Log3Fn>,
    ) -> Inst,
    pub instantiate_cs: InstantiateCs,
    pub instantiate_se: InstantiateSe,
    pub free_instance: unsafe extern "C" fn(Inst),
    pub enter_initialization_mode: unsafe extern "C" fn(Inst, bool, f64, f64, bool, f64) -> c_int,
    pub exit_initialization_mode: unsafe extern "C" fn(Inst) -> c_int,
    pub enter_event_mode: unsafe extern "C" fn(Inst) -> c_int,
    pub terminate: unsafe extern "C" fn(Inst) -> c_int,
    pub reset: unsafe extern "C" fn(Inst) -> c_int,
    pub get_float64: unsafe extern "C" fn(Inst, Vr, usize, *mut f64, usize) -> c_int,
    pub set_float64: unsafe extern "C" fn(Inst, Vr, usize, *const f64, usize) -> c_int,
    pub get_int32: unsafe extern "C" fn(Inst, Vr, usize, *mut i32, usize) -> c_int,
    pub set_int32: unsafe extern "C" fn(Inst, Vr, usize, *const i32, usize) -> c_int,
    pub get_boolean: unsafe extern "C" fn(Inst, Vr, usize, *mut bool, usize) -> c_int,
    pub set_boolean: unsafe extern "C" fn(Inst, Vr, usize, *const bool, usize) -> c_int,
    pub get_float32: unsafe extern "C" fn(Inst, Vr, usize, *mut f32, usize) -> c_int,
    pub set_uint64: unsafe extern "C" fn(Inst, Vr, usize, *const u64, usize) -> c_int,
    pub get_string: unsafe extern "C" fn(Inst, Vr, usize, *mut *const c_char, usize) -> c_int,
    pub get_binary: unsafe extern "C" fn(Inst, Vr, usize, *mut usize, *mut *const u8, usize) -> c_int,
    pub get_clock: unsafe extern "C" fn(Inst, Vr, usize, *mut bool) -> c_int,
    pub get_number_of_variable_dependencies: unsafe extern "C" fn(Inst, u32, *mut usize) -> c_int,
    pub get_fmu_state: unsafe extern "C" fn(Inst, *mut *mut c_void) -> c_int,
    pub set_fmu_state: unsafe extern "C" fn(Inst, *mut c_void) -> c_int,
    pub free_fmu_state: unsafe extern "C" fn(Inst, *mut *mut c_void) -> c_int,
    pub serialized_size: unsafe extern "C" fn(Inst, *mut c_void, *mut usize) -> c_int,
    pub serialize: unsafe extern "C" fn(Inst, *mut c_void, *mut u8, usize) -> c_int,
    pub deserialize: unsafe extern "C" fn(Inst, *const u8, usize, *mut *mut c_void) -> c_int,
    pub get_directional_derivative:
        unsafe extern "C" fn(Inst, Vr, usize, Vr, usize, *const f64, usize, *mut f64, usize) -> c_int,
    pub get_adjoint_derivative:
        unsafe extern "C" fn(Inst, Vr, usize, Vr, usize, *const f64, usize, *mut f64, usize) -> c_int,
    pub enter_configuration_mode: unsafe extern "C" fn(Inst) -> c_int,
    pub exit_configuration_mode: unsafe extern "C" fn(Inst) -> c_int,
    pub get_interval_decimal: unsafe extern "C" fn(Inst, Vr, usize, *mut f64, *mut c_int) -> c_int,
    pub evaluate_discrete_states: unsafe extern "C" fn(Inst) -> c_int,
    pub update_discrete_states:
        unsafe extern "C" fn(Inst, *mut bool, *mut bool, *mut bool, *mut bool, *mut bool, *mut f64) -> c_int,
    pub enter_continuous_time_mode: unsafe extern "C" fn(Inst) -> c_int,
    pub completed_integrator_step: unsafe extern "C" fn(Inst, bool, *mut bool, *mut bool) -> c_int,
    pub set_time: unsafe extern "C" fn(Inst, f64) -> c_int,
    pub set_continuous_states: unsafe extern "C" fn(Inst, *const f64, usize) -> c_int,
    pub get_continuous_state_derivatives: unsafe extern "C" fn(Inst, *mut f64, usize) -> c_int,
    pub get_event_indicators: unsafe extern "C" fn(Inst, *mut f64, usize) -> c_int,
    pub get_continuous_states: unsafe extern "C" fn(Inst, *mut f64, usize) -> c_int,
    pub get_nominals_of_continuous_states: unsafe extern "C" fn(Inst, *mut f64, usize) -> c_int,
    pub get_number_of_event_indicators: unsafe extern "C" fn(Inst, *mut usize) -> c_int,
    pub get_number_of_continuous_states: unsafe extern "C" fn(Inst, *mut usize) -> c_int,
    pub enter_step_mode: unsafe extern "C" fn(Inst) -> c_int,
    pub get_output_derivatives: unsafe extern "C" fn(Inst, Vr, usize, *const i32, *mut f64, usize) -> c_int,
    #[allow(clippy::type_complexity)]
    pub do_step: unsafe extern "C" fn(Inst, f64, f64, bool, *mut bool, *mut bool, *mut bool, *mut f64) -> c_int,
    pub activate_model_partition: unsafe extern "C" fn(Inst, u32, f64) -> c_int,
}

static API3: OnceLock<Api3> = OnceLock::new();

/// The library's FMI 3.0 functions, loaded once per test process.
pub fn api3() -> &'static Api3 {
    API3.get_or_init(|| {
        let path = library_path();
        // SAFETY: loading the FMU library runs no initialisers beyond Rust's std.
        let lib = unsafe { Library::new(&path) }.unwrap_or_else(|e| panic!("loading {}: {e}", path.display()));
        macro_rules! f {
            ($name:literal) => {
                // SAFETY: the symbol has the FMI 3.0 signature declared in the field's type.
                *unsafe { lib.get(concat!($name, "\0").as_bytes()) }.unwrap_or_else(|e| panic!("{}: {e}", $name))
            };
        }
        Api3 {
            get_version: f!("fmi3GetVersion"),
            set_debug_logging: f!("fmi3SetDebugLogging"),
            instantiate_me: f!("fmi3InstantiateModelExchange"),
            instantiate_cs: f!("fmi3InstantiateCoSimulation"),
            instantiate_se: f!("fmi3InstantiateScheduledExecution"),
            free_instance: f!("fmi3FreeInstance"),
            enter_initialization_mode: f!("fmi3EnterInitializationMode"),
            exit_initialization_mode: f!("fmi3ExitInitializationMode"),
            enter_event_mode: f!("fmi3EnterEventMode"),
            terminate: f!("fmi3Terminate"),
            reset: f!("fmi3Reset"),
            get_float64: f!("fmi3GetFloat64"),
            set_float64: f!("fmi3SetFloat64"),
            get_int32: f!("fmi3GetInt32"),
            set_int32: f!("fmi3SetInt32"),
            get_boolean: f!("fmi3GetBoolean"),
            set_boolean: f!("fmi3SetBoolean"),
            get_float32: f!("fmi3GetFloat32"),
            set_uint64: f!("fmi3SetUInt64"),
            get_string: f!("fmi3GetString"),
            get_binary: f!("fmi3GetBinary"),
            get_clock: f!("fmi3GetClock"),
            get_number_of_variable_dependencies: f!("fmi3GetNumberOfVariableDependencies"),
            get_fmu_state: f!("fmi3GetFMUState"),
            set_fmu_state: f!("fmi3SetFMUState"),
            free_fmu_state: f!("fmi3FreeFMUState"),
            serialized_size: f!("fmi3SerializedFMUStateSize"),
            serialize: f!("fmi3SerializeFMUState"),
            deserialize: f!("fmi3DeserializeFMUState"),
            get_directional_derivative: f!("fmi3GetDirectionalDerivative"),
            get_adjoint_derivative: f!("fmi3GetAdjointDerivative"),
            enter_configuration_mode: f!("fmi3EnterConfigurationMode"),
            exit_configuration_mode: f!("fmi3ExitConfigurationMode"),
            get_interval_decimal: f!("fmi3GetIntervalDecimal"),
            evaluate_discrete_states: f!("fmi3EvaluateDiscreteStates"),
            update_discrete_states: f!("fmi3UpdateDiscreteStates"),
            enter_continuous_time_mode: f!("fmi3EnterContinuousTimeMode"),
            completed_integrator_step: f!("fmi3CompletedIntegratorStep"),
            set_time: f!("fmi3SetTime"),
            set_continuous_states: f!("fmi3SetContinuousStates"),
            get_continuous_state_derivatives: f!("fmi3GetContinuousStateDerivatives"),
            get_event_indicators: f!("fmi3GetEventIndicators"),
            get_continuous_states: f!("fmi3GetContinuousStates"),
            get_nominals_of_continuous_states: f!("fmi3GetNominalsOfContinuousStates"),
            get_number_of_event_indicators: f!("fmi3GetNumberOfEventIndicators"),
            get_number_of_continuous_states: f!("fmi3GetNumberOfContinuousStates"),
            enter_step_mode: f!("fmi3EnterStepMode"),
            get_output_derivatives: f!("fmi3GetOutputDerivatives"),
            do_step: f!("fmi3DoStep"),
            activate_model_partition: f!("fmi3ActivateModelPartition"),
            _lib: Some(lib),
        }
    })
}

/// Makes [`api3`] use the fmi3 functions of the `furuta-fmu` crate linked into this executable
/// instead of loading the library (for a coverage-guided fuzzer). Returns `false` if [`api3`]
/// was already initialised with the loaded library.
pub fn use_linked_api3() -> bool {
    use furuta_fmu::fmi3_c as f;
    // SAFETY: the callbacks' types differ only in the parameters of a function pointer the
    // FMU never calls (intermediateUpdate, the Scheduled Execution callbacks); the ABI is the same.
    let (instantiate_cs, instantiate_se) = unsafe {
        (
            std::mem::transmute::<*const (), InstantiateCs>(f::fmi3InstantiateCoSimulation as *const ()),
            std::mem::transmute::<*const (), InstantiateSe>(f::fmi3InstantiateScheduledExecution as *const ()),
        )
    };
    let linked = Api3 {
        _lib: None,
        get_version: f::fmi3GetVersion,
        set_debug_logging: f::fmi3SetDebugLogging,
        instantiate_me: f::fmi3InstantiateModelExchange,
        instantiate_cs,
        instantiate_se,
        free_instance: f::fmi3FreeInstance,
        enter_initialization_mode: f::fmi3EnterInitializationMode,
        exit_initialization_mode: f::fmi3ExitInitializationMode,
        enter_event_mode: f::fmi3EnterEventMode,
        terminate: f::fmi3Terminate,
        reset: f::fmi3Reset,
        get_float64: f::fmi3GetFloat64,
        set_float64: f::fmi3SetFloat64,
        get_int32: f::fmi3GetInt32,
        set_int32: f::fmi3SetInt32,
        get_boolean: f::fmi3GetBoolean,
        set_boolean: f::fmi3SetBoolean,
        get_float32: f::fmi3GetFloat32,
        set_uint64: f::fmi3SetUInt64,
        get_string: f::fmi3GetString,
        get_binary: f::fmi3GetBinary,
        get_clock: f::fmi3GetClock,
        get_number_of_variable_dependencies: f::fmi3GetNumberOfVariableDependencies,
        get_fmu_state: f::fmi3GetFMUState,
        set_fmu_state: f::fmi3SetFMUState,
        free_fmu_state: f::fmi3FreeFMUState,
        serialized_size: f::fmi3SerializedFMUStateSize,
        serialize: f::fmi3SerializeFMUState,
        deserialize: f::fmi3DeserializeFMUState,
        get_directional_derivative: f::fmi3GetDirectionalDerivative,
        get_adjoint_derivative: f::fmi3GetAdjointDerivative,
        enter_configuration_mode: f::fmi3EnterConfigurationMode,
        exit_configuration_mode: f::fmi3ExitConfigurationMode,
        get_interval_decimal: f::fmi3GetIntervalDecimal,
        evaluate_discrete_states: f::fmi3EvaluateDiscreteStates,
        update_discrete_states: f::fmi3UpdateDiscreteStates,
        enter_continuous_time_mode: f::fmi3EnterContinuousTimeMode,
        completed_integrator_step: f::fmi3CompletedIntegratorStep,
        set_time: f::fmi3SetTime,
        set_continuous_states: f::fmi3SetContinuousStates,
        get_continuous_state_derivatives: f::fmi3GetContinuousStateDerivatives,
        get_event_indicators: f::fmi3GetEventIndicators,
        get_continuous_states: f::fmi3GetContinuousStates,
        get_nominals_of_continuous_states: f::fmi3GetNominalsOfContinuousStates,
        get_number_of_event_indicators: f::fmi3GetNumberOfEventIndicators,
        get_number_of_continuous_states: f::fmi3GetNumberOfContinuousStates,
        enter_step_mode: f::fmi3EnterStepMode,
        get_output_derivatives: f::fmi3GetOutputDerivatives,
        do_step: f::fmi3DoStep,
        activate_model_partition: f::fmi3ActivateModelPartition,
    };
    API3.set(linked).is_ok()
}

/// One logged message.
#[derive(Debug, Clone, PartialEq)]
pub struct Message3 {
    pub status: c_int,
    pub category: String,
    pub text: String,
}

/// Where the test logger puts messages (the instance environment points here).
#[derive(Debug, Default)]
pub struct Log3(pub Mutex<Vec<Message3>>);

impl Log3 {
    pub fn messages(&self) -> Vec<Message3> {
        self.0.lock().unwrap().clone()
    }
    pub fn clear(&self) {
        self.0.lock().unwrap().clear();
    }
    /// The last message, or panics.
    pub fn last(&self) -> Message3 {
        self.messages().last().cloned().expect("a logged message")
    }
}

unsafe fn string(p: *const c_char) -> String {
    if p.is_null() { "<NULL>".into() } else { unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned() }
}

/// The test's fmi3LogMessageCallback.
pub unsafe extern "C" fn logger3(env: *mut c_void, status: c_int, category: *const c_char, message: *const c_char) {
    // SAFETY: env is the Log3 of the instance that registered this callback; the strings are the FMU's.
    unsafe {
        let log = &*(env as *const Log3);
        let m = Message3 { status, category: string(category), text: string(message) };
        log.0.lock().unwrap().push(m);
    }
}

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
