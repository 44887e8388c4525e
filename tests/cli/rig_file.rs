//! A parameter file is the rig: `identify --params rig.toml --params-out fit.toml` keeps every
//! key the fit did not estimate (the encoders, the drive's limits and inductance) and writes
//! the logger's delays it estimated as keys (`input_delay`, `current_delay`); `validate`,
//! `simulate --input`, `fmu` and `design --from-fit` take them from there with no option
//! retyped; the fit's JSON records the encoders and the drive's limits.
#![allow(clippy::unwrap_used)] // a test fails loudly on purpose
use crate::{furuta, ok, p, text};
use std::io::Read;
use std::path::{Path, PathBuf};

const INDUCTANCE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/resources/rigs/qube-servo-2-inductance.toml");
const QUBE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/resources/rigs/qube-servo-2.toml");

/// A 10 s voltage log of `rig` at 500 Hz with a logged current, the logger delaying the
/// voltage by one sample and the current by one.
fn log(dir: &Path, rig: &str, name: &str, seed: &str, excitation: &str) -> PathBuf {
    let path = dir.join(name);
    let args = [
        "synth",
        "--params",
        rig,
        "-o",
        p(&path),
        "--amplitude",
        "2",
        "--current-column",
        "--delay",
        "voltage=1,current=1",
        "--rate",
        "500",
        "--seed",
        seed,
        "--excitation",
        excitation,
    ];
    ok(&furuta(&args));
    path
}

/// The value of `key` in a parameter file's text, as written (`None` if the key is absent).
fn key<'a>(toml: &'a str, key: &str) -> Option<&'a str> {
    toml.lines().find_map(|l| {
        let (k, v) = l.split_once('=')?;
        (k.trim() == key).then(|| v.split('#').next().unwrap().trim())
    })
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The current residual [A] `validate` reports for the log.
fn current_residual(out: &std::process::Output) -> f64 {
    let t = text(out);
    let at = t.find("current residual ").unwrap_or_else(|| panic!("{t}")) + "current residual ".len();
    t[at..].split_whitespace().next().unwrap().parse().unwrap()
}

#[test]
fn params_out_is_the_whole_rig_and_every_command_reads_it() {
    let dir = tempfile::tempdir().unwrap();
    let fitted = log(dir.path(), INDUCTANCE, "fitted.csv", "5", "multisine");
    let held = log(dir.path(), INDUCTANCE, "held.csv", "6", "chirp");
    let (rig, fit) = (dir.path().join("rig.toml"), dir.path().join("fit.json"));
    let out = furuta(&["identify", p(&fitted), "--params", INDUCTANCE, "--params-out", p(&rig), "--json", p(&fit)]);
    ok(&out);
    let toml = std::fs::read_to_string(&rig).unwrap();
    // The keys the fit did not estimate, as the rig's file gives them.
    for (name, value) in
        [("cpr0", "512"), ("cpr1", "512"), ("drive", "\"voltage\""), ("Lm", "1.16e-3"), ("v_max", "1e1")]
    {
        assert_eq!(key(&toml, name), Some(value), "{name} in\n{toml}");
    }
    assert_eq!(key(&toml, "eps").map(|v| v.parse::<f64>().unwrap()), Some(0.01), "{toml}");
    // The delays estimated, as keys: the voltage's one sample; the current's one sample of the
    // logger and one of the inductance the fit holds at 0 (its note says so).
    let f = json(&fit);
    assert_eq!(f["drive"]["delays"]["input"], 1, "{}", f["drive"]);
    assert_eq!(key(&toml, "input_delay"), Some("1"), "{toml}");
    assert_eq!(key(&toml, "current_delay").map(str::to_string), Some(f["drive"]["delays"]["current"].to_string()));
    // The JSON records the encoders and the drive's limits.
    assert_eq!((f["encoders"]["lines0"].as_u64(), f["encoders"]["lines1"].as_u64()), (Some(512), Some(512)));
    assert_eq!(f["encoders"]["source1"], "parameter file");
    assert_eq!(f["drive"]["parameters"]["v_max"]["value"].as_f64(), Some(10.0));
    assert_eq!(f["drive"]["parameters"]["v_max"]["fitted"], false);

    // validate takes the file's delays: the current residual is the log's noise (3 mA), as
    // with the delays retyped, and well below the residual without them.
    let with_file = furuta(&["validate", p(&held), "--params", p(&rig)]);
    ok(&with_file);
    assert!(text(&with_file).contains("delays are"), "{}", text(&with_file));
    let delay = format!("voltage=1,current={}", f["drive"]["delays"]["current"]);
    let retyped = furuta(&["validate", p(&held), "--params", p(&rig), "--delay", &delay]);
    let none = furuta(&["validate", p(&held), "--params", p(&rig), "--delay", "voltage=0,current=0"]);
    let (a, b, c) = (current_residual(&with_file), current_residual(&retyped), current_residual(&none));
    assert_eq!(a, b, "the file's delays are the retyped ones");
    assert!(a < 4e-3 && c > 2.0 * a, "current residual {a} A with the file's delays, {c} A without");

    // simulate --input applies the input delay: the command acts one row after it is logged.
    let replay = dir.path().join("replay.csv");
    let out = furuta(&["simulate", "--input", p(&fitted), "--params", p(&rig), "-o", p(&replay)]);
    ok(&out);
    assert!(text(&out).contains("input_delay = 1"), "{}", text(&out));
    let column = |path: &Path| -> Vec<f64> {
        let mut r = csv::Reader::from_path(path).unwrap();
        let at = r.headers().unwrap().iter().position(|h| h == "voltage").unwrap();
        r.records().map(|row| row.unwrap()[at].parse().unwrap()).collect()
    };
    let (logged, acted) = (column(&fitted), column(&replay));
    assert_eq!(acted[0], 0.0);
    assert_eq!(&acted[1..200], &logged[..199]);

    // The FMU's encoders are the rig's: 512 lines, so 1024 counts at hanging.
    let fmu = dir.path().join("rig.fmu");
    ok(&furuta(&["fmu", "--params", p(&rig), "-o", p(&fmu)]));
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&fmu).unwrap()).unwrap();
    let mut xml = String::new();
    zip.by_name("modelDescription.xml").unwrap().read_to_string(&mut xml).unwrap();
    for name in ["cpr0", "cpr1"] {
        let at = xml.find(&format!("name=\"{name}\"")).unwrap();
        let element = &xml[at..at + xml[at..].find("</ScalarVariable>").unwrap()];
        assert!(element.contains("start=\"512\""), "{element}");
    }

    // design --from-fit takes the fit's encoders and the drive's limit: no --max-command.
    let (design, report) = (dir.path().join("design.csv"), dir.path().join("design.json"));
    let out = furuta(&["design", "--from-fit", p(&fit), "--evaluations", "2", "-o", p(&design), "--json", p(&report)]);
    ok(&out);
    let d = json(&report);
    assert_eq!((d["design_point"]["lines0"].as_u64(), d["design_point"]["lines1"].as_u64()), (Some(512), Some(512)));
    assert_eq!(d["limits"]["max_command"].as_f64(), Some(10.0));
    assert!(!text(&out).contains("inf V"), "{}", text(&out));

    // A second fit with the written file takes its delays as given.
    let again = dir.path().join("again.json");
    ok(&furuta(&["identify", p(&held), "--params", p(&rig), "--json", p(&again), "-q"]));
    let g = json(&again);
    assert_eq!(g["drive"]["delays"]["estimated"], false);
    assert_eq!(g["drive"]["delays"]["input"], 1);
}

#[test]
fn a_delay_key_is_checked_at_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let rig = dir.path().join("rig.toml");
    let qube = std::fs::read_to_string(QUBE).unwrap();
    let lines = qube.lines().count() + 1;
    for (extra, says) in [("input_delay = 7\n", "from 0 to 3"), ("current_delay = 0.5\n", "whole number")] {
        std::fs::write(&rig, format!("{qube}{extra}")).unwrap();
        let out = furuta(&["fmu", "--params", p(&rig), "-o", p(&dir.path().join("x.fmu"))]);
        assert_eq!(out.status.code(), Some(2), "{}", text(&out));
        let t = text(&out);
        assert!(t.contains(&format!("line {lines}")) && t.contains(says), "{t}");
    }
    // On a torque rig the key is refused: a torque log's delay is not the drive's.
    std::fs::write(&rig, "b0 = 1e-4\ninput_delay = 1\n").unwrap();
    let out = furuta(&["simulate", "--params", p(&rig)]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out).contains("input_delay") && text(&out).contains("set `drive`"), "{}", text(&out));
}
