//! `furuta synth` and `furuta identify` on the QUBE-Servo 2 with its published motor inductance
//! Lm = 1.16 mH, as processes: synth carries the motor current as a fifth state (its log's
//! current is the state i(t_k), which `furuta simulate --input` reproduces), and identify,
//! whose motor is quasi-static, holds Lm at 0 with a note and still finds the mechanics, km,
//! Rm and the delays.

use crate::simulate_current::qube_with_inductance;
use crate::{furuta, ok, p, text};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// The published inductance [H], km [N·m/A] and Rm [Ω] of the QUBE-Servo 2.
const LM: f64 = 1.16e-3;
const KM: f64 = 0.042;
const RM: f64 = 8.4;

/// The rows of a CSV with a header, and the header.
fn csv(path: &Path) -> (String, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_string();
    (header, lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect())
}

/// A noiseless 2 s, 1 kHz log of `rig` under a 4 V RMS multisine, exact angles and current.
fn exact_log(dir: &Path, rig: &Path, name: &str) -> PathBuf {
    let out = dir.join(name);
    let mut args = vec!["synth", "--params", p(rig), "--amplitude", "4", "--duration", "2", "--lines0", "0"];
    args.extend(["--lines1", "0", "--torque-noise", "0", "--current-column", "--current-noise", "0", "-o", p(&out)]);
    ok(&furuta(&args));
    out
}

#[test]
fn synth_logs_the_motor_current_state_which_lags_the_quasi_static_one_by_a_sample() {
    let dir = tempfile::tempdir().unwrap();
    let with_lm = exact_log(dir.path(), &qube_with_inductance(dir.path(), LM), "lm.csv");
    let quasi = exact_log(dir.path(), &qube_with_inductance(dir.path(), 0.0), "quasi.csv");
    let ((header, l), (_, q)) = (csv(&with_lm), csv(&quasi));
    assert_eq!(header, "t,voltage,theta0,theta1,current");
    assert_eq!(l[0][4], 0.0, "the motor current starts at rest");
    assert!(q[0][4] != 0.0, "the quasi-static current jumps with the voltage");
    // Lm/Rm = 0.14 ms against a 1 ms sample: i(t_k) has settled to the quasi-static current of
    // the voltage held over the sample before, (v_(k−1) − km·θ̇0(t_k))/Rm, which the quasi-static
    // log holds at row k − 1 with θ̇0(t_(k−1)).
    let peak = q.iter().fold(0.0f64, |m, r| m.max(r[4].abs()));
    let (mut lagged, mut aligned) = (0.0f64, 0.0f64);
    for k in 1..l.len() {
        lagged = lagged.max((l[k][4] - q[k - 1][4]).abs());
        aligned = aligned.max((l[k][4] - q[k][4]).abs());
    }
    assert!(peak > 0.3, "the multisine drives {peak} A");
    assert!(lagged < 0.05 * peak && aligned > 4.0 * lagged, "one sample behind: {lagged} A, aligned: {aligned} A");
    // The inductance slows the torque only a little: the arms stay within 10 mrad over 2 s.
    let worst = l.iter().zip(&q).fold(0.0f64, |m, (a, b)| m.max((a[2] - b[2]).abs()));
    assert!(worst > 0.0 && worst < 1e-2, "arm angles differ by {worst} rad");

    // simulate --input of the log replays the same five-state model from the log's first current.
    let sim = dir.path().join("sim.csv");
    let rig = qube_with_inductance(dir.path(), LM);
    ok(&furuta(&["simulate", "--params", p(&rig), "--input", p(&with_lm), "--tolerance", "1e-10", "-o", p(&sim)]));
    let (header, s) = csv(&sim);
    assert_eq!(header, "t,voltage,theta0,omega0,theta1,omega1,current");
    for (a, b) in l.iter().zip(&s) {
        assert!((a[4] - b[6]).abs() < 1e-8, "t = {}: current {} vs {}", a[0], a[4], b[6]);
        assert!((a[2] - b[2]).abs() < 1e-6 && (a[3] - b[4]).abs() < 1e-6, "t = {}: {a:?} vs {b:?}", a[0]);
        // the quasi-static current of the state, to within the inductance's lag
        assert!((b[6] - (b[1] - KM * b[3]) / RM).abs() < 0.6, "{b:?}");
    }
}

/// Synthetic truth of the fit below; km and Rm are the file's.
const TRUTH: [(&str, f64); 6] =
    [("I0", 2.3339e-4), ("J1", 3.3282e-5), ("b0", 1e-4), ("b1", 1e-5), ("km", KM), ("Rm", RM)];

#[test]
fn identify_holds_lm_at_zero_with_a_note_and_finds_the_qube_within_the_acceptance() {
    let dir = tempfile::tempdir().unwrap();
    let rig = qube_with_inductance(dir.path(), LM);
    // Three logs of 3, 5 and 8 s every 2 ms: 8 V RMS clamped at ±10 V (over the top), the
    // file's 512-line encoders, 3 mA of current noise, the voltage applied one sample late.
    let set = "I0=2.3339e-4,J1=3.3282e-5,b0=1e-4,b1=1e-5,fc0=0,fc1=0";
    let mut logs = Vec::new();
    for (seed, duration) in [("1", "3"), ("2", "5"), ("3", "8")] {
        let out = dir.path().join(format!("qube{seed}.csv"));
        let mut args = vec!["synth", "--params", p(&rig), "--set", set, "--amplitude", "8", "--duration", duration];
        args.extend(["--rate", "500", "--torque-noise", "1e-4", "--seed", seed, "--current-column"]);
        args.extend(["--current-noise", "0.003", "--delay", "voltage=1", "-o", p(&out)]);
        ok(&furuta(&args));
        logs.push(out);
    }
    let theta1: Vec<f64> = csv(&logs[2]).1.iter().map(|r| r[3]).collect();
    assert!(theta1.iter().any(|t| !(0.0..=2.0 * std::f64::consts::PI).contains(t)), "over the top");
    let json = dir.path().join("fit.json");
    let paths: Vec<&str> = logs.iter().map(|l| p(l)).collect();
    let written = dir.path().join("identified.toml");
    let known = ["--params", p(&rig), "--known", "L0=0.085,m1=0.024,l1=0.0645", "--json", p(&json)];
    let known = [&known[..], &["--params-out", p(&written)]].concat();
    let out = furuta(&[&["identify"][..], &paths, &known].concat());
    ok(&out);
    let printed = text(&out);
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["status"], "converged", "{printed}");
    for (name, truth) in TRUTH {
        let got = v["parameters"][name]["value"].as_f64().unwrap();
        let bound = if name.starts_with('b') { 0.2 } else { 0.02 };
        assert!((got / truth - 1.0).abs() < bound, "{name} = {got} against {truth}: {printed}");
    }
    // The voltage's delay is found; the current, sampled after settling to the voltage held
    // over the sample before, shows as one sample of current delay (as the note says).
    let d = &v["drive"]["delays"];
    assert_eq!((d["input"].as_u64(), d["current"].as_u64()), (Some(1), Some(1)), "{printed}");
    assert!(printed.contains("Lm is held at 0 (the quasi-static motor), not at the given 1.16e-3 H"), "{printed}");
    assert!(printed.contains("one sample of current delay"), "{printed}");
    // The parameter file written keeps the rig's inductance as given, and simulate runs it.
    let file = std::fs::read_to_string(&written).unwrap();
    assert!(file.lines().any(|l| l.starts_with("Lm = 1.16e-3") && l.contains("given")), "{file}");
    let out = furuta(&["simulate", "--params", p(&written), "--stop", "0.1", "-o", p(&dir.path().join("s.csv"))]);
    ok(&out);

    // validate takes the file too, with the same note; the current residual is the noise's
    // with the sample of delay the note names, and far above it without.
    let residual = |delay: &str| {
        let out = furuta(&["validate", "--params", p(&rig), p(&logs[0]), "--delay", delay]);
        ok(&out);
        let t = text(&out);
        assert!(t.contains("Lm is held at 0 (the quasi-static motor), not at the given 1.16e-3 H"), "{t}");
        let at = t.find("current residual ").unwrap_or_else(|| panic!("{t}")) + "current residual ".len();
        t[at..].split_whitespace().next().unwrap().parse::<f64>().unwrap()
    };
    let (with, without) = (residual("voltage=1,current=1"), residual("voltage=1,current=0"));
    assert!(with < 4e-3 && without > 5.0 * with, "current residual {with} A with the delay, {without} A without");
}
