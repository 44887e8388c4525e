//! The FMI 3.0 side of the boundary: instantiation with FMI 3.0's logger callback, and the
//! argument checks FMI 3.0 adds (each array with its own length). Everything else — null
//! checks, slices, `catch_unwind`, the one place an error becomes a status and is logged — is
//! the FMI 2.0 boundary's ([`crate::fmi2::boundary`]), called with the fmi3 function's name.

use super::types::{Fmi3Instance, Fmi3InstanceEnvironment, Fmi3LogMessageCallback, Fmi3Status, Fmi3String};
use crate::error::FmiError;
use crate::fmi2::boundary::{self as b2, c_str, c_string, call, slice, slice_mut};
use crate::instance::{Category, Instance, Logger};
use crate::mode::Interface;
use crate::status::Status;
use std::ffi::CString;
use std::panic::{AssertUnwindSafe, catch_unwind};

/// The importer's fmi3LogMessageCallback and its instanceEnvironment, kept from instantiation.
pub(crate) struct CLogger3 {
    callback: Fmi3LogMessageCallback,
    environment: Fmi3InstanceEnvironment,
}

impl Logger for CLogger3 {
    fn log(&self, _instance_name: &str, status: Status, category: Category, message: &str) {
        let Some(logger) = self.callback else { return };
        let message: CString = c_string(message);
        // SAFETY: `logger` is the importer's fmi3LogMessageCallback, called with valid
        // NUL-terminated strings that outlive the call (FMI 3.0 passes the message whole, no format).
        unsafe { logger(self.environment, status as Fmi3Status, category.as_cstr().as_ptr(), message.as_ptr()) }
    }
}

/// What fmi3InstantiateModelExchange and fmi3InstantiateCoSimulation pass, still as C values.
pub(crate) struct Instantiate3 {
    /// The FMI function called.
    pub function: &'static str,
    /// The interface it instantiates.
    pub interface: Interface,
    /// instanceName.
    pub name: Fmi3String,
    /// instantiationToken.
    pub token: Fmi3String,
    /// resourcePath.
    pub resource_path: Fmi3String,
    /// loggingOn.
    pub logging_on: bool,
    /// eventModeUsed (Co-Simulation; false for Model Exchange).
    pub event_mode_used: bool,
    /// instanceEnvironment.
    pub environment: Fmi3InstanceEnvironment,
    /// logMessage.
    pub log_message: Fmi3LogMessageCallback,
}

/// fmi3InstantiateModelExchange / fmi3InstantiateCoSimulation: an instance, or NULL with the reason logged.
///
/// # Safety
/// The strings in `a` must be NULL or NUL-terminated; `a.log_message` NULL or a valid callback.
pub(crate) unsafe fn instantiate(a: &Instantiate3) -> Fmi3Instance {
    let result = catch_unwind(AssertUnwindSafe(|| {
        let logger = CLogger3 { callback: a.log_message, environment: a.environment };
        let refuse = |name: &str, why: &str| {
            logger.log(name, Status::Error, Category::Error, &format!("{}: {why}", a.function));
            std::ptr::null_mut()
        };
        // SAFETY: NULL or NUL-terminated by the caller's contract (and below likewise).
        let Some(name) = (unsafe { c_str(a.name) }) else { return refuse("", "instanceName is NULL") };
        // SAFETY: as above.
        let Some(token) = (unsafe { c_str(a.token) }) else { return refuse(&name, "instantiationToken is NULL") };
        if a.event_mode_used {
            return refuse(
                &name,
                "eventModeUsed is true, but this FMU has no event mode in Co-Simulation (hasEventMode is false)",
            );
        }
        // SAFETY: as above.
        let path = unsafe { c_str(a.resource_path) };
        match Instance::instantiate_fmi3(
            a.function,
            &name,
            a.interface,
            &token,
            path.as_deref(),
            a.logging_on,
            Box::new(logger),
        ) {
            Ok(instance) => b2::into_handle(instance),
            Err(_) => std::ptr::null_mut(),
        }
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// `WrongLength` unless an array's own length `n_values` is that of the value references, `n_vr`
/// (every variable of this FMU is a scalar).
fn same_length(function: &'static str, argument: &'static str, n_vr: usize, n_values: usize) -> Result<(), FmiError> {
    if n_vr == n_values {
        Ok(())
    } else {
        Err(FmiError::WrongLength { function, argument, expected: n_vr, got: n_values })
    }
}

/// A getter (fmi3GetFloat64, fmi3GetInt32).
///
/// # Safety
/// As [`call`]; `vr` valid for `n` elements, `value` for `n_values`.
pub(crate) unsafe fn get<T>(
    c: Fmi3Instance,
    function: &'static str,
    vr: *const u32,
    n: usize,
    value: *mut T,
    n_values: usize,
    get: impl FnOnce(&Instance, &[u32], &mut [T]) -> Result<(), FmiError>,
) -> Fmi3Status {
    // SAFETY: forwarded from the caller.
    unsafe {
        call(c, function, |inst| {
            same_length(function, "nValues", n, n_values)?;
            let vr = slice(vr, n, function, "valueReferences")?;
            let value = slice_mut(value, n, function, "values")?;
            get(inst, vr, value)
        })
    }
}

/// A setter (fmi3SetFloat64, fmi3SetInt32): all values or none.
///
/// # Safety
/// As [`call`]; `vr` valid for `n` elements, `value` for `n_values`.
pub(crate) unsafe fn set<T>(
    c: Fmi3Instance,
    function: &'static str,
    vr: *const u32,
    n: usize,
    value: *const T,
    n_values: usize,
    set: impl FnOnce(&mut Instance, &[u32], &[T]) -> Result<(), FmiError>,
) -> Fmi3Status {
    // SAFETY: forwarded from the caller.
    unsafe {
        call(c, function, |inst| {
            same_length(function, "nValues", n, n_values)?;
            let vr = slice(vr, n, function, "valueReferences")?;
            let value = slice(value, n, function, "values")?;
            set(inst, vr, value)
        })
    }
}

/// A getter or setter of a type this FMU has no variables of.
///
/// # Safety
/// As [`call`]; `vr` valid for `n` elements.
pub(crate) unsafe fn absent(
    c: Fmi3Instance,
    function: &'static str,
    type_name: &'static str,
    setter: bool,
    vr: *const u32,
    n: usize,
) -> Fmi3Status {
    // SAFETY: forwarded from the caller.
    unsafe {
        call(c, function, |inst| {
            let vr = slice(vr, n, function, "valueReferences")?;
            inst.access_absent(function, type_name, setter, vr)
        })
    }
}

/// What fmi3GetDirectionalDerivative and fmi3GetAdjointDerivative pass, still as C arrays,
/// each with its own length.
pub(crate) struct Derivative3 {
    /// false: the directional derivative (seed the knowns, sense the unknowns); true: the
    /// adjoint derivative (seed the unknowns, sense the knowns).
    pub adjoint: bool,
    /// unknowns, the value references of the unknowns.
    pub unknowns: *const u32,
    /// nUnknowns.
    pub n_unknowns: usize,
    /// knowns, the value references of the knowns.
    pub knowns: *const u32,
    /// nKnowns.
    pub n_knowns: usize,
    /// seed.
    pub seed: *const f64,
    /// nSeed.
    pub n_seed: usize,
    /// sensitivity, written.
    pub sensitivity: *mut f64,
    /// nSensitivity.
    pub n_sensitivity: usize,
}

/// fmi3GetDirectionalDerivative (`a.adjoint` false) or fmi3GetAdjointDerivative (`a.adjoint` true).
///
/// # Safety
/// As [`call`]; each array of `a` valid for its length.
pub(crate) unsafe fn derivative(c: Fmi3Instance, a: &Derivative3) -> Fmi3Status {
    let Derivative3 { adjoint, unknowns, n_unknowns, knowns, n_knowns, seed, n_seed, sensitivity, n_sensitivity } = *a;
    let function = if adjoint { "fmi3GetAdjointDerivative" } else { "fmi3GetDirectionalDerivative" };
    // The directional derivative seeds the knowns and senses the unknowns; the adjoint the reverse.
    let (n_in, n_out) = if adjoint { (n_unknowns, n_knowns) } else { (n_knowns, n_unknowns) };
    // SAFETY: forwarded from the caller.
    unsafe {
        call(c, function, |inst| {
            same_length(function, "nSeed", n_in, n_seed)?;
            same_length(function, "nSensitivity", n_out, n_sensitivity)?;
            let unknowns = slice(unknowns, n_unknowns, function, "unknowns")?;
            let knowns = slice(knowns, n_knowns, function, "knowns")?;
            let seed = slice(seed, n_seed, function, "seed")?;
            let sensitivity = slice_mut(sensitivity, n_sensitivity, function, "sensitivity")?;
            if adjoint {
                inst.get_adjoint_derivative(unknowns, knowns, seed, sensitivity)
            } else {
                inst.get_directional_derivative(unknowns, knowns, seed, sensitivity)
            }
        })
    }
}
