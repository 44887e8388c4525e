//! The mistakes a lab user makes reading a current drive's log, through the command line: a
//! current logged in mA or of the reversed sign, a current command in mA or of the reversed
//! sign. Each is refused before the fit, naming the file, the column and what reads it right
//! (not the hints of a torque log's slips, which blamed the command for a current in mA); read
//! with the option it names, the log fits exactly as the log `furuta synth` wrote. And a drive
//! log too short for the filter is refused as too short, not as a log whose arm turns the other
//! way.

use crate::drive_mistakes::damaged;
use crate::{furuta, ok, p, text};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// The paper's rig on a current loop (wc = 200 rad/s, i_max = 2 A).
const CURRENT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/resources/rigs/table1-current.toml");

/// The QUBE-Servo 2 with its motor's inductance (a voltage drive).
const QUBE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/resources/rigs/qube-servo-2-inductance.toml");

/// The known values of the fits.
const KNOWN: &str = "L0=0.1414,m1=0.038";

/// A 4 s current-drive log at 500 Hz with its current (`t,current_command,theta0,theta1,current`),
/// the current sampled one sample late.
fn current_log(dir: &Path) -> PathBuf {
    let out = dir.join("loop.csv");
    ok(&furuta(&[
        "synth",
        "--params",
        CURRENT,
        "--amplitude",
        "0.5",
        "--duration",
        "4",
        "--rate",
        "500",
        "--current-column",
        "--delay",
        "current=1",
        "--seed",
        "5",
        "-o",
        p(&out),
    ]));
    out
}

/// `furuta identify` of `log` with the current-drive file, the known values and `extra`; its JSON.
fn fit(log: &Path, extra: &[&str]) -> Value {
    let json = log.with_extension("json");
    let out =
        furuta(&[&["identify", p(log), "--params", CURRENT, "--known", KNOWN, "--json", p(&json)][..], extra].concat());
    ok(&out);
    serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap()
}

#[test]
fn a_current_drive_log_in_other_units_is_refused_with_what_reads_it() {
    let dir = tempfile::tempdir().unwrap();
    let log = current_log(dir.path());
    let reference = fit(&log, &[]);
    assert_eq!(reference["status"], "converged");
    // (file, its columns, the words of the refusal, the options that read it as the original)
    type Case = (&'static str, fn(&[f64]) -> [f64; 5], &'static str, Option<&'static [&'static str]>);
    let cases: [Case; 4] = [
        (
            "milliamps.csv",
            |r| [r[0], r[1], r[2], r[3], 1e3 * r[4]],
            "--current-scale 1e-3",
            Some(&["--current-scale", "1e-3"]),
        ),
        (
            "reversed_current.csv",
            |r| [r[0], r[1], r[2], r[3], -r[4]],
            "--current-scale -1",
            Some(&["--current-scale", "-1"]),
        ),
        ("command_milliamps.csv", |r| [r[0], 1e3 * r[1], r[2], r[3], r[4]], "converted to A", None),
        ("reversed_command.csv", |r| [r[0], -r[1], r[2], r[3], r[4]], "of the opposite sign", None),
    ];
    for (name, f, hint, options) in cases {
        let path = damaged(&log, name, f);
        let json = dir.path().join("refused.json");
        let out = furuta(&["identify", p(&path), "--params", CURRENT, "--known", KNOWN, "--json", p(&json)]);
        assert_eq!(out.status.code(), Some(2), "{name}: {}", text(&out));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(name) && stderr.contains(hint), "{name}: {stderr}");
        assert!(!json.exists(), "{name}: nothing written");
        let out = furuta(&["validate", p(&path), "--params", CURRENT]);
        assert_eq!(out.status.code(), Some(2), "{name}: {}", text(&out));
        assert!(String::from_utf8_lossy(&out.stderr).contains(hint), "{name}: {}", text(&out));
        let Some(options) = options else { continue };
        let read = fit(&path, options);
        for p in ["I0", "J1", "km", "wc"] {
            let (a, b) = (
                reference["parameters"][p]["value"].as_f64().unwrap(),
                read["parameters"][p]["value"].as_f64().unwrap(),
            );
            // The rescaled log differs from the original in the last bits (x·1e3·1e-3), which the
            // fit's convergence tolerance carries to about 1e-6 of wc.
            assert!((a / b - 1.0).abs() < 1e-5, "{name} {p}: {a} and {b}");
        }
    }
    // Without a current, a command in mA is refused by its size against i_max.
    let text_log = std::fs::read_to_string(&log).unwrap();
    let no_current: String = text_log
        .lines()
        .enumerate()
        .map(|(k, l)| {
            let f: Vec<&str> = l.split(',').take(4).collect();
            if k == 0 {
                format!("{}\n", f.join(","))
            } else {
                let u: f64 = f[1].parse().unwrap();
                format!("{},{:e},{},{}\n", f[0], 1e3 * u, f[2], f[3])
            }
        })
        .collect();
    let path = dir.path().join("command_milliamps_alone.csv");
    std::fs::write(&path, no_current).unwrap();
    let out = furuta(&["identify", p(&path), "--params", CURRENT, "--known", KNOWN]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("±i_max = 2 A") && stderr.contains("converted to A"), "{stderr}");
}

#[test]
fn a_drive_log_too_short_for_the_filter_is_refused_as_too_short() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("qube.csv");
    ok(&furuta(&[
        "synth",
        "--params",
        QUBE,
        "--amplitude",
        "4",
        "--duration",
        "1",
        "--rate",
        "500",
        "--current-column",
        "-o",
        p(&log),
    ]));
    let text_log = std::fs::read_to_string(&log).unwrap();
    let short = dir.path().join("short.csv");
    std::fs::write(&short, text_log.lines().take(11).map(|l| format!("{l}\n")).collect::<String>()).unwrap();
    let out = furuta(&["identify", p(&short), "--params", QUBE, "--known", "L0=0.085,m1=0.024"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("short.csv") && stderr.contains("10 samples are too few"), "{stderr}");
    assert!(!stderr.contains("reverse-theta0"), "{stderr}");
}

#[test]
fn a_current_drive_fit_that_fails_names_the_current_drives_options() {
    let dir = tempfile::tempdir().unwrap();
    let log = current_log(dir.path());
    // The command column read as the motor current: the loop's bandwidth runs away.
    let out =
        furuta(&["identify", p(&log), "--params", CURRENT, "--known", KNOWN, "--current-column", "current_command"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("wc") && stderr.contains("--current-column names the motor current"), "{stderr}");
    assert!(!stderr.contains("--voltage-scale"), "a current drive has no voltage: {stderr}");
    // A current drive's log with a voltage drive's file: what the file needs, in words that parse.
    let qube = concat!(env!("CARGO_MANIFEST_DIR"), "/resources/rigs/qube-servo-2.toml");
    let out = furuta(&["identify", p(&log), "--params", qube]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("drive = \"current\" and km and i_max") && stderr.contains("km is where the fit starts"),
        "{stderr}"
    );
}

#[test]
fn a_known_bandwidth_is_held_and_the_note_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let log = current_log(dir.path());
    let json = dir.path().join("held.json");
    ok(&furuta(&[
        "identify",
        p(&log),
        "--params",
        CURRENT,
        "--known",
        "L0=0.1414,m1=0.038,wc=150",
        "--json",
        p(&json),
    ]));
    let held: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(held["parameters"]["wc"]["value"].as_f64(), Some(150.0), "{held}");
    let notes = held["notes"].to_string();
    assert!(notes.contains("gives wc = ") && notes.contains("(the fit holds the given 1.5e2 rad/s)"), "{notes}");
    assert!(!notes.contains("starts the fit at wc"), "{notes}");
    // identify's help says what the default delays and the drive's free parameters are.
    let help = text(&furuta(&["identify", "--help"]));
    assert!(help.contains("the loop's current run from the commands of a current drive"), "{help}");
    assert!(help.contains("loop bandwidth wc [rad/s] where the file's wc > 0"), "{help}");
    assert!(!help.contains("(0 without one)"), "{help}");
}

#[test]
fn an_angle_read_as_the_current_is_refused_as_not_the_motor_current() {
    // The pendulum angle read as the current: not "reversed", but not a current at all.
    let dir = tempfile::tempdir().unwrap();
    let log = current_log(dir.path());
    for column in ["theta1", "theta0"] {
        let out = furuta(&["identify", p(&log), "--params", CURRENT, "--known", KNOWN, "--current-column", column]);
        assert_eq!(out.status.code(), Some(2), "{column}: {}", text(&out));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            stderr.contains("names the motor current") && stderr.contains("% of its variation"),
            "{column}: {stderr}"
        );
        assert!(!stderr.contains("reversed"), "{column}: {stderr}");
    }
}

#[test]
fn a_log_shorter_than_a_swing_is_a_poor_fit_for_its_length_not_a_slip() {
    // 0.21 s at 500 Hz: after the filter's edges stage 1 has 5 samples, and its exact fit of
    // any sign was reported as a log read with a slip (θ1 from hanging, θ0 reversed).
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("short.csv");
    ok(&furuta(&["synth", "--duration", "0.21", "--rate", "500", "-o", p(&log)]));
    let current = dir.path().join("short_loop.csv");
    ok(&furuta(&[
        "synth",
        "--params",
        CURRENT,
        "--amplitude",
        "0.5",
        "--duration",
        "0.21",
        "--rate",
        "500",
        "--current-column",
        "-o",
        p(&current),
    ]));
    for (path, params) in [(&log, None), (&current, Some(CURRENT))] {
        let mut args = vec!["identify", p(path), "--known", KNOWN];
        if let Some(f) = params {
            args.extend_from_slice(&["--params", f]);
        }
        let out = furuta(&args);
        assert_eq!(out.status.code(), Some(3), "{}", text(&out));
        let printed = text(&out);
        assert!(printed.contains("too short for stage 1") && printed.contains("less than one swing"), "{printed}");
        assert!(!printed.contains("slip"), "{printed}");
    }
}
