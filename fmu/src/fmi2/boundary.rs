//! The thin layer between the C exports and the safe instance.
//!
//! Each helper null-checks its pointers, turns (pointer, length) pairs into
//! slices once, and runs the safe code under `catch_unwind`; [`call`] converts
//! the `Result<(), FmiError>` into an `fmi2Status` and logs the error — the one
//! place where that happens. A panic is caught, logged, makes the instance
//! `Fatal` and returns fmi2Fatal; it never unwinds into the importer.
//!
//! The FMU state functions' helpers are in [`super::fmu_state`], over these.
//! The FMI 3.0 front end ([`crate::fmi3`]) calls the same helpers with its functions'
//! names: its handles are the same boxes, and its status codes those of FMI 2.0.

use super::types::{
    Fmi2Boolean, Fmi2CallbackFunctions, Fmi2CallbackLogger, Fmi2Component, Fmi2ComponentEnvironment, Fmi2Status,
    Fmi2String, Status,
};
use crate::error::FmiError;
use crate::instance::{Category, Instance, InstantiateArgs, Logger};
use crate::mode::Mode;
use crate::variables::VarType;
use std::ffi::{CStr, CString, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// The handle (fmi2Component, fmi3Instance) of a new instance: its box, tagged live.
pub(crate) fn into_handle(instance: Instance) -> *mut c_void {
    Box::into_raw(Box::new(InstanceBox { tag: INSTANCE_TAG, instance })).cast::<c_void>()
}

/// Tag at the start of a live instance allocation.
const INSTANCE_TAG: u64 = 0x4655_5255_5441_4649;

/// What an fmi2Component points to.
pub(crate) struct InstanceBox {
    tag: u64,
    instance: Instance,
}

impl Drop for InstanceBox {
    fn drop(&mut self) {
        self.tag = 0;
    }
}

/// The importer's logger callback, copied out of fmi2CallbackFunctions at fmi2Instantiate.
pub(crate) struct CLogger {
    callback: Fmi2CallbackLogger,
    environment: Fmi2ComponentEnvironment,
    name: CString,
}

/// A C string for the logger: interior NULs would cut the message short, so they become spaces.
pub(crate) fn c_string(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).unwrap_or_default()
}

impl Logger for CLogger {
    fn log(&self, _instance_name: &str, status: Status, category: Category, message: &str) {
        let Some(logger) = self.callback else { return };
        let message = c_string(message);
        // SAFETY: `logger` is the importer's fmi2CallbackLogger, called with valid
        // NUL-terminated strings that outlive the call; the format is "%s", so the
        // one variadic argument is read as a string and a `%` in the message is
        // never interpreted.
        unsafe {
            logger(
                self.environment,
                self.name.as_ptr(),
                status as Fmi2Status,
                category.as_cstr().as_ptr(),
                c"%s".as_ptr(),
                message.as_ptr(),
            );
        }
    }
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".to_string())
}

/// The instance behind `c`, if `c` looks like one this library created.
///
/// # Safety
/// `c` must be NULL or a pointer returned by fmi2Instantiate and not yet freed.
unsafe fn instance_box<'a>(c: Fmi2Component) -> Option<&'a mut InstanceBox> {
    if c.is_null() || !c.cast::<InstanceBox>().is_aligned() {
        return None;
    }
    // SAFETY: the caller guarantees `c` came from fmi2Instantiate (a Box<InstanceBox>)
    // and is not used concurrently; the tag catches some misuse (a freed or foreign pointer).
    let b = unsafe { &mut *c.cast::<InstanceBox>() };
    (b.tag == INSTANCE_TAG).then_some(b)
}

/// Runs `f` on the instance behind `c` and converts its result into an fmi2Status.
///
/// # Safety
/// As [`instance_box`].
pub(crate) unsafe fn call(
    c: Fmi2Component,
    function: &'static str,
    f: impl FnOnce(&mut Instance) -> Result<(), FmiError>,
) -> Fmi2Status {
    // SAFETY: forwarded from the caller.
    let Some(b) = (unsafe { instance_box(c) }) else {
        return Status::Error as Fmi2Status;
    };
    let inst = &mut b.instance;
    let status = catch_unwind(AssertUnwindSafe(|| {
        if inst.mode() == Mode::Fatal {
            return Err(FmiError::InstanceFatal { function });
        }
        f(inst)
    }));
    let error = match status {
        Ok(Ok(())) => return Status::Ok as Fmi2Status,
        Ok(Err(e)) => e,
        Err(payload) => {
            inst.make_fatal();
            FmiError::Panic { function, message: panic_message(payload.as_ref()) }
        }
    };
    let status = error.status();
    // Logging calls back into the importer; a panic there must not escape either.
    let _ = catch_unwind(AssertUnwindSafe(|| inst.log(status, &format!("{function}: {error}"))));
    status as Fmi2Status
}

/// A function whose capability flag is false in modelDescription.xml: fmi2Error, with `reason` logged.
///
/// # Safety
/// As [`call`].
pub(crate) unsafe fn unsupported(c: Fmi2Component, function: &'static str, reason: &'static str) -> Fmi2Status {
    // SAFETY: forwarded from the caller.
    unsafe { call(c, function, |_| Err(FmiError::Unsupported { function, reason })) }
}

/// `NullArgument` unless `ptr` can start a slice of `n` elements: non-NULL, aligned,
/// and `n` elements within `isize::MAX` bytes.
fn check_array<T>(ptr: *const T, n: usize, function: &'static str, argument: &'static str) -> Result<(), FmiError> {
    if ptr.is_null() || !ptr.is_aligned() || n > isize::MAX as usize / size_of::<T>().max(1) {
        return Err(FmiError::NullArgument { function, argument });
    }
    Ok(())
}

/// A slice from a C array, or `NullArgument` for a NULL pointer with `n > 0`.
///
/// # Safety
/// A non-NULL `ptr` must point to `n` valid, initialized `T`s that live as long as `'a`.
pub(crate) unsafe fn slice<'a, T>(
    ptr: *const T,
    n: usize,
    function: &'static str,
    argument: &'static str,
) -> Result<&'a [T], FmiError> {
    if n == 0 {
        return Ok(&[]);
    }
    check_array(ptr, n, function, argument)?;
    // SAFETY: non-NULL, aligned, and by the caller's contract valid for `n` elements.
    Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
}

/// A mutable slice from a C array, as [`slice()`].
///
/// # Safety
/// A non-NULL `ptr` must point to `n` writable `T`s, not aliased, that live as long as `'a`.
pub(crate) unsafe fn slice_mut<'a, T>(
    ptr: *mut T,
    n: usize,
    function: &'static str,
    argument: &'static str,
) -> Result<&'a mut [T], FmiError> {
    if n == 0 {
        return Ok(&mut []);
    }
    check_array(ptr, n, function, argument)?;
    // SAFETY: non-NULL, aligned, and by the caller's contract valid and exclusive for `n` elements.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

/// A writable out-parameter, or `NullArgument`.
///
/// # Safety
/// A non-NULL `ptr` must be valid for writes of one `T`.
pub(crate) unsafe fn out<'a, T>(
    ptr: *mut T,
    function: &'static str,
    argument: &'static str,
) -> Result<&'a mut T, FmiError> {
    // SAFETY: forwarded from the caller.
    unsafe { ptr.as_mut() }.ok_or(FmiError::NullArgument { function, argument })
}

/// A C string as `&str` (lossy for invalid UTF-8), or `None` for NULL.
///
/// # Safety
/// A non-NULL `s` must point to a NUL-terminated string valid for `'a`.
pub(crate) unsafe fn c_str<'a>(s: Fmi2String) -> Option<std::borrow::Cow<'a, str>> {
    if s.is_null() {
        return None;
    }
    // SAFETY: non-NULL and NUL-terminated by the caller's contract.
    Some(unsafe { CStr::from_ptr(s) }.to_string_lossy())
}

/// fmi2Instantiate.
///
/// # Safety
/// The string arguments must be NULL or NUL-terminated; `functions` must be NULL
/// or point to a valid fmi2CallbackFunctions.
pub(crate) unsafe fn instantiate(
    name: Fmi2String,
    fmu_type: i32,
    guid: Fmi2String,
    resource_location: Fmi2String,
    functions: *const Fmi2CallbackFunctions,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: NULL or a valid struct by the caller's contract; copied by value, never kept.
        let callbacks = unsafe { functions.as_ref() }.copied();
        // SAFETY: NULL or NUL-terminated by the caller's contract (and below likewise).
        let name = unsafe { c_str(name) };
        let logger = CLogger {
            callback: callbacks.and_then(|f| f.logger),
            environment: callbacks.map_or(std::ptr::null_mut(), |f| f.component_environment),
            name: c_string(name.as_deref().unwrap_or("")),
        };
        let Some(name) = name else {
            logger.log("", Status::Error, Category::Error, "fmi2Instantiate: instanceName is NULL");
            return std::ptr::null_mut();
        };
        // SAFETY: as above.
        let Some(guid) = (unsafe { c_str(guid) }) else {
            logger.log(&name, Status::Error, Category::Error, "fmi2Instantiate: fmuGUID is NULL");
            return std::ptr::null_mut();
        };
        // SAFETY: as above.
        let location = unsafe { c_str(resource_location) };
        let args = InstantiateArgs {
            name: &name,
            fmu_type,
            guid: &guid,
            resource_location: location.as_deref(),
            logging_on: logging_on != 0,
        };
        match Instance::instantiate(&args, Box::new(logger)) {
            Ok(instance) => into_handle(instance),
            Err(_) => std::ptr::null_mut(),
        }
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// fmi2FreeInstance.
///
/// # Safety
/// As [`instance_box`]; `c` must not be used afterwards.
pub(crate) unsafe fn free_instance(c: Fmi2Component) {
    // SAFETY: forwarded from the caller.
    if unsafe { instance_box(c) }.is_none() {
        return;
    }
    // SAFETY: `c` is a live Box<InstanceBox> from fmi2Instantiate; ownership returns here.
    let b = unsafe { Box::from_raw(c.cast::<InstanceBox>()) };
    let _ = catch_unwind(AssertUnwindSafe(move || drop(b)));
}

/// fmi2SetDebugLogging.
///
/// # Safety
/// As [`call`]; `categories` must point to `n` NUL-terminated strings (or NULL when `n` is 0).
#[allow(non_snake_case)] // `F`, the FMI function's name, as the other helpers' constant
pub(crate) unsafe fn set_debug_logging(
    F: &'static str,
    c: Fmi2Component,
    on: Fmi2Boolean,
    n: usize,
    categories: *const Fmi2String,
) -> Fmi2Status {
    // SAFETY: forwarded from the caller.
    unsafe {
        call(c, F, |inst| {
            let ptrs = slice(categories, n, F, "categories")?;
            let mut names = Vec::with_capacity(n);
            for &p in ptrs {
                names.push(c_str(p).ok_or(FmiError::NullArgument { function: F, argument: "categories[i]" })?);
            }
            inst.set_debug_logging(on != 0, names.iter().map(|s| s.as_ref()))
        })
    }
}

/// Getter of Real or Integer values.
///
/// # Safety
/// As [`call`]; `vr` and `value` must be valid for `n` elements.
pub(crate) unsafe fn get<T>(
    c: Fmi2Component,
    function: &'static str,
    vr: *const u32,
    n: usize,
    value: *mut T,
    get: impl FnOnce(&Instance, &[u32], &mut [T]) -> Result<(), FmiError>,
) -> Fmi2Status {
    // SAFETY: forwarded from the caller.
    unsafe {
        call(c, function, |inst| {
            let vr = slice(vr, n, function, "vr")?;
            let value = slice_mut(value, n, function, "value")?;
            get(inst, vr, value)
        })
    }
}

/// Setter of Real or Integer values.
///
/// # Safety
/// As [`call`]; `vr` and `value` must be valid for `n` elements.
pub(crate) unsafe fn set<T>(
    c: Fmi2Component,
    function: &'static str,
    vr: *const u32,
    n: usize,
    value: *const T,
    set: impl FnOnce(&mut Instance, &[u32], &[T]) -> Result<(), FmiError>,
) -> Fmi2Status {
    // SAFETY: forwarded from the caller.
    unsafe {
        call(c, function, |inst| {
            let vr = slice(vr, n, function, "vr")?;
            let value = slice(value, n, function, "value")?;
            set(inst, vr, value)
        })
    }
}

/// Getter or setter for a type this FMU has no variables of (Boolean, String).
///
/// # Safety
/// As [`call`]; `vr` must be valid for `n` elements.
pub(crate) unsafe fn none(
    c: Fmi2Component,
    function: &'static str,
    ty: VarType,
    setter: bool,
    vr: *const u32,
    n: usize,
) -> Fmi2Status {
    // SAFETY: forwarded from the caller.
    unsafe {
        call(c, function, |inst| {
            let vr = slice(vr, n, function, "vr")?;
            inst.access_none(function, ty, setter, vr)
        })
    }
}

/// A Model Exchange function reading an array of `n` reals (fmi2SetContinuousStates).
///
/// # Safety
/// As [`call`]; `ptr` must be valid for `n` reads.
pub(crate) unsafe fn reals_in(
    c: Fmi2Component,
    function: &'static str,
    argument: &'static str,
    ptr: *const f64,
    n: usize,
    f: impl FnOnce(&mut Instance, &[f64]) -> Result<(), FmiError>,
) -> Fmi2Status {
    // SAFETY: forwarded from the caller.
    unsafe { call(c, function, |inst| f(inst, slice(ptr, n, function, argument)?)) }
}

/// A Model Exchange function filling an array of `n` reals (fmi2GetDerivatives, …).
///
/// # Safety
/// As [`call`]; `ptr` must be valid for `n` writes.
pub(crate) unsafe fn reals_out(
    c: Fmi2Component,
    function: &'static str,
    argument: &'static str,
    ptr: *mut f64,
    n: usize,
    f: impl FnOnce(&Instance, &mut [f64]) -> Result<(), FmiError>,
) -> Fmi2Status {
    // SAFETY: forwarded from the caller.
    unsafe { call(c, function, |inst| f(inst, slice_mut(ptr, n, function, argument)?)) }
}

/// fmi2GetDirectionalDerivative.
///
/// # Safety
/// As [`call`]; `unknowns` and `dv_unknown` valid for `n_unknown` elements,
/// `knowns` and `dv_known` for `n_known`.
pub(crate) unsafe fn directional_derivative(
    c: Fmi2Component,
    unknowns: *const u32,
    n_unknown: usize,
    knowns: *const u32,
    n_known: usize,
    dv_known: *const f64,
    dv_unknown: *mut f64,
) -> Fmi2Status {
    const F: &str = "fmi2GetDirectionalDerivative";
    // SAFETY: forwarded from the caller.
    unsafe {
        call(c, F, |inst| {
            let unknowns = slice(unknowns, n_unknown, F, "vUnknown_ref")?;
            let knowns = slice(knowns, n_known, F, "vKnown_ref")?;
            let dv_known = slice(dv_known, n_known, F, "dvKnown")?;
            let dv_unknown = slice_mut(dv_unknown, n_unknown, F, "dvUnknown")?;
            inst.get_directional_derivative(unknowns, knowns, dv_known, dv_unknown)
        })
    }
}

/// Writes a status-inquiry result.
///
/// # Safety
/// As [`call`]; `value` must be NULL or valid for one write.
pub(crate) unsafe fn status_of<T>(
    c: Fmi2Component,
    function: &'static str,
    value: *mut T,
    get: impl FnOnce(&Instance) -> Result<T, FmiError>,
) -> Fmi2Status {
    // SAFETY: forwarded from the caller.
    unsafe {
        call(c, function, |inst| {
            // The out-pointer first: a NULL one is fmi2Error, whatever the inquiry would answer.
            let slot = out(value, function, "value")?;
            *slot = get(inst)?;
            Ok(())
        })
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A Co-Simulation instance of the torque FMU, instantiated through the boundary.
    pub(crate) fn new_component() -> Fmi2Component {
        let guid = CString::new(crate::guid::guid()).unwrap_or_default();
        // SAFETY: valid strings, no callbacks.
        let c = unsafe { instantiate(c"t".as_ptr(), 1, guid.as_ptr(), std::ptr::null(), std::ptr::null(), 0) };
        assert!(!c.is_null());
        c
    }

    #[test]
    fn a_panic_is_caught_and_makes_the_instance_fatal() {
        let c = new_component();
        // SAFETY: `c` is a live instance throughout; freed at the end.
        unsafe {
            let s = call(c, "fmi2Test", |_| panic!("boom"));
            assert_eq!(s, Status::Fatal as Fmi2Status);
            assert_eq!(instance_box(c).map(|b| b.instance.mode()), Some(Mode::Fatal));
            let s = call(c, "fmi2Reset", |i| i.reset());
            assert_eq!(s, Status::Fatal as Fmi2Status, "nothing but fmi2FreeInstance after a panic");
            free_instance(c);
        }
    }

    #[test]
    fn regression_null_status_out_pointer_is_an_error() {
        // fmi2GetStatus and the inquiries that always answer fmi2Discard returned fmi2Discard
        // for a NULL out-pointer too, instead of refusing the argument.
        let c = new_component();
        // SAFETY: `c` is a live instance throughout; freed at the end.
        unsafe {
            assert_eq!(
                call(c, "fmi2EnterInitializationMode", |i| {
                    i.setup_experiment(None, 0.0, None)?;
                    i.enter_initialization_mode()
                }),
                0
            );
            assert_eq!(call(c, "fmi2ExitInitializationMode", |i| i.exit_initialization_mode()), 0);
            for kind in 0..4 {
                let s =
                    status_of::<i32>(c, "fmi2GetStatus", std::ptr::null_mut(), |i| i.status(kind).map(|v| v as i32));
                assert_eq!(s, Status::Error as Fmi2Status, "kind {kind}");
                let s = status_of::<i32>(c, "fmi2GetIntegerStatus", std::ptr::null_mut(), |i| i.integer_status(kind));
                assert_eq!(s, Status::Error as Fmi2Status, "kind {kind}");
            }
            free_instance(c);
        }
    }

    #[test]
    fn errors_become_their_status_and_success_ok() {
        let c = new_component();
        // SAFETY: `c` is a live instance throughout; freed at the end.
        unsafe {
            assert_eq!(call(c, "fmi2Test", |_| Ok(())), Status::Ok as Fmi2Status);
            let discard = || Err(FmiError::StatusUnavailable { function: "fmi2Test", kind: 0, reason: "test" });
            assert_eq!(call(c, "fmi2Test", |_| discard()), Status::Discard as Fmi2Status);
            assert_eq!(call(c, "fmi2DoStep", |i| i.do_step(0.0, 1e-3)), Status::Error as Fmi2Status);
            assert_eq!(call(std::ptr::null_mut(), "fmi2Test", |_| Ok(())), Status::Error as Fmi2Status);
            free_instance(c);
        }
    }

    #[test]
    fn slices_refuse_null_with_elements_and_accept_it_without() {
        // SAFETY: NULL pointers only; never dereferenced.
        unsafe {
            assert!(slice::<u32>(std::ptr::null(), 0, "f", "vr").is_ok());
            assert!(matches!(slice::<u32>(std::ptr::null(), 1, "f", "vr"), Err(FmiError::NullArgument { .. })));
            assert!(slice_mut::<f64>(std::ptr::null_mut(), 2, "f", "value").is_err());
        }
    }

    #[test]
    fn messages_keep_their_text_but_lose_interior_nuls() {
        assert_eq!(c_string("a\0b %s").as_bytes(), b"a b %s");
    }
}
