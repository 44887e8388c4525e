//! Synthetic rigs and logs shared by the identifier's tests (`ident/tests/identifier/`)
//! and the command line's (`tests/cli/`, which include this file with `#[path]`).

#![allow(dead_code)] // each test binary uses part of the helpers

use furuta_ident::RigLog;
use furuta_ident::synth::{SynthSettings, synthesize};
use furuta_model::{Excitation, Parameters, table1};
use serde_json::Value;

/// The parameters in which the synthetic rig ([`furuta_ident::synth::example_rig`])
/// differs from Table I of Antonio-Cruz et al. (2015), as (name, value) pairs in
/// SI units: I0 (kg·m²), J1 (kg·m²), l1 (m), b0 (N·m·s/rad), fc0 (N·m),
/// b1 (N·m·s/rad), fc1 (N·m); `furuta synth --set` takes them as `name=value`.
pub const RIG_TRUTH: [(&str, f64); 7] =
    [("I0", 6e-4), ("J1", 2.2e-4), ("l1", 0.13), ("b0", 4e-4), ("fc0", 3e-3), ("b1", 2e-5), ("fc1", 1e-4)];

/// The synthetic rig, the one the demo, the examples and the benchmarks use.
pub fn rig() -> Parameters {
    let p = furuta_ident::synth::example_rig();
    let mut from_pairs = table1();
    for (name, value) in RIG_TRUTH {
        from_pairs.set(name, value).unwrap();
    }
    assert_eq!(p, from_pairs, "RIG_TRUTH names every value in which example_rig differs from Table I");
    p
}

/// A log of `n` samples at 1 kHz from per-sample functions of k.
pub fn log_from(
    name: &str,
    n: usize,
    tau: impl Fn(usize) -> f64,
    th0: impl Fn(usize) -> f64,
    th1: impl Fn(usize) -> f64,
) -> RigLog {
    RigLog {
        source: name.into(),
        dt: 1e-3,
        t: (0..n).map(|k| k as f64 * 1e-3).collect(),
        tau: (0..n).map(&tau).collect(),
        drive: furuta_model::DriveKind::Torque,
        current: None,
        theta0: (0..n).map(&th0).collect(),
        theta1: (0..n).map(&th1).collect(),
        arm_locked: false,
        resolution0: None,
        resolution1: None,
    }
}

/// Seeded uniform noise in [-1, 1) (splitmix64), a pure function of (seed, k).
pub fn noise(seed: u64, k: usize) -> f64 {
    let mut z = seed.wrapping_add((k as u64 + 1).wrapping_mul(0x9e37_79b9_7f4a_7c15));
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

/// A synthetic log of `seconds` (s) at 1 kHz of the rig `parameters` driven by a
/// 12-tone multisine torque (RMS 0.05 N·m, 0.2–4 Hz), default seed and noise.
pub fn multisine(parameters: Parameters, seconds: f64) -> RigLog {
    let excitation = Excitation::Multisine { rms: 0.05, f_min: 0.2, f_max: 4.0, count: 12 };
    synthesize(&SynthSettings { parameters, excitation, duration: seconds, ..SynthSettings::default() }).unwrap()
}

/// Every number in a JSON value is finite (serde_json writes non-finite floats as null;
/// this checks none slipped through as a string or a huge stand-in either).
pub fn assert_finite_json(v: &Value, path: &str) {
    match v {
        Value::Number(n) => {
            let x = n.as_f64().unwrap_or(f64::NAN);
            assert!(x.is_finite() && x.abs() < 1e300, "{path} = {n}");
        }
        Value::String(s) => assert!(!["NaN", "inf", "-inf", "Infinity"].contains(&s.as_str()), "{path} = {s}"),
        Value::Array(a) => a.iter().enumerate().for_each(|(i, x)| assert_finite_json(x, &format!("{path}[{i}]"))),
        Value::Object(o) => o.iter().for_each(|(k, x)| assert_finite_json(x, &format!("{path}.{k}"))),
        _ => {}
    }
}

/// Whether `text` spells a non-finite number (`NaN`, `inf`, `-inf`, `infinity`) as a word.
pub fn non_finite_word(text: &str) -> bool {
    text.split(|c: char| !c.is_ascii_alphanumeric())
        .any(|w| ["nan", "inf", "infinity"].contains(&w.to_ascii_lowercase().as_str()))
}

/// Log lines joined back into a file's bytes, each line ended by `\n`.
pub fn join_lines(lines: &[String]) -> Vec<u8> {
    let mut s = lines.join("\n");
    s.push('\n');
    s.into_bytes()
}
