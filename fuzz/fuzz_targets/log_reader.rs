//! Any bytes as a rig log, in the default and the arm-locked format: no panic,
//! and every error names the log.
#![no_main]

use furuta_ident::log::{LogFormat, parse_log};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    for format in [LogFormat { min_samples: 2, ..LogFormat::default() }, LogFormat::arm_locked()] {
        match parse_log(&text, "fuzz.csv", &format) {
            Ok(log) => assert!(log.validate().is_ok()),
            Err(e) => assert!(e.to_string().starts_with("fuzz.csv: "), "{e}"),
        }
    }
});
