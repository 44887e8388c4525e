//! Logs as tools write them: `;`- and tab-separated files and numpy's `savetxt` header
//! (`# t,tau,theta0,theta1`) read as the same log as the comma-separated original.

use serde_json::Value;
use std::process::Command;

fn identify_i0(path: &std::path::Path, json: &std::path::Path) -> f64 {
    let out = Command::new(env!("CARGO_BIN_EXE_furuta"))
        .args(["identify", path.to_str().unwrap(), "--method", "ls", "--json", json.to_str().unwrap(), "--quiet"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}: {}", path.display(), String::from_utf8_lossy(&out.stderr));
    let fit: Value = serde_json::from_str(&std::fs::read_to_string(json).unwrap()).unwrap();
    fit["parameters"]["I0"]["value"].as_f64().unwrap()
}

#[test]
fn semicolons_tabs_and_a_numpy_header_read_as_the_comma_separated_log() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("log.csv");
    let out = Command::new(env!("CARGO_BIN_EXE_furuta"))
        .args(["synth", "--duration", "3", "-o", csv.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = std::fs::read_to_string(&csv).unwrap();
    let json = dir.path().join("fit.json");
    let reference = identify_i0(&csv, &json);
    let variants = [
        ("semicolon.csv", text.replace(',', ";")),
        ("tab.tsv", text.replace(',', "\t")),
        ("numpy.csv", format!("# {text}")),
        ("numpy_semicolon.csv", format!("# {}", text.replace(',', ";"))),
        // An ordinary comment above the header stays a comment.
        ("commented.csv", format!("# recorded on the lab rig, 1 kHz\n{text}")),
    ];
    for (name, contents) in variants {
        let path = dir.path().join(name);
        std::fs::write(&path, contents).unwrap();
        assert_eq!(identify_i0(&path, &json), reference, "{name}");
    }
}
