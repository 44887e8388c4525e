//! The FMI 3.0 Model Exchange functions: discrete-state updates, continuous-time mode, the
//! time, the continuous states, their derivatives and nominals, the event indicators.

use crate::fmi2::boundary as b2;
use crate::fmi3::types::*;

/// `fmi3UpdateDiscreteStates`: samples the encoders at or after their sample time; never asks
/// for another iteration, and announces the next sample k·`encoder_period` \[s\] as
/// nextEventTime (nextEventTimeDefined true).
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
