//! `furuta identify --profile` of drive logs as a process: the profile likelihood of a QUBE
//! voltage log (`furuta synth --params resources/rigs/qube-servo-2.toml`) of a model parameter
//! and of the drive's km, refitted through the drive's own fit, in the table, the JSON and the
//! figure; a current drive's km and wc; a parameter the fit does not estimate on its own (km of
//! a voltage log without a logged current) skipped with a note, the fit and its outputs still
//! written; drive parameters of another drive refused before the fit.

use crate::{furuta, p, text};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// The QUBE-Servo 2's parameter file (a voltage drive).
const QUBE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/resources/rigs/qube-servo-2.toml");

/// Table I with a current drive of a 200 rad/s loop.
const CURRENT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/resources/rigs/table1-current.toml");

/// The mechanical truth of the QUBE logs given to `synth --set` (km = 0.042 N·m/A and
/// Rm = 8.4 Ohm are the file's).
const SET: &str = "I0=2.3339e-4,J1=3.3282e-5,b0=1e-4,b1=1e-5,fc0=0,fc1=0";

/// The QUBE's known geometry in the fits.
const KNOWN: &str = "L0=0.085,m1=0.024,l1=0.0645";

/// A 5 s QUBE voltage log at 500 Hz, a multisine of 8 V RMS, 0.1 mN·m of unlogged torque, plus `extra`.
fn qube_log(dir: &Path, name: &str, extra: &[&str]) -> PathBuf {
    let path = dir.join(name);
    let mut args = vec!["synth", "--params", QUBE, "--set", SET, "--amplitude", "8", "--duration", "5"];
    args.extend(["--rate", "500", "--torque-noise", "1e-4", "--seed", "3", "-o", p(&path)]);
    args.extend(extra);
    let out = furuta(&args);
    assert!(out.status.success(), "{}", text(&out));
    path
}

/// The JSON at `path`.
fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The 95 % interval of `name` in the JSON `v`, both ends given, after checking that the
/// profiles' section agrees and that it holds the estimate.
fn interval(v: &Value, name: &str) -> (f64, f64) {
    let ends = v["parameters"][name]["interval95"].as_array().unwrap_or_else(|| panic!("{name}: {v}"));
    let (lo, hi) = (ends[0].as_f64().unwrap(), ends[1].as_f64().unwrap());
    assert_eq!(v["profiles"][name]["interval95"], v["parameters"][name]["interval95"], "{name}");
    let value = v["parameters"][name]["value"].as_f64().unwrap();
    assert!(lo < value && value < hi, "{name} = {value:e} outside [{lo:e}, {hi:e}]");
    (lo, hi)
}

#[test]
fn a_voltage_logs_km_and_b1_are_profiled_through_the_drive_fit() {
    let dir = tempfile::tempdir().unwrap();
    let log = qube_log(dir.path(), "qube.csv", &["--current-column"]);
    let (out_json, svg, toml) = (dir.path().join("fit.json"), dir.path().join("p.svg"), dir.path().join("fit.toml"));
    let out = furuta(&[
        "identify",
        "--params",
        QUBE,
        p(&log),
        "-q",
        "--known",
        KNOWN,
        "--profile",
        "b1,km",
        "--json",
        p(&out_json),
        "--params-out",
        p(&toml),
        "--plot-profile",
        p(&svg),
    ]);
    assert!(out.status.success(), "{}", text(&out));
    let v = json(&out_json);
    let (lo, hi) = interval(&v, "km");
    // The truth inside, and the interval as narrow as the standard error says (the likelihood
    // is quadratic in km): each end 1.96 σ from the estimate, to within 10 %.
    assert!(lo < 0.042 && 0.042 < hi, "km: [{lo:e}, {hi:e}] misses the truth 0.042");
    let (value, se) =
        (v["parameters"]["km"]["value"].as_f64().unwrap(), v["parameters"]["km"]["stderr"].as_f64().unwrap());
    for end in [value - lo, hi - value] {
        assert!((end / (1.96 * se) - 1.0).abs() < 0.1, "km: {end:e} from the estimate, σ = {se:e}");
    }
    assert_eq!(v["profiles"]["km"]["unit"], "N.m/A");
    assert!(v["profiles"]["km"]["refits"].as_u64().unwrap() > 3, "{}", v["profiles"]["km"]);
    let (lo, hi) = interval(&v, "b1");
    assert!(lo < 1e-5 && 1e-5 < hi, "b1: [{lo:e}, {hi:e}] misses the truth 1e-5");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.lines().any(|l| l.starts_with("km") && l.contains("N.m/A") && l.contains('[')), "{stdout}");
    let figure = std::fs::read_to_string(&svg).unwrap();
    assert!(figure.contains("km [N.m/A]") && figure.contains("b1 [N.m.s/rad]"), "both profiles drawn");
    assert!(toml.exists());
}

#[test]
fn a_current_drives_km_and_wc_are_profiled() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("current.csv");
    let synth = ["synth", "--params", CURRENT, "--amplitude", "0.5", "--duration", "5", "--rate", "500"];
    let out = furuta(&[&synth[..], &["--seed", "2", "--current-column", "-o", p(&log)]].concat());
    assert!(out.status.success(), "{}", text(&out));
    let out_json = dir.path().join("fit.json");
    let out = furuta(&["identify", "--params", CURRENT, p(&log), "-q", "--profile", "km,wc", "--json", p(&out_json)]);
    assert!(out.status.success(), "{}", text(&out));
    let v = json(&out_json);
    let (lo, hi) = interval(&v, "km");
    assert!(lo < 0.05 && 0.05 < hi, "km: [{lo:e}, {hi:e}] misses the truth 0.05");
    let (lo, hi) = interval(&v, "wc");
    assert!(lo < 200.0 && 200.0 < hi, "wc: [{lo:e}, {hi:e}] misses the truth 200");
}

#[test]
fn a_drive_parameter_the_fit_does_not_estimate_is_skipped_and_the_fit_written() {
    let dir = tempfile::tempdir().unwrap();
    // No logged current: the log determines km/Rm, and km is held at the file's value.
    let log = qube_log(dir.path(), "no_current.csv", &[]);
    let (out_json, toml) = (dir.path().join("fit.json"), dir.path().join("fit.toml"));
    let out = furuta(&[
        "identify",
        "--params",
        QUBE,
        p(&log),
        "-q",
        "--known",
        KNOWN,
        "--profile",
        "b1,km,Rm",
        "--json",
        p(&out_json),
        "--params-out",
        p(&toml),
    ]);
    assert!(out.status.success(), "{}", text(&out));
    let v = json(&out_json);
    interval(&v, "b1");
    let profiles: Vec<&String> = v["profiles"].as_object().unwrap().keys().collect();
    assert_eq!(profiles, ["b1"], "only b1 is profiled");
    let notes: Vec<&str> = v["notes"].as_array().unwrap().iter().filter_map(Value::as_str).collect();
    for name in ["km", "Rm"] {
        let note = notes
            .iter()
            .find(|n| n.starts_with(&format!("the profile likelihood of {name} was not computed")))
            .unwrap_or_else(|| panic!("no note on {name}: {notes:#?}"));
        assert!(note.contains("without a logged current"), "{note}");
    }
    assert!(toml.exists(), "the parameter file is written");
    // A parameter of another drive, or of none, is refused before the fit, nothing written.
    std::fs::remove_file(&out_json).unwrap();
    for (args, words) in [
        (vec!["--params", QUBE, "--profile", "wc"], ["wc", "voltage drive"]),
        (vec!["--params", QUBE, "--profile", "Lm"], ["Lm", "(km, Rm)"]),
        (vec!["--params", QUBE, "--known", "km=0.042", "--profile", "km"], ["km", "not fitted"]),
    ] {
        let mut all = vec!["identify", p(&log), "-q", "--json", p(&out_json)];
        all.extend(args);
        let out = furuta(&all);
        assert_eq!(out.status.code(), Some(2), "{}", text(&out));
        for w in words {
            assert!(text(&out).contains(w), "`{w}` not in {}", text(&out));
        }
        assert!(!out_json.exists(), "nothing written");
    }
}
