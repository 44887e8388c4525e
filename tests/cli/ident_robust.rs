//! `furuta identify` as a process on logs that break the solvers (the
//! in-process cases through `pipeline::identify` are in
//! `ident/tests/identifier/robust.rs`): exit code 2 or 3 with a message where
//! the data cannot determine the parameters, no panic, no NaN or infinity in
//! the output or the JSON.

use crate::support::{assert_finite_json, log_from, multisine, noise, non_finite_word};
use furuta_model::Parameters;
use serde_json::Value;
use std::process::Command;

/// Through the command line: exit code 2 or 3 with a message for the logs that do not
/// determine the parameters, and a JSON (when written) of finite numbers or null.
#[test]
fn command_line_exits_2_or_3_and_writes_finite_json() {
    let dir = tempfile::tempdir().unwrap();
    let mut locked = multisine(Parameters::default(), 2.0);
    locked.theta1.iter_mut().for_each(|x| *x = std::f64::consts::PI);
    let cases = [
        (log_from("still.csv", 2000, |k| 0.05 * noise(1, k), |_| 0.3, |_| 3.0), true),
        (locked, true),
        (log_from("noise.csv", 2000, |k| noise(1, k), |k| noise(2, k), |k| 3.0 + noise(3, k)), false),
    ];
    for (i, (log, undetermined)) in cases.into_iter().enumerate() {
        let path = dir.path().join(format!("case{i}.csv"));
        log.write_csv(&path).unwrap();
        for method in ["ls", "cls", "oe"] {
            let json = dir.path().join(format!("case{i}-{method}.json"));
            let out = Command::new(env!("CARGO_BIN_EXE_furuta"))
                .args(["identify", "-q", "--method", method, path.to_str().unwrap(), "--json", json.to_str().unwrap()])
                .output()
                .unwrap();
            let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
            assert!(!text.contains("panicked") && !non_finite_word(&text), "case {i} {method}: {text}");
            let code = out.status.code();
            if undetermined {
                assert!(matches!(code, Some(2 | 3)), "case {i} {method}: {code:?}\n{text}");
                assert!(text.contains("not identifiable") || text.contains("error:"), "case {i} {method}: {text}");
            } else {
                assert!(matches!(code, Some(0 | 2 | 3)), "case {i} {method}: {code:?}\n{text}");
            }
            if json.exists() {
                let v: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
                assert_finite_json(&v, &format!("case {i} {method}"));
            }
        }
    }
}
