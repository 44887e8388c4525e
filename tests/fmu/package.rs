//! `furuta_fmu_pack::pack` packs the built library into an archive that an importer can
//! unpack and run: the binary under binaries/linux64/Furuta.so, the XML's start
//! values equal to the parameters the unpacked instance starts with; `furuta fmu`
//! writes that archive as an ordinary file, whole or not at all.

#![allow(clippy::unwrap_used)] // a test fails loudly on purpose

use crate::support::fmu;
use fmu::{Instance, InstantiateOptions, OK};
use std::io::{Cursor, Read};

fn start_value(xml: &str, name: &str) -> f64 {
    let at = xml.find(&format!("name=\"{name}\"")).unwrap_or_else(|| panic!("{name} in XML"));
    let rest = &xml[at..];
    let rest = &rest[rest.find("start=\"").unwrap() + 7..];
    rest[..rest.find('"').unwrap()].parse().unwrap()
}

#[test]
fn the_packed_fmu_unpacks_and_runs_with_its_baked_parameters() {
    let dir = tempfile::tempdir().unwrap();
    let mut params = furuta_model::table1();
    params.m1 = 0.041;
    params.b0 = 3e-4;
    params.fc1 = 1.5e-4;
    let library = fmu::library_path();
    let fmu = furuta_fmu_pack::pack(&library, params).unwrap();

    let mut zip = zip::ZipArchive::new(Cursor::new(fmu)).unwrap();
    let mut so = Vec::new();
    zip.by_name("binaries/linux64/Furuta.so").unwrap().read_to_end(&mut so).unwrap();
    assert_eq!(so, std::fs::read(&library).unwrap(), "the binary is the built library");
    let mut xml = String::new();
    zip.by_name("modelDescription.xml").unwrap().read_to_string(&mut xml).unwrap();
    // The GUID follows the start values: not the Table I FMU's, with its structural part.
    let guid = furuta_fmu::guid_for(&furuta_fmu::Defaults::from(params));
    assert!(xml.contains(&format!("guid=\"{guid}\"")));
    assert_ne!(guid, furuta_fmu::guid());
    assert!(furuta_fmu::structure_matches(&guid));
    let resources = dir.path().join("unpacked/resources");
    std::fs::create_dir_all(&resources).unwrap();
    let mut toml = String::new();
    zip.by_name("resources/parameters.toml").unwrap().read_to_string(&mut toml).unwrap();
    std::fs::write(resources.join("parameters.toml"), toml).unwrap();

    // An importer that sets no start values gets the XML's start values anyway.
    let uri = format!("file://{}", resources.display());
    let inst = Instance::with(InstantiateOptions { resource_location: Some(uri), ..Default::default() }).unwrap();
    assert_eq!(inst.setup(None, 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    for p in furuta_model::PARAMETERS {
        let inside = inst.real(&[p.name])[0];
        assert_eq!(inside, start_value(&xml, p.name), "{}", p.name);
        assert_eq!(inside, params.get(p.name).unwrap(), "{}", p.name);
    }
    for (name, v) in [("theta0", 0.0), ("omega0", 0.0), ("theta1", std::f64::consts::PI), ("omega1", 0.0), ("tau", 0.0)]
    {
        assert_eq!(start_value(&xml, name), v, "{name}");
        assert_eq!(inst.real(&[name])[0], v, "{name}");
    }
    assert_eq!(inst.integer(&["cpr0", "cpr1"]), [500, 1024]);
    assert_eq!(start_value(&xml, "cpr0"), 500.0);
}

#[test]
fn the_command_writes_the_packed_archive_readable_by_others_or_nothing() {
    use std::os::unix::fs::PermissionsExt;
    use std::process::Command;
    let dir = tempfile::tempdir().unwrap();
    let library = fmu::library_path();
    let out = dir.path().join("Furuta.fmu");
    let run = |library: &std::path::Path| {
        Command::new(env!("CARGO_BIN_EXE_furuta"))
            .args(["fmu", "--library"])
            .arg(library)
            .arg("-o")
            .arg(&out)
            .output()
            .unwrap()
    };
    let done = run(&library);
    assert!(done.status.success(), "{}", String::from_utf8_lossy(&done.stderr));
    assert_eq!(std::fs::read(&out).unwrap(), furuta_fmu_pack::pack(&library, furuta_model::table1()).unwrap());
    // An ordinary file's mode (0644 before the umask), not a temporary file's private 0600.
    let mode = std::fs::metadata(&out).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode & 0o044, 0o044, "mode {mode:o}");
    let leftovers = std::fs::read_dir(dir.path()).unwrap().count();
    assert_eq!(leftovers, 1, "no temporary file left beside the FMU");

    std::fs::remove_file(&out).unwrap();
    let other = dir.path().join("libother.so");
    std::fs::write(&other, b"\x7fELF some other library").unwrap();
    let refused = run(&other);
    assert!(!refused.status.success());
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert!(
        stderr.contains("is not the FMU library (no ELF header, or no fmi2Instantiate/fmi2DoStep in it)"),
        "{stderr}"
    );
    assert!(!out.exists(), "a refused library leaves no output");
}
