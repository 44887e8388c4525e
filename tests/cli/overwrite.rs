//! No command replaces one of its own inputs: an output path that is a log or parameter file
//! it reads (by any spelling, or through a link) is refused with exit 2, and the input stays
//! byte for byte as it was.

use std::path::Path;
use std::process::{Command, Output};

fn furuta(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_furuta")).current_dir(dir).args(args).output().unwrap()
}

/// Runs `args` in `dir` and checks that it is refused naming `input`, which stays unchanged.
fn refused(dir: &Path, args: &[&str], input: &str) {
    let before = std::fs::read(dir.join(input)).unwrap();
    let out = furuta(dir, args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(err.contains("is an input of this command") && err.contains("refusing to overwrite"), "{args:?}: {err}");
    assert_eq!(std::fs::read(dir.join(input)).unwrap(), before, "{args:?} changed {input}");
}

#[test]
fn an_output_that_is_an_input_is_refused_in_every_command() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    assert!(furuta(d, &["synth", "--duration", "2", "-o", "log.csv"]).status.success());
    assert!(furuta(d, &["identify", "log.csv", "--params-out", "rig.toml", "--quiet"]).status.success());
    #[cfg(unix)]
    std::os::unix::fs::symlink(d.join("log.csv"), d.join("link.csv")).unwrap();
    refused(d, &["identify", "log.csv", "--json", "log.csv", "--quiet"], "log.csv");
    refused(d, &["identify", "./log.csv", "--params-out", "log.csv", "--quiet"], "log.csv");
    #[cfg(unix)]
    refused(d, &["identify", "log.csv", "--json", "link.csv", "--quiet"], "log.csv");
    refused(d, &["identify", "log.csv", "--params", "rig.toml", "--params-out", "rig.toml", "--quiet"], "rig.toml");
    refused(d, &["validate", "log.csv", "--params", "rig.toml", "--json", "rig.toml"], "rig.toml");
    refused(d, &["validate", "log.csv", "--params", "rig.toml", "--json", "log.csv"], "log.csv");
    refused(d, &["simulate", "--params", "rig.toml", "-o", "rig.toml"], "rig.toml");
    refused(d, &["synth", "--params", "rig.toml", "-o", "./rig.toml"], "rig.toml");
    refused(d, &["fmu", "--params", "rig.toml", "-o", "rig.toml"], "rig.toml");
    refused(d, &["linearize", "--params", "rig.toml", "--json", "rig.toml"], "rig.toml");
    // Another output path works as before.
    assert!(furuta(d, &["identify", "log.csv", "--json", "fit.json", "--quiet"]).status.success());
    assert!(d.join("fit.json").exists());
}
