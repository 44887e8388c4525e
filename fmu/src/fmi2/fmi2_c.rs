//! The FMI 2.0 C ABI: the common, Co-Simulation and Model Exchange functions (fmi2Functions.h).
//!
//! Every export is a one-line call into the `boundary` module, which null-checks,
//! builds slices, catches panics and maps errors to `fmi2Status`. The C types
//! are in the `types` module and re-exported here.
#![allow(non_snake_case)]

use super::boundary;
use super::fmu_state;
pub use super::types::*;
use crate::variables::VarType;
use std::ffi::c_char;

/// `fmi2GetTypesPlatform`: `"default"`.
///
/// # Safety
/// None needed; `unsafe` only for the FMI signature.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// `fmi2GetVersion`: `"2.0"`.
///
/// # Safety
/// None needed; `unsafe` only for the FMI signature.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// `fmi2SetDebugLogging`: with no categories switches all on or off.
///
/// # Safety
/// `c` from fmi2Instantiate; `categories` NULL (n = 0) or `n` NUL-terminated strings.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: Fmi2Component,
    loggingOn: Fmi2Boolean,
    nCategories: usize,
    categories: *const Fmi2String,
) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::set_debug_logging("fmi2SetDebugLogging", c, loggingOn, nCategories, categories) }
}

/// `fmi2Instantiate`: a Model Exchange or Co-Simulation instance, or NULL (reason
/// logged) for an empty or NULL name, another fmuType or GUID, or an unusable parameter file.
///
/// # Safety
/// Strings NULL or NUL-terminated; `functions` NULL or a valid fmi2CallbackFunctions.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: Fmi2String,
    fmuType: Fmi2Type,
    fmuGUID: Fmi2String,
    fmuResourceLocation: Fmi2String,
    functions: *const Fmi2CallbackFunctions,
    _visible: Fmi2Boolean,
    loggingOn: Fmi2Boolean,
) -> Fmi2Component {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::instantiate(instanceName, fmuType, fmuGUID, fmuResourceLocation, functions, loggingOn) }
}

/// `fmi2FreeInstance` (NULL is fine).
///
/// # Safety
/// `c` NULL or from fmi2Instantiate, not used afterwards.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: Fmi2Component) {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::free_instance(c) }
}

/// `fmi2SetupExperiment`: the tolerance, if defined, is the integrator's (default 1e-8).
///
/// # Safety
/// `c` from fmi2Instantiate.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: Fmi2Component,
    toleranceDefined: Fmi2Boolean,
    tolerance: Fmi2Real,
    startTime: Fmi2Real,
    stopTimeDefined: Fmi2Boolean,
    stopTime: Fmi2Real,
) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe {
        boundary::call(c, "fmi2SetupExperiment", |i| {
            i.setup_experiment(
                (toleranceDefined != 0).then_some(tolerance),
                startTime,
                (stopTimeDefined != 0).then_some(stopTime),
            )
        })
    }
}

/// `fmi2EnterInitializationMode`.
///
/// # Safety
/// `c` from fmi2Instantiate.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::call(c, "fmi2EnterInitializationMode", |i| i.enter_initialization_mode()) }
}

/// `fmi2ExitInitializationMode`.
///
/// # Safety
/// `c` from fmi2Instantiate.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::call(c, "fmi2ExitInitializationMode", |i| i.exit_initialization_mode()) }
}

/// `fmi2Terminate`.
///
/// # Safety
/// `c` from fmi2Instantiate.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::call(c, "fmi2Terminate", |i| i.terminate()) }
}

/// `fmi2Reset`: back to the state after fmi2Instantiate (baked parameters, default state).
///
/// # Safety
/// `c` from fmi2Instantiate.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::call(c, "fmi2Reset", |i| i.reset()) }
}

/// `fmi2GetReal`.
///
/// # Safety
/// `c` from fmi2Instantiate; `vr` and `value` valid for `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut Fmi2Real,
) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::get(c, "fmi2GetReal", vr, nvr, value, |i, vr, v| i.get_real(vr, v)) }
}

/// `fmi2GetInteger`.
///
/// # Safety
/// `c` from fmi2Instantiate; `vr` and `value` valid for `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut Fmi2Integer,
) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::get(c, "fmi2GetInteger", vr, nvr, value, |i, vr, v| i.get_integer(vr, v)) }
}

/// `fmi2GetBoolean`: this FMU has no Boolean variables.
///
/// # Safety
/// `c` from fmi2Instantiate; `vr` valid for `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    _value: *mut Fmi2Boolean,
) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::none(c, "fmi2GetBoolean", VarType::Boolean, false, vr, nvr) }
}

/// `fmi2GetString`: this FMU has no String variables.
///
/// # Safety
/// `c` from fmi2Instantiate; `vr` valid for `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    _value: *mut Fmi2String,
) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::none(c, "fmi2GetString", VarType::String, false, vr, nvr) }
}

/// `fmi2SetReal`: all values or none; NaN, infinity, out-of-range parameters and
/// variables not settable in the current mode are refused with fmi2Error.
///
/// # Safety
/// `c` from fmi2Instantiate; `vr` and `value` valid for `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const Fmi2Real,
) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::set(c, "fmi2SetReal", vr, nvr, value, |i, vr, v| i.set_real(vr, v)) }
}

/// `fmi2SetInteger`: all values or none.
///
/// # Safety
/// `c` from fmi2Instantiate; `vr` and `value` valid for `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const Fmi2Integer,
) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::set(c, "fmi2SetInteger", vr, nvr, value, |i, vr, v| i.set_integer(vr, v)) }
}

/// `fmi2SetBoolean`: this FMU has no Boolean variables.
///
/// # Safety
/// `c` from fmi2Instantiate; `vr` valid for `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    _value: *const Fmi2Boolean,
) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::none(c, "fmi2SetBoolean", VarType::Boolean, true, vr, nvr) }
}

/// `fmi2SetString`: this FMU has no String variables.
///
/// # Safety
/// `c` from fmi2Instantiate; `vr` valid for `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    _value: *const Fmi2String,
) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::none(c, "fmi2SetString", VarType::String, true, vr, nvr) }
}

/// `fmi2GetFMUstate`: allocates a state, or overwrites `*FMUstate` if it is one.
///
/// # Safety
/// `c` from fmi2Instantiate; `FMUstate` valid, `*FMUstate` NULL or a live state.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Fmi2Component, FMUstate: *mut Fmi2FMUstate) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { fmu_state::get_fmu_state("fmi2GetFMUstate", c, FMUstate) }
}

/// `fmi2SetFMUstate`.
///
/// # Safety
/// `c` from fmi2Instantiate; `FMUstate` a live state of this FMU.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Fmi2Component, FMUstate: Fmi2FMUstate) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { fmu_state::set_fmu_state("fmi2SetFMUstate", c, FMUstate) }
}

/// `fmi2FreeFMUstate`: frees `*FMUstate` and sets it to NULL (NULL is fine).
///
/// # Safety
/// `c` from fmi2Instantiate; `FMUstate` NULL or valid, `*FMUstate` NULL or a live state.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: Fmi2Component, FMUstate: *mut Fmi2FMUstate) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { fmu_state::free_fmu_state("fmi2FreeFMUstate", c, FMUstate) }
}

/// `fmi2SerializedFMUstateSize`.
///
/// # Safety
/// `c` from fmi2Instantiate; `FMUstate` a live state; `size` valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: Fmi2Component,
    FMUstate: Fmi2FMUstate,
    size: *mut usize,
) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { fmu_state::serialized_size("fmi2SerializedFMUstateSize", c, FMUstate, size) }
}

/// `fmi2SerializeFMUstate`.
///
/// # Safety
/// `c` from fmi2Instantiate; `FMUstate` a live state; `serializedState` valid for `size` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: Fmi2Component,
    FMUstate: Fmi2FMUstate,
    serializedState: *mut Fmi2Byte,
    size: usize,
) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { fmu_state::serialize("fmi2SerializeFMUstate", c, FMUstate, serializedState, size) }
}

/// `fmi2DeSerializeFMUstate`: bytes this FMU did not write give fmi2Error.
///
/// # Safety
/// `c` from fmi2Instantiate; `serializedState` valid for `size` bytes; `FMUstate` valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: Fmi2Component,
    serializedState: *const Fmi2Byte,
    size: usize,
    FMUstate: *mut Fmi2FMUstate,
) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { fmu_state::deserialize("fmi2DeSerializeFMUstate", c, serializedState, size, FMUstate) }
}

/// `fmi2GetDirectionalDerivative`: exact, by the model's dual numbers, for the
/// knowns τ and the states and the unknowns der(...) and the Real outputs.
///
/// # Safety
/// `c` from fmi2Instantiate; `vUnknown_ref` and `dvUnknown` valid for `nUnknown`
/// elements, `vKnown_ref` and `dvKnown` for `nKnown`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: Fmi2Component,
    vUnknown_ref: *const Fmi2ValueReference,
    nUnknown: usize,
    vKnown_ref: *const Fmi2ValueReference,
    nKnown: usize,
    dvKnown: *const Fmi2Real,
    dvUnknown: *mut Fmi2Real,
) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::directional_derivative(c, vUnknown_ref, nUnknown, vKnown_ref, nKnown, dvKnown, dvUnknown) }
}

/// `fmi2SetRealInputDerivatives`: not provided (canInterpolateInputs = false).
///
/// # Safety
/// `c` from fmi2Instantiate.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    _nvr: usize,
    _order: *const Fmi2Integer,
    _value: *const Fmi2Real,
) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::unsupported(c, "fmi2SetRealInputDerivatives", "canInterpolateInputs is false") }
}

/// `fmi2GetRealOutputDerivatives`: not provided (maxOutputDerivativeOrder = 0).
///
/// # Safety
/// `c` from fmi2Instantiate.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    _nvr: usize,
    _order: *const Fmi2Integer,
    _value: *mut Fmi2Real,
) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::unsupported(c, "fmi2GetRealOutputDerivatives", "maxOutputDerivativeOrder is 0") }
}

/// `fmi2DoStep`: one communication step with τ held constant. Allocates nothing on success.
///
/// # Safety
/// `c` from fmi2Instantiate.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(
    c: Fmi2Component,
    currentCommunicationPoint: Fmi2Real,
    communicationStepSize: Fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: Fmi2Boolean,
) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::call(c, "fmi2DoStep", |i| i.do_step(currentCommunicationPoint, communicationStepSize)) }
}

/// `fmi2CancelStep`: steps are synchronous, so there is never one to cancel (fmi2Error).
///
/// # Safety
/// `c` from fmi2Instantiate.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::call(c, "fmi2CancelStep", |i| i.cancel_step()) }
}

/// `fmi2GetStatus`: fmi2Discard, as fmi2DoStep never returns fmi2Pending.
///
/// # Safety
/// `c` from fmi2Instantiate; `value` NULL or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(c: Fmi2Component, s: Fmi2StatusKind, value: *mut Fmi2Status) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::status_of(c, "fmi2GetStatus", value, |i| i.status(s).map(|v: Status| v as Fmi2Status)) }
}

/// `fmi2GetRealStatus`: fmi2LastSuccessfulTime \[s\]; other kinds fmi2Discard.
///
/// # Safety
/// `c` from fmi2Instantiate; `value` valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(c: Fmi2Component, s: Fmi2StatusKind, value: *mut Fmi2Real) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::status_of(c, "fmi2GetRealStatus", value, |i| i.real_status(s)) }
}

/// `fmi2GetIntegerStatus`: FMI 2.0 defines no integer status (fmi2Discard).
///
/// # Safety
/// `c` from fmi2Instantiate; `value` valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: Fmi2Component,
    s: Fmi2StatusKind,
    value: *mut Fmi2Integer,
) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::status_of(c, "fmi2GetIntegerStatus", value, |i| i.integer_status(s)) }
}

/// `fmi2GetBooleanStatus`: fmi2Terminated (true after a failed step); other kinds fmi2Discard.
///
/// # Safety
/// `c` from fmi2Instantiate; `value` valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: Fmi2Component,
    s: Fmi2StatusKind,
    value: *mut Fmi2Boolean,
) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::status_of(c, "fmi2GetBooleanStatus", value, |i| i.boolean_status(s).map(Fmi2Boolean::from)) }
}

/// `fmi2GetStringStatus`: fmi2Discard, as fmi2DoStep never returns fmi2Pending.
///
/// # Safety
/// `c` from fmi2Instantiate; `value` valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: Fmi2Component,
    s: Fmi2StatusKind,
    value: *mut Fmi2String,
) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::status_of(c, "fmi2GetStringStatus", value, |i| i.string_status(s).map(|()| std::ptr::null())) }
}

/// `fmi2EnterEventMode` (Model Exchange): from continuous-time mode.
///
/// # Safety
/// `c` from fmi2Instantiate.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterEventMode(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::call(c, "fmi2EnterEventMode", |i| i.enter_event_mode()) }
}

/// `fmi2NewDiscreteStates` (Model Exchange): samples the encoders at or after their sample
/// time; newDiscreteStatesNeeded and the other flags false but nextEventTimeDefined, with the
/// next sample k·`encoder_period` \[s\] as nextEventTime.
///
/// # Safety
/// `c` from fmi2Instantiate; `fmi2eventInfo` valid for one write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2NewDiscreteStates(c: Fmi2Component, fmi2eventInfo: *mut Fmi2EventInfo) -> Fmi2Status {
    const F: &str = "fmi2NewDiscreteStates";
    // SAFETY: the caller's contract is the helper's.
    unsafe {
        boundary::call(c, F, |i| {
            let slot = boundary::out(fmi2eventInfo, F, "fmi2eventInfo")?;
            let e = i.new_discrete_states()?;
            *slot = Fmi2EventInfo {
                new_discrete_states_needed: e.new_discrete_states_needed.into(),
                terminate_simulation: e.terminate_simulation.into(),
                nominals_of_continuous_states_changed: e.nominals_of_continuous_states_changed.into(),
                values_of_continuous_states_changed: e.values_of_continuous_states_changed.into(),
                next_event_time_defined: e.next_event_time_defined.into(),
                next_event_time: e.next_event_time,
            };
            Ok(())
        })
    }
}

/// `fmi2EnterContinuousTimeMode` (Model Exchange): from event mode.
///
/// # Safety
/// `c` from fmi2Instantiate.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::call(c, "fmi2EnterContinuousTimeMode", |i| i.enter_continuous_time_mode()) }
}

/// `fmi2CompletedIntegratorStep` (Model Exchange): never asks for event mode or termination.
///
/// # Safety
/// `c` from fmi2Instantiate; `enterEventMode` and `terminateSimulation` valid for one write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: Fmi2Component,
    _noSetFMUStatePriorToCurrentPoint: Fmi2Boolean,
    enterEventMode: *mut Fmi2Boolean,
    terminateSimulation: *mut Fmi2Boolean,
) -> Fmi2Status {
    const F: &str = "fmi2CompletedIntegratorStep";
    // SAFETY: the caller's contract is the helper's.
    unsafe {
        boundary::call(c, F, |i| {
            let event = boundary::out(enterEventMode, F, "enterEventMode")?;
            let terminate = boundary::out(terminateSimulation, F, "terminateSimulation")?;
            let (e, t) = i.completed_integrator_step()?;
            (*event, *terminate) = (e.into(), t.into());
            Ok(())
        })
    }
}

/// `fmi2SetTime` (Model Exchange): the time \[s\] of the next evaluation.
///
/// # Safety
/// `c` from fmi2Instantiate.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetTime(c: Fmi2Component, time: Fmi2Real) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::call(c, "fmi2SetTime", |i| i.set_time(time)) }
}

/// `fmi2SetContinuousStates` (Model Exchange): x = (θ0, θ̇0, θ1, θ̇1), nx = 4.
///
/// # Safety
/// `c` from fmi2Instantiate; `x` valid for `nx` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetContinuousStates(c: Fmi2Component, x: *const Fmi2Real, nx: usize) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::reals_in(c, "fmi2SetContinuousStates", "x", x, nx, |i, x| i.set_continuous_states(x)) }
}

/// `fmi2GetDerivatives` (Model Exchange): ẋ = f(x, τ) of the model, nx = 4.
///
/// # Safety
/// `c` from fmi2Instantiate; `derivatives` valid for `nx` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDerivatives(c: Fmi2Component, derivatives: *mut Fmi2Real, nx: usize) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::reals_out(c, "fmi2GetDerivatives", "derivatives", derivatives, nx, |i, d| i.get_derivatives(d)) }
}

/// `fmi2GetEventIndicators` (Model Exchange): the model has none (ni = 0).
///
/// # Safety
/// `c` from fmi2Instantiate; `eventIndicators` valid for `ni` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetEventIndicators(
    c: Fmi2Component,
    eventIndicators: *mut Fmi2Real,
    ni: usize,
) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe {
        boundary::reals_out(c, "fmi2GetEventIndicators", "eventIndicators", eventIndicators, ni, |i, z| {
            i.get_event_indicators(z)
        })
    }
}

/// `fmi2GetContinuousStates` (Model Exchange), nx = 4.
///
/// # Safety
/// `c` from fmi2Instantiate; `x` valid for `nx` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetContinuousStates(c: Fmi2Component, x: *mut Fmi2Real, nx: usize) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::reals_out(c, "fmi2GetContinuousStates", "x", x, nx, |i, x| i.get_continuous_states(x)) }
}

/// `fmi2GetNominalsOfContinuousStates` (Model Exchange): 1 for every state, nx = 4.
///
/// # Safety
/// `c` from fmi2Instantiate; `x_nominal` valid for `nx` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
    c: Fmi2Component,
    x_nominal: *mut Fmi2Real,
    nx: usize,
) -> Fmi2Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe {
        boundary::reals_out(c, "fmi2GetNominalsOfContinuousStates", "x_nominal", x_nominal, nx, |i, x| {
            i.get_nominals_of_continuous_states(x)
        })
    }
}
