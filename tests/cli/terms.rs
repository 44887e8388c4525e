//! The optional model terms as a user meets them (issue 26): `identify --terms` fits them,
//! `select` tells which the logs support by held-out prediction, `--params-out` and `simulate`
//! carry them, and mistakes get a clear message. The logs here are `furuta synth`'s; the
//! independent generator's cases are in tests/fmpy/test_terms.py.

use serde_json::Value;

use crate::{furuta, ok, p, text};

/// The synthetic rig of these tests: Table I with friction, and the terms given.
fn rig(dir: &std::path::Path, name: &str, terms: &str) -> std::path::PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, format!("b0 = 4e-4\nfc0 = 3e-3\nb1 = 2e-5\nfc1 = 1e-4\n{terms}")).unwrap();
    path
}

fn synth(rig: &std::path::Path, seed: &str, out: &std::path::Path) {
    ok(&furuta(&["synth", "--params", p(rig), "--duration", "8", "--seed", seed, "-o", p(out)]));
}

const KNOWN: &str = "m1=0.038,L0=0.1414,g=9.81,eps=0.01";

fn json(path: &std::path::Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn identify_fits_a_spring_and_a_bias_and_writes_them_to_the_parameter_file() {
    let dir = tempfile::tempdir().unwrap();
    let file = rig(dir.path(), "spring.toml", "k0 = 5e-3\ntau_bias = 2e-3\n");
    let log = dir.path().join("log.csv");
    synth(&file, "3", &log);
    let (fit, out) = (dir.path().join("fit.json"), dir.path().join("fit.toml"));
    let run = furuta(&[
        "identify",
        p(&log),
        "--known",
        KNOWN,
        "--terms",
        "spring,bias",
        "--json",
        p(&fit),
        "--params-out",
        p(&out),
        "--quiet",
    ]);
    ok(&run);
    let fit = json(&fit);
    assert_eq!(fit["status"], "converged", "{}", text(&run));
    for (name, truth) in [("k0", 5e-3), ("tau_bias", 2e-3)] {
        let v = fit["parameters"][name]["value"].as_f64().unwrap();
        let se = fit["parameters"][name]["stderr"].as_f64().unwrap();
        assert!(((v - truth) / truth).abs() < 0.05, "{name} = {v} (truth {truth})");
        assert!(se > 0.0 && (v - truth).abs() < 5.0 * se, "{name} = {v} ± {se} (truth {truth})");
    }
    let written = furuta_model::ParameterFile::from_toml_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert!((written.parameters.k0 - 5e-3).abs() < 2.5e-4, "{}", written.parameters.k0);
    // The terms not fitted stay out of the file and the table: the paper's model has none.
    let table = String::from_utf8_lossy(&run.stdout).into_owned();
    assert!(table.lines().any(|l| l.starts_with("k0 ")) && !table.lines().any(|l| l.starts_with("fs0 ")), "{table}");
    assert!(!std::fs::read_to_string(&out).unwrap().contains("fs0"));

    // Without the terms the same log is a poor fit: the model needs a disturbance it cannot give.
    let plain = furuta(&["identify", p(&log), "--known", KNOWN, "--quiet"]);
    assert_eq!(plain.status.code(), Some(3), "{}", text(&plain));
    assert!(text(&plain).contains("status: poor fit"), "{}", text(&plain));
}

#[test]
fn select_chooses_the_spring_a_rig_has_and_leaves_out_the_one_it_has_not() {
    let dir = tempfile::tempdir().unwrap();
    for (rig_terms, expect) in [("k0 = 5e-3\n", "spring"), ("", "none")] {
        let file = rig(dir.path(), "rig.toml", rig_terms);
        let (fit_log, held) = (dir.path().join("fit.csv"), dir.path().join("held.csv"));
        synth(&file, "3", &fit_log);
        synth(&file, "8", &held);
        let (sel, chosen) = (dir.path().join("sel.json"), dir.path().join("chosen.toml"));
        let run = furuta(&[
            "select",
            p(&fit_log),
            "--validate",
            p(&held),
            "--known",
            KNOWN,
            "--terms",
            "spring",
            "--json",
            p(&sel),
            "--params-out",
            p(&chosen),
            "--quiet",
        ]);
        ok(&run);
        let out = String::from_utf8_lossy(&run.stdout).into_owned();
        assert!(out.contains(&format!("chosen: {expect} ")), "{out}");
        let sel = json(&sel);
        assert_eq!(sel["chosen"], expect, "{out}");
        let names: Vec<&str> =
            sel["candidates"].as_array().unwrap().iter().map(|c| c["name"].as_str().unwrap()).collect();
        assert_eq!(names, ["none", "spring"]);
        let spring = &sel["candidates"][1];
        let (k0, se) = (spring["parameters"]["k0"].as_f64().unwrap(), spring["stderr"]["k0"].as_f64().unwrap());
        for c in sel["candidates"].as_array().unwrap() {
            assert!(c["validation"]["nrmse"].as_f64().is_some() || c["status"] != "converged", "{c}");
            assert!(c["bic"].as_f64().is_some() && c["aic"].as_f64().is_some(), "{c}");
        }
        let file = std::fs::read_to_string(&chosen).unwrap();
        if expect == "spring" {
            assert!(((k0 - 5e-3) / 5e-3).abs() < 0.05, "k0 = {k0}");
            assert!(file.contains("k0 = "), "{file}");
        } else {
            // No spring on the rig: its estimate is 0 within two standard errors.
            assert!(k0.abs() < 2.0 * se, "k0 = {k0} ± {se} on a rig without a spring");
            assert!(!file.contains("k0 = "), "{file}");
        }
    }
}

#[test]
fn mistakes_with_terms_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("log.csv");
    ok(&furuta(&["synth", "--duration", "2", "-o", p(&log)]));
    let run = furuta(&["identify", p(&log), "--terms", "spring,cable"]);
    assert_eq!(run.status.code(), Some(2));
    assert!(text(&run).contains("`cable` is not a model term") && text(&run).contains("stribeck"), "{}", text(&run));
    let run = furuta(&["identify", p(&log), "--terms", "spring", "--fix", "k0"]);
    assert_eq!(run.status.code(), Some(2));
    assert!(text(&run).contains("--fix k0") && text(&run).contains("--terms spring"), "{}", text(&run));
    let run = furuta(&["select", p(&log), "--validate", p(&log), "--profile", "b1"]);
    assert_eq!(run.status.code(), Some(2));
    assert!(text(&run).contains("--profile"), "{}", text(&run));
    // A Stribeck static torque below the joint's Coulomb torque is no parameter set.
    let bad = rig(dir.path(), "bad.toml", "fs1 = 5e-5\n");
    let run = furuta(&["synth", "--params", p(&bad), "-o", p(&dir.path().join("x.csv"))]);
    assert_eq!(run.status.code(), Some(2));
    assert!(text(&run).contains("fs1") && text(&run).contains("Coulomb"), "{}", text(&run));
    assert!(!dir.path().join("x.csv").exists());
}

#[test]
fn linearize_takes_a_named_equilibrium_where_the_spring_balances_the_bias() {
    let dir = tempfile::tempdir().unwrap();
    for (terms, theta0, u) in [("k0 = 5e-3\ntau_bias = 2e-3\n", 0.4, 0.0), ("tau_bias = 1e-3\n", 0.0, -1e-3)] {
        let file = rig(dir.path(), "rig.toml", terms);
        let lin = dir.path().join("lin.json");
        let run = furuta(&["linearize", "--params", p(&file), "--at", "hanging", "--json", p(&lin)]);
        ok(&run);
        assert!(!text(&run).contains("not an equilibrium"), "{}", text(&run));
        let lin = json(&lin);
        assert!((lin["x"][0].as_f64().unwrap() - theta0).abs() < 1e-12, "{terms}: {}", lin["x"]);
        assert!((lin["u"][0].as_f64().unwrap() - u).abs() < 1e-12, "{terms}: {}", lin["u"]);
        // The spring stiffens the arm: ∂θ̈0/∂θ0 = −k0·(M⁻¹)₀₀, negative with a spring, 0 without.
        let a10 = lin["A"][1][0].as_f64().unwrap();
        assert!(if theta0 > 0.0 { a10 < 0.0 } else { a10 == 0.0 }, "{terms}: A[1][0] = {a10}");
    }
}

#[test]
fn a_voltage_rigs_bias_is_read_as_its_amplifier_offset() {
    let dir = tempfile::tempdir().unwrap();
    let qube = concat!(env!("CARGO_MANIFEST_DIR"), "/resources/rigs/qube-servo-2.toml");
    let log = dir.path().join("qube.csv");
    let synth = ["synth", "--params", qube, "--set", "k0=1e-3,v_offset=0.1", "--duration", "10", "--rate", "500"];
    ok(&furuta(&[&synth[..], &["-o", p(&log)]].concat()));
    let run = furuta(&["identify", p(&log), "--params", qube, "--terms", "spring,bias", "--quiet"]);
    ok(&run);
    let out = text(&run);
    let note = out.lines().find(|l| l.contains("v_offset = ")).unwrap_or_else(|| panic!("{out}"));
    let v: f64 = note.split("v_offset = ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
    assert!((v - 0.1).abs() < 0.01, "{note}");
}
