//! The FMI 3.0 functions of capabilities this FMU does not declare (clocks, configuration mode,
//! variable dependencies, output derivatives, Scheduled Execution): fmi3Error with the reason
//! logged.

use crate::fmi2::boundary as b2;
use crate::fmi3::types::*;

/// Functions of capabilities this FMU does not declare: fmi3Error with the reason logged.
macro_rules! unsupported {
    ($($name:ident ( $($arg:ident : $ty:ty),* ) => $reason:literal;)*) => {$(
        #[doc = concat!("`", stringify!($name), "`: not supported (", $reason, "); fmi3Error.")]
        ///
        /// # Safety
        /// `instance` from an fmi3Instantiate function.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(instance: Fmi3Instance, $($arg: $ty),*) -> Fmi3Status {
            // SAFETY: the caller's contract is the helper's.
            unsafe { b2::unsupported(instance, stringify!($name), $reason) }
        }
    )*};
}

unsupported! {
    fmi3GetNumberOfVariableDependencies(_vr: Fmi3ValueReference, _n: *mut usize)
        => "the dependencies are in modelDescription.xml";
    fmi3GetVariableDependencies(
        _dependent: Fmi3ValueReference,
        _element_of_dependent: *mut usize,
        _independents: *mut Fmi3ValueReference,
        _element_of_independents: *mut usize,
        _kinds: *mut i32,
        _n: usize
    ) => "the dependencies are in modelDescription.xml";
    fmi3EnterConfigurationMode() => "the FMU has no structural parameters";
    fmi3ExitConfigurationMode() => "the FMU has no structural parameters";
    fmi3GetIntervalDecimal(_vr: *const Fmi3ValueReference, _n: usize, _intervals: *mut f64, _q: *mut i32)
        => "the FMU has no clocks";
    fmi3GetIntervalFraction(
        _vr: *const Fmi3ValueReference,
        _n: usize,
        _counters: *mut u64,
        _resolutions: *mut u64,
        _q: *mut i32
    ) => "the FMU has no clocks";
    fmi3GetShiftDecimal(_vr: *const Fmi3ValueReference, _n: usize, _shifts: *mut f64) => "the FMU has no clocks";
    fmi3GetShiftFraction(_vr: *const Fmi3ValueReference, _n: usize, _counters: *mut u64, _resolutions: *mut u64)
        => "the FMU has no clocks";
    fmi3SetIntervalDecimal(_vr: *const Fmi3ValueReference, _n: usize, _intervals: *const f64)
        => "the FMU has no clocks";
    fmi3SetIntervalFraction(_vr: *const Fmi3ValueReference, _n: usize, _counters: *const u64, _resolutions: *const u64)
        => "the FMU has no clocks";
    fmi3SetShiftDecimal(_vr: *const Fmi3ValueReference, _n: usize, _shifts: *const f64) => "the FMU has no clocks";
    fmi3SetShiftFraction(_vr: *const Fmi3ValueReference, _n: usize, _counters: *const u64, _resolutions: *const u64)
        => "the FMU has no clocks";
    fmi3EvaluateDiscreteStates() => "providesEvaluateDiscreteStates is false";
    fmi3EnterStepMode() => "hasEventMode is false: Co-Simulation instances are in step mode after initialization";
    fmi3GetOutputDerivatives(
        _vr: *const Fmi3ValueReference,
        _n: usize,
        _orders: *const Fmi3Int32,
        _values: *mut Fmi3Float64,
        _n_values: usize
    ) => "maxOutputDerivativeOrder is 0";
    fmi3ActivateModelPartition(_clock: Fmi3ValueReference, _time: Fmi3Float64)
        => "the FMU provides no Scheduled Execution";
}
