//! Why an FMI call fails, and the status it returns then; why serialized FMU state bytes are refused.

use crate::mode::{Interface, Mode};
use crate::status::Status;
use crate::variables::{CURRENT_STATE_FORMAT_VERSION, DRIVE_FORMAT_VERSION, FORMAT_VERSION, Structure, VarType};
use furuta_model::ModelError;
use thiserror::Error;

/// Everything that makes an FMI call fail. Converted to [`Status`] in one place, the C boundary.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FmiError {
    /// The call is not allowed in the instance's current mode.
    #[error("not allowed in mode {mode:?}")]
    WrongState {
        /// The FMI function called.
        function: &'static str,
        /// The instance's mode.
        mode: Mode,
    },
    /// A function of the other interface (fmi2DoStep on a Model Exchange instance,
    /// fmi2GetDerivatives on a Co-Simulation one).
    #[error("not a function of {interface:?}, the interface this instance was instantiated for")]
    WrongInterface {
        /// The FMI function called.
        function: &'static str,
        /// The instance's interface.
        interface: Interface,
    },
    /// An array whose length is not the one the standard fixes (nx, nz).
    #[error("argument `{argument}` has {got} elements, this FMU has {expected}")]
    WrongLength {
        /// The FMI function called.
        function: &'static str,
        /// The argument's name.
        argument: &'static str,
        /// The length this FMU needs.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// A variable that is not a known (fmi2GetDirectionalDerivative's vKnown_ref:
    /// the input and the states) or not an unknown (vUnknown_ref: the Real outputs
    /// and the state derivatives).
    #[error(
        "variable `{name}` is not {role} of the directional derivative (the input and the states are the knowns; the state derivatives and the Real outputs the unknowns)"
    )]
    NotDifferentiable {
        /// The variable's name.
        name: &'static str,
        /// "a known" or "an unknown".
        role: &'static str,
    },
    /// A value reference that names no variable of the requested type.
    #[error("unknown value reference {vr} for type {ty:?}")]
    UnknownValueReference {
        /// The value reference given.
        vr: u32,
        /// The type of the getter or setter called.
        ty: VarType,
    },
    /// A value reference given to a getter or setter of a type this FMU has no variables of.
    #[error("value reference {vr}: this FMU has no variables of type {type_name}")]
    NoVariableOfType {
        /// The value reference given.
        vr: u32,
        /// The FMI type of the getter or setter called.
        type_name: &'static str,
    },
    /// A variable that may not be set in the current mode.
    #[error("variable `{name}` cannot be set in mode {mode:?}")]
    NotSettable {
        /// The variable's name.
        name: &'static str,
        /// The instance's mode.
        mode: Mode,
    },
    /// A NaN or infinite value for a variable.
    #[error("variable `{name}` = {value} is not finite")]
    NonFinite {
        /// The variable's name.
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// A model parameter outside its range.
    #[error(transparent)]
    Parameter(#[from] ModelError),
    /// An encoder resolution that is not positive.
    #[error("variable `{name}` = {value} is invalid: must be > 0")]
    InvalidCpr {
        /// The variable's name.
        name: &'static str,
        /// The value given.
        value: i32,
    },
    /// A setting (tolerance, start or stop time, step size) that cannot be used.
    #[error("invalid {name} = {value}: {reason}")]
    InvalidSetting {
        /// The setting's name.
        name: &'static str,
        /// The value given.
        value: f64,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// fmi2DoStep's currentCommunicationPoint is not the instance's time.
    #[error("currentCommunicationPoint = {got} s is not the instance's time {expected} s")]
    CommunicationPoint {
        /// The instance's time \[s\].
        expected: f64,
        /// The communication point given \[s\].
        got: f64,
    },
    /// fmi2SetTime / fmi3SetTime to a time before the start time, the second-last completed
    /// integrator step or the last event mode (FMI 3.0 §3.2.1: time only moves forward).
    #[error("time = {time} s lies before {bound}, {earliest} s: the time of Model Exchange only moves forward")]
    TimeBackwards {
        /// The time given \[s\].
        time: f64,
        /// The earliest time allowed \[s\].
        earliest: f64,
        /// What bounds it.
        bound: &'static str,
    },
    /// A step that would end after the stop time given to fmi2SetupExperiment.
    #[error("the step would end at {end} s, past the stop time {stop} s")]
    PastStopTime {
        /// Where the step would end \[s\].
        end: f64,
        /// The stop time \[s\].
        stop: f64,
    },
    /// The integrator failed inside a step; the state is that of the step's start.
    #[error("the step from t = {time} s failed: {source}")]
    Integration {
        /// Start of the failed step \[s\].
        time: f64,
        /// What the integrator reported.
        source: ModelError,
    },
    /// An encoder count that does not fit a 32-bit integer (fmi2Integer, fmi3Int32).
    #[error("`{name}` does not fit a 32-bit integer (fmi2Integer, fmi3Int32) at the current angle")]
    CountOverflow {
        /// The variable's name.
        name: &'static str,
    },
    /// A function whose capability flag is false in modelDescription.xml.
    #[error("not supported: {reason}")]
    Unsupported {
        /// The FMI function called.
        function: &'static str,
        /// Which capability says so.
        reason: &'static str,
    },
    /// A status kind this FMU cannot report.
    #[error("status kind {kind} is not available ({reason})")]
    StatusUnavailable {
        /// The FMI function called.
        function: &'static str,
        /// The fmi2StatusKind given.
        kind: i32,
        /// Why.
        reason: &'static str,
    },
    /// A NULL pointer where the standard requires a valid one.
    #[error("argument `{argument}` is NULL")]
    NullArgument {
        /// The FMI function called.
        function: &'static str,
        /// The argument's name.
        argument: &'static str,
    },
    /// An fmi2Component or fmi2FMUstate that this library did not create (or already freed).
    #[error("`{argument}` is not a live object of this FMU")]
    InvalidHandle {
        /// The FMI function called.
        function: &'static str,
        /// The argument's name.
        argument: &'static str,
    },
    /// Serialized FMU state bytes that this FMU did not write.
    #[error(transparent)]
    State(#[from] StateError),
    /// fmi2Instantiate refused to create an instance.
    #[error("{reason}")]
    Instantiate {
        /// Why.
        reason: String,
    },
    /// A log category name that is not declared in modelDescription.xml.
    #[error("unknown log category `{name}`")]
    UnknownCategory {
        /// The name given.
        name: String,
    },
    /// A panic inside the FMU, caught at the boundary.
    #[error("internal error (panic): {message}; the instance is unusable")]
    Panic {
        /// The FMI function called.
        function: &'static str,
        /// The panic's message.
        message: String,
    },
    /// A call on an instance that an earlier panic made unusable.
    #[error("the instance is unusable after an earlier internal error")]
    InstanceFatal {
        /// The FMI function called.
        function: &'static str,
    },
}

impl FmiError {
    /// The status an FMI function returns for this error.
    pub fn status(&self) -> Status {
        match self {
            FmiError::Integration { .. } | FmiError::StatusUnavailable { .. } => Status::Discard,
            FmiError::Panic { .. } | FmiError::InstanceFatal { .. } => Status::Fatal,
            _ => Status::Error,
        }
    }
}

/// Why serialized bytes were refused.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum StateError {
    /// Fewer bytes than the format needs.
    #[error("serialized FMU state is truncated: {len} bytes, {needed} needed")]
    Truncated {
        /// Bytes given.
        len: usize,
        /// Bytes needed.
        needed: usize,
    },
    /// Not written by this FMU.
    #[error("serialized FMU state has no Furuta magic number")]
    BadMagic,
    /// Written by another version of the format.
    #[error(
        "serialized FMU state has format version {found}, this FMU reads version {FORMAT_VERSION} (torque FMU), \
         {DRIVE_FORMAT_VERSION} (drive FMU) or {CURRENT_STATE_FORMAT_VERSION} (drive FMU with the motor current as a \
         state)"
    )]
    Version {
        /// Version found.
        found: u16,
    },
    /// A state of an FMU of another drive.
    #[error("serialized FMU state is one of a {found} FMU, this is a {own} FMU: states of another drive are refused")]
    Drive {
        /// The drive of the state (its input: torque, current or voltage).
        found: &'static str,
        /// The drive of this instance.
        own: &'static str,
    },
    /// A state of an FMU of the same drive but another structure (with or without the motor
    /// current as a state).
    #[error(
        "serialized FMU state is one of an FMU of the {found}, this is an FMU of the {own}: states of another \
         structure (motor current a state or not) are refused"
    )]
    Structure {
        /// The structure of the state's FMU.
        found: Structure,
        /// The structure of this instance's FMU.
        own: Structure,
    },
    /// A payload length other than this version's.
    #[error(
        "serialized FMU state of format version {version} has a payload of {found} bytes, that version has {expected}"
    )]
    Length {
        /// Format version found.
        version: u16,
        /// Length found.
        found: u32,
        /// Length of that version's payload.
        expected: usize,
    },
    /// The bytes were altered.
    #[error("serialized FMU state checksum mismatch: the bytes are corrupted")]
    Checksum,
    /// The content is not a state this FMU can be in.
    #[error("serialized FMU state is inconsistent: {0}")]
    Invalid(&'static str),
    /// A buffer too small to serialize into.
    #[error("buffer of {len} bytes is too small for the serialized FMU state ({size} bytes)")]
    BufferTooSmall {
        /// Bytes given.
        len: usize,
        /// Bytes needed.
        size: usize,
    },
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_map_to_the_standards_statuses() {
        let e = FmiError::Integration { time: 1.0, source: ModelError::NonFiniteState { time: 1.0 } };
        assert_eq!(e.status(), Status::Discard);
        assert_eq!(FmiError::InstanceFatal { function: "fmi2DoStep" }.status(), Status::Fatal);
        let e = FmiError::UnknownValueReference { vr: 99, ty: VarType::Real };
        assert_eq!(e.status(), Status::Error);
        assert!(e.to_string().contains("99"));
    }
}
