//! The FMI 3.0 functions the tests call ([`Api3`]): resolved by name from the built library
//! ([`api3`]), or those of the `furuta-fmu` crate linked into the executable
//! ([`use_linked_api3`]).

use super::super::fmu::library_path;
use libloading::Library;
use std::ffi::{c_char, c_int, c_void};
use std::sync::OnceLock;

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
