//! The FMI 3.0 exports of an instance's lifecycle: the version, debug logging, instantiation
//! (Model Exchange, Co-Simulation; Scheduled Execution refused), freeing, initialization,
//! event mode, termination and reset.

use crate::fmi2::boundary as b2;
use crate::fmi3::boundary::{self, Instantiate3};
use crate::fmi3::types::*;
use crate::mode::Interface;
use crate::status::Status;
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
                Status::Error as Fmi3Status,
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
