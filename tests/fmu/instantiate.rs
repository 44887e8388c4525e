//! fmi2Instantiate: refuses another GUID, an fmuType that is neither Model
//! Exchange nor Co-Simulation, an empty or NULL
//! name (returning NULL with the reason logged), and takes its parameters
//! from `<resourceLocation>/parameters.toml` in every legal URI spelling.

#![allow(clippy::unwrap_used)] // a test fails loudly on purpose

use crate::support::fmu;
use fmu::{CO_SIMULATION, Instance, InstantiateOptions, MODEL_EXCHANGE, OK, api};

fn refused(opts: InstantiateOptions<'_>, reason: &str) {
    let log = Instance::with(opts).err().expect("fmi2Instantiate should return NULL");
    let m = log.last();
    assert_eq!(m.status, fmu::ERROR);
    assert!(m.text.starts_with("fmi2Instantiate") && m.text.contains(reason), "{}", m.text);
}

#[test]
fn refuses_another_guid_type_or_an_empty_name() {
    refused(
        InstantiateOptions { guid: "{12345678-0000-8000-8000-000000000000}".into(), ..Default::default() },
        "fmuGUID",
    );
    refused(InstantiateOptions { guid: String::new(), ..Default::default() }, "fmuGUID");
    refused(InstantiateOptions { fmu_type: 7, ..Default::default() }, "fmuType");
    refused(InstantiateOptions { name: "", ..Default::default() }, "instanceName");
    refused(InstantiateOptions { fmu_type: -1, ..Default::default() }, "fmuType");
    assert!(Instance::with(InstantiateOptions { fmu_type: CO_SIMULATION, ..Default::default() }).is_ok());
    assert!(Instance::with(InstantiateOptions { fmu_type: MODEL_EXCHANGE, ..Default::default() }).is_ok());
}

#[test]
fn refuses_null_name_and_guid() {
    let guid = std::ffi::CString::new(furuta_fmu::guid()).unwrap();
    // SAFETY: NULL strings are what is being tested; no callbacks.
    unsafe {
        assert!(
            (api().instantiate)(std::ptr::null(), 1, guid.as_ptr(), std::ptr::null(), std::ptr::null(), 0, 0).is_null()
        );
        assert!(
            (api().instantiate)(c"x".as_ptr(), 1, std::ptr::null(), std::ptr::null(), std::ptr::null(), 0, 0).is_null()
        );
    }
}

fn initialized_values(inst: &Instance, names: &[&str]) -> Vec<f64> {
    assert_eq!(inst.setup(None, 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    inst.real(names)
}

#[test]
fn reads_baked_parameters_from_the_resources_in_every_uri_spelling() {
    let dir = tempfile::tempdir().unwrap();
    let res = dir.path().join("my resources");
    std::fs::create_dir(&res).unwrap();
    std::fs::write(res.join("parameters.toml"), "m1 = 0.05\nb1 = 2.5e-5\n").unwrap();
    let path = res.display().to_string();
    let encoded = path.replace(' ', "%20");
    for uri in [format!("file://{encoded}"), format!("file:{encoded}/"), format!("file://localhost{encoded}")] {
        let inst = Instance::with(InstantiateOptions { resource_location: Some(uri.clone()), ..Default::default() })
            .unwrap_or_else(|log| panic!("{uri}: {:?}", log.messages()));
        assert_eq!(initialized_values(&inst, &["m1", "b1", "l1"]), [0.05, 2.5e-5, 0.1475], "{uri}");
        assert!(inst.log.messages().iter().any(|m| m.text.contains("parameters read from")), "{uri}");
        // fmi2Reset returns to the baked values, not to Table I.
        assert_eq!(inst.set_real(&["b1"], &[0.0]), OK);
        assert_eq!(inst.reset(), OK);
        assert_eq!(initialized_values(&inst, &["b1"]), [2.5e-5]);
    }
}

#[test]
fn no_or_foreign_resource_location_means_table1_with_a_note() {
    for loc in [None, Some("http://example.invalid/resources".to_string()), Some("file:///no/such/dir".to_string())] {
        let inst = Instance::with(InstantiateOptions { resource_location: loc.clone(), ..Default::default() }).unwrap();
        assert_eq!(initialized_values(&inst, &["m1", "b1"]), [0.038, 0.0], "{loc:?}");
        assert!(inst.log.messages().iter().any(|m| m.category == "logEvents" && m.text.contains("Table I")), "{loc:?}");
    }
}

#[test]
fn a_malformed_parameter_file_fails_instantiation_with_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    let uri = format!("file://{}", dir.path().display());
    for (text, reason) in [("m1 = -0.05\n", "m1"), ("J2 = 1\n", "J2"), ("I0 = \n", "line 1")] {
        std::fs::write(dir.path().join("parameters.toml"), text).unwrap();
        refused(InstantiateOptions { resource_location: Some(uri.clone()), ..Default::default() }, reason);
    }
}
