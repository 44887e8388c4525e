//! The test's fmi3LogMessageCallback ([`logger3`]) and the log it writes into ([`Log3`]).

use std::ffi::{CStr, c_char, c_int, c_void};
use std::sync::Mutex;

/// One logged message.
#[derive(Debug, Clone, PartialEq)]
pub struct Message3 {
    pub status: c_int,
    pub category: String,
    pub text: String,
}

/// Where the test logger puts messages (the instance environment points here).
#[derive(Debug, Default)]
pub struct Log3(pub Mutex<Vec<Message3>>);

impl Log3 {
    pub fn messages(&self) -> Vec<Message3> {
        self.0.lock().unwrap().clone()
    }
    pub fn clear(&self) {
        self.0.lock().unwrap().clear();
    }
    /// The last message, or panics.
    pub fn last(&self) -> Message3 {
        self.messages().last().cloned().expect("a logged message")
    }
}

unsafe fn string(p: *const c_char) -> String {
    if p.is_null() { "<NULL>".into() } else { unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned() }
}

/// The test's fmi3LogMessageCallback.
pub unsafe extern "C" fn logger3(env: *mut c_void, status: c_int, category: *const c_char, message: *const c_char) {
    // SAFETY: env is the Log3 of the instance that registered this callback; the strings are the FMU's.
    unsafe {
        let log = &*(env as *const Log3);
        let m = Message3 { status, category: string(category), text: string(message) };
        log.0.lock().unwrap().push(m);
    }
}
