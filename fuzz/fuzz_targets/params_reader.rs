//! Any bytes as a parameter file: no panic; accepted parameters are valid and
//! errors are located parameter-file errors.
#![no_main]

use furuta_model::{ModelError, Parameters};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    match Parameters::from_toml_str(&text) {
        Ok(p) => assert!(p.validate().is_ok()),
        Err(ModelError::ParameterFile { line, column, .. }) => assert!(line >= 1 && column >= 1),
        Err(e) => panic!("not a parameter-file error: {e:?}"),
    }
});
