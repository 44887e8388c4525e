//! The logger: called through its variadic pointer with the format "%s" and
//! the message as the argument, with the instance name, status and category;
//! a NULL logger is fine; debug logging switches notes, never error reasons.

#![allow(clippy::unwrap_used)] // a test fails loudly on purpose

use crate::support::fmu;
use fmu::{ERROR, Instance, InstantiateOptions, OK, api};

#[test]
fn messages_come_with_format_percent_s_name_status_and_category() {
    let inst = Instance::with(InstantiateOptions { name: "pendulum 1", ..Default::default() }).unwrap();
    assert_eq!(inst.do_step(0.0, 1e-3), ERROR);
    let m = inst.log.last();
    assert_eq!(m.format, "%s", "the message is an argument, never the format");
    assert_eq!(m.instance, "pendulum 1");
    assert_eq!(m.status, ERROR);
    assert_eq!(m.category, "logStatusError");
    assert!(m.text.starts_with("fmi2DoStep: not allowed in mode Instantiated"), "{}", m.text);
    assert!(inst.log.messages().iter().all(|m| m.format == "%s"));
}

#[test]
fn a_percent_in_a_message_is_not_a_format_code() {
    let inst = Instance::new();
    let cats = [c"log%s%n%d".as_ptr()];
    // SAFETY: valid instance and strings; a '%' reaches the message through the category name.
    let s = unsafe { (api().set_debug_logging)(inst.c, 1, 1, cats.as_ptr()) };
    assert_eq!(s, ERROR);
    assert!(inst.log.last().text.contains("`log%s%n%d`"), "{}", inst.log.last().text);
}

#[test]
fn notes_only_with_logging_on() {
    let quiet = Instance::with(InstantiateOptions { logging_on: false, ..Default::default() }).unwrap();
    assert!(quiet.log.messages().is_empty(), "{:?}", quiet.log.messages());
    let chatty = Instance::with(InstantiateOptions { logging_on: true, ..Default::default() }).unwrap();
    let notes = chatty.log.messages();
    assert!(
        notes.iter().any(|m| m.status == OK && m.category == "logEvents" && m.text.contains("Table I")),
        "{notes:?}"
    );
    // Switching debug logging off silences notes but not error reasons.
    // SAFETY: valid instance; no categories.
    assert_eq!(unsafe { (api().set_debug_logging)(chatty.c, 0, 0, std::ptr::null()) }, OK);
    chatty.log.clear();
    assert_eq!(chatty.setup(None, 0.0, None), OK);
    assert_eq!(chatty.enter_init(), OK);
    assert_eq!(chatty.exit_init(), OK);
    assert!(chatty.log.messages().is_empty());
    assert_eq!(chatty.do_step(1.0, 1e-3), ERROR);
    assert_eq!(chatty.log.messages().len(), 1);
}

#[test]
fn a_null_logger_is_fine() {
    let inst = Instance::with(InstantiateOptions { with_logger: false, ..Default::default() }).unwrap();
    assert_eq!(inst.do_step(0.0, 1e-3), ERROR, "an error with nobody to tell");
    assert_eq!(inst.setup(None, 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    assert_eq!(inst.do_step(0.0, 1e-3), OK);
    assert!(inst.log.messages().is_empty());
    // NULL callbacks struct altogether.
    let guid = std::ffi::CString::new(furuta_fmu::guid()).unwrap();
    // SAFETY: valid strings; NULL callbacks.
    let c =
        unsafe { (api().instantiate)(c"bare".as_ptr(), 1, guid.as_ptr(), std::ptr::null(), std::ptr::null(), 0, 1) };
    assert!(!c.is_null());
    // SAFETY: c is a live instance.
    unsafe {
        assert_eq!((api().do_step)(c, 0.0, 1e-3, 0), ERROR);
        (api().free_instance)(c);
    }
}
