//! An arm-locked fit's parameter file (issue 13, smaller items): the values it identified, the
//! ones asked for that an arm-locked log cannot inform (I0, l1, the arm's friction: the given
//! values, kept) and the given ones each in their own section, every line saying which it is;
//! `furuta simulate --params` reads it.

use serde_json::Value;

use crate::{furuta, ok, p};

#[test]
fn an_arm_locked_parameter_file_marks_the_values_it_did_not_identify() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("drop.csv");
    ok(&furuta(&["synth", "--arm-locked", "--theta1", "1.6", "--duration", "4", "-o", p(&log)]));
    let (json, params) = (dir.path().join("fit.json"), dir.path().join("fit.toml"));
    let out = furuta(&["identify", p(&log), "--arm-locked", "--json", p(&json), "--params-out", p(&params), "--quiet"]);
    ok(&out);
    let file = std::fs::read_to_string(&params).unwrap();
    let line = |name: &str| {
        file.lines().find(|l| l.split_whitespace().next() == Some(name)).unwrap_or_else(|| panic!("{name}: {file}"))
    };
    let section_of = |name: &str| {
        let at = file.find(line(name)).unwrap();
        file[..at].lines().rev().find(|l| l.starts_with("# ") && !l.contains(" = ")).unwrap().to_string()
    };
    for name in ["J1", "b1", "fc1"] {
        assert!(line(name).contains("# identified;"), "{}", line(name));
        assert!(section_of(name).contains("identified from the logs"), "{name}: {file}");
    }
    for name in ["I0", "l1", "b0", "fc0"] {
        assert!(line(name).contains("# not identified: given value kept"), "{}", line(name));
        assert!(section_of(name).starts_with("# not identified"), "{name}: {file}");
    }
    for name in ["L0", "m1", "g", "eps"] {
        assert!(line(name).contains("# given;"), "{}", line(name));
    }
    // The table and the JSON say the same.
    let stdout = String::from_utf8_lossy(&out.stdout);
    let row = stdout.lines().find(|l| l.starts_with("I0")).unwrap();
    assert!(row.contains("not identified: given value kept") && !row.contains(" fitted"), "{row}");
    let fit: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(fit["parameters"]["I0"]["fitted"], false);
    assert!(fit["parameters"]["I0"]["not_identified"].is_string(), "{}", fit["parameters"]["I0"]);
    assert_eq!(fit["parameters"]["J1"]["fitted"], true);
    // The file still feeds the simulator, with the fitted J1.
    let j1 = fit["parameters"]["J1"]["value"].as_f64().unwrap();
    assert!(line("J1").starts_with(&format!("J1 = {j1:e}")), "{}", line("J1"));
    ok(&furuta(&["simulate", "--params", p(&params), "--stop", "0.1"]));
}
