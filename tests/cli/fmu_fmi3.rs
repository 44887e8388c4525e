//! `furuta fmu --fmi-version 3`: an FMI 3.0 FMU with Co-Simulation and Model Exchange, its
//! zip laid out as FMI 3.0 prescribes (binaries/x86_64-linux), the same library and GUID as
//! the FMI 2.0 FMU, drive FMUs from a parameter file, `--variables` with FMI 3.0's type names;
//! any other version is refused without writing a file.
#![allow(clippy::unwrap_used)] // a test fails loudly on purpose
use crate::{furuta, ok, p, text};
use std::io::Read;

fn entries(fmu: &std::path::Path) -> Vec<String> {
    let zip = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
    let mut names: Vec<String> = zip.file_names().map(str::to_string).collect();
    names.sort();
    names
}

fn read(fmu: &std::path::Path, name: &str) -> Vec<u8> {
    let mut zip = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
    let mut bytes = Vec::new();
    zip.by_name(name).unwrap().read_to_end(&mut bytes).unwrap();
    bytes
}

fn attribute<'a>(xml: &'a str, name: &str) -> &'a str {
    let at = xml.find(&format!(" {name}=\"")).unwrap_or_else(|| panic!("no {name}")) + name.len() + 3;
    &xml[at..at + xml[at..].find('"').unwrap()]
}

#[test]
fn fmi_version_3_writes_an_fmi3_fmu_with_the_fmi2_library_and_guid() {
    let dir = tempfile::tempdir().unwrap();
    let (fmu3, fmu2) = (dir.path().join("Furuta3.fmu"), dir.path().join("Furuta.fmu"));
    let out = furuta(&["fmu", "--fmi-version", "3", "-o", p(&fmu3)]);
    ok(&out);
    assert!(String::from_utf8_lossy(&out.stderr).contains("wrote"), "{}", text(&out));
    ok(&furuta(&["fmu", "-o", p(&fmu2)]));
    assert_eq!(
        entries(&fmu3),
        [
            "binaries/x86_64-linux/Furuta.so",
            "documentation/index.html",
            "modelDescription.xml",
            "resources/parameters.toml"
        ]
    );
    assert!(entries(&fmu2).contains(&"binaries/linux64/Furuta.so".to_string()), "the default stays FMI 2.0");
    assert_eq!(
        read(&fmu3, "binaries/x86_64-linux/Furuta.so"),
        read(&fmu2, "binaries/linux64/Furuta.so"),
        "one library for both versions"
    );
    let xml3 = String::from_utf8(read(&fmu3, "modelDescription.xml")).unwrap();
    let xml2 = String::from_utf8(read(&fmu2, "modelDescription.xml")).unwrap();
    assert_eq!(attribute(&xml3, "fmiVersion"), "3.0");
    assert_eq!(attribute(&xml2, "fmiVersion"), "2.0");
    assert_eq!(attribute(&xml3, "instantiationToken"), attribute(&xml2, "guid"));
    assert!(xml3.contains("<ModelExchange ") && xml3.contains("<CoSimulation "));
    assert!(xml3.contains("<Float64 name=\"theta0\"") && xml3.contains("<Int32 name=\"counts0\""));
    assert!(xml3.contains("<ContinuousStateDerivative ") && xml3.contains("<InitialUnknown "));
    assert_eq!(read(&fmu3, "resources/parameters.toml"), read(&fmu2, "resources/parameters.toml"));
    let html = String::from_utf8(read(&fmu3, "documentation/index.html")).unwrap();
    assert!(html.contains("FMI 3.0") && html.contains("Float64"), "{html}");
    ok(&furuta(&["fmu", "--fmi-version", "2", "-o", p(&dir.path().join("Two.fmu"))]));
    assert_eq!(std::fs::read(dir.path().join("Two.fmu")).unwrap(), std::fs::read(&fmu2).unwrap());
}

#[test]
fn a_drive_fmu_in_fmi3_has_its_drive_and_the_fmi2_drive_fmus_token() {
    let dir = tempfile::tempdir().unwrap();
    let rig = dir.path().join("rig.toml");
    std::fs::write(&rig, "drive = \"voltage\"\nkm = 0.05\nRm = 2\nv_max = 12\n").unwrap();
    let (fmu3, fmu2) = (dir.path().join("V3.fmu"), dir.path().join("V2.fmu"));
    ok(&furuta(&["fmu", "--fmi-version", "3", "--params", p(&rig), "-o", p(&fmu3)]));
    ok(&furuta(&["fmu", "--params", p(&rig), "-o", p(&fmu2)]));
    let xml3 = String::from_utf8(read(&fmu3, "modelDescription.xml")).unwrap();
    let xml2 = String::from_utf8(read(&fmu2, "modelDescription.xml")).unwrap();
    assert_eq!(attribute(&xml3, "instantiationToken"), attribute(&xml2, "guid"));
    assert!(xml3.contains("<Float64 name=\"voltage\"") && xml3.contains("<Float64 name=\"current\""));
    assert!(xml3.contains("name=\"Rm\"") && xml3.contains("start=\"2\""));
}

#[test]
fn variables_are_listed_with_fmi3_type_names() {
    let out = furuta(&["fmu", "--variables", "--fmi-version", "3"]);
    ok(&out);
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(table.contains("| `theta0` |") && table.contains("| Float64 |") && table.contains("| Int32 |"), "{table}");
    assert!(!table.contains("| Real |"), "{table}");
    let two = furuta(&["fmu", "--variables"]);
    ok(&two);
    let two = String::from_utf8_lossy(&two.stdout);
    assert_eq!(two.lines().count(), table.lines().count(), "the same variables");
    assert!(two.contains("| Real |"));
}

#[test]
fn another_fmi_version_is_refused_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    for bad in ["1", "4", "3.0", "two", ""] {
        let out_path = dir.path().join("x.fmu");
        let out = furuta(&["fmu", "--fmi-version", bad, "-o", p(&out_path)]);
        assert_eq!(out.status.code(), Some(2), "{bad}: {}", text(&out));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("--fmi-version") && err.contains("possible values: 2, 3"), "{bad}: {err}");
        assert!(!out_path.exists(), "{bad}: a file was written");
    }
}
