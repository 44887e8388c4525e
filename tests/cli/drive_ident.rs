//! `furuta identify` of drive logs, through the command line: `furuta synth` writes logs of the
//! QUBE-Servo 2 (resources/rigs/qube-servo-2.toml, a voltage drive) and of the paper's rig with a
//! current drive, with the truth given to it by `--set`; `furuta identify` fits them and its JSON
//! is compared with that truth: the mechanical parameters, km and Rm, the channels' delays, the
//! combinations a log without a current determines, logs of different drives in one fit, other
//! column layouts, and the refusals.

use crate::{furuta, ok, p, text};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// The QUBE-Servo 2 parameter file (km = 0.042 N·m/A, Rm = 8.4 Ω, v_max = 10 V, 512-line encoders).
const QUBE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/resources/rigs/qube-servo-2.toml");

/// The synthetic truth of the QUBE logs: (name, value) given to `synth --set`; km and Rm are the file's.
const TRUTH: [(&str, f64); 8] = [
    ("I0", 2.3339e-4),
    ("J1", 3.3282e-5),
    ("b0", 1e-4),
    ("b1", 1e-5),
    ("fc0", 0.0),
    ("fc1", 0.0),
    ("km", 0.042),
    ("Rm", 8.4),
];

/// The known values of the QUBE fits: L0, m1, l1 as the file has them.
const KNOWN: &str = "L0=0.085,m1=0.024,l1=0.0645";

/// The truth of `name`.
fn truth(name: &str) -> f64 {
    TRUTH.iter().find(|(n, _)| *n == name).unwrap().1
}

/// `--set` of the mechanical truth.
fn set() -> String {
    TRUTH[..6].iter().map(|(n, v)| format!("{n}={v:e}")).collect::<Vec<_>>().join(",")
}

/// A 5 s QUBE voltage log sampled every 2 ms (`rate` Hz): a multisine of 8 V RMS, clamped at
/// ±10 V, that swings the pendulum over the top, 0.1 mN·m of unlogged torque, seed `seed`,
/// plus `extra`.
fn qube_log(dir: &Path, seed: u64, rate: &str, extra: &[&str]) -> PathBuf {
    let out = dir.join(format!("qube{seed}.csv"));
    let (set, seed) = (set(), seed.to_string());
    let args = [
        &["synth", "--params", QUBE, "--set", &set, "--amplitude", "8", "--duration", "5", "--rate", rate][..],
        &["--torque-noise", "1e-4", "--seed", &seed, "-o", p(&out)],
        extra,
    ]
    .concat();
    ok(&furuta(&args));
    out
}

/// Runs `furuta identify` with `args` and `--json`; returns the JSON and what it printed.
fn identify(dir: &Path, args: &[&str]) -> (Value, String) {
    let json = dir.join("fit.json");
    let out = furuta(&[&["identify"][..], args, &["--json", p(&json)]].concat());
    ok(&out);
    (serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap(), text(&out))
}

/// The relative error of the JSON's `name` against `expected`.
fn error(v: &Value, name: &str, expected: f64) -> f64 {
    let got = v["parameters"][name]["value"].as_f64().unwrap_or_else(|| panic!("{name}: {}", v["parameters"][name]));
    (got / expected - 1.0).abs()
}

#[test]
fn qube_voltage_logs_with_a_current_give_the_mechanics_the_motor_and_the_delays() {
    let dir = tempfile::tempdir().unwrap();
    let delay = ["--current-column", "--delay", "voltage=1,current=1"];
    let logs: Vec<PathBuf> = (1..=3).map(|s| qube_log(dir.path(), s, "500", &delay)).collect();
    let theta1: Vec<f64> = std::fs::read_to_string(&logs[0])
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(3).unwrap().parse().unwrap())
        .collect();
    let (lo, hi) = theta1.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
    assert!(lo < 0.0 || hi > 2.0 * std::f64::consts::PI, "the pendulum goes over the top: θ1 in [{lo}, {hi}]");
    let paths: Vec<&str> = logs.iter().map(|l| p(l)).collect();
    let (v, printed) = identify(dir.path(), &[&paths[..], &["--params", QUBE, "--known", KNOWN]].concat());
    assert_eq!(v["status"], "converged", "{printed}");
    for name in ["I0", "J1", "km", "Rm"] {
        assert!(error(&v, name, truth(name)) < 0.02, "{name}: {printed}");
        assert_eq!(v["parameters"][name]["fitted"], true, "{name}");
    }
    for name in ["b0", "b1"] {
        assert!(error(&v, name, truth(name)) < 0.2, "{name}: {printed}");
    }
    let d = &v["drive"];
    assert_eq!(d["kind"], "voltage");
    assert_eq!((d["delays"]["input"].as_u64(), d["delays"]["current"].as_u64()), (Some(1), Some(1)), "{printed}");
    assert_eq!(d["delays"]["estimated"], true);
    // The current's residual is its noise (synth: 3 mA).
    let rms = d["current_rms"].as_f64().unwrap();
    assert!((rms / 3e-3 - 1.0).abs() < 0.1, "current residual {rms} A");
    assert!(printed.contains("delays (estimated): input 1 sample, current 1 sample"), "{printed}");
    assert!(printed.contains("Lm is held at 0"), "{printed}");
    // A given delay is used as given; a wrong one leaves a larger current residual.
    let (given, _) = identify(
        dir.path(),
        &[&paths[..1], &["--params", QUBE, "--known", KNOWN, "--delay", "voltage=1,current=1"]].concat(),
    );
    assert_eq!(given["drive"]["delays"]["estimated"], false);
    let (wrong, _) = identify(
        dir.path(),
        &[&paths[..1], &["--params", QUBE, "--known", KNOWN, "--delay", "voltage=0,current=0"]].concat(),
    );
    let (r1, r0) = (given["drive"]["current_rms"].as_f64().unwrap(), wrong["drive"]["current_rms"].as_f64().unwrap());
    assert!(r0 > 2.0 * r1, "delays 0/0 leave {r0} A, 1/1 {r1} A");
}

#[test]
fn a_voltage_log_without_a_current_determines_km_over_rm_and_the_damping_with_the_back_emf() {
    let dir = tempfile::tempdir().unwrap();
    // Sampled every 5 ms, the voltage applied two samples late.
    let logs: Vec<PathBuf> = (4..=5).map(|s| qube_log(dir.path(), s, "200", &["--delay", "voltage=2"])).collect();
    let paths: Vec<&str> = logs.iter().map(|l| p(l)).collect();
    let (v, printed) = identify(dir.path(), &[&paths[..], &["--params", QUBE, "--known", KNOWN]].concat());
    let (km, rm, b0) = (truth("km"), truth("Rm"), truth("b0"));
    assert!(error(&v, "km/Rm", km / rm) < 0.02, "{printed}");
    assert!(error(&v, "b0+km2/Rm", b0 + km * km / rm) < 0.2, "{printed}");
    assert!(error(&v, "I0", truth("I0")) < 0.02 && error(&v, "J1", truth("J1")) < 0.02, "{printed}");
    // km, Rm and b0 apart are not presented as fitted.
    assert_eq!(v["parameters"]["km"]["fixed"], true);
    for name in ["Rm", "b0"] {
        assert_eq!(v["parameters"][name]["fitted"], false, "{name}");
        assert!(v["parameters"][name]["value"].is_null(), "{name}");
    }
    assert!(printed.contains("km/Rm") && printed.contains("log the current"), "{printed}");
    assert_eq!(v["drive"]["current_logged"], false);
    // The input delay from the arm equation of stage 1.
    assert_eq!(v["drive"]["delays"]["input"].as_u64(), Some(2), "{printed}");
    assert_eq!(v["drive"]["delays"]["estimated"], true);
}

#[test]
fn current_drive_logs_of_the_papers_rig_give_km() {
    let dir = tempfile::tempdir().unwrap();
    let rig = dir.path().join("servo.toml");
    let table1 = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/resources/rigs/table1.toml")).unwrap();
    std::fs::write(&rig, format!("{table1}\ndrive = \"current\"\nkm = 0.05\ni_max = 4\n")).unwrap();
    let mut logs = Vec::new();
    for seed in ["1", "2"] {
        let out = dir.path().join(format!("servo{seed}.csv"));
        let args = ["synth", "--params", p(&rig), "--set", "b0=1e-4,b1=2e-5", "--amplitude", "1", "--duration", "5"];
        ok(&furuta(&[&args[..], &["--rate", "500", "--torque-noise", "1e-4", "--seed", seed, "-o", p(&out)]].concat()));
        logs.push(out);
    }
    // The fit starts from a km 20 % off.
    let start = dir.path().join("start.toml");
    std::fs::write(&start, format!("{table1}\ndrive = \"current\"\nkm = 0.06\ni_max = 4\n")).unwrap();
    let known = "L0=0.1414,m1=0.038,l1=0.1475";
    let (v, printed) = identify(dir.path(), &[p(&logs[0]), p(&logs[1]), "--params", p(&start), "--known", known]);
    assert_eq!(v["status"], "converged", "{printed}");
    assert!(error(&v, "km", 0.05) < 0.01, "{printed}");
    assert!(error(&v, "I0", 0.4592e-3) < 0.02 && error(&v, "J1", 0.2755e-3) < 0.02, "{printed}");
    assert_eq!(v["drive"]["kind"], "current");
}

#[test]
fn torque_and_voltage_logs_share_the_mechanical_parameters() {
    let dir = tempfile::tempdir().unwrap();
    let voltage = qube_log(dir.path(), 7, "500", &["--current-column"]);
    // The same mechanics as a torque log: the QUBE file without its drive.
    let file = std::fs::read_to_string(QUBE).unwrap();
    let mechanics: String = file
        .lines()
        .filter(|l| !["drive", "km", "Rm", "Lm", "v_max"].iter().any(|k| l.starts_with(k)))
        .map(|l| format!("{l}\n"))
        .collect();
    let rig = dir.path().join("mechanics.toml");
    std::fs::write(&rig, mechanics).unwrap();
    let torque = dir.path().join("torque.csv");
    let args =
        ["synth", "--params", p(&rig), "--set", &set(), "--amplitude", "0.02", "--duration", "5", "--rate", "500"];
    ok(&furuta(&[&args[..], &["--torque-noise", "1e-4", "--seed", "8", "-o", p(&torque)]].concat()));
    let (v, printed) = identify(dir.path(), &[p(&torque), p(&voltage), "--params", QUBE, "--known", KNOWN]);
    assert_eq!(v["status"], "converged", "{printed}");
    assert_eq!(v["logs"].as_array().unwrap().len(), 2);
    for name in ["I0", "J1", "km", "Rm"] {
        assert!(error(&v, name, truth(name)) < 0.02, "{name}: {printed}");
    }
}

#[test]
fn other_layouts_read_with_the_voltage_and_current_options_fit_as_the_default_layout() {
    let dir = tempfile::tempdir().unwrap();
    let log = qube_log(dir.path(), 9, "500", &["--current-column"]);
    // The same log with the voltage in mV under `u` and the current under `i_m`.
    let text = std::fs::read_to_string(&log).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,voltage,theta0,theta1,current"));
    let mut other = String::from("t,u,theta0,theta1,i_m\n");
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        let mv: f64 = f[1].parse::<f64>().unwrap() * 1e3;
        other.push_str(&format!("{},{mv:e},{},{},{}\n", f[0], f[2], f[3], f[4]));
    }
    let renamed = dir.path().join("renamed.csv");
    std::fs::write(&renamed, other).unwrap();
    let delay = ["--delay", "voltage=0,current=0"];
    let (a, _) = identify(dir.path(), &[&[p(&log), "--params", QUBE, "--known", KNOWN][..], &delay].concat());
    let layout = ["--voltage-column", "u", "--voltage-scale", "1e-3", "--current-column", "i_m"];
    let (b, printed) =
        identify(dir.path(), &[&[p(&renamed), "--params", QUBE, "--known", KNOWN][..], &layout, &delay].concat());
    for name in ["I0", "J1", "km", "Rm", "b0", "b1"] {
        let (x, y) =
            (a["parameters"][name]["value"].as_f64().unwrap(), b["parameters"][name]["value"].as_f64().unwrap());
        assert!((x / y - 1.0).abs() < 1e-6, "{name}: {x} and {y}: {printed}");
    }
    assert_eq!(b["drive"]["current_logged"], true);
}

#[test]
fn a_drive_log_needs_a_parameter_file_of_its_drive() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("qube.csv");
    ok(&furuta(&["synth", "--params", QUBE, "--duration", "1", "--amplitude", "3", "-o", p(&log)]));
    let table1 = concat!(env!("CARGO_MANIFEST_DIR"), "/resources/rigs/table1.toml");
    let json = dir.path().join("fit.json");
    for extra in [&[][..], &["--params", table1][..]] {
        let out = furuta(&[&["identify", p(&log), "--json", p(&json)][..], extra].concat());
        assert_eq!(out.status.code(), Some(2), "{}", text(&out));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains("qube.csv") && stderr.contains("a voltage drive's log"), "{stderr}");
        assert!(stderr.contains("--params FILE with drive = \"voltage\"") && stderr.contains("v_max"), "{stderr}");
        assert!(!json.exists(), "nothing written");
    }
    // A current column where the log is a torque log, and delays out of range, are refused.
    let out = furuta(&["identify", p(&log), "--params", QUBE, "--delay", "voltage=4"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--delay: voltage=4"), "{}", text(&out));
    let torque = dir.path().join("torque.csv");
    ok(&furuta(&["synth", "--duration", "1", "-o", p(&torque)]));
    let out = furuta(&["identify", p(&torque), "--current-column", "theta1"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    assert!(String::from_utf8_lossy(&out.stderr).contains("current-column"), "{}", text(&out));
}

#[test]
fn validate_takes_drive_logs_through_the_drive_of_the_parameter_file() {
    let dir = tempfile::tempdir().unwrap();
    let delay = ["--current-column", "--delay", "voltage=1,current=1"];
    let fitted_on = qube_log(dir.path(), 21, "500", &delay);
    let held_out = qube_log(dir.path(), 22, "500", &delay);
    let params = dir.path().join("fitted.toml");
    ok(&furuta(&["identify", p(&fitted_on), "--params", QUBE, "--known", KNOWN, "--params-out", p(&params)]));
    let written = std::fs::read_to_string(&params).unwrap();
    assert!(written.contains("drive = \"voltage\"") && written.contains("# identified; [N.m/A]"), "{written}");
    let prediction = |params: &str, extra: &[&str]| {
        let json = dir.path().join("validation.json");
        let out = furuta(&[&["validate", p(&held_out), "--params", params, "--json", p(&json)][..], extra].concat());
        ok(&out);
        let v: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        (v["fit"]["nrmse_theta1_prediction"].as_f64().unwrap(), text(&out))
    };
    let given = ["--delay", "voltage=1,current=1"];
    let (fitted, printed) = prediction(p(&params), &given);
    // The parameter file without friction and the log read without its delays predict worse.
    let (unfitted, _) = prediction(QUBE, &given);
    let (undelayed, _) = prediction(p(&params), &["--delay", "voltage=0,current=0"]);
    assert!(fitted < 5e-4, "{printed}");
    assert!(unfitted > 3.0 * fitted && undelayed > 3.0 * fitted, "{fitted} {unfitted} {undelayed}");
    // The written file carries the delays the fit found: validate removes them unasked.
    let (from_file, printed_from_file) = prediction(p(&params), &[]);
    assert_eq!(from_file, fitted, "{printed_from_file}");
    assert!(printed_from_file.contains("the logs' delays are"), "{printed_from_file}");
    let (_, printed_undelayed) = prediction(QUBE, &[]);
    assert!(printed_undelayed.contains("no delay removed"), "{printed_undelayed}");
    // A drive log with a parameter file of the torque drive is refused as identify refuses it.
    let table1 = concat!(env!("CARGO_MANIFEST_DIR"), "/resources/rigs/table1.toml");
    let out = furuta(&["validate", p(&held_out), "--params", table1]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    assert!(text(&out).contains("a voltage drive's log"), "{}", text(&out));
}

#[test]
fn mat_files_hold_the_voltage_and_the_current_as_channels() {
    // Fixtures written by scipy.io.savemat from qube_voltage.csv (tests/data/mat/make_drive_fixtures.py).
    let data = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/mat/");
    let file = |name: &str| format!("{data}{name}");
    let dir = tempfile::tempdir().unwrap();
    let fit = |args: &[&str]| {
        let (v, printed) = identify(dir.path(), &[args, &["--params", QUBE, "--known", KNOWN]].concat());
        assert_eq!(v["drive"]["current_logged"], true, "{printed}");
        v
    };
    let csv = fit(&[&file("qube_voltage.csv")]);
    let rows =
        fit(&[&file("qube_rows.mat"), "--mat", "t=time,voltage=u(1,:),theta0=y(1,:),theta1=y(2,:),current=y(3,:)"]);
    let vectors = fit(&[&file("qube_vectors.mat")]);
    for v in [&rows, &vectors] {
        assert_eq!(v["parameters"], csv["parameters"]);
        assert_eq!(v["drive"], csv["drive"]);
    }
    assert!(error(&csv, "km", truth("km")) < 0.02 && error(&csv, "Rm", truth("Rm")) < 0.02);
    // One input per log.
    let out = furuta(&["identify", &file("qube_rows.mat"), "--mat", "tau=u(1,:),voltage=u(1,:)", "--params", QUBE]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    assert!(text(&out).contains("--mat names tau and voltage"), "{}", text(&out));
}

#[test]
fn a_voltage_log_of_a_rig_without_arm_damping_presents_the_combination_as_fitted_and_b0_without_a_value() {
    // The rig file's own b0 = 0: the fit holds b0 at its bound 0, and b0 + km²/Rm is still
    // what the log determines (it is km²/Rm), while b0 alone is not shown as a fitted 0.
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("qube.csv");
    ok(&furuta(&["synth", "--params", QUBE, "--amplitude", "8", "--duration", "5", "--seed", "3", "-o", p(&log)]));
    let (v, printed) = identify(dir.path(), &[p(&log), "--params", QUBE, "--known", KNOWN]);
    let b0 = &v["parameters"]["b0"];
    assert!(b0["value"].is_null() && b0["fitted"] == false, "{printed}");
    let combination = &v["parameters"]["b0+km2/Rm"];
    assert_eq!(combination["fitted"], true, "{printed}");
    assert!(error(&v, "b0+km2/Rm", truth("km") * truth("km") / truth("Rm")) < 0.02, "{printed}");
}

#[test]
fn a_given_km_that_the_logged_current_contradicts_is_a_poor_fit_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let log = qube_log(dir.path(), 7, "500", &["--current-column"]);
    // The true km held: the fit converges and meets the current equation's residual.
    let right = format!("{KNOWN},km={}", truth("km"));
    let (v, printed) = identify(dir.path(), &[p(&log), "--params", QUBE, "--known", &right]);
    assert_eq!(v["status"], "converged", "{printed}");
    // A km 19 % off held: exit 3, no fitted values, the reason names km and the free fit's.
    let wrong = format!("{KNOWN},km={}", truth("km") * 1.19);
    let json = dir.path().join("wrong.json");
    let out = furuta(&["identify", p(&log), "--params", QUBE, "--known", &wrong, "--json", p(&json)]);
    assert_eq!(out.status.code(), Some(3), "{}", text(&out));
    let printed = text(&out);
    assert!(printed.contains("the logged current contradicts the given km = "), "{printed}");
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert!(v["parameters"]["I0"]["value"].is_null(), "{printed}");
}

#[test]
fn a_current_log_and_a_voltage_log_in_one_fit_are_refused_naming_both_files_and_drives() {
    let dir = tempfile::tempdir().unwrap();
    let voltage = qube_log(dir.path(), 11, "500", &[]);
    let current_rig = concat!(env!("CARGO_MANIFEST_DIR"), "/resources/rigs/table1-current.toml");
    let current = dir.path().join("current.csv");
    let args = ["synth", "--params", current_rig, "--amplitude", "0.5", "--duration", "2", "--rate", "500"];
    ok(&furuta(&[&args[..], &["-o", p(&current)]].concat()));
    let torque = dir.path().join("torque.csv");
    ok(&furuta(&["synth", "--duration", "2", "--rate", "500", "-o", p(&torque)]));
    let params = dir.path().join("fit.toml");
    // Whichever drive the parameter file has, and with a torque log beside them.
    for rig in [QUBE, current_rig] {
        for files in [vec![p(&current), p(&voltage)], vec![p(&torque), p(&voltage), p(&current)]] {
            let out = furuta(&[&["identify"][..], &files, &["--params", rig, "--params-out", p(&params)]].concat());
            assert_eq!(out.status.code(), Some(2), "{files:?}: {}", text(&out));
            let t = text(&out);
            for w in [p(&current), "current drive's log", p(&voltage), "voltage drive's log", "separate runs"] {
                assert!(t.contains(w), "{files:?} with {rig}: lacks {w}: {t}");
            }
            assert!(!params.exists(), "no parameter file written");
        }
    }
}
