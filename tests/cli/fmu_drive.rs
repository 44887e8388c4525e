//! `furuta fmu --params rig.toml` with a drive: the FMU's input is the drive's command
//! (`voltage` [V] or `current_command` [A]), the drive's parameters are variables with the
//! file's values as start values, the motor current and the torque are outputs, and the
//! GUID's structural part is the drive's own; the torque FMU keeps its interface. A motor
//! inductance (Lm > 0) or a current loop of finite bandwidth (wc > 0) makes the motor current
//! the fifth continuous state; a file the FMU cannot use is refused naming the file and key.
#![allow(clippy::unwrap_used)] // a test fails loudly on purpose
use crate::{furuta, ok, p, text};
use std::io::Read;

/// Packs an FMU with the parameter file `toml` (none: Table I) and returns its
/// modelDescription.xml and resources/parameters.toml.
fn pack(dir: &std::path::Path, name: &str, toml: Option<&str>) -> (String, String) {
    let fmu = dir.join(format!("{name}.fmu"));
    let mut args = vec!["fmu", "-o", p(&fmu)];
    let rig = dir.join(format!("{name}.toml"));
    if let Some(toml) = toml {
        std::fs::write(&rig, toml).unwrap();
        args.extend(["--params", p(&rig)]);
    }
    ok(&furuta(&args));
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&fmu).unwrap()).unwrap();
    let mut xml = String::new();
    zip.by_name("modelDescription.xml").unwrap().read_to_string(&mut xml).unwrap();
    let mut baked = String::new();
    zip.by_name("resources/parameters.toml").unwrap().read_to_string(&mut baked).unwrap();
    (xml, baked)
}

/// The ScalarVariable element named `name`, if there is one.
fn element<'a>(xml: &'a str, name: &str) -> Option<&'a str> {
    let at = xml.find(&format!("<ScalarVariable name=\"{name}\""))?;
    Some(&xml[at..at + xml[at..].find("</ScalarVariable>")?])
}

fn guid(xml: &str) -> &str {
    let at = xml.find("guid=\"").unwrap() + 6;
    &xml[at..at + 38]
}

#[test]
fn a_voltage_rig_exports_an_fmu_driven_by_the_voltage() {
    let dir = tempfile::tempdir().unwrap();
    let (torque, _) = pack(dir.path(), "torque", None);
    let rig = "b0 = 1e-4\ndrive = \"voltage\"\nkm = 0.042\nRm = 8.4\nv_max = 10.0\n";
    let (xml, baked) = pack(dir.path(), "qube", Some(rig));
    let input = element(&xml, "voltage").unwrap();
    assert!(input.contains("valueReference=\"1\"") && input.contains("causality=\"input\""), "{input}");
    assert!(input.contains("unit=\"V\""), "{input}");
    for (name, start, unit) in [("km", "0.042", "N.m/A"), ("Rm", "8.4", "Ohm"), ("v_max", "10", "V")] {
        let e = element(&xml, name).unwrap_or_else(|| panic!("no {name}"));
        assert!(e.contains("causality=\"parameter\""), "{e}");
        assert!(e.contains(&format!("start=\"{start}\"")) && e.contains(&format!("unit=\"{unit}\"")), "{e}");
    }
    for (name, unit) in [("current", "A"), ("tau", "N.m")] {
        let e = element(&xml, name).unwrap();
        assert!(e.contains("causality=\"output\"") && e.contains(&format!("unit=\"{unit}\"")), "{e}");
    }
    assert!(element(&xml, "Lm").is_none() && element(&xml, "current_command").is_none());
    assert!(xml.contains("<Unit name=\"Ohm\">") && !torque.contains("<Unit name=\"Ohm\">"));
    // The torque FMU keeps its input and its GUID; the voltage FMU's structure is its own.
    let tau = element(&torque, "tau").unwrap();
    assert!(tau.contains("causality=\"input\"") && element(&torque, "current").is_none(), "{tau}");
    assert_eq!(guid(&torque), "{d9ce757a-eeb2-86a0-b350-287d13530914}");
    assert_ne!(&guid(&xml)[..19], &guid(&torque)[..19]);
    // The baked file carries the drive the instance reads at fmi2Instantiate.
    let file = furuta_model::ParameterFile::from_toml_str(&baked).unwrap();
    assert_eq!(file.drive, furuta_model::Drive::voltage_drive(0.042, 8.4, 10.0));
    assert_eq!(file.parameters.b0, 1e-4);
}

#[test]
fn a_current_rig_exports_an_fmu_driven_by_the_current_command() {
    let dir = tempfile::tempdir().unwrap();
    let (xml, _) = pack(dir.path(), "servo", Some("drive = \"current\"\nkm = 0.05\ni_max = 3\n"));
    let input = element(&xml, "current_command").unwrap();
    assert!(input.contains("causality=\"input\"") && input.contains("unit=\"A\""), "{input}");
    assert!(element(&xml, "i_max").unwrap().contains("start=\"3\""));
    assert!(element(&xml, "Rm").is_none() && element(&xml, "voltage").is_none());
    let (voltage, _) = pack(dir.path(), "motor", Some("drive = \"voltage\"\nkm = 0.05\nRm = 2\n"));
    assert_ne!(&guid(&xml)[..19], &guid(&voltage)[..19], "each drive has its own interface");
    // Without v_max the amplifier has no limit: the start value is xs:double's INF.
    assert!(element(&voltage, "v_max").unwrap().contains("start=\"INF\""));
}

/// The names of the state variables of a modelDescription.xml's Derivatives, in order.
fn states_of(xml: &str) -> Vec<String> {
    let names: Vec<&str> = xml.split("<ScalarVariable name=\"").skip(1).map(|s| &s[..s.find('"').unwrap()]).collect();
    let mut states = Vec::new();
    for e in xml.split("<ScalarVariable ").skip(1) {
        if let Some(at) = e.find("derivative=\"") {
            let index: usize = e[at + 12..].split('"').next().unwrap().parse().unwrap();
            states.push(names[index - 1].to_string());
        }
    }
    states
}

#[test]
fn a_motor_inductance_or_a_current_loop_exports_an_fmu_with_the_current_as_fifth_state() {
    let dir = tempfile::tempdir().unwrap();
    let (quasi, _) = pack(dir.path(), "quasi", Some("drive = \"voltage\"\nkm = 0.042\nRm = 8.4\nv_max = 10\n"));
    assert_eq!(states_of(&quasi), ["theta0", "omega0", "theta1", "omega1"]);
    let rig = "drive = \"voltage\"\nkm = 0.042\nRm = 8.4\nLm = 1.16e-3\nv_max = 10\n";
    let (xml, baked) = pack(dir.path(), "qube", Some(rig));
    assert_eq!(states_of(&xml), ["theta0", "omega0", "theta1", "omega1", "current"]);
    let lm = element(&xml, "Lm").unwrap();
    assert!(lm.contains("start=\"0.00116\"") && lm.contains("unit=\"H\""), "{lm}");
    let current = element(&xml, "current").unwrap();
    assert!(current.contains("initial=\"exact\"") && current.contains("start=\"0\""), "{current}");
    assert!(element(&xml, "der(current)").unwrap().contains("unit=\"A/s\""));
    assert_ne!(&guid(&xml)[..19], &guid(&quasi)[..19], "the five-state FMU is another interface");
    assert_eq!(furuta_model::ParameterFile::with_current_from_toml_str(&baked).unwrap().drive.parameters.lm, 1.16e-3);
    let (servo, _) = pack(dir.path(), "servo", Some("drive = \"current\"\nkm = 0.05\ni_max = 2\nwc = 200\n"));
    assert_eq!(states_of(&servo), ["theta0", "omega0", "theta1", "omega1", "current"]);
    assert!(element(&servo, "wc").unwrap().contains("start=\"200\""));
    // The shipped QUBE file with its published inductance, in FMI 3.0 too.
    let fmu = dir.path().join("q3.fmu");
    ok(&furuta(&[
        "fmu",
        "--fmi-version",
        "3",
        "--params",
        "resources/rigs/qube-servo-2-inductance.toml",
        "-o",
        p(&fmu),
    ]));
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&fmu).unwrap()).unwrap();
    let mut xml3 = String::new();
    zip.by_name("modelDescription.xml").unwrap().read_to_string(&mut xml3).unwrap();
    assert_eq!(xml3.matches("<ContinuousStateDerivative ").count(), 5, "{xml3}");
    assert!(xml3.contains("name=\"der(current)\""));
}

#[test]
fn a_drive_file_the_fmu_cannot_export_is_refused_naming_the_file_and_key() {
    let dir = tempfile::tempdir().unwrap();
    for (toml, key, line) in [
        ("drive = \"voltage\"\nkm = 0.042\nRm = 8.4\nLm = -1.16e-3\n", "Lm", "line 4"),
        ("drive = \"voltage\"\nkm = 0.042\nRm = 8.4\nwc = 200\n", "wc", "line 4"),
        ("drive = \"current\"\nkm = 0.05\nwc = nan\n", "wc", "line 3"),
    ] {
        let rig = dir.path().join("rig.toml");
        std::fs::write(&rig, toml).unwrap();
        let fmu = dir.path().join("rig.fmu");
        let out = furuta(&["fmu", "--params", p(&rig), "-o", p(&fmu)]);
        assert_eq!(out.status.code(), Some(2), "{}", text(&out));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains("rig.toml") && stderr.contains(line) && stderr.contains(key), "{toml}: {stderr}");
        assert!(!fmu.exists());
    }
}

#[test]
fn variables_with_a_drive_file_lists_the_variables_of_the_fmu_it_packs() {
    let dir = tempfile::tempdir().unwrap();
    let rig = "drive = \"voltage\"\nkm = 0.05\nRm = 2.0\nv_max = 12.0\n";
    let (xml, _) = pack(dir.path(), "v", Some(rig));
    let out = furuta(&["fmu", "--variables", "--params", p(&dir.path().join("v.toml"))]);
    ok(&out);
    let table = String::from_utf8_lossy(&out.stdout);
    let listed: Vec<&str> = table.lines().skip(2).filter_map(|l| l.split('`').nth(1)).collect();
    let mut packed = Vec::new();
    let mut rest = xml.as_str();
    while let Some(at) = rest.find("<ScalarVariable name=\"") {
        rest = &rest[at + 22..];
        packed.push(&rest[..rest.find('"').unwrap()]);
    }
    assert_eq!(listed, packed, "{table}");
    assert!(listed.contains(&"voltage") && !listed.contains(&"current_command"), "{listed:?}");
    assert!(table.contains("| `Rm` | ") && table.contains("| 2 | Ohm |"), "{table}");
    // A motor with inductance: the five-state FMU's table, with Lm and der(current).
    let lm = dir.path().join("lm.toml");
    std::fs::write(&lm, "drive = \"voltage\"\nkm = 0.05\nRm = 2.0\nLm = 1e-3\n").unwrap();
    let out = furuta(&["fmu", "--variables", "--params", p(&lm)]);
    ok(&out);
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(table.contains("| `Lm` | ") && table.contains("| `der(current)` | "), "{table}");
    // Without a file: the torque FMU's table, `tau` the input.
    let out = furuta(&["fmu", "--variables"]);
    ok(&out);
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(table.contains("| `tau` | 1 | Real | input |") && !table.contains("`voltage`"), "{}", text(&out));
}
