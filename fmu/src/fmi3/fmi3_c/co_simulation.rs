//! The FMI 3.0 Co-Simulation step: fmi3DoStep with its out-arguments.

use crate::fmi2::boundary as b2;
use crate::fmi3::types::*;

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
