//! The status every FMI function returns (fmi2Status; fmi3Status has the same codes). A leaf:
//! the errors, the instance's logger and both front ends report it.

/// `fmi2Status`, the result of every FMI function.
#[repr(i32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    /// All well.
    Ok = 0,
    /// Something is questionable; the call did its job.
    Warning = 1,
    /// The call could not be completed as asked (a step that failed part-way, a status not available).
    Discard = 2,
    /// The call failed; the instance is left as it was before it.
    Error = 3,
    /// The instance is unusable (a panic was caught).
    Fatal = 4,
    /// An asynchronous step is running (never returned by this FMU).
    Pending = 5,
}
