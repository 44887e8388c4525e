//! The boundary of the FMU state functions (fmi2GetFMUstate … fmi2DeSerializeFMUstate, and
//! FMI 3.0's, called with their names): the fmi2FMUstate handle, a boxed [`Snapshot`], checked
//! before every use; the bytes through the instance layer's serialization.

use super::boundary::{call, out, slice, slice_mut};
use super::types::{Fmi2Component, Fmi2FMUstate, Fmi2Status};
use crate::error::{FmiError, StateError};
use crate::instance::{self, Snapshot};
use std::ffi::{c_char, c_void};

/// The snapshot behind an fmi2FMUstate, if it looks like one of ours.
///
/// # Safety
/// `s` must be NULL or a pointer from fmi2GetFMUstate / fmi2DeSerializeFMUstate not yet freed.
unsafe fn snapshot<'a>(s: Fmi2FMUstate, function: &'static str) -> Result<&'a mut Snapshot, FmiError> {
    if s.is_null() || !s.cast::<Snapshot>().is_aligned() {
        return Err(FmiError::NullArgument { function, argument: "FMUstate" });
    }
    // SAFETY: by the caller's contract `s` is a live Box<Snapshot>; the tag catches some misuse.
    let snap = unsafe { &mut *s.cast::<Snapshot>() };
    if snap.is_live() { Ok(snap) } else { Err(FmiError::InvalidHandle { function, argument: "FMUstate" }) }
}

/// fmi2GetFMUstate: a new snapshot, or the given one overwritten.
///
/// # Safety
/// As [`call`]; `state` must be valid for reads and writes of one pointer, and
/// `*state` NULL or a live FMU state of this library.
#[allow(non_snake_case)] // `F`, the FMI function's name, as the other helpers' constant
pub(crate) unsafe fn get_fmu_state(F: &'static str, c: Fmi2Component, state: *mut Fmi2FMUstate) -> Fmi2Status {
    // SAFETY: forwarded from the caller.
    unsafe {
        call(c, F, |inst| {
            let slot = out(state, F, "FMUstate")?;
            let core = inst.get_state()?;
            if slot.is_null() {
                *slot = Box::into_raw(Box::new(Snapshot::new(core))).cast::<c_void>();
            } else {
                snapshot(*slot, F)?.core = core;
            }
            Ok(())
        })
    }
}

/// fmi2SetFMUstate.
///
/// # Safety
/// As [`call`]; `state` as in [`snapshot`].
#[allow(non_snake_case)] // `F`, the FMI function's name, as the other helpers' constant
pub(crate) unsafe fn set_fmu_state(F: &'static str, c: Fmi2Component, state: Fmi2FMUstate) -> Fmi2Status {
    // SAFETY: forwarded from the caller.
    unsafe { call(c, F, |inst| inst.set_state(&snapshot(state, F)?.core)) }
}

/// fmi2FreeFMUstate: frees `*state` and sets it to NULL (NULL is fine).
///
/// # Safety
/// As [`call`]; `state` must be NULL or valid for reads and writes of one pointer.
#[allow(non_snake_case)] // `F`, the FMI function's name, as the other helpers' constant
pub(crate) unsafe fn free_fmu_state(F: &'static str, c: Fmi2Component, state: *mut Fmi2FMUstate) -> Fmi2Status {
    // SAFETY: forwarded from the caller.
    unsafe {
        call(c, F, |_| {
            let Some(slot) = state.as_mut() else { return Ok(()) };
            if slot.is_null() {
                return Ok(());
            }
            snapshot(*slot, F)?;
            // SAFETY: checked above to be a live Box<Snapshot> of this library.
            drop(Box::from_raw(slot.cast::<Snapshot>()));
            *slot = std::ptr::null_mut();
            Ok(())
        })
    }
}

/// fmi2SerializedFMUstateSize.
///
/// # Safety
/// As [`call`]; `state` as in [`snapshot`]; `size` valid for one write.
#[allow(non_snake_case)] // `F`, the FMI function's name, as the other helpers' constant
pub(crate) unsafe fn serialized_size(
    F: &'static str,
    c: Fmi2Component,
    state: Fmi2FMUstate,
    size: *mut usize,
) -> Fmi2Status {
    // SAFETY: forwarded from the caller.
    unsafe {
        call(c, F, |_| {
            let structure = snapshot(state, F)?.core.structure();
            *out(size, F, "size")? = instance::serialized_size(structure);
            Ok(())
        })
    }
}

/// fmi2SerializeFMUstate.
///
/// # Safety
/// As [`call`]; `state` as in [`snapshot`]; `bytes` valid for `size` writes.
#[allow(non_snake_case)] // `F`, the FMI function's name, as the other helpers' constant
pub(crate) unsafe fn serialize(
    F: &'static str,
    c: Fmi2Component,
    state: Fmi2FMUstate,
    bytes: *mut c_char,
    size: usize,
) -> Fmi2Status {
    // SAFETY: forwarded from the caller.
    unsafe {
        call(c, F, |_| {
            let core = snapshot(state, F)?.core;
            let buf = slice_mut(bytes.cast::<u8>(), size, F, "serializedState")?;
            Ok(instance::serialize(&core, buf)?)
        })
    }
}

/// fmi2DeSerializeFMUstate: always allocates a new FMU state.
///
/// # Safety
/// As [`call`]; `bytes` valid for `size` reads; `state` valid for one write.
#[allow(non_snake_case)] // `F`, the FMI function's name, as the other helpers' constant
pub(crate) unsafe fn deserialize(
    F: &'static str,
    c: Fmi2Component,
    bytes: *const c_char,
    size: usize,
    state: *mut Fmi2FMUstate,
) -> Fmi2Status {
    // SAFETY: forwarded from the caller.
    unsafe {
        call(c, F, |inst| {
            let slot = out(state, F, "FMUstate")?;
            let buf = slice(bytes.cast::<u8>(), size, F, "serializedState")?;
            let core = instance::deserialize(buf)?;
            let own = inst.drive_kind();
            if core.drive.kind != own {
                let input = |k: furuta_model::DriveKind| k.input_name();
                return Err(StateError::Drive { found: input(core.drive.kind), own: input(own) }.into());
            }
            if core.structure() != inst.structure() {
                return Err(StateError::Structure { found: core.structure(), own: inst.structure() }.into());
            }
            *slot = Box::into_raw(Box::new(Snapshot::new(core))).cast::<c_void>();
            Ok(())
        })
    }
}
