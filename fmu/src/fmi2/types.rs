//! The C types of FMI 2.0 (fmi2TypesPlatform.h, fmi2FunctionTypes.h), and the status codes
//! ([`Status`], re-exported from the crate's leaf `status`).

pub use crate::status::Status;
use std::ffi::{c_char, c_int, c_uint, c_void};

/// `fmi2Component`: an instance handle.
pub type Fmi2Component = *mut c_void;
/// `fmi2ComponentEnvironment`: the importer's pointer, passed back to its callbacks.
pub type Fmi2ComponentEnvironment = *mut c_void;
/// `fmi2FMUstate`: an FMU state handle.
pub type Fmi2FMUstate = *mut c_void;
/// `fmi2ValueReference`.
pub type Fmi2ValueReference = c_uint;
/// `fmi2Real`.
pub type Fmi2Real = f64;
/// `fmi2Integer`.
pub type Fmi2Integer = c_int;
/// `fmi2Boolean` (0 false, otherwise true).
pub type Fmi2Boolean = c_int;
/// `fmi2String`: a NUL-terminated string.
pub type Fmi2String = *const c_char;
/// `fmi2Byte`.
pub type Fmi2Byte = c_char;
/// `fmi2Status` as passed through the C ABI (the values of [`Status`]).
pub type Fmi2Status = c_int;
/// `fmi2Type` (0 Model Exchange, 1 Co-Simulation).
pub type Fmi2Type = c_int;
/// `fmi2StatusKind` (0 DoStepStatus, 1 PendingStatus, 2 LastSuccessfulTime, 3 Terminated).
pub type Fmi2StatusKind = c_int;

/// `fmi2CallbackLogger`: printf-style; this FMU always passes the format `"%s"`.
pub type Fmi2CallbackLogger =
    Option<unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2String, Fmi2Status, Fmi2String, Fmi2String, ...)>;

/// `fmi2CallbackFunctions`. Only `logger` and `componentEnvironment` are used
/// (canNotUseMemoryManagementFunctions is true).
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct Fmi2CallbackFunctions {
    /// The logger; may be NULL.
    pub logger: Fmi2CallbackLogger,
    /// Memory allocator (unused).
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    /// Memory release (unused).
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    /// Asynchronous step notification (unused: steps are synchronous).
    pub step_finished: Option<unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2Status)>,
    /// Passed back as the logger's first argument.
    pub component_environment: Fmi2ComponentEnvironment,
}

/// `fmi2EventInfo` (fmi2FunctionTypes.h), filled by fmi2NewDiscreteStates.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct Fmi2EventInfo {
    /// Another event iteration is needed.
    pub new_discrete_states_needed: Fmi2Boolean,
    /// The simulation should stop.
    pub terminate_simulation: Fmi2Boolean,
    /// The nominal values of the states changed.
    pub nominals_of_continuous_states_changed: Fmi2Boolean,
    /// The values of the states changed.
    pub values_of_continuous_states_changed: Fmi2Boolean,
    /// `next_event_time` is defined.
    pub next_event_time_defined: Fmi2Boolean,
    /// Time of the next time event \[s\].
    pub next_event_time: Fmi2Real,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statuses_have_the_c_values() {
        assert_eq!(Status::Ok as Fmi2Status, 0);
        assert_eq!(Status::Discard as Fmi2Status, 2);
        assert_eq!(Status::Fatal as Fmi2Status, 4);
        assert_eq!(Status::Pending as Fmi2Status, 5);
    }
}
