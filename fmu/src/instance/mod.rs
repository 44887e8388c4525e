//! One FMU instance: the Co-Simulation and Model Exchange state machines over the model,
//! for both FMI versions.
//!
//! Safe code only. The FMI 2.0 and FMI 3.0 front ends ([`crate::fmi2`], [`crate::fmi3`])
//! turn pointers into slices and call the methods here; every method returns
//! `Result<_, FmiError>` and the boundary maps that to an `fmi2Status` / `fmi3Status`
//! (the same codes). FMI 3.0's step mode is [`Mode::StepComplete`](crate::mode::Mode::StepComplete); the calls FMI 3.0
//! shapes otherwise (initialization with the experiment, the step's out-arguments, the
//! adjoint derivative) are in `fmi3_calls`.
//!
//! Error policy: a call rejected for its arguments or the mode (fmi2Error)
//! changes nothing, so the instance stays usable; a step whose integration
//! fails returns fmi2Discard, restores the state of the step's start and puts
//! the instance into `StepFailed` (fmi2SetFMUstate, fmi2Reset or
//! fmi2Terminate go on from there); a caught panic makes it `Fatal`.
//!
//! The parts, each file using only those before it (and the crate's leaves `mode`,
//! `status`, `error`, `variables`): [`logger`] (the log categories and the logger trait),
//! [`core_state`] (the dynamic state and its invariants), [`saved_state`] (FMU state
//! snapshots and their serialized bytes), [`lifecycle`] (the instance itself: instantiation,
//! setup, initialization, termination, reset, get and set state), then the calls on it:
//! [`logging`] (what it logs, fmi2SetDebugLogging), [`values`] (fmi2Get*/fmi2Set*),
//! [`stepping`] (fmi2DoStep and the step statuses), [`model_exchange`] (the Model Exchange
//! functions), [`derivatives`] (fmi2GetDirectionalDerivative by dual numbers) and
//! [`fmi3_calls`]. This file only declares them.

mod core_state;
mod derivatives;
mod fmi3_calls;
mod lifecycle;
mod logger;
mod logging;
mod model_exchange;
mod saved_state;
mod stepping;
mod values;

pub use fmi3_calls::StepOutcome;
pub use lifecycle::{DEFAULT_TOLERANCE, Instance, InstantiateArgs};
pub use logger::{Category, Logger};
pub use model_exchange::EventInfo;
pub use saved_state::{SERIALIZED_SIZE, Snapshot, deserialize, serialize, serialized_size};
