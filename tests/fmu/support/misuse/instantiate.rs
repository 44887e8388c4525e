//! fmi2Instantiate misused: wrong arguments and callbacks ([`instantiate_arguments`]), odd
//! fmuResourceLocation values ([`resource_locations`]), and instantiate/free cycles with the
//! growth of the resident set they leave ([`instantiate_free_cycles`]).

use super::super::fmu::{self, Callbacks, ERROR, Instance, InstantiateOptions, OK, api, vr};
use super::rig::{INPUT, Rig, on_all};
use furuta_fmu::Defaults;
use furuta_model::{DriveKind, ParameterFile};
use std::ffi::{CString, c_char, c_int, c_void};

/// Instantiates with raw arguments; the returned component (maybe NULL) is the caller's.
///
/// # Safety
/// The pointers must be NULL or valid as fmi2Instantiate requires.
pub unsafe fn instantiate_raw(
    name: *const c_char,
    fmu_type: c_int,
    guid: *const c_char,
    location: *const c_char,
    callbacks: *const Callbacks,
) -> *mut c_void {
    // SAFETY: forwarded from the caller.
    unsafe { (api().instantiate)(name, fmu_type, guid, location, callbacks, 0, 1) }
}

/// Runs a short experiment and provokes an error on a raw component, then frees it.
fn exercise_and_free(c: *mut c_void, context: &str) {
    assert!(!c.is_null(), "{context}: fmi2Instantiate returned NULL");
    let a = api();
    // SAFETY: `c` is a live component; the arrays are valid; freed at the end.
    unsafe {
        assert_eq!((a.setup_experiment)(c, 0, 0.0, 0.0, 1, 0.01), OK, "{context}");
        assert_eq!((a.enter_initialization_mode)(c), OK, "{context}");
        assert_eq!((a.exit_initialization_mode)(c), OK, "{context}");
        assert_eq!((a.do_step)(c, 0.0, 0.01, 1), OK, "{context}");
        assert_eq!((a.do_step)(c, 0.01, 0.01, 1), ERROR, "{context}: past the stop time, logged without a logger");
        let mut t = [0.0];
        assert_eq!((a.get_real)(c, [vr("time")].as_ptr(), 1, t.as_mut_ptr()), OK);
        assert_eq!(t, [0.01], "{context}");
        (a.free_instance)(c);
    }
}

/// fmi2Instantiate with wrong arguments: refused (NULL, with a logged reason
/// where a logger exists) or, where the standard lets the FMU cope, a usable instance.
pub fn instantiate_arguments() -> usize {
    on_all(instantiate_arguments_on)
}

/// [`instantiate_arguments`] on `rig`, and the GUIDs of the other FMUs with `rig`'s resources.
pub fn instantiate_arguments_on(rig: &Rig) -> usize {
    let mut cases = 0;
    let guid = CString::new(rig.guid.as_str()).unwrap();
    let location = rig.uri.as_deref().map(|u| CString::new(u).unwrap());
    let loc = location.as_ref().map_or(std::ptr::null(), |l| l.as_ptr());
    let log = Box::new(fmu::Log::default());
    let env = (&raw const *log).cast_mut().cast::<c_void>();
    let full = Callbacks {
        logger: Some(fmu::logger),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: env,
    };
    // Refused: the GUID of another FMU of this library (another drive's interface) with these resources.
    for other in Rig::all().iter().filter(|o| o.structure != rig.structure) {
        let g = CString::new(other.guid.as_str()).unwrap();
        log.clear();
        // SAFETY: valid strings and callbacks.
        let c = unsafe { instantiate_raw(c"a".as_ptr(), 1, g.as_ptr(), loc, &full) };
        assert!(c.is_null(), "the {} FMU's GUID with the {} FMU's resources", other.structure, rig.structure);
        assert!(log.last().text.contains("fmuGUID"), "{:?}", log.last());
        cases += 1;
    }
    // Refused: another GUID in every spelling an importer could get wrong, another type.
    let upper = guid.to_str().unwrap().to_uppercase();
    let bare = guid.to_str().unwrap().trim_matches(['{', '}']).to_string();
    let spaced = format!("{} ", guid.to_str().unwrap());
    let long = "{".repeat(10_000);
    for g in [upper.as_str(), bare.as_str(), spaced.as_str(), "{}", "x", long.as_str()] {
        let g = CString::new(g).unwrap();
        log.clear();
        // SAFETY: valid strings and callbacks.
        let c = unsafe { instantiate_raw(c"a".as_ptr(), 1, g.as_ptr(), loc, &full) };
        assert!(c.is_null(), "GUID {g:?}");
        assert!(log.last().text.contains("fmuGUID"), "{:?}", log.last());
        cases += 1;
    }
    for t in [-1, 2, c_int::MAX, c_int::MIN] {
        // SAFETY: as above.
        let c = unsafe { instantiate_raw(c"a".as_ptr(), t, guid.as_ptr(), loc, &full) };
        assert!(c.is_null(), "fmuType {t}");
        assert!(log.last().text.contains("fmuType"));
        cases += 1;
    }
    // NULL or empty names, with and without callbacks: refused, never a crash.
    let no_logger = Callbacks { logger: None, ..full };
    for (name, callbacks) in [
        (std::ptr::null(), std::ptr::null()),
        (c"".as_ptr(), std::ptr::null()),
        (std::ptr::null(), &raw const no_logger),
        (c"".as_ptr(), &raw const full),
    ] {
        // SAFETY: NULL or valid strings and callbacks.
        let c = unsafe { instantiate_raw(name, 1, guid.as_ptr(), loc, callbacks) };
        assert!(c.is_null());
        cases += 1;
    }
    // SAFETY: as above; every argument NULL.
    let c = unsafe { instantiate_raw(std::ptr::null(), 1, std::ptr::null(), std::ptr::null(), std::ptr::null()) };
    assert!(c.is_null());
    cases += 1;
    // Usable: a NULL functions pointer, a NULL logger, NULL allocateMemory/freeMemory
    // (the FMU uses neither), a stepFinished it never calls, a NULL environment.
    unsafe extern "C" fn step_finished(_: *mut c_void, _: c_int) {
        panic!("fmi2DoStep is synchronous: stepFinished must never be called");
    }
    unsafe extern "C" fn allocate(_: usize, _: usize) -> *mut c_void {
        std::ptr::null_mut()
    }
    unsafe extern "C" fn free(_: *mut c_void) {}
    for (what, callbacks) in [
        ("NULL functions", std::ptr::null()),
        ("NULL logger", &raw const no_logger),
        ("NULL allocateMemory/freeMemory", &raw const full),
        (
            "an allocator that always fails",
            &Callbacks {
                allocate_memory: Some(allocate),
                free_memory: Some(free),
                step_finished: Some(step_finished),
                ..full
            } as *const _,
        ),
        (
            "logger with NULL environment",
            &Callbacks { component_environment: std::ptr::null_mut(), logger: None, ..full } as *const _,
        ),
    ] {
        // SAFETY: as above.
        let c = unsafe { instantiate_raw(c"raw".as_ptr(), 1, guid.as_ptr(), loc, callbacks) };
        exercise_and_free(c, what);
        cases += 1;
    }
    // The callbacks struct is copied: the caller may drop it right after fmi2Instantiate.
    let temporary = Box::new(Callbacks { logger: Some(fmu::logger), ..full });
    // SAFETY: as above; the struct is freed before the component is used.
    let c = unsafe { instantiate_raw(c"copied".as_ptr(), 1, guid.as_ptr(), loc, &*temporary) };
    drop(temporary);
    log.clear();
    exercise_and_free(c, "callbacks freed after fmi2Instantiate");
    assert!(log.messages().iter().any(|m| m.text.contains("past the stop time")), "the copied logger still works");
    cases += 1;
    // The name is copied too.
    let name = CString::new("short-lived").unwrap();
    // SAFETY: as above; the name is freed before the component is used.
    let c = unsafe { instantiate_raw(name.as_ptr(), 1, guid.as_ptr(), loc, &full) };
    drop(name);
    log.clear();
    exercise_and_free(c, "name freed after fmi2Instantiate");
    assert_eq!(log.last().instance, "short-lived");
    cases += 1;
    cases
}

/// Odd fmuResourceLocation values: every spelling of a local file URI finds the
/// parameter file; anything else falls back to Table I with a note (which a drive
/// FMU's GUID then refuses: Table I is the torque FMU); a location whose file cannot
/// be read is refused with the reason. Never a crash.
pub fn resource_locations() -> usize {
    on_all(resource_locations_on)
}

/// [`resource_locations`] for the FMU of `rig`'s drive, packed with `rig`'s file and m1 = 0.05 kg.
pub fn resource_locations_on(rig: &Rig) -> usize {
    let mut cases = 0;
    let dir = tempfile::tempdir().unwrap();
    let res = dir.path().join("res dir ü");
    std::fs::create_dir(&res).unwrap();
    let toml = format!("{}m1 = 0.05\n", rig.toml);
    std::fs::write(res.join("parameters.toml"), &toml).unwrap();
    let guid = furuta_fmu::guid_for(&Defaults::from_file(&ParameterFile::with_current_from_toml_str(&toml).unwrap()));
    let path = res.to_str().unwrap().to_string();
    let encode_all = |s: &str, upper: bool| -> String {
        // Every byte but the slashes, which would otherwise read as part of a host name.
        s.bytes()
            .map(|b| match (b, upper) {
                (b'/', _) => "/".to_string(),
                (_, true) => format!("%{b:02X}"),
                (_, false) => format!("%{b:02x}"),
            })
            .collect()
    };
    let encode_some = |s: &str| s.replace(' ', "%20").replace('ü', "%C3%BC");
    let m1 = |loc: Option<&str>| -> Result<f64, String> {
        let opts =
            InstantiateOptions { resource_location: loc.map(str::to_string), guid: guid.clone(), ..Default::default() };
        match Instance::with(opts) {
            Ok(inst) => {
                assert_eq!(inst.setup(None, 0.0, None), OK);
                assert_eq!(inst.enter_init(), OK);
                Ok(inst.real(&["m1"])[0])
            }
            Err(log) => Err(log.last().text),
        }
    };
    let finds = [
        format!("file:{path}"),
        format!("file:{path}/"),
        format!("file://{path}"),
        format!("file://{path}/"),
        format!("file://localhost{path}"),
        format!("file://LOCALHOST{path}/"),
        format!("FILE://{path}"),
        format!("file:{}", encode_some(&path)),
        format!("file://{}", encode_all(&path, true)),
        format!("file://{}/", encode_all(&path, false)),
        format!("file://{}/./", path),
        format!("file://{}/../{}", path, res.file_name().unwrap().to_str().unwrap()),
    ];
    for loc in &finds {
        assert_eq!(m1(Some(loc)), Ok(0.05), "{loc}");
        cases += 1;
    }
    let defaults = [
        None,
        Some(String::new()),
        Some("file:".into()),
        Some("file:/".into()),
        Some("file://".into()),
        Some("file:///".into()),
        Some("file:relative/resources".into()),
        Some("file:./resources".into()),
        Some("resources".into()),
        Some(path.clone()),
        Some("https://example.invalid/resources/".into()),
        Some(format!("file://otherhost{path}")),
        Some(format!("file:{path}%")),
        Some(format!("file:{path}%zz")),
        Some(format!("file:{}%FF", path)),
        Some("C:\\Temp\\resources".into()),
        Some("file:///C:/Temp/resources".into()),
        Some("\u{1F600}".into()),
    ];
    for loc in &defaults {
        match rig.kind {
            DriveKind::Torque => assert_eq!(m1(loc.as_deref()), Ok(0.038), "{loc:?}: Table I"),
            _ => {
                let e = m1(loc.as_deref()).expect_err("Table I is not a drive FMU");
                assert!(e.starts_with("fmi2Instantiate") && e.contains("fmuGUID"), "{loc:?}: {e}");
            }
        }
        cases += 1;
    }
    // A location the file system cannot read: refused, naming it.
    let a_file = dir.path().join("not-a-dir");
    std::fs::write(&a_file, "").unwrap();
    for loc in
        [format!("file://{}", a_file.display()), format!("file:{path}%00x"), format!("file:///{}", "d/".repeat(3000))]
    {
        let e = m1(Some(&loc)).expect_err(&loc);
        assert!(e.starts_with("fmi2Instantiate") && e.contains("parameters.toml"), "{loc}: {e}");
        cases += 1;
    }
    cases
}

/// `cycles` cycles of fmi2Instantiate/fmi2FreeInstance of each FMU of [`Rig::all`] (with
/// logging on and an FMU state taken and freed each time); returns the growth of the
/// resident set in bytes (from /proc/self/statm) over them, after a warm-up.
pub fn instantiate_free_cycles(cycles: u32) -> i64 {
    let rigs = Rig::all();
    let cycle = || {
        for rig in &rigs {
            let inst = rig.instance();
            assert_eq!(inst.set_real_vr(&[INPUT], &[0.1]), OK);
            let (_, mut s) = inst.get_fmu_state();
            assert_eq!(inst.free_fmu_state(&mut s), OK);
            assert_eq!(inst.get_real_vr(&[9999]).0, ERROR, "an error, so a logged message");
        }
    };
    for _ in 0..cycles / 10 {
        cycle();
    }
    let before = resident_bytes();
    for _ in 0..cycles {
        cycle();
    }
    resident_bytes() - before
}

/// The resident set size of this process in bytes.
pub fn resident_bytes() -> i64 {
    let statm = std::fs::read_to_string("/proc/self/statm").unwrap();
    let pages: i64 = statm.split_whitespace().nth(1).unwrap().parse().unwrap();
    // SAFETY: sysconf has no preconditions.
    let page = unsafe {
        sysconf(30 /* _SC_PAGESIZE on Linux */)
    };
    pages * page
}

unsafe extern "C" {
    fn sysconf(name: c_int) -> i64;
}
