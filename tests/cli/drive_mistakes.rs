//! The mistakes a QUBE-Servo 2 owner makes reading a voltage log, through the command line: a
//! current logged in mA or of the reversed sign, a voltage in mV or of the reversed sign, the
//! voltage and current columns swapped. Each is refused before the fit, naming the file and the
//! option that reads it right; read with that option, the damaged log fits exactly as the log
//! `furuta synth` wrote. And what identify reports of the drive: the parameter file's km and Rm
//! beside the fitted ones, the JSON drive's units, the delays `--params-out` records for
//! `furuta validate`.

use crate::{furuta, ok, p, text};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// The QUBE-Servo 2 parameter file (a voltage drive).
const QUBE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/resources/rigs/qube-servo-2.toml");

/// The known values of the QUBE fits: L0, m1, l1 as the file has them.
const KNOWN: &str = "L0=0.085,m1=0.024,l1=0.0645";

/// A 5 s QUBE voltage log with its current (`t,voltage,theta0,theta1,current`), 8 V RMS, the
/// voltage applied one sample late and the current sampled one sample early.
fn qube_log(dir: &Path) -> PathBuf {
    let out = dir.join("qube.csv");
    ok(&furuta(&[
        "synth",
        "--params",
        QUBE,
        "--amplitude",
        "8",
        "--duration",
        "5",
        "--current-column",
        "--delay",
        "voltage=1,current=1",
        "--seed",
        "11",
        "-o",
        p(&out),
    ]));
    out
}

/// `log` rewritten as `name` with its five columns (t, voltage or current_command, theta0,
/// theta1, current) mapped by `f`.
pub(crate) fn damaged(log: &Path, name: &str, f: impl Fn(&[f64]) -> [f64; 5]) -> PathBuf {
    let text = std::fs::read_to_string(log).unwrap();
    let mut lines = text.lines();
    let mut out = format!("{}\n", lines.next().unwrap());
    for l in lines {
        let row: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
        out.push_str(&f(&row).map(|x| format!("{x:e}")).join(","));
        out.push('\n');
    }
    let path = log.with_file_name(name);
    std::fs::write(&path, out).unwrap();
    path
}

/// `furuta identify` of `log` with the QUBE file, the known values and `extra`; its JSON.
fn fit(log: &Path, extra: &[&str]) -> Value {
    let json = log.with_extension("json");
    let out =
        furuta(&[&["identify", p(log), "--params", QUBE, "--known", KNOWN, "--json", p(&json)][..], extra].concat());
    ok(&out);
    serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap()
}

#[test]
fn a_log_in_other_units_is_refused_with_the_option_that_reads_it() {
    let dir = tempfile::tempdir().unwrap();
    let log = qube_log(dir.path());
    let reference = fit(&log, &[]);
    assert_eq!(reference["status"], "converged");
    // (file, its columns, the words of the refusal, the options that read it as the original)
    type Case = (&'static str, fn(&[f64]) -> [f64; 5], &'static str, &'static [&'static str]);
    let cases: [Case; 4] = [
        (
            "milliamps.csv",
            |r| [r[0], r[1], r[2], r[3], 1e3 * r[4]],
            "--current-scale 1e-3",
            &["--current-scale", "1e-3"],
        ),
        (
            "millivolts.csv",
            |r| [r[0], 1e3 * r[1], r[2], r[3], r[4]],
            "--voltage-scale 1e-3",
            &["--voltage-scale", "1e-3"],
        ),
        ("reversed_current.csv", |r| [r[0], r[1], r[2], r[3], -r[4]], "--current-scale -1", &["--current-scale", "-1"]),
        ("reversed_voltage.csv", |r| [r[0], -r[1], r[2], r[3], r[4]], "--voltage-scale -1", &["--voltage-scale", "-1"]),
    ];
    for (name, f, hint, options) in cases {
        let path = damaged(&log, name, f);
        let json = dir.path().join("refused.json");
        let out = furuta(&["identify", p(&path), "--params", QUBE, "--known", KNOWN, "--json", p(&json)]);
        assert_eq!(out.status.code(), Some(2), "{name}: {}", text(&out));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(name) && stderr.contains(hint), "{name}: {stderr}");
        assert!(!json.exists(), "{name}: nothing written");
        // validate refuses it as identify does.
        let out = furuta(&["validate", p(&path), "--params", QUBE]);
        assert_eq!(out.status.code(), Some(2), "{name}: {}", text(&out));
        assert!(String::from_utf8_lossy(&out.stderr).contains(hint), "{name}: {}", text(&out));
        // Read with the option it names, the log fits as the original.
        let read = fit(&path, options);
        for p in ["I0", "J1", "km", "Rm"] {
            let (a, b) = (
                reference["parameters"][p]["value"].as_f64().unwrap(),
                read["parameters"][p]["value"].as_f64().unwrap(),
            );
            assert!((a / b - 1.0).abs() < 1e-6, "{name} {p}: {a} and {b}");
        }
    }
    // The voltage and current columns swapped: the file and both column options are named.
    let path = damaged(&log, "swapped.csv", |r| [r[0], r[4], r[2], r[3], r[1]]);
    let out = furuta(&["identify", p(&path), "--params", QUBE, "--known", KNOWN]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("swapped.csv") && stderr.contains("--voltage-column, --current-column"), "{stderr}");
    let out = furuta(&["identify", p(&log), "--params", QUBE, "--current-scale", "0"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    assert!(text(&out).contains("current-scale"), "{}", text(&out));
}

#[test]
fn the_drive_report_shows_the_given_motor_its_units_and_the_delays_validate_needs() {
    let dir = tempfile::tempdir().unwrap();
    let log = qube_log(dir.path());
    let params = dir.path().join("fitted.toml");
    let json = dir.path().join("fit.json");
    let out = furuta(&[
        "identify",
        p(&log),
        "--params",
        QUBE,
        "--known",
        KNOWN,
        "--json",
        p(&json),
        "--params-out",
        p(&params),
    ]);
    ok(&out);
    // The given column holds the file's km and Rm, read here from the file itself.
    let file = std::fs::read_to_string(QUBE).unwrap();
    let file_value = |name: &str| -> f64 {
        let line = file.lines().find(|l| l.split('=').next().unwrap().trim() == name).unwrap();
        line.split('=').nth(1).unwrap().split('#').next().unwrap().trim().parse().unwrap()
    };
    let printed = text(&out);
    for name in ["km", "Rm"] {
        let row: Vec<&str> =
            printed.lines().find(|l| l.starts_with(&format!("{name} "))).unwrap().split_whitespace().collect();
        let given: f64 = row[3].parse().unwrap_or_else(|_| panic!("{name}: {row:?}"));
        assert!((given / file_value(name) - 1.0).abs() < 1e-6, "{name}: {row:?}");
    }
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["drive"]["delays"]["unit"], "samples");
    assert_eq!(v["drive"]["current_rms_unit"], "A");
    assert_eq!(v["parameters"]["km"]["unit"], "N.m/A");
    // The parameter file records the delays found as its keys, the --delay validate takes.
    let written = std::fs::read_to_string(&params).unwrap();
    let (d_u, d_i) =
        (v["drive"]["delays"]["input"].as_u64().unwrap(), v["drive"]["delays"]["current"].as_u64().unwrap());
    let delay = format!("voltage={d_u},current={d_i}");
    assert!(written.contains(&format!("\ninput_delay = {d_u}  #")), "{written}");
    assert!(written.contains(&format!("\ncurrent_delay = {d_i}  #")), "{written}");
    let out = furuta(&["validate", p(&log), "--params", p(&params), "--delay", &delay]);
    ok(&out);
    assert!(!text(&out).contains("no delay removed"), "{}", text(&out));
    // validate reports the current's residual [A]: the synthetic noise (3 mA, `synth
    // --current-noise`'s default) with the fitted km, far more with a km ten times off.
    let current_rms = |params: &Path| {
        let json = dir.path().join("validation.json");
        let out = furuta(&["validate", p(&log), "--params", p(params), "--delay", &delay, "--json", p(&json)]);
        ok(&out);
        let v: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        assert_eq!(v["logs"][0]["current_rms_unit"], "A");
        assert!(text(&out).contains("current residual"), "{}", text(&out));
        v["logs"][0]["current_rms"].as_f64().unwrap()
    };
    let fitted = current_rms(&params);
    assert!((fitted / 3e-3 - 1.0).abs() < 0.2, "current residual {fitted} A");
    let km = v["parameters"]["km"]["value"].as_f64().unwrap();
    let off = dir.path().join("km_off.toml");
    let lines: Vec<String> = written
        .lines()
        .map(|l| if l.starts_with("km =") { format!("km = {:e}", 10.0 * km) } else { l.to_string() })
        .collect();
    std::fs::write(&off, lines.join("\n")).unwrap();
    let wrong = current_rms(&off);
    assert!(wrong > 10.0 * fitted, "km ten times off: current residual {wrong} A, fitted {fitted} A");
}

#[test]
fn a_drive_parameter_of_another_drive_is_refused_by_known_and_fix() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("short.csv");
    ok(&furuta(&["synth", "--params", QUBE, "--duration", "1", "--amplitude", "3", "-o", p(&log)]));
    let torque = dir.path().join("torque.csv");
    ok(&furuta(&["synth", "--duration", "1", "-o", p(&torque)]));
    // wc is a current drive's bandwidth, and a torque fit has no drive parameter at all.
    for (args, words) in [
        (vec![p(&log), "--params", QUBE, "--fix", "wc"], "--fix wc: not a parameter of the voltage drive"),
        (vec![p(&log), "--params", QUBE, "--known", "wc=100"], "--known wc: not a parameter of the voltage drive"),
        (vec![p(&torque), "--known", "km=0.05"], "--known km: a drive's parameter, and the fit has the torque drive"),
    ] {
        let out = furuta(&[&["identify"][..], &args].concat());
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", text(&out));
        assert!(text(&out).contains(words), "{args:?}: {}", text(&out));
    }
}
