//! The FMI 3.0 C ABI: the common, Co-Simulation and Model Exchange functions (fmi3Functions.h),
//! exported from the same library as the FMI 2.0 functions and over the same instances.
//!
//! Every export is a one-line call into a boundary helper. The functions of capabilities
//! this FMU does not declare (Scheduled Execution, clocks, configuration mode, event mode in
//! Co-Simulation, output derivatives, variable dependencies) and the getters and setters of
//! types it has no variables of return fmi3Error with the reason logged.
#![allow(non_snake_case)]

use super::boundary::{self, Instantiate3};
pub use super::types::*;
use crate::fmi2::boundary as b2;
use crate::fmi2::fmu_state;
use crate::mode::Interface;
use std::ffi::c_char;

/// `fmi3GetVersion`: `"3.0"`.
///
/// # Safety
/// None needed; `unsafe` only for the FMI signature.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

/// `fmi3SetDebugLogging`: with no categories switches all on or off.
///
/// # Safety
/// `instance` from an fmi3Instantiate function; `categories` NULL (n = 0) or `n` NUL-terminated strings.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    instance: Fmi3Instance,
    loggingOn: Fmi3Boolean,
    nCategories: usize,
    categories: *const Fmi3String,
) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { b2::set_debug_logging("fmi3SetDebugLogging", instance, loggingOn.into(), nCategories, categories) }
}

/// `fmi3InstantiateModelExchange`: an instance, or NULL (reason logged) for an empty or NULL
/// name, another instantiationToken or an unusable parameter file in `resourcePath`.
///
/// # Safety
/// Strings NULL or NUL-terminated; `logMessage` NULL or a valid callback.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    instanceName: Fmi3String,
    instantiationToken: Fmi3String,
    resourcePath: Fmi3String,
    _visible: Fmi3Boolean,
    loggingOn: Fmi3Boolean,
    instanceEnvironment: Fmi3InstanceEnvironment,
    logMessage: Fmi3LogMessageCallback,
) -> Fmi3Instance {
    let a = Instantiate3 {
        function: "fmi3InstantiateModelExchange",
        interface: Interface::ModelExchange,
        name: instanceName,
        token: instantiationToken,
        resource_path: resourcePath,
        logging_on: loggingOn,
        event_mode_used: false,
        environment: instanceEnvironment,
        log_message: logMessage,
    };
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::instantiate(&a) }
}

/// `fmi3InstantiateCoSimulation`: as [`fmi3InstantiateModelExchange`]; also NULL for
/// `eventModeUsed` (hasEventMode is false). No early return and no intermediate update is ever
/// made, so `earlyReturnAllowed`, the required intermediate variables and `intermediateUpdate`
/// are not used.
///
/// # Safety
/// Strings NULL or NUL-terminated; `logMessage` NULL or a valid callback.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instanceName: Fmi3String,
    instantiationToken: Fmi3String,
    resourcePath: Fmi3String,
    _visible: Fmi3Boolean,
    loggingOn: Fmi3Boolean,
    eventModeUsed: Fmi3Boolean,
    _earlyReturnAllowed: Fmi3Boolean,
    _requiredIntermediateVariables: *const Fmi3ValueReference,
    _nRequiredIntermediateVariables: usize,
    instanceEnvironment: Fmi3InstanceEnvironment,
    logMessage: Fmi3LogMessageCallback,
    _intermediateUpdate: Fmi3IntermediateUpdateCallback,
) -> Fmi3Instance {
    let a = Instantiate3 {
        function: "fmi3InstantiateCoSimulation",
        interface: Interface::CoSimulation,
        name: instanceName,
        token: instantiationToken,
        resource_path: resourcePath,
        logging_on: loggingOn,
        event_mode_used: eventModeUsed,
        environment: instanceEnvironment,
        log_message: logMessage,
    };
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::instantiate(&a) }
}

/// `fmi3InstantiateScheduledExecution`: not provided (no ScheduledExecution element): NULL,
/// with the reason logged.
///
/// # Safety
/// `logMessage` NULL or a valid callback.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    _instanceName: Fmi3String,
    _instantiationToken: Fmi3String,
    _resourcePath: Fmi3String,
    _visible: Fmi3Boolean,
    _loggingOn: Fmi3Boolean,
    instanceEnvironment: Fmi3InstanceEnvironment,
    logMessage: Fmi3LogMessageCallback,
    _clockUpdate: Fmi3ClockUpdateCallback,
    _lockPreemption: Fmi3PreemptionCallback,
    _unlockPreemption: Fmi3PreemptionCallback,
) -> Fmi3Instance {
    if let Some(log) = logMessage {
        // SAFETY: the importer's callback with valid NUL-terminated strings.
        unsafe {
            log(
                instanceEnvironment,
                crate::status::Status::Error as Fmi3Status,
                c"logStatusError".as_ptr(),
                c"fmi3InstantiateScheduledExecution: not supported: this FMU provides Co-Simulation and Model Exchange only"
                    .as_ptr(),
            )
        }
    }
    std::ptr::null_mut()
}

/// `fmi3FreeInstance` (NULL is fine).
///
/// # Safety
/// `instance` NULL or from an fmi3Instantiate function, not used afterwards.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3FreeInstance(instance: Fmi3Instance) {
    // SAFETY: the caller's contract is the helper's.
    unsafe { b2::free_instance(instance) }
}

/// `fmi3EnterInitializationMode`: `tolerance`, if `toleranceDefined`, is the integrator's
/// relative tolerance (dimensionless, in (0, 1); default 1e-8); `startTime` t0 \[s\] and, if
/// `stopTimeDefined`, `stopTime` t_end ≥ t0 \[s\] as fmi2SetupExperiment's. All or nothing.
///
/// # Safety
/// `instance` from an fmi3Instantiate function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    instance: Fmi3Instance,
    toleranceDefined: Fmi3Boolean,
    tolerance: Fmi3Float64,
    startTime: Fmi3Float64,
    stopTimeDefined: Fmi3Boolean,
    stopTime: Fmi3Float64,
) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe {
        b2::call(instance, "fmi3EnterInitializationMode", |i| {
            i.enter_initialization_mode_with(
                toleranceDefined.then_some(tolerance),
                startTime,
                stopTimeDefined.then_some(stopTime),
            )
        })
    }
}

/// `fmi3ExitInitializationMode`: to step mode (Co-Simulation) or event mode (Model Exchange).
///
/// # Safety
/// `instance` from an fmi3Instantiate function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: Fmi3Instance) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { b2::call(instance, "fmi3ExitInitializationMode", |i| i.exit_initialization_mode()) }
}

/// `fmi3EnterEventMode` (Model Exchange): from continuous-time mode. Co-Simulation has no event mode here.
///
/// # Safety
/// `instance` from an fmi3Instantiate function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterEventMode(instance: Fmi3Instance) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { b2::call(instance, "fmi3EnterEventMode", |i| i.enter_event_mode()) }
}

/// `fmi3Terminate`.
///
/// # Safety
/// `instance` from an fmi3Instantiate function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3Terminate(instance: Fmi3Instance) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { b2::call(instance, "fmi3Terminate", |i| i.terminate()) }
}

/// `fmi3Reset`: back to the state after instantiation (baked parameters, default state).
///
/// # Safety
/// `instance` from an fmi3Instantiate function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3Reset(instance: Fmi3Instance) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { b2::call(instance, "fmi3Reset", |i| i.reset()) }
}

/// `fmi3GetFloat64`: the values of the Float64 variables `valueReferences`, each in the unit
/// modelDescription.xml gives it (θ \[rad\], ω \[rad/s\], τ \[N·m\], energy \[J\], …);
/// `nValues` must equal `nValueReferences` (every variable is a scalar).
///
/// # Safety
/// `instance` from an fmi3Instantiate function; `valueReferences` valid for
/// `nValueReferences` elements, `values` for `nValues`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetFloat64(
    instance: Fmi3Instance,
    valueReferences: *const Fmi3ValueReference,
    nValueReferences: usize,
    values: *mut Fmi3Float64,
    nValues: usize,
) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe {
        boundary::get(instance, "fmi3GetFloat64", valueReferences, nValueReferences, values, nValues, |i, vr, v| {
            i.get_real(vr, v)
        })
    }
}

/// `fmi3GetInt32`: the encoder resolutions and counts.
///
/// # Safety
/// As [`fmi3GetFloat64`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetInt32(
    instance: Fmi3Instance,
    valueReferences: *const Fmi3ValueReference,
    nValueReferences: usize,
    values: *mut Fmi3Int32,
    nValues: usize,
) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe {
        boundary::get(instance, "fmi3GetInt32", valueReferences, nValueReferences, values, nValues, |i, vr, v| {
            i.get_integer(vr, v)
        })
    }
}

/// `fmi3SetFloat64`: sets the Float64 variables `valueReferences` (the input τ \[N·m\] or
/// a drive's command, parameters in their modelDescription.xml units), all values or none;
/// NaN, infinity, out-of-range parameters and variables not settable in the current mode are
/// refused with fmi3Error.
///
/// # Safety
/// As [`fmi3GetFloat64`], with `values` read.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetFloat64(
    instance: Fmi3Instance,
    valueReferences: *const Fmi3ValueReference,
    nValueReferences: usize,
    values: *const Fmi3Float64,
    nValues: usize,
) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe {
        boundary::set(instance, "fmi3SetFloat64", valueReferences, nValueReferences, values, nValues, |i, vr, v| {
            i.set_real(vr, v)
        })
    }
}

/// `fmi3SetInt32`: the encoder resolutions (before initialization); all values or none.
///
/// # Safety
/// As [`fmi3SetFloat64`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetInt32(
    instance: Fmi3Instance,
    valueReferences: *const Fmi3ValueReference,
    nValueReferences: usize,
    values: *const Fmi3Int32,
    nValues: usize,
) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe {
        boundary::set(instance, "fmi3SetInt32", valueReferences, nValueReferences, values, nValues, |i, vr, v| {
            i.set_integer(vr, v)
        })
    }
}

/// The getters and setters of the types this FMU has no variables of: fmi3Error for any value
/// reference (none asked for: fmi3OK in a mode that allows the call).
macro_rules! absent_accessors {
    ($($get:ident / $set:ident : $ty:ty, $name:literal;)*) => {$(
        #[doc = concat!("`", stringify!($get), "`: this FMU has no ", $name, " variables.")]
        ///
        /// # Safety
        /// `instance` from an fmi3Instantiate function; `valueReferences` valid for `nValueReferences` elements.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $get(
            instance: Fmi3Instance,
            valueReferences: *const Fmi3ValueReference,
            nValueReferences: usize,
            _values: *mut $ty,
            _nValues: usize,
        ) -> Fmi3Status {
            // SAFETY: the caller's contract is the helper's.
            unsafe { boundary::absent(instance, stringify!($get), $name, false, valueReferences, nValueReferences) }
        }

        #[doc = concat!("`", stringify!($set), "`: this FMU has no ", $name, " variables.")]
        ///
        /// # Safety
        /// `instance` from an fmi3Instantiate function; `valueReferences` valid for `nValueReferences` elements.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $set(
            instance: Fmi3Instance,
            valueReferences: *const Fmi3ValueReference,
            nValueReferences: usize,
            _values: *const $ty,
            _nValues: usize,
        ) -> Fmi3Status {
            // SAFETY: the caller's contract is the helper's.
            unsafe { boundary::absent(instance, stringify!($set), $name, true, valueReferences, nValueReferences) }
        }
    )*};
}

absent_accessors! {
    fmi3GetFloat32 / fmi3SetFloat32: f32, "Float32";
    fmi3GetInt8 / fmi3SetInt8: i8, "Int8";
    fmi3GetUInt8 / fmi3SetUInt8: u8, "UInt8";
    fmi3GetInt16 / fmi3SetInt16: i16, "Int16";
    fmi3GetUInt16 / fmi3SetUInt16: u16, "UInt16";
    fmi3GetUInt32 / fmi3SetUInt32: u32, "UInt32";
    fmi3GetInt64 / fmi3SetInt64: i64, "Int64";
    fmi3GetUInt64 / fmi3SetUInt64: u64, "UInt64";
    fmi3GetBoolean / fmi3SetBoolean: Fmi3Boolean, "Boolean";
    fmi3GetString / fmi3SetString: Fmi3String, "String";
}

/// `fmi3GetBinary`: this FMU has no Binary variables.
///
/// # Safety
/// `instance` from an fmi3Instantiate function; `valueReferences` valid for `nValueReferences` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetBinary(
    instance: Fmi3Instance,
    valueReferences: *const Fmi3ValueReference,
    nValueReferences: usize,
    _valueSizes: *mut usize,
    _values: *mut *const Fmi3Byte,
    _nValues: usize,
) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::absent(instance, "fmi3GetBinary", "Binary", false, valueReferences, nValueReferences) }
}

/// `fmi3SetBinary`: this FMU has no Binary variables.
///
/// # Safety
/// `instance` from an fmi3Instantiate function; `valueReferences` valid for `nValueReferences` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetBinary(
    instance: Fmi3Instance,
    valueReferences: *const Fmi3ValueReference,
    nValueReferences: usize,
    _valueSizes: *const usize,
    _values: *const *const Fmi3Byte,
    _nValues: usize,
) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::absent(instance, "fmi3SetBinary", "Binary", true, valueReferences, nValueReferences) }
}

/// `fmi3GetClock`: this FMU has no clocks.
///
/// # Safety
/// `instance` from an fmi3Instantiate function; `valueReferences` valid for `nValueReferences` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetClock(
    instance: Fmi3Instance,
    valueReferences: *const Fmi3ValueReference,
    nValueReferences: usize,
    _values: *mut Fmi3Boolean,
) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::absent(instance, "fmi3GetClock", "Clock", false, valueReferences, nValueReferences) }
}

/// `fmi3SetClock`: this FMU has no clocks.
///
/// # Safety
/// `instance` from an fmi3Instantiate function; `valueReferences` valid for `nValueReferences` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetClock(
    instance: Fmi3Instance,
    valueReferences: *const Fmi3ValueReference,
    nValueReferences: usize,
    _values: *const Fmi3Boolean,
) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::absent(instance, "fmi3SetClock", "Clock", true, valueReferences, nValueReferences) }
}

/// Functions of capabilities this FMU does not declare: fmi3Error with the reason logged.
macro_rules! unsupported {
    ($($name:ident ( $($arg:ident : $ty:ty),* ) => $reason:literal;)*) => {$(
        #[doc = concat!("`", stringify!($name), "`: not supported (", $reason, "); fmi3Error.")]
        ///
        /// # Safety
        /// `instance` from an fmi3Instantiate function.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(instance: Fmi3Instance, $($arg: $ty),*) -> Fmi3Status {
            // SAFETY: the caller's contract is the helper's.
            unsafe { b2::unsupported(instance, stringify!($name), $reason) }
        }
    )*};
}

unsupported! {
    fmi3GetNumberOfVariableDependencies(_vr: Fmi3ValueReference, _n: *mut usize)
        => "the dependencies are in modelDescription.xml";
    fmi3GetVariableDependencies(
        _dependent: Fmi3ValueReference,
        _element_of_dependent: *mut usize,
        _independents: *mut Fmi3ValueReference,
        _element_of_independents: *mut usize,
        _kinds: *mut i32,
        _n: usize
    ) => "the dependencies are in modelDescription.xml";
    fmi3EnterConfigurationMode() => "the FMU has no structural parameters";
    fmi3ExitConfigurationMode() => "the FMU has no structural parameters";
    fmi3GetIntervalDecimal(_vr: *const Fmi3ValueReference, _n: usize, _intervals: *mut f64, _q: *mut i32)
        => "the FMU has no clocks";
    fmi3GetIntervalFraction(
        _vr: *const Fmi3ValueReference,
        _n: usize,
        _counters: *mut u64,
        _resolutions: *mut u64,
        _q: *mut i32
    ) => "the FMU has no clocks";
    fmi3GetShiftDecimal(_vr: *const Fmi3ValueReference, _n: usize, _shifts: *mut f64) => "the FMU has no clocks";
    fmi3GetShiftFraction(_vr: *const Fmi3ValueReference, _n: usize, _counters: *mut u64, _resolutions: *mut u64)
        => "the FMU has no clocks";
    fmi3SetIntervalDecimal(_vr: *const Fmi3ValueReference, _n: usize, _intervals: *const f64)
        => "the FMU has no clocks";
    fmi3SetIntervalFraction(_vr: *const Fmi3ValueReference, _n: usize, _counters: *const u64, _resolutions: *const u64)
        => "the FMU has no clocks";
    fmi3SetShiftDecimal(_vr: *const Fmi3ValueReference, _n: usize, _shifts: *const f64) => "the FMU has no clocks";
    fmi3SetShiftFraction(_vr: *const Fmi3ValueReference, _n: usize, _counters: *const u64, _resolutions: *const u64)
        => "the FMU has no clocks";
    fmi3EvaluateDiscreteStates() => "providesEvaluateDiscreteStates is false";
    fmi3EnterStepMode() => "hasEventMode is false: Co-Simulation instances are in step mode after initialization";
    fmi3GetOutputDerivatives(
        _vr: *const Fmi3ValueReference,
        _n: usize,
        _orders: *const Fmi3Int32,
        _values: *mut Fmi3Float64,
        _n_values: usize
    ) => "maxOutputDerivativeOrder is 0";
    fmi3ActivateModelPartition(_clock: Fmi3ValueReference, _time: Fmi3Float64)
        => "the FMU provides no Scheduled Execution";
}

/// `fmi3GetFMUState`: allocates a state, or overwrites `*FMUState` if it is one.
///
/// # Safety
/// `instance` from an fmi3Instantiate function; `FMUState` valid, `*FMUState` NULL or a live state.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetFMUState(instance: Fmi3Instance, FMUState: *mut Fmi3FMUState) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { fmu_state::get_fmu_state("fmi3GetFMUState", instance, FMUState) }
}

/// `fmi3SetFMUState`.
///
/// # Safety
/// `instance` from an fmi3Instantiate function; `FMUState` a live state of this FMU.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetFMUState(instance: Fmi3Instance, FMUState: Fmi3FMUState) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { fmu_state::set_fmu_state("fmi3SetFMUState", instance, FMUState) }
}

/// `fmi3FreeFMUState`: frees `*FMUState` and sets it to NULL (NULL is fine).
///
/// # Safety
/// `instance` from an fmi3Instantiate function; `FMUState` NULL or valid, `*FMUState` NULL or a live state.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3FreeFMUState(instance: Fmi3Instance, FMUState: *mut Fmi3FMUState) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { fmu_state::free_fmu_state("fmi3FreeFMUState", instance, FMUState) }
}

/// `fmi3SerializedFMUStateSize`.
///
/// # Safety
/// `instance` from an fmi3Instantiate function; `FMUState` a live state; `size` valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    instance: Fmi3Instance,
    FMUState: Fmi3FMUState,
    size: *mut usize,
) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { fmu_state::serialized_size("fmi3SerializedFMUStateSize", instance, FMUState, size) }
}

/// `fmi3SerializeFMUState`: the bytes of fmi2SerializeFMUstate (one format for both versions).
///
/// # Safety
/// `instance` from an fmi3Instantiate function; `FMUState` a live state; `serializedState` valid for `size` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    instance: Fmi3Instance,
    FMUState: Fmi3FMUState,
    serializedState: *mut Fmi3Byte,
    size: usize,
) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's; bytes are bytes whatever their signedness.
    unsafe { fmu_state::serialize("fmi3SerializeFMUState", instance, FMUState, serializedState.cast::<c_char>(), size) }
}

/// `fmi3DeserializeFMUState`: bytes this FMU did not write give fmi3Error.
///
/// # Safety
/// `instance` from an fmi3Instantiate function; `serializedState` valid for `size` bytes; `FMUState` valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    instance: Fmi3Instance,
    serializedState: *const Fmi3Byte,
    size: usize,
    FMUState: *mut Fmi3FMUState,
) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's; bytes are bytes whatever their signedness.
    unsafe { fmu_state::deserialize("fmi3DeserializeFMUState", instance, serializedState.cast::<c_char>(), size, FMUState) }
}

/// `fmi3GetDirectionalDerivative`: `sensitivity[i]` = Σ_j ∂unknown_i/∂known_j · `seed[j]`,
/// exact, by the model's dual numbers; knowns the input τ \[N·m\] and the states
/// (θ \[rad\], ω \[rad/s\]), unknowns der(...) and the Float64 outputs, each sensitivity in
/// the unknown's unit per the seed's known unit. `nSeed` = `nKnowns`, `nSensitivity` = `nUnknowns`.
///
/// # Safety
/// `instance` from an fmi3Instantiate function; each array valid for its length.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
    instance: Fmi3Instance,
    unknowns: *const Fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const Fmi3ValueReference,
    nKnowns: usize,
    seed: *const Fmi3Float64,
    nSeed: usize,
    sensitivity: *mut Fmi3Float64,
    nSensitivity: usize,
) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe {
        boundary::derivative(
            instance,
            false,
            unknowns,
            nUnknowns,
            knowns,
            nKnowns,
            seed,
            nSeed,
            sensitivity,
            nSensitivity,
        )
    }
}

/// `fmi3GetAdjointDerivative`: the transposed Jacobian of [`fmi3GetDirectionalDerivative`]
/// applied to `seed`; `nSeed` = `nUnknowns`, `nSensitivity` = `nKnowns`.
///
/// # Safety
/// `instance` from an fmi3Instantiate function; each array valid for its length.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetAdjointDerivative(
    instance: Fmi3Instance,
    unknowns: *const Fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const Fmi3ValueReference,
    nKnowns: usize,
    seed: *const Fmi3Float64,
    nSeed: usize,
    sensitivity: *mut Fmi3Float64,
    nSensitivity: usize,
) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe {
        boundary::derivative(
            instance,
            true,
            unknowns,
            nUnknowns,
            knowns,
            nKnowns,
            seed,
            nSeed,
            sensitivity,
            nSensitivity,
        )
    }
}

/// `fmi3UpdateDiscreteStates`: no discrete states, so every flag is false (and nextEventTime 0).
///
/// # Safety
/// `instance` from an fmi3Instantiate function; each out-pointer valid for one write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
    instance: Fmi3Instance,
    discreteStatesNeedUpdate: *mut Fmi3Boolean,
    terminateSimulation: *mut Fmi3Boolean,
    nominalsOfContinuousStatesChanged: *mut Fmi3Boolean,
    valuesOfContinuousStatesChanged: *mut Fmi3Boolean,
    nextEventTimeDefined: *mut Fmi3Boolean,
    nextEventTime: *mut Fmi3Float64,
) -> Fmi3Status {
    const F: &str = "fmi3UpdateDiscreteStates";
    // SAFETY: the caller's contract is the helper's.
    unsafe {
        b2::call(instance, F, |i| {
            let update = b2::out(discreteStatesNeedUpdate, F, "discreteStatesNeedUpdate")?;
            let terminate = b2::out(terminateSimulation, F, "terminateSimulation")?;
            let nominals = b2::out(nominalsOfContinuousStatesChanged, F, "nominalsOfContinuousStatesChanged")?;
            let values = b2::out(valuesOfContinuousStatesChanged, F, "valuesOfContinuousStatesChanged")?;
            let defined = b2::out(nextEventTimeDefined, F, "nextEventTimeDefined")?;
            let time = b2::out(nextEventTime, F, "nextEventTime")?;
            let e = i.new_discrete_states()?;
            *update = e.new_discrete_states_needed;
            *terminate = e.terminate_simulation;
            *nominals = e.nominals_of_continuous_states_changed;
            *values = e.values_of_continuous_states_changed;
            *defined = e.next_event_time_defined;
            *time = e.next_event_time;
            Ok(())
        })
    }
}

/// `fmi3EnterContinuousTimeMode` (Model Exchange): from event mode.
///
/// # Safety
/// `instance` from an fmi3Instantiate function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(instance: Fmi3Instance) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { b2::call(instance, "fmi3EnterContinuousTimeMode", |i| i.enter_continuous_time_mode()) }
}

/// `fmi3CompletedIntegratorStep` (Model Exchange): never asks for event mode or termination.
///
/// # Safety
/// `instance` from an fmi3Instantiate function; `enterEventMode` and `terminateSimulation` valid for one write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
    instance: Fmi3Instance,
    _noSetFMUStatePriorToCurrentPoint: Fmi3Boolean,
    enterEventMode: *mut Fmi3Boolean,
    terminateSimulation: *mut Fmi3Boolean,
) -> Fmi3Status {
    const F: &str = "fmi3CompletedIntegratorStep";
    // SAFETY: the caller's contract is the helper's.
    unsafe {
        b2::call(instance, F, |i| {
            let event = b2::out(enterEventMode, F, "enterEventMode")?;
            let terminate = b2::out(terminateSimulation, F, "terminateSimulation")?;
            (*event, *terminate) = i.completed_integrator_step()?;
            Ok(())
        })
    }
}

/// `fmi3SetTime` (Model Exchange): the time \[s\] of the next evaluation.
///
/// # Safety
/// `instance` from an fmi3Instantiate function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetTime(instance: Fmi3Instance, time: Fmi3Float64) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { b2::call(instance, "fmi3SetTime", |i| i.set_time(time)) }
}

/// `fmi3SetContinuousStates` (Model Exchange): x = (θ0, θ̇0, θ1, θ̇1), nContinuousStates = 4.
///
/// # Safety
/// `instance` from an fmi3Instantiate function; `continuousStates` valid for `nContinuousStates` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetContinuousStates(
    instance: Fmi3Instance,
    continuousStates: *const Fmi3Float64,
    nContinuousStates: usize,
) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe {
        b2::reals_in(
            instance,
            "fmi3SetContinuousStates",
            "continuousStates",
            continuousStates,
            nContinuousStates,
            |i, x| i.set_continuous_states(x),
        )
    }
}

/// `fmi3GetContinuousStateDerivatives` (Model Exchange): ẋ = f(x, u) of the model, nContinuousStates = 4.
///
/// # Safety
/// `instance` from an fmi3Instantiate function; `derivatives` valid for `nContinuousStates` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
    instance: Fmi3Instance,
    derivatives: *mut Fmi3Float64,
    nContinuousStates: usize,
) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe {
        b2::reals_out(
            instance,
            "fmi3GetContinuousStateDerivatives",
            "derivatives",
            derivatives,
            nContinuousStates,
            |i, d| i.get_derivatives(d),
        )
    }
}

/// `fmi3GetEventIndicators` (Model Exchange): the model has none (nEventIndicators = 0).
///
/// # Safety
/// `instance` from an fmi3Instantiate function; `eventIndicators` valid for `nEventIndicators` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetEventIndicators(
    instance: Fmi3Instance,
    eventIndicators: *mut Fmi3Float64,
    nEventIndicators: usize,
) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe {
        b2::reals_out(
            instance,
            "fmi3GetEventIndicators",
            "eventIndicators",
            eventIndicators,
            nEventIndicators,
            |i, z| i.get_event_indicators(z),
        )
    }
}

/// `fmi3GetContinuousStates` (Model Exchange), nContinuousStates = 4.
///
/// # Safety
/// `instance` from an fmi3Instantiate function; `continuousStates` valid for `nContinuousStates` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetContinuousStates(
    instance: Fmi3Instance,
    continuousStates: *mut Fmi3Float64,
    nContinuousStates: usize,
) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe {
        b2::reals_out(
            instance,
            "fmi3GetContinuousStates",
            "continuousStates",
            continuousStates,
            nContinuousStates,
            |i, x| i.get_continuous_states(x),
        )
    }
}

/// `fmi3GetNominalsOfContinuousStates` (Model Exchange): 1 for every state, nContinuousStates = 4.
///
/// # Safety
/// `instance` from an fmi3Instantiate function; `nominals` valid for `nContinuousStates` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
    instance: Fmi3Instance,
    nominals: *mut Fmi3Float64,
    nContinuousStates: usize,
) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe {
        b2::reals_out(instance, "fmi3GetNominalsOfContinuousStates", "nominals", nominals, nContinuousStates, |i, x| {
            i.get_nominals_of_continuous_states(x)
        })
    }
}

/// `fmi3GetNumberOfEventIndicators` (Model Exchange): 0.
///
/// # Safety
/// `instance` from an fmi3Instantiate function; `nEventIndicators` valid for one write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(
    instance: Fmi3Instance,
    nEventIndicators: *mut usize,
) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe {
        b2::status_of(instance, "fmi3GetNumberOfEventIndicators", nEventIndicators, |i| i.number_of_event_indicators())
    }
}

/// `fmi3GetNumberOfContinuousStates` (Model Exchange): 4.
///
/// # Safety
/// `instance` from an fmi3Instantiate function; `nContinuousStates` valid for one write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(
    instance: Fmi3Instance,
    nContinuousStates: *mut usize,
) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe {
        b2::status_of(instance, "fmi3GetNumberOfContinuousStates", nContinuousStates, |i| {
            i.number_of_continuous_states()
        })
    }
}

/// `fmi3DoStep`: one communication step from `currentCommunicationPoint` t_c \[s\] (the
/// instance's time) over `communicationStepSize` h > 0 \[s\] with the input held constant. On success
/// eventHandlingNeeded, terminateSimulation and earlyReturn are false and lastSuccessfulTime
/// is the step's end \[s\]; a failed integration (fmi3Discard) keeps the step's start, which
/// lastSuccessfulTime then is, and sets terminateSimulation. Allocates nothing on success.
///
/// # Safety
/// `instance` from an fmi3Instantiate function; each out-pointer valid for one write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3DoStep(
    instance: Fmi3Instance,
    currentCommunicationPoint: Fmi3Float64,
    communicationStepSize: Fmi3Float64,
    _noSetFMUStatePriorToCurrentPoint: Fmi3Boolean,
    eventHandlingNeeded: *mut Fmi3Boolean,
    terminateSimulation: *mut Fmi3Boolean,
    earlyReturn: *mut Fmi3Boolean,
    lastSuccessfulTime: *mut Fmi3Float64,
) -> Fmi3Status {
    const F: &str = "fmi3DoStep";
    // SAFETY: the caller's contract is the helper's.
    unsafe {
        b2::call(instance, F, |i| {
            let event = b2::out(eventHandlingNeeded, F, "eventHandlingNeeded")?;
            let terminate = b2::out(terminateSimulation, F, "terminateSimulation")?;
            let early = b2::out(earlyReturn, F, "earlyReturn")?;
            let last = b2::out(lastSuccessfulTime, F, "lastSuccessfulTime")?;
            let (result, outcome) = i.do_step_reporting(currentCommunicationPoint, communicationStepSize);
            if let Some(o) = outcome {
                (*event, *terminate, *early, *last) =
                    (o.event_handling_needed, o.terminate_simulation, o.early_return, o.last_successful_time);
            }
            result
        })
    }
}
