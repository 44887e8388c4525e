//! Malformed parameter files: `Parameters::from_toml_str` answers each with a
//! [`ModelError::ParameterFile`] at a line and column, `furuta identify
//! --params` exits 2 naming the file, and a bounded random-mutation fuzz finds
//! no input that panics.

use super::mutate;
use furuta_model::{ModelError, Parameters, table1};
use std::process::Command;

fn located(text: &str) -> (usize, usize, String) {
    match Parameters::from_toml_str(text) {
        Err(ModelError::ParameterFile { line, column, message }) => (line, column, message),
        other => panic!("expected a located error for {text:?}, got {other:?}"),
    }
}

#[test]
fn catalogue_of_bad_parameter_files_is_located() {
    let cases: [(&str, (usize, usize), &str); 9] = [
        ("I0 = 5e-4\nJ1 = \n", (2, 6), ""),
        ("I0 = 5e-4\nI0 = 6e-4\n", (2, 1), "duplicate"),
        ("m1 = \"heavy\"\n", (1, 6), ""),
        ("m1 = nan\n", (1, 6), "m1"),
        ("b0 = -inf\n", (1, 6), "b0"),
        ("l1 = 1e400\n", (1, 6), ""),
        ("[rig]\nI0 = 5e-4\n", (1, 2), "rig"),
        ("g = [9.81]\n", (1, 5), ""),
        ("\u{feff}I0 = 5e-4\nl1 = 0\n", (2, 6), "l1"),
    ];
    for (text, (line, column), words) in cases {
        let (l, c, message) = located(text);
        assert_eq!((l, c), (line, column), "{text:?}: {message}");
        assert!(message.contains(words), "{text:?}: {message}");
    }
}

#[test]
fn empty_file_and_comments_only_are_table1() {
    assert_eq!(Parameters::from_toml_str("").unwrap(), table1());
    assert_eq!(Parameters::from_toml_str("# nothing\r\n\r\n").unwrap(), table1());
}

#[test]
fn identify_with_a_bad_parameter_file_exits_2_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let params = dir.path().join("bad.toml");
    std::fs::write(&params, "I0 = 5e-4\nfc0 = -1\n").unwrap();
    let log = dir.path().join("log.csv");
    let out = Command::new(env!("CARGO_BIN_EXE_furuta"))
        .args(["synth", "--duration", "1", "-o", log.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success());
    let json = dir.path().join("fit.json");
    let out = Command::new(env!("CARGO_BIN_EXE_furuta"))
        .args(["identify", "-q", "--method", "ls", log.to_str().unwrap(), "--params", params.to_str().unwrap()])
        .args(["--json", json.to_str().unwrap()])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("bad.toml") && stderr.contains("line 2, column 7"), "{stderr}");
    assert!(!json.exists());
}

/// Random mutations of valid parameter files (seeded, a fixed count of
/// executions): no panic; an accepted file is valid, and a rejected one is a
/// located parameter-file error within the text.
#[test]
fn fuzz_parameter_file_reader_never_panics_and_locates_errors() {
    let seeds = [
        table1().to_toml_string().into_bytes(),
        b"I0 = 5e-4\nb0 = 1e-4 # viscous\nfc1 = 0\n".to_vec(),
        "# \u{e9}t\u{e9}\nJ1 = 2.2e-4\r\nl1 = 0.13\r\n".as_bytes().to_vec(),
    ];
    let stats = mutate::run(0x7011_0002, 100_000, &seeds, |input, _| {
        let text = String::from_utf8_lossy(input);
        match Parameters::from_toml_str(&text) {
            Ok(p) => {
                assert!(p.validate().is_ok(), "accepted invalid parameters {p:?}");
                true
            }
            Err(ModelError::ParameterFile { line, column, message }) => {
                let lines = text.split('\n').count();
                assert!(
                    (1..=lines).contains(&line) && column >= 1,
                    "line {line}, column {column} of {lines} lines: {message}"
                );
                assert!(!message.is_empty());
                false
            }
            Err(other) => panic!("not a parameter-file error: {other:?}"),
        }
    });
    eprintln!("parameter file fuzz: {stats}");
    assert_eq!(stats.executions, 100_000);
}

#[test]
fn the_fmus_encoder_keys_are_accepted_checked_and_become_the_fmus_start_values() {
    use std::io::Read;
    let dir = tempfile::tempdir().unwrap();
    let run = |text: &str, args: &[&str]| {
        let params = dir.path().join("p.toml");
        std::fs::write(&params, text).unwrap();
        Command::new(env!("CARGO_BIN_EXE_furuta")).args(args).arg("--params").arg(&params).output().unwrap()
    };
    // Every command that reads a parameter file takes them (the model has no encoders).
    let out = run("b0 = 1e-4\ncpr0 = 250\ncpr1 = 4096\n", &["simulate", "--stop", "0.1"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // `furuta fmu` writes them as the start values of cpr0/cpr1 and into the baked file.
    let fmu = dir.path().join("F.fmu");
    let out = run("b0 = 1e-4\ncpr0 = 250\ncpr1 = 4096\n", &["fmu", "-o", fmu.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&fmu).unwrap()).unwrap();
    let mut xml = String::new();
    zip.by_name("modelDescription.xml").unwrap().read_to_string(&mut xml).unwrap();
    for (name, start) in [("cpr0", 250), ("cpr1", 4096)] {
        let at = xml.find(&format!("name=\"{name}\"")).unwrap();
        let element = &xml[at..at + xml[at..].find("</ScalarVariable>").unwrap()];
        assert!(element.contains(&format!("start=\"{start}\"")), "{element}");
    }
    let mut baked = String::new();
    zip.by_name("resources/parameters.toml").unwrap().read_to_string(&mut baked).unwrap();
    let file = furuta_model::ParameterFile::from_toml_str(&baked).unwrap();
    assert_eq!((file.cpr, file.parameters.b0), ([Some(250), Some(4096)], 1e-4));
    // A resolution that is not a whole number of lines ≥ 1 is refused at its line and column.
    for (text, line) in [("cpr0 = 0\n", 1), ("b0 = 0\ncpr1 = 512.5\n", 2), ("cpr1 = -4\n", 1)] {
        let out = run(text, &["fmu", "-o", fmu.to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{text:?}: {stderr}");
        assert!(stderr.contains(&format!("line {line}")), "{text:?}: {stderr}");
    }
    let out = run("cpr0 = 0\n", &["simulate"]);
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("invalid cpr0 = 0"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
