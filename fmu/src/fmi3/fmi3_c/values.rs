//! The FMI 3.0 getters and setters: Float64 and Int32 through the variable table, those of the
//! types this FMU has no variables of (the other numeric types, Boolean, String, Binary, Clock)
//! refused.

use crate::fmi3::boundary;
use crate::fmi3::types::*;

/// `fmi3GetFloat64`: the values of the Float64 variables `valueReferences`, each in the unit
/// modelDescription.xml gives it (θ \[rad\], ω \[rad/s\], τ \[N·m\], energy \[J\], …);
/// `nValues` must equal `nValueReferences` (every variable is a scalar).
///
/// # Safety
/// `instance` from an fmi3Instantiate function; `valueReferences` valid for
/// `nValueReferences` elements, `values` for `nValues`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetFloat64(
    instance: Fmi3Instance,
    valueReferences: *const Fmi3ValueReference,
    nValueReferences: usize,
    values: *mut Fmi3Float64,
    nValues: usize,
) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe {
        boundary::get(instance, "fmi3GetFloat64", valueReferences, nValueReferences, values, nValues, |i, vr, v| {
            i.get_real(vr, v)
        })
    }
}

/// `fmi3GetInt32`: the encoder resolutions and counts.
///
/// # Safety
/// As [`fmi3GetFloat64`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetInt32(
    instance: Fmi3Instance,
    valueReferences: *const Fmi3ValueReference,
    nValueReferences: usize,
    values: *mut Fmi3Int32,
    nValues: usize,
) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe {
        boundary::get(instance, "fmi3GetInt32", valueReferences, nValueReferences, values, nValues, |i, vr, v| {
            i.get_integer(vr, v)
        })
    }
}

/// `fmi3SetFloat64`: sets the Float64 variables `valueReferences` (the input τ \[N·m\] or
/// a drive's command, parameters in their modelDescription.xml units), all values or none;
/// NaN, infinity, out-of-range parameters and variables not settable in the current mode are
/// refused with fmi3Error.
///
/// # Safety
/// As [`fmi3GetFloat64`], with `values` read.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetFloat64(
    instance: Fmi3Instance,
    valueReferences: *const Fmi3ValueReference,
    nValueReferences: usize,
    values: *const Fmi3Float64,
    nValues: usize,
) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe {
        boundary::set(instance, "fmi3SetFloat64", valueReferences, nValueReferences, values, nValues, |i, vr, v| {
            i.set_real(vr, v)
        })
    }
}

/// `fmi3SetInt32`: the encoder resolutions (before initialization); all values or none.
///
/// # Safety
/// As [`fmi3SetFloat64`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetInt32(
    instance: Fmi3Instance,
    valueReferences: *const Fmi3ValueReference,
    nValueReferences: usize,
    values: *const Fmi3Int32,
    nValues: usize,
) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe {
        boundary::set(instance, "fmi3SetInt32", valueReferences, nValueReferences, values, nValues, |i, vr, v| {
            i.set_integer(vr, v)
        })
    }
}

/// The getters and setters of the types this FMU has no variables of: fmi3Error for any value
/// reference (none asked for: fmi3OK in a mode that allows the call).
macro_rules! absent_accessors {
    ($($get:ident / $set:ident : $ty:ty, $name:literal;)*) => {$(
        #[doc = concat!("`", stringify!($get), "`: this FMU has no ", $name, " variables.")]
        ///
        /// # Safety
        /// `instance` from an fmi3Instantiate function; `valueReferences` valid for `nValueReferences` elements.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $get(
            instance: Fmi3Instance,
            valueReferences: *const Fmi3ValueReference,
            nValueReferences: usize,
            _values: *mut $ty,
            _nValues: usize,
        ) -> Fmi3Status {
            // SAFETY: the caller's contract is the helper's.
            unsafe { boundary::absent(instance, stringify!($get), $name, false, valueReferences, nValueReferences) }
        }

        #[doc = concat!("`", stringify!($set), "`: this FMU has no ", $name, " variables.")]
        ///
        /// # Safety
        /// `instance` from an fmi3Instantiate function; `valueReferences` valid for `nValueReferences` elements.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $set(
            instance: Fmi3Instance,
            valueReferences: *const Fmi3ValueReference,
            nValueReferences: usize,
            _values: *const $ty,
            _nValues: usize,
        ) -> Fmi3Status {
            // SAFETY: the caller's contract is the helper's.
            unsafe { boundary::absent(instance, stringify!($set), $name, true, valueReferences, nValueReferences) }
        }
    )*};
}

absent_accessors! {
    fmi3GetFloat32 / fmi3SetFloat32: f32, "Float32";
    fmi3GetInt8 / fmi3SetInt8: i8, "Int8";
    fmi3GetUInt8 / fmi3SetUInt8: u8, "UInt8";
    fmi3GetInt16 / fmi3SetInt16: i16, "Int16";
    fmi3GetUInt16 / fmi3SetUInt16: u16, "UInt16";
    fmi3GetUInt32 / fmi3SetUInt32: u32, "UInt32";
    fmi3GetInt64 / fmi3SetInt64: i64, "Int64";
    fmi3GetUInt64 / fmi3SetUInt64: u64, "UInt64";
    fmi3GetBoolean / fmi3SetBoolean: Fmi3Boolean, "Boolean";
    fmi3GetString / fmi3SetString: Fmi3String, "String";
}

/// `fmi3GetBinary`: this FMU has no Binary variables.
///
/// # Safety
/// `instance` from an fmi3Instantiate function; `valueReferences` valid for `nValueReferences` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetBinary(
    instance: Fmi3Instance,
    valueReferences: *const Fmi3ValueReference,
    nValueReferences: usize,
    _valueSizes: *mut usize,
    _values: *mut *const Fmi3Byte,
    _nValues: usize,
) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::absent(instance, "fmi3GetBinary", "Binary", false, valueReferences, nValueReferences) }
}

/// `fmi3SetBinary`: this FMU has no Binary variables.
///
/// # Safety
/// `instance` from an fmi3Instantiate function; `valueReferences` valid for `nValueReferences` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetBinary(
    instance: Fmi3Instance,
    valueReferences: *const Fmi3ValueReference,
    nValueReferences: usize,
    _valueSizes: *const usize,
    _values: *const *const Fmi3Byte,
    _nValues: usize,
) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::absent(instance, "fmi3SetBinary", "Binary", true, valueReferences, nValueReferences) }
}

/// `fmi3GetClock`: this FMU has no clocks.
///
/// # Safety
/// `instance` from an fmi3Instantiate function; `valueReferences` valid for `nValueReferences` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetClock(
    instance: Fmi3Instance,
    valueReferences: *const Fmi3ValueReference,
    nValueReferences: usize,
    _values: *mut Fmi3Boolean,
) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::absent(instance, "fmi3GetClock", "Clock", false, valueReferences, nValueReferences) }
}

/// `fmi3SetClock`: this FMU has no clocks.
///
/// # Safety
/// `instance` from an fmi3Instantiate function; `valueReferences` valid for `nValueReferences` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetClock(
    instance: Fmi3Instance,
    valueReferences: *const Fmi3ValueReference,
    nValueReferences: usize,
    _values: *const Fmi3Boolean,
) -> Fmi3Status {
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::absent(instance, "fmi3SetClock", "Clock", true, valueReferences, nValueReferences) }
}
