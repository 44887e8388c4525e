//! A current drive's loop of finite bandwidth (wc > 0) through the command line: `furuta synth`
//! writes the loop's current, `--set` takes the drive's parameters, `furuta fmu` refuses wc > 0
//! at its key, and `furuta identify` fits km and wc on synthetic logs of the paper's rig
//! (resources/rigs/table1-current.toml: Table I, km = 0.05 N·m/A, i_max = 2 A, wc = 200 rad/s),
//! with and without a logged current, started away from the truth.

use crate::{furuta, ok, p, text};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// The paper's rig on a current drive with a 200 rad/s loop.
const RIG: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/resources/rigs/table1-current.toml");
/// The file's truth: km [N·m/A], wc [rad/s], i_max [A].
const KM: f64 = 0.05;
const WC: f64 = 200.0;
const I_MAX: f64 = 2.0;

/// The columns of a CSV log with a header, by row.
fn rows(path: &Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect()
}

#[test]
fn synth_logs_the_loop_current_as_the_exact_first_order_recursion_of_the_clamped_command() {
    let dir = tempfile::tempdir().unwrap();
    for (set, wc) in [(None, WC), (Some("wc=50,km=0.08"), 50.0)] {
        let log = dir.path().join("loop.csv");
        let mut args = vec!["synth", "--params", RIG, "--excitation", "multisine", "--amplitude", "2.5"];
        args.extend(["--duration", "0.5", "--current-column", "--current-noise", "0", "-o", p(&log)]);
        if let Some(s) = set {
            args.extend(["--set", s]);
        }
        let out = furuta(&args);
        ok(&out);
        let r = rows(&log);
        let header = std::fs::read_to_string(&log).unwrap().lines().next().unwrap().to_string();
        assert_eq!(header, "t,current_command,theta0,theta1,current");
        // i_0 = 0, i_{k+1} = a·i_k + (1 − a)·clamp(u_k, ±i_max), a = e^{−wc·T}
        let a = (-wc * 1e-3f64).exp();
        let mut i = 0.0;
        let mut clamped = 0;
        for (k, row) in r.iter().enumerate() {
            assert!((row[4] - i).abs() < 1e-12, "wc = {wc}, row {k}: {} vs {i}", row[4]);
            let uc = row[1].clamp(-I_MAX, I_MAX);
            clamped += usize::from(uc != row[1]);
            i = a * i + (1.0 - a) * uc;
        }
        assert!(clamped > 0, "the multisine reaches the limit");
        assert!(r.iter().any(|row| row[2] != 0.0), "the torque km·i moves the arm");
    }
}

#[test]
fn set_takes_the_drives_parameters_and_refuses_those_of_another_drive() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("x.csv");
    for (args, words) in [
        (vec!["--params", RIG, "--set", "Rm=3"], vec!["--set", "`Rm`", "\"voltage\"", "\"current\""]),
        (vec!["--set", "km=0.05"], vec!["--set", "`km`", "torque", "--params"]),
        (vec!["--params", RIG, "--set", "wc=-1"], vec!["--set wc=-1", ">= 0"]),
        (vec!["--params", RIG, "--set", "kw=1"], vec!["unknown parameter `kw`", "km", "wc", "i_max"]),
    ] {
        let out = furuta(&[&["synth", "--duration", "0.01", "-o", p(&log)][..], &args].concat());
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", text(&out));
        for w in words {
            assert!(text(&out).contains(w), "{args:?} lacks {w}: {}", text(&out));
        }
        assert!(!log.exists(), "nothing written");
    }
    // a model parameter and a drive parameter in one list
    let out = furuta(&["synth", "--params", RIG, "--set", "I0=5e-4,i_max=0.5", "--duration", "0.01", "-o", p(&log)]);
    ok(&out);
    assert!(text(&out).contains("i_max = 0.5 A"), "{}", text(&out));
}

#[test]
fn the_fmu_takes_a_current_loop_of_finite_bandwidth_as_a_fifth_state() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = dir.path().join("rig.fmu");
    let out = furuta(&["fmu", "--params", RIG, "-o", p(&fmu)]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&fmu).unwrap()).unwrap();
    let mut xml = String::new();
    std::io::Read::read_to_string(&mut zip.by_name("modelDescription.xml").unwrap(), &mut xml).unwrap();
    assert!(xml.contains("name=\"der(current)\"") && xml.contains("name=\"wc\""), "{xml}");
}

/// Three 4 s logs of the rig at 1 kHz, multisine command of 0.6 A RMS, 500/1024-line encoders,
/// seeds from `seed`, with a current of 3 mA noise when `current`.
fn logs(dir: &Path, seed: u64, current: bool) -> Vec<PathBuf> {
    (0..3)
        .map(|j| {
            let out = dir.join(format!("c{seed}-{j}-{current}.csv"));
            let s = (seed * 10 + j).to_string();
            let mut args = vec!["synth", "--params", RIG, "--excitation", "multisine", "--amplitude", "0.6"];
            args.extend(["--duration", "4", "--rate", "1000", "--seed", &s, "-o", p(&out)]);
            if current {
                args.extend(["--current-column", "--current-noise", "0.003"]);
            }
            ok(&furuta(&args));
            out
        })
        .collect()
}

#[test]
fn identify_fits_km_within_1_percent_and_wc_within_10_percent_with_and_without_a_logged_current() {
    let dir = tempfile::tempdir().unwrap();
    // The fit starts from km = 0.04 N·m/A and wc = 100 rad/s, away from the truth.
    let start = dir.path().join("start.toml");
    let text_of_rig = std::fs::read_to_string(RIG).unwrap();
    let off: String = text_of_rig
        .lines()
        .map(|l| match l {
            l if l.starts_with("km =") => "km = 0.04".to_string(),
            l if l.starts_with("wc =") => "wc = 100".to_string(),
            l => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(&start, off).unwrap();
    let mut worst = [[0.0f64; 2]; 2];
    for current in [true, false] {
        for seed in 1..=5 {
            let files = logs(dir.path(), seed, current);
            let json = dir.path().join("fit.json");
            let paths: Vec<&str> = files.iter().map(|f| p(f)).collect();
            let out = furuta(&[&["identify"][..], &paths, &["--params", p(&start), "--json", p(&json)]].concat());
            ok(&out);
            let v: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
            let got = |n: &str| v["parameters"][n]["value"].as_f64().unwrap_or_else(|| panic!("{n}: {}", text(&out)));
            let (ekm, ewc) = ((got("km") / KM - 1.0).abs(), (got("wc") / WC - 1.0).abs());
            assert_eq!(v["parameters"]["wc"]["fitted"], true);
            assert_eq!(v["drive"]["current_logged"], current);
            let w = &mut worst[usize::from(!current)];
            (w[0], w[1]) = (w[0].max(ekm), w[1].max(ewc));
            assert!(ekm < 0.01 && ewc < 0.1, "seed {seed}, current {current}: km {ekm:e}, wc {ewc:e}\n{}", text(&out));
            if current {
                assert!(text(&out).contains("the current loop's recursion"), "{}", text(&out));
            }
        }
    }
    eprintln!(
        "worst relative errors over 5 seeds: with a current km {:e} wc {:e}; without km {:e} wc {:e}",
        worst[0][0], worst[0][1], worst[1][0], worst[1][1]
    );
}

#[test]
fn identify_finds_a_one_sample_current_delay_from_the_loops_recursion_run_from_the_commands() {
    let dir = tempfile::tempdir().unwrap();
    // The fit starts from wc = 100 rad/s: a delay of T = 1 ms and the loop's lag 1/wc = 5 ms
    // both delay the current; the recursion run from the commands tells them apart.
    let start = dir.path().join("start.toml");
    let off = std::fs::read_to_string(RIG).unwrap().replace("wc = 200.0", "wc = 100.0");
    assert!(off.contains("wc = 100.0"));
    std::fs::write(&start, off).unwrap();
    for (delay, expected) in [("current=1", (0, 1)), ("current_command=1,current=1", (1, 1)), ("current=0", (0, 0))] {
        let files: Vec<PathBuf> = (0..3)
            .map(|j| {
                let out = dir.path().join(format!("d{j}.csv"));
                let s = (40 + j).to_string();
                let mut args = vec!["synth", "--params", RIG, "--excitation", "multisine", "--amplitude", "0.6"];
                args.extend(["--duration", "4", "--seed", &s, "--current-column", "--current-noise", "0.003"]);
                args.extend(["--delay", delay, "-o", p(&out)]);
                ok(&furuta(&args));
                out
            })
            .collect();
        let json = dir.path().join("fit.json");
        let paths: Vec<&str> = files.iter().map(|f| p(f)).collect();
        let out = furuta(&[&["identify"][..], &paths, &["--params", p(&start), "--json", p(&json)]].concat());
        ok(&out);
        let v: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        let d = &v["drive"]["delays"];
        assert_eq!(d["estimated"], true);
        let found = (d["input"].as_u64().unwrap(), d["current"].as_u64().unwrap());
        assert_eq!(found, expected, "--delay {delay}: {}", text(&out));
        assert!(text(&out).contains("from the current loop's recursion"), "{}", text(&out));
        let got = |n: &str| v["parameters"][n]["value"].as_f64().unwrap();
        assert!((got("km") / KM - 1.0).abs() < 0.01 && (got("wc") / WC - 1.0).abs() < 0.1, "{delay}: {}", text(&out));
    }
}

#[test]
fn the_current_is_weighed_by_its_noise_at_a_10_ms_sample() {
    // 3 mA of current noise at 100 Hz, where the loop's recursion i_(k+1) = a·i_k + (1 − a)·u_k
    // (a = e^(−2)) leaves √(1 + a²) of the noise and the weight it gave was that over √2: 2.1 mA.
    let rig = concat!(env!("CARGO_MANIFEST_DIR"), "/resources/rigs/table1-current.toml");
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("loop10ms.csv");
    crate::ok(&crate::furuta(&[
        "synth",
        "--params",
        rig,
        "--amplitude",
        "0.5",
        "--duration",
        "8",
        "--rate",
        "100",
        "--current-column",
        "--current-noise",
        "0.003",
        "-o",
        crate::p(&log),
    ]));
    let out = crate::furuta(&["identify", "-q", crate::p(&log), "--params", rig, "--known", "L0=0.1414,m1=0.038"]);
    crate::ok(&out);
    let printed = crate::text(&out);
    let note = printed.lines().find(|l| l.contains("at that wc leaves")).unwrap_or_else(|| panic!("{printed}"));
    let sigma: f64 = note.split("at that wc leaves ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
    assert!((sigma / 3e-3 - 1.0).abs() < 0.1, "{sigma} A: {note}");
}
