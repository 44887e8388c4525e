//! The FMI 3.0 FMU state functions: get, set, free, serialize and deserialize, over the FMI 2.0
//! front end's handles (one byte format for both versions).

use crate::fmi2::fmu_state;
use crate::fmi3::types::*;
use std::ffi::c_char;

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
    unsafe {
        fmu_state::deserialize("fmi3DeserializeFMUState", instance, serializedState.cast::<c_char>(), size, FMUState)
    }
}
