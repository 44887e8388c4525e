//! The C types of FMI 3.0 (fmi3PlatformTypes.h, fmi3FunctionTypes.h).
//!
//! The status codes fmi3OK … fmi3Fatal have the values of FMI 2.0's ([`crate::Status`], without
//! fmi2Pending), so both front ends share the conversion of errors into statuses.

use std::ffi::{c_char, c_int, c_void};

/// `fmi3Instance`: an instance handle.
pub type Fmi3Instance = *mut c_void;
/// `fmi3InstanceEnvironment`: the importer's pointer, passed back to its callbacks.
pub type Fmi3InstanceEnvironment = *mut c_void;
/// `fmi3FMUState`: an FMU state handle.
pub type Fmi3FMUState = *mut c_void;
/// `fmi3ValueReference`.
pub type Fmi3ValueReference = u32;
/// `fmi3Float64`.
pub type Fmi3Float64 = f64;
/// `fmi3Int32`.
pub type Fmi3Int32 = i32;
/// `fmi3Boolean`: C's `bool`.
pub type Fmi3Boolean = bool;
/// `fmi3String`: a NUL-terminated string.
pub type Fmi3String = *const c_char;
/// `fmi3Byte`.
pub type Fmi3Byte = u8;
/// `fmi3Status` as passed through the C ABI (0 fmi3OK, 1 fmi3Warning, 2 fmi3Discard, 3 fmi3Error, 4 fmi3Fatal).
pub type Fmi3Status = c_int;

/// `fmi3LogMessageCallback`: status, category and the whole message (no format string in FMI 3.0).
pub type Fmi3LogMessageCallback =
    Option<unsafe extern "C" fn(Fmi3InstanceEnvironment, Fmi3Status, Fmi3String, Fmi3String)>;

/// `fmi3IntermediateUpdateCallback` (never called: providesIntermediateUpdate is false).
pub type Fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        Fmi3InstanceEnvironment,
        Fmi3Float64,
        Fmi3Boolean,
        Fmi3Boolean,
        Fmi3Boolean,
        Fmi3Boolean,
        *mut Fmi3Boolean,
        *mut Fmi3Float64,
    ),
>;

/// `fmi3ClockUpdateCallback` (Scheduled Execution, not provided).
pub type Fmi3ClockUpdateCallback = Option<unsafe extern "C" fn(Fmi3InstanceEnvironment)>;
/// `fmi3LockPreemptionCallback` / `fmi3UnlockPreemptionCallback` (Scheduled Execution, not provided).
pub type Fmi3PreemptionCallback = Option<unsafe extern "C" fn()>;

#[cfg(test)]
mod tests {
    use crate::status::Status;

    #[test]
    fn statuses_have_the_fmi3_values() {
        // fmi3OK, fmi3Warning, fmi3Discard, fmi3Error, fmi3Fatal in the order of fmi3FunctionTypes.h.
        let all = [Status::Ok, Status::Warning, Status::Discard, Status::Error, Status::Fatal];
        for (i, s) in all.iter().enumerate() {
            assert_eq!(*s as super::Fmi3Status, i as super::Fmi3Status);
        }
    }
}
