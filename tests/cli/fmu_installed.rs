//! A copied or installed `furuta` (outside the source tree, run from another folder) packs
//! FMUs that load and instantiate: the FMU library is built into the program. Each FMU's
//! GUID follows its start values, every one instantiates, and a GUID of another interface
//! is refused at fmi2Instantiate. `demo` writes its folder whole or leaves it as it was.

use super::{p, text};
use libloading::Library;
use std::ffi::{CString, c_char, c_int, c_uint, c_void};
use std::io::{Cursor, Read};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// `furuta` copied into `<dir>/bin/`, as `cp target/release/furuta ~/bin` would.
fn install(dir: &Path) -> PathBuf {
    let bin = dir.join("bin");
    std::fs::create_dir(&bin).unwrap();
    let exe = bin.join("furuta");
    std::fs::copy(env!("CARGO_BIN_EXE_furuta"), &exe).unwrap();
    exe
}

/// Runs the installed program with `args` in the folder `cwd`.
///
/// A process that another test thread forks while [`install`] still holds the copy open for
/// writing keeps that descriptor until it execs, and for that moment the copy cannot be run
/// ("Text file busy"): such a start is tried again.
fn run_in(exe: &Path, cwd: &Path, args: &[&str]) -> Output {
    let mut tries = 0;
    loop {
        match Command::new(exe).args(args).current_dir(cwd).output() {
            Err(e) if e.kind() == std::io::ErrorKind::ExecutableFileBusy && tries < 50 => {
                tries += 1;
                std::thread::sleep(std::time::Duration::from_millis(20));
            }
            result => return result.unwrap(),
        }
    }
}

/// An unpacked FMU: its description, its binary and its resources folder.
struct Unpacked {
    xml: String,
    binary: PathBuf,
    resources: PathBuf,
}

fn unpack(fmu: &Path, into: &Path) -> Unpacked {
    let mut zip = zip::ZipArchive::new(Cursor::new(std::fs::read(fmu).unwrap())).unwrap();
    let mut read = |name: &str| {
        let mut bytes = Vec::new();
        zip.by_name(name)
            .unwrap_or_else(|e| panic!("{name} in {}: {e}", fmu.display()))
            .read_to_end(&mut bytes)
            .unwrap();
        bytes
    };
    let resources = into.join("resources");
    std::fs::create_dir_all(&resources).unwrap();
    std::fs::write(resources.join("parameters.toml"), read("resources/parameters.toml")).unwrap();
    let binary = into.join("Furuta.so");
    std::fs::write(&binary, read("binaries/linux64/Furuta.so")).unwrap();
    let xml = String::from_utf8(read("modelDescription.xml")).unwrap();
    Unpacked { xml, binary, resources }
}

/// The `guid` attribute of a modelDescription.xml.
fn guid_of(xml: &str) -> String {
    let at = xml.find("guid=\"").expect("a guid attribute") + 6;
    xml[at..at + xml[at..].find('"').unwrap()].to_string()
}

type Instantiate = unsafe extern "C" fn(
    *const c_char,
    c_int,
    *const c_char,
    *const c_char,
    *const c_void,
    c_int,
    c_int,
) -> *mut c_void;
type GetInteger = unsafe extern "C" fn(*mut c_void, *const c_uint, usize, *mut c_int) -> c_int;
type FreeInstance = unsafe extern "C" fn(*mut c_void);
type EnterInitializationMode = unsafe extern "C" fn(*mut c_void) -> c_int;

/// Loads the FMU's binary and instantiates it for Co-Simulation with `guid` and its resources:
/// `Some(cpr0, cpr1)` read back from the instance, or `None` if fmi2Instantiate refused.
fn instantiate(fmu: &Unpacked, guid: &str) -> Option<[i32; 2]> {
    // SAFETY: the FMU's binary runs no initialisers beyond Rust's std.
    let lib = unsafe { Library::new(&fmu.binary) }.unwrap();
    // SAFETY: the symbols have the FMI 2.0 signatures of the types above.
    let (inst, init, get, free) = unsafe {
        (
            *lib.get::<Instantiate>(b"fmi2Instantiate\0").unwrap(),
            *lib.get::<EnterInitializationMode>(b"fmi2EnterInitializationMode\0").unwrap(),
            *lib.get::<GetInteger>(b"fmi2GetInteger\0").unwrap(),
            *lib.get::<FreeInstance>(b"fmi2FreeInstance\0").unwrap(),
        )
    };
    let name = CString::new("installed").unwrap();
    let guid = CString::new(guid).unwrap();
    let location = CString::new(format!("file://{}", fmu.resources.display())).unwrap();
    // SAFETY: NUL-terminated strings; NULL callbacks are allowed by this FMU (it logs nowhere then).
    let c = unsafe { inst(name.as_ptr(), 1, guid.as_ptr(), location.as_ptr(), std::ptr::null(), 0, 0) };
    if c.is_null() {
        return None;
    }
    let vr = |name: &str| furuta_fmu::variables().iter().find(|v| v.name == name).unwrap().value_reference;
    let vrs = [vr("cpr0"), vr("cpr1")];
    let mut cpr = [0; 2];
    // SAFETY: a live instance; two value references and room for two values.
    let status = unsafe { [init(c), get(c, vrs.as_ptr(), 2, cpr.as_mut_ptr())] };
    // SAFETY: the instance is not used afterwards.
    unsafe { free(c) };
    assert_eq!(status, [0, 0], "fmi2EnterInitializationMode, fmi2GetInteger");
    Some(cpr)
}

#[test]
fn a_copied_program_run_elsewhere_packs_an_fmu_that_instantiates() {
    let dir = tempfile::tempdir().unwrap();
    let exe = install(dir.path());
    let cwd = dir.path().join("work");
    std::fs::create_dir(&cwd).unwrap();
    let out = run_in(&exe, &cwd, &["fmu", "-o", "x.fmu"]);
    assert!(out.status.success(), "{}", text(&out));
    assert!(text(&out).contains("wrote x.fmu (the FMU library built into this program)"), "{}", text(&out));
    let bin: Vec<_> = std::fs::read_dir(dir.path().join("bin")).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(bin, ["furuta"], "nothing but the program beside it");

    let fmu = unpack(&cwd.join("x.fmu"), &dir.path().join("unpacked"));
    let guid = guid_of(&fmu.xml);
    assert_eq!(guid, furuta_fmu::guid(), "the Table I FMU keeps the GUID of interface revision 3");
    assert_eq!(instantiate(&fmu, &guid), Some([500, 1024]));

    // `--library FILE` still packs the file given, and names it.
    let library = dir.path().join("unpacked/Furuta.so");
    let out = run_in(&exe, &cwd, &["fmu", "--library", p(&library), "-o", "y.fmu"]);
    assert!(out.status.success(), "{}", text(&out));
    assert!(text(&out).contains(&format!("(library {})", library.display())), "{}", text(&out));
}

#[test]
fn fmus_with_other_start_values_get_other_guids_and_all_instantiate() {
    let dir = tempfile::tempdir().unwrap();
    let exe = install(dir.path());
    let cwd = dir.path();
    std::fs::write(cwd.join("friction.toml"), "b0 = 1e-4\n").unwrap();
    std::fs::write(cwd.join("encoders.toml"), "b0 = 1e-4\ncpr0 = 250\ncpr1 = 2048\n").unwrap();
    let mut guids = Vec::new();
    for (name, params, cpr) in [
        ("table1", None, [500, 1024]),
        ("friction", Some("friction.toml"), [500, 1024]),
        ("encoders", Some("encoders.toml"), [250, 2048]),
    ] {
        let file = format!("{name}.fmu");
        let mut args = vec!["fmu", "-o", file.as_str()];
        args.extend(params.iter().flat_map(|p| ["--params", *p]));
        let out = run_in(&exe, cwd, &args);
        assert!(out.status.success(), "{name}: {}", text(&out));
        let fmu = unpack(&cwd.join(&file), &cwd.join(name));
        let guid = guid_of(&fmu.xml);
        assert_eq!(instantiate(&fmu, &guid), Some(cpr), "{name} instantiates with its own GUID and encoders");
        assert!(fmu.xml.contains(&format!("<Integer min=\"1\" start=\"{}\"/>", cpr[0])), "{name}: cpr0 start");
        // A GUID of another interface (its structural part changed) is refused.
        let flipped = if &guid[1..2] == "0" { "1" } else { "0" };
        let tampered = format!("{{{flipped}{}", &guid[2..]);
        assert_eq!(instantiate(&fmu, &tampered), None, "{name}: tampered GUID {tampered} accepted");
        assert_eq!(instantiate(&fmu, "{00000000-0000-0000-0000-000000000000}"), None);
        guids.push(guid);
    }
    assert!(guids[0] != guids[1] && guids[1] != guids[2] && guids[0] != guids[2], "{guids:?}");
}

/// The folders and files in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

#[test]
fn a_failing_demo_leaves_nothing_half_made() {
    let dir = tempfile::tempdir().unwrap();
    let exe = install(dir.path());
    let cwd = dir.path().join("work");
    std::fs::create_dir(&cwd).unwrap();

    // The parent of --out is a file: refused, nothing created.
    std::fs::write(cwd.join("notes.txt"), "mine\n").unwrap();
    let out = run_in(&exe, &cwd, &["demo", "--out", "notes.txt/out"]);
    assert!(!out.status.success());
    assert!(text(&out).contains("notes.txt is a file, not a folder"), "{}", text(&out));
    assert_eq!(names(&cwd), ["notes.txt"]);

    // A library that is not the FMU's fails the demo inside its staging folder: nothing is left.
    std::fs::write(cwd.join("libz.so"), b"\x7fELF some other library").unwrap();
    let out = run_in(&exe, &cwd, &["demo", "--out", "new/out", "--library", "libz.so"]);
    assert!(!out.status.success());
    assert!(text(&out).contains("libz.so is not the FMU library"), "{}", text(&out));
    std::fs::remove_file(cwd.join("libz.so")).unwrap();
    assert_eq!(names(&cwd), ["notes.txt"], "neither new/out nor a staging folder");

    // An existing folder whose name for one of the demo's files is taken by a folder:
    // the demo fails after its work, and the folder keeps exactly what it had.
    let mine = cwd.join("mine");
    std::fs::create_dir_all(mine.join("fit.json")).unwrap();
    std::fs::write(mine.join("data.csv"), "t,tau\n").unwrap();
    let out = run_in(&exe, &cwd, &["demo", "--out", "mine"]);
    assert!(!out.status.success(), "{}", text(&out));
    assert!(text(&out).contains("fit.json is a folder"), "{}", text(&out));
    assert_eq!(names(&mine), ["data.csv", "fit.json"]);
    assert_eq!(std::fs::read_to_string(mine.join("data.csv")).unwrap(), "t,tau\n");
    assert_eq!(names(&cwd), ["mine", "notes.txt"], "no staging folder left");

    // Without the obstacle it writes everything beside the user's file.
    std::fs::remove_dir(mine.join("fit.json")).unwrap();
    let out = run_in(&exe, &cwd, &["demo", "--out", "mine"]);
    assert!(out.status.success(), "{}", text(&out));
    let shown = String::from_utf8_lossy(&out.stdout);
    assert!(shown.contains("drive = \"current\" | \"voltage\"") && shown.contains("resources/rigs/"), "{shown}");
    let written = names(&mine);
    for f in ["Furuta.fmu", "data.csv", "fit.json", "paper_experiment.csv", "synthetic_log.csv"] {
        assert!(written.contains(&f.to_string()), "{f} in {written:?}");
    }
    assert_eq!(names(&cwd), ["mine", "notes.txt"], "no staging folder left");
}
