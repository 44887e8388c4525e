//! Shared helpers of the `log_*` tests: synthetic logs, rewritten as loggers and tools write
//! them, and fits through the command line.

use serde_json::Value;
use std::path::{Path, PathBuf};

use crate::{furuta, ok, p, text};

/// Writes `furuta synth` output with `extra` options to `dir/name`.
pub fn synth(dir: &Path, name: &str, extra: &[&str]) -> PathBuf {
    let path = dir.join(name);
    let mut args = vec!["synth", "-o", p(&path)];
    args.extend_from_slice(extra);
    ok(&furuta(&args));
    path
}

/// The rows of a log in the default format (`t,tau,theta0,theta1`, header skipped).
pub fn rows(path: &Path) -> Vec<[f64; 4]> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|c| c.parse().unwrap()).collect();
            [v[0], v[1], v[2], v[3]]
        })
        .collect()
}

/// Writes `header` and one line per row, formatted by `line`, to `dir/name`.
pub fn write(
    dir: &Path,
    name: &str,
    header: &str,
    rows: &[[f64; 4]],
    mut line: impl FnMut(&[f64; 4]) -> String,
) -> PathBuf {
    let mut s = format!("{header}\n");
    for r in rows {
        s.push_str(&line(r));
        s.push('\n');
    }
    let path = dir.join(name);
    std::fs::write(&path, s).unwrap();
    path
}

/// `furuta identify LOG… ARGS --json` (quiet): the fit as JSON and what was printed. Panics
/// (showing the output) unless the command succeeds.
pub fn fit(logs: &[&Path], args: &[&str]) -> (Value, String) {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("fit.json");
    let mut all: Vec<&str> = vec!["identify"];
    all.extend(logs.iter().map(|l| p(l)));
    all.extend_from_slice(&["--quiet", "--json", p(&json)]);
    all.extend_from_slice(args);
    let out = furuta(&all);
    ok(&out);
    (serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap(), text(&out))
}

/// A fitted parameter's value.
pub fn value(json: &Value, name: &str) -> f64 {
    json["parameters"][name]["value"].as_f64().unwrap_or_else(|| panic!("{name}: {json}"))
}

/// The fitted parameters of the default set.
pub const FITTED: [&str; 7] = ["I0", "J1", "l1", "b0", "fc0", "b1", "fc1"];

/// Asserts that two fits agree on every parameter of [`FITTED`] to `rel` of their size: both
/// give it a value, or neither does (a least-squares friction below 0, which is not reported);
/// the inertias and l1 have values in both.
pub fn assert_same_fit(a: &Value, b: &Value, rel: f64, what: &str) {
    for name in FITTED {
        let (x, y) = (a["parameters"][name]["value"].as_f64(), b["parameters"][name]["value"].as_f64());
        match (x, y) {
            (Some(x), Some(y)) => {
                assert!((x - y).abs() <= rel * x.abs().max(y.abs()), "{what}: {name} {x:e} against {y:e}")
            }
            (None, None) if !["I0", "J1", "l1"].contains(&name) => {}
            _ => panic!("{what}: {name} {x:?} against {y:?}"),
        }
    }
}
