//! `furuta design` through the command line: a designed excitation, played by `furuta synth
//! --input` on seeded logs and identified by `furuta identify`, against the flat multisine of
//! the same RMS torque; the table played sample by sample by `synth --input` and `simulate
//! --input`; `--from-fit`; the limits in the simulated logs; the command of a drive rig;
//! refusals and bad input named by file and option.

use crate::{furuta, ok, p, text};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// The example rig of the synthetic logs (`furuta_ident::synth::example_rig`) as a parameter file.
const RIG: &str = "I0 = 6e-4\nJ1 = 2.2e-4\nl1 = 0.13\nb0 = 4e-4\nfc0 = 3e-3\nb1 = 2e-5\nfc1 = 1e-4\n";

/// The QUBE-Servo 2 parameter file (a voltage drive).
const QUBE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/resources/rigs/qube-servo-2.toml");

/// A CSV's header and rows of numbers.
fn table(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let s = std::fs::read_to_string(path).unwrap();
    let mut lines = s.lines();
    let header = lines.next().unwrap().split(',').map(str::to_string).collect();
    let rows = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    (header, rows)
}

/// Column `name` of a CSV.
fn column(path: &Path, name: &str) -> Vec<f64> {
    let (header, rows) = table(path);
    let j = header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name} in {header:?}"));
    rows.iter().map(|r| r[j]).collect()
}

/// A JSON file.
fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The example rig's parameter file in `dir`.
fn rig(dir: &Path) -> PathBuf {
    let path = dir.join("rig.toml");
    std::fs::write(&path, RIG).unwrap();
    path
}

/// `identify LOG --json`: the fitted values of `names`.
fn identify(dir: &Path, log: &Path, names: &[&str]) -> Vec<f64> {
    let out = dir.join("fit.json");
    ok(&furuta(&["identify", p(log), "--json", p(&out), "-q"]));
    let v = json(&out);
    names.iter().map(|n| v["parameters"][n]["value"].as_f64().unwrap()).collect()
}

/// RMS of `v`.
fn rms(v: &[f64]) -> f64 {
    (v.iter().map(|e| e * e).sum::<f64>() / v.len() as f64).sqrt()
}

/// `synth --theta0 --theta1` for `seed`: each encoder's zero placed within one count of the start
/// as `furuta_ident::synth::SynthSettings::with_encoder_zeros` places it (500 and 1024 lines),
/// as repeating an experiment would. The default start sits on the edge of both encoders'
/// counts in every log, which reads the rest of the start as precisely as a zero crossing.
/// The start within a count as the seed places it, the encoders' edges on their zeros (the
/// setting the design's acceptance was measured in; `furuta synth` draws the edges' phases
/// from the seed by default).
fn encoder_zeros(seed: u64) -> [String; 8] {
    let s = furuta_ident::synth::SynthSettings { cpr0: Some(500), cpr1: Some(1024), ..Default::default() };
    let x = s.with_encoder_zeros(seed).initial_state;
    [
        "--theta0".into(),
        x[0].to_string(),
        "--theta1".into(),
        x[2].to_string(),
        "--encoder-phase0".into(),
        "0".into(),
        "--encoder-phase1".into(),
        "0".into(),
    ]
}

/// The acceptance on the rig of the parameter file `rig` whose b1 and fc1 are `truth`
/// [N·m·s/rad, N·m]: its design for 20 s played on twenty seeded logs and the flat multisine of
/// the designed RMS on ten, each identified by `furuta identify`. The designed logs keep every
/// limit; their RMS errors on b1 and fc1 are at least 1.5 times below the flat multisine's and
/// within 0.7–1.5 of the design's predicted standard errors.
fn designed_signal_beats_the_flat_multisine_of_its_rms(rig: &Path, truth: [f64; 2]) {
    let dir = tempfile::tempdir().unwrap();
    let exc = dir.path().join("excitation.csv");
    let report = dir.path().join("design.json");
    let out = furuta(&["design", "--params", p(rig), "--duration", "20", "-o", p(&exc), "--json", p(&report)]);
    ok(&out);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("predicted standard error") && stdout.contains("limits reached"), "{stdout}");
    let d = json(&report);
    let designed = &d["signals"]["designed"];
    let rms_tau = designed["reached"]["rms_input"].as_f64().unwrap();
    // The table's own RMS (all rows but the last, which acts on no interval) is the reported one.
    let tau = column(&exc, "tau");
    assert!((rms(&tau[..tau.len() - 1]) - rms_tau).abs() < 1e-9 * rms_tau);
    let names = ["b1", "fc1"];
    // Twenty designed logs for the predicted standard errors, the first ten of them against ten
    // flat-multisine logs for the gain.
    let (seeds, flat_seeds) = (20, 10);
    let (mut err_designed, mut err_flat) = (vec![Vec::new(); 2], vec![Vec::new(); 2]);
    for seed in 1..=seeds {
        let s = seed.to_string();
        let zeros = encoder_zeros(seed);
        let zeros: Vec<&str> = zeros.iter().map(String::as_str).collect();
        let log = dir.path().join(format!("designed{seed}.csv"));
        let mut args = vec!["synth", "--params", p(rig), "--input", p(&exc), "--seed", &s, "-o", p(&log)];
        args.extend(&zeros);
        ok(&furuta(&args));
        // Every limit holds in the simulated log: the commanded torque, the arm's range and its
        // speed (differences over 10 ms, where the arm encoder's step makes at most 0.32 rad/s).
        let (tau, theta0) = (column(&log, "tau"), column(&log, "theta0"));
        assert_eq!(tau.len(), 20001);
        assert!(tau.iter().all(|v| v.abs() <= 0.1), "seed {seed}: torque above 0.1 N·m");
        assert!(theta0.iter().all(|v| v.abs() <= 3.0), "seed {seed}: arm outside ±3 rad");
        let speed = theta0.windows(11).map(|w| ((w[10] - w[0]) / 0.01).abs()).fold(0.0, f64::max);
        assert!(speed <= 20.0, "seed {seed}: arm speed {speed} rad/s");
        for (j, v) in identify(dir.path(), &log, &names).into_iter().enumerate() {
            err_designed[j].push((v - truth[j]) / truth[j]);
        }
        if seed > flat_seeds {
            continue;
        }
        let flat = dir.path().join(format!("flat{seed}.csv"));
        let amplitude = rms_tau.to_string();
        let mut args = vec![
            "synth",
            "--params",
            p(rig),
            "--excitation",
            "multisine",
            "--amplitude",
            &amplitude,
            "--duration",
            "20",
            "--seed",
            &s,
            "-o",
            p(&flat),
        ];
        args.extend(&zeros);
        ok(&furuta(&args));
        for (j, v) in identify(dir.path(), &flat, &names).into_iter().enumerate() {
            err_flat[j].push((v - truth[j]) / truth[j]);
        }
    }
    for (j, name) in names.iter().enumerate() {
        let (a, b) = (rms(&err_designed[j]), rms(&err_flat[j]));
        let predicted = designed["relative_std"][name].as_f64().unwrap();
        // The RMS of n errors is within about ±1.4/√n of their standard deviation (95 %): ±44 % for
        // ten, ±31 % for twenty. `design_accuracy --seeds 20` measured, as gain and predicted /
        // measured, b1 2.14 and 1.13, fc1 3.07 and 1.01 on the example rig; b1 1.64 and 1.00,
        // fc1 1.55 and 1.00 on table1-friction.toml.
        assert!(b / a >= 1.5, "{name}: RMS error designed {a}, flat {b}");
        assert!((0.7..=1.5).contains(&(predicted / a)), "{name}: predicted {predicted}, RMS error {a}");
    }
}

#[test]
fn the_designed_signal_identifies_b1_and_fc1_better_than_the_flat_multisine_of_its_rms() {
    let dir = tempfile::tempdir().unwrap();
    designed_signal_beats_the_flat_multisine_of_its_rms(&rig(dir.path()), [2e-5, 1e-4]);
}

#[test]
fn on_the_friction_rig_too_the_designed_signal_beats_the_flat_multisine_of_its_rms() {
    // Table I's inertias with the example rig's friction: the arm is held by its friction more
    // often, where the fit weighs a run of equal counts as few samples (`design_accuracy --seeds
    // 20` without that weighting: gains 1.42 and 1.28).
    let friction = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/resources/rigs/table1-friction.toml"));
    designed_signal_beats_the_flat_multisine_of_its_rms(friction, [2e-5, 1e-4]);
}

#[test]
fn synth_and_simulate_play_the_table_sample_by_sample_as_steps_held_over_the_hold() {
    let dir = tempfile::tempdir().unwrap();
    let rig = rig(dir.path());
    let exc = dir.path().join("excitation.csv");
    let args = ["design", "--params", p(&rig), "--duration", "3", "--evaluations", "4", "--signal", "steps"];
    ok(&furuta(&[&args[..], &["--hold", "0.05", "-o", p(&exc)]].concat()));
    let (header, rows) = table(&exc);
    assert_eq!(header, ["t", "tau"]);
    assert_eq!(rows.len(), 3001);
    // Piecewise constant: one value per 50 samples.
    for (k, r) in rows.iter().enumerate() {
        assert!((r[0] - k as f64 * 1e-3).abs() < 1e-12);
        assert_eq!(r[1], rows[k - k % 50][1], "row {k}");
    }
    assert!(rows.iter().any(|r| r[1] != rows[0][1]));
    // synth --input: the log's torque is the table's, row for row, and the log as long as the table.
    let log = dir.path().join("log.csv");
    let exact = ["--torque-noise", "0", "--lines0", "0", "--lines1", "0"];
    ok(&furuta(&[&["synth", "--params", p(&rig), "--input", p(&exc), "-o", p(&log)][..], &exact[..]].concat()));
    assert_eq!(column(&log, "tau"), column(&exc, "tau"));
    // simulate --input of the input-only table: the angles of the synthetic rig's own
    // (independent, tolerance 1e-11) simulation, and those of replaying the whole log.
    let sim = dir.path().join("sim.csv");
    let out = furuta(&["simulate", "--params", p(&rig), "--input", p(&exc), "--tolerance", "1e-10", "-o", p(&sim)]);
    ok(&out);
    assert!(text(&out).contains("input table") && text(&out).contains("hanging at rest"), "{}", text(&out));
    assert!(!text(&out).contains("first row"), "{}", text(&out));
    let replay = dir.path().join("replay.csv");
    ok(&furuta(&["simulate", "--params", p(&rig), "--input", p(&log), "--tolerance", "1e-10", "-o", p(&replay)]));
    for name in ["theta0", "theta1"] {
        let (a, b, c) = (column(&sim, name), column(&log, name), column(&replay, name));
        assert_eq!(a.len(), b.len());
        let max = |x: &[f64], y: &[f64]| x.iter().zip(y).map(|(u, v)| (u - v).abs()).fold(0.0, f64::max);
        assert!(max(&a, &b) < 1e-6, "{name}: simulate vs synth {}", max(&a, &b));
        assert!(max(&a, &c) < 1e-9, "{name}: the table and the log it drove replay alike: {}", max(&a, &c));
    }
}

#[test]
fn keep_hanging_keeps_the_pendulum_below_the_top_in_every_seeded_log() {
    let dir = tempfile::tempdir().unwrap();
    let rig = rig(dir.path());
    let (exc, report) = (dir.path().join("excitation.csv"), dir.path().join("design.json"));
    let args = ["design", "--params", p(&rig), "--duration", "8", "--evaluations", "20", "--keep-hanging"];
    ok(&furuta(&[&args[..], &["--max-torque", "0.1", "-o", p(&exc), "--json", p(&report)]].concat()));
    let d = json(&report);
    let reached = &d["signals"]["designed"]["reached"];
    assert_eq!(reached["over_the_top"], false);
    assert!(reached["peak_swing"].as_f64().unwrap() < PI);
    assert_eq!(d["limits"]["keep_hanging"], true);
    for seed in ["1", "2", "3"] {
        let log = dir.path().join(format!("log{seed}.csv"));
        ok(&furuta(&["synth", "--params", p(&rig), "--input", p(&exc), "--seed", seed, "-o", p(&log)]));
        let theta1 = column(&log, "theta1");
        assert!(theta1.iter().all(|v| *v > 0.0 && *v < 2.0 * PI), "seed {seed}: the pendulum went over the top");
    }
}

#[test]
fn from_fit_designs_at_the_fits_parameters_and_noise_estimates() {
    let dir = tempfile::tempdir().unwrap();
    let rig = rig(dir.path());
    let log = dir.path().join("first.csv");
    ok(&furuta(&["synth", "--params", p(&rig), "--duration", "10", "-o", p(&log)]));
    let fit = dir.path().join("fit.json");
    ok(&furuta(&["identify", p(&log), "--json", p(&fit), "-q"]));
    let report = dir.path().join("design.json");
    let exc = dir.path().join("second.csv");
    let args = ["design", "--from-fit", p(&fit), "--duration", "3", "--evaluations", "3"];
    let out = furuta(&[&args[..], &["-o", p(&exc), "--json", p(&report)]].concat());
    ok(&out);
    assert!(text(&out).contains("design point from the fit"), "{}", text(&out));
    let (f, d) = (json(&fit), json(&report));
    for name in ["I0", "J1", "l1", "b0", "fc0", "b1", "fc1"] {
        assert_eq!(d["design_point"]["parameters"][name], f["parameters"][name]["value"], "{name}");
    }
    assert_eq!(d["design_point"]["torque_noise"], f["noise"]["process_torque_std"]);
    // The encoders are the ones the fit recorded (here read from the log's quantisation, the
    // rig's 500 and 1024 lines), not guessed from the residuals.
    for j in 0..2 {
        assert_eq!(f["encoders"][format!("source{j}")], "quantisation of the logged angles");
        assert_eq!(d["design_point"][format!("lines{j}")], f["encoders"][format!("lines{j}")]);
    }
    assert_eq!((d["design_point"]["lines0"].as_u64(), d["design_point"]["lines1"].as_u64()), (Some(500), Some(1024)));
}

#[test]
fn refusals_and_bad_input_name_the_file_or_option_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let exc = dir.path().join("excitation.csv");
    let fails = |args: &[&str], words: &[&str]| {
        let out = furuta(args);
        assert!(!out.status.success(), "{args:?} succeeded");
        let t = text(&out);
        for w in words {
            assert!(t.contains(w), "{args:?}: no `{w}` in\n{t}");
        }
        assert!(!exc.exists(), "{args:?} wrote {}", exc.display());
    };
    let o = p(&exc);
    // The input limit of the rig's drive: a voltage rig is limited by --max-command [V], a torque
    // rig by --max-torque; a drive file without its clamp needs --max-command.
    fails(&["design", "--params", QUBE, "--max-torque", "0.1", "-o", o], &["--max-torque", "voltage", "--max-command"]);
    fails(&["design", "--max-command", "5", "-o", o], &["--max-command", "no drive", "--max-torque"]);
    fails(&["design", "--params", QUBE, "--max-command", "0", "-o", o], &["--max-command", "0 V"]);
    let unclamped = dir.path().join("unclamped.toml");
    std::fs::write(&unclamped, "drive = \"current\"\nkm = 0.05\n").unwrap();
    fails(&["design", "--params", p(&unclamped), "-o", o], &["--max-command", "i_max", "[A]"]);
    fails(&["design", "--arm-range", "3,-3", "-o", o], &["--arm-range", "MIN < 0 < MAX"]);
    fails(&["design", "--arm-range", "x", "-o", o], &["--arm-range", "MIN,MAX"]);
    fails(&["design", "--target", "b1,zz", "-o", o], &["--target", "`zz`"]);
    fails(&["design", "--criterion", "a", "-o", o], &["--target", "b1 = 0", "--criterion d"]);
    fails(&["design", "--signal", "steps", "--hold", "0", "-o", o], &["--hold"]);
    fails(&["design", "--max-torque", "-1", "-o", o], &["--max-torque"]);
    // A torque far below the arm's friction moves nothing: named as the limit, with what it reached.
    let friction = concat!(env!("CARGO_MANIFEST_DIR"), "/resources/rigs/table1-friction.toml");
    fails(
        &["design", "--params", friction, "--duration", "2", "--max-torque", "1e-6", "-o", o],
        &["--max-torque", "1.000e-6 N·m peak", "loosen"],
    );
    fails(&["design", "--f-max", "600", "-o", o], &["--f-max", "half the sample rate"]);
    let bad = dir.path().join("bad.json");
    std::fs::write(&bad, "{\"a\": 1}").unwrap();
    fails(&["design", "--from-fit", p(&bad), "-o", o], &["--from-fit", "bad.json", "parameters"]);
    fails(&["design", "--from-fit", p(&bad), "--params", QUBE, "-o", o], &["--from-fit", "--params"]);
    let missing = dir.path().join("no/such/dir/x.csv");
    fails(&["design", "-o", p(&missing)], &["--output"]);
    // Bad tables for simulate --input and synth --input: file, line and column.
    let table = dir.path().join("table.csv");
    std::fs::write(&table, "t,tau\n0,0.01\n0.001,abc\n").unwrap();
    fails(&["simulate", "--input", p(&table), "-o", o], &["table.csv", "line 3", "column 2", "`abc`"]);
    fails(&["synth", "--input", p(&table), "-o", o], &["table.csv", "line 3", "column 2"]);
    std::fs::write(&table, "t,tau\n0,0.01\n0.002,0\n0.001,0\n").unwrap();
    fails(&["synth", "--input", p(&table), "-o", o], &["table.csv", "line 4", "does not follow"]);
    std::fs::write(&table, "t,voltage\n0,1\n0.001,0\n").unwrap();
    fails(&["synth", "--input", p(&table), "-o", o], &["table.csv", "`voltage`", "`tau`"]);
    fails(&["synth", "--input", p(&table), "--excitation", "pulse", "-o", o], &["--excitation"]);
    // A log longer than the table would hold its last row: refused, naming both lengths.
    std::fs::write(&table, "t,tau\n0,0.01\n0.001,0\n0.002,0.01\n").unwrap();
    fails(&["synth", "--input", p(&table), "--duration", "1", "-o", o], &["--duration 1 s", "table.csv", "0.002 s"]);
}

#[test]
fn synth_input_plays_a_drive_command_table_on_a_drive_rig() {
    let dir = tempfile::tempdir().unwrap();
    let volts = dir.path().join("volts.csv");
    let rows: String =
        (0..=500).map(|k| format!("{},{}\n", k as f64 * 1e-3, if k % 100 < 50 { 2.0 } else { -1.5 })).collect();
    std::fs::write(&volts, format!("t,voltage\n{rows}")).unwrap();
    let log = dir.path().join("log.csv");
    ok(&furuta(&["synth", "--params", QUBE, "--input", p(&volts), "-o", p(&log)]));
    let (header, _) = table(&log);
    assert_eq!(header[..2], ["t", "voltage"]);
    assert_eq!(column(&log, "voltage"), column(&volts, "voltage"));
    // simulate --input replays the voltage table on the voltage rig as synth plays it without
    // noise: the same motion, within one count of the QUBE's 512-line encoders.
    let quiet = dir.path().join("quiet.csv");
    // The encoders' edges on their zeros, as `simulate` reads its angles.
    ok(&furuta(&[
        "synth",
        "--params",
        QUBE,
        "--input",
        p(&volts),
        "--torque-noise",
        "0",
        "--encoder-phase0",
        "0",
        "--encoder-phase1",
        "0",
        "-o",
        p(&quiet),
    ]));
    let replay = dir.path().join("replay.csv");
    ok(&furuta(&["simulate", "--params", QUBE, "--input", p(&volts), "--tolerance", "1e-10", "-o", p(&replay)]));
    assert_eq!(column(&replay, "voltage"), column(&volts, "voltage"));
    let count = 2.0 * PI / (4.0 * 512.0);
    for name in ["theta0", "theta1"] {
        let (a, b) = (column(&replay, name), column(&quiet, name));
        assert_eq!(a.len(), b.len());
        let worst = a.iter().zip(&b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        assert!(worst <= count, "{name}: simulate and synth differ by {worst} rad");
    }
    assert!(column(&replay, "theta0").iter().any(|v| v.abs() > 10.0 * count), "the arm did not move");
    // A torque table on the voltage rig is refused, naming both inputs.
    let torque = dir.path().join("torque.csv");
    std::fs::write(&torque, "t,tau\n0,0.01\n0.001,0\n").unwrap();
    let out = furuta(&["synth", "--params", QUBE, "--input", p(&torque), "-o", p(&log)]);
    assert!(
        !out.status.success() && text(&out).contains("`tau`") && text(&out).contains("`voltage`"),
        "{}",
        text(&out)
    );
}

#[test]
fn a_short_log_is_noted_and_its_table_is_the_reported_sines_faded_in_over_a_quarter_of_it() {
    let dir = tempfile::tempdir().unwrap();
    let rig = rig(dir.path());
    let (exc, report) = (dir.path().join("excitation.csv"), dir.path().join("design.json"));
    let args = ["design", "--params", p(&rig), "--duration", "0.4", "--evaluations", "5"];
    let out = furuta(&[&args[..], &["-o", p(&exc), "--json", p(&report)]].concat());
    ok(&out);
    assert!(text(&out).contains("shorter than the period of the band's lowest sine"), "{}", text(&out));
    // Every applied row is Σ a_k sin(2π f_k t + φ_k) of the JSON's sines, times a raised
    // cosine over the first 0.1 s (a quarter of the log).
    let sines = json(&report)["sines"].as_array().unwrap().clone();
    let (_, rows) = table(&exc);
    assert_eq!(rows.len(), 401);
    for r in &rows[..rows.len() - 1] {
        let t = r[0];
        let fade = if t < 0.1 { 0.5 * (1.0 - (PI * t / 0.1).cos()) } else { 1.0 };
        let sum: f64 = sines
            .iter()
            .map(|s| {
                let (f, a, phi) =
                    (s["f"].as_f64().unwrap(), s["amplitude"].as_f64().unwrap(), s["phase"].as_f64().unwrap());
                a * (2.0 * PI * f * t + phi).sin()
            })
            .sum();
        assert!((r[1] - fade * sum).abs() < 1e-9, "t = {t}: table {} vs sines {}", r[1], fade * sum);
    }
}

#[test]
fn the_held_arm_limit_keeps_the_simulated_arm_moving_and_is_reported() {
    // Steps on the friction rig stop the arm often (there the estimator's errors exceed the
    // bound the design optimises); `--max-held` limits how often the simulated arm is slower
    // than 2ε, in the response `furuta simulate --input` plays from the table.
    let dir = tempfile::tempdir().unwrap();
    let friction = concat!(env!("CARGO_MANIFEST_DIR"), "/resources/rigs/table1-friction.toml");
    let eps = 0.01;
    let mut held = Vec::new();
    for max_held in ["0.05", "1"] {
        let exc = dir.path().join(format!("excitation{max_held}.csv"));
        let report = dir.path().join(format!("design{max_held}.json"));
        let args = ["design", "--params", friction, "--signal", "steps", "--hold", "0.05", "--duration", "10"];
        let out = furuta(
            &[&args[..], &["--evaluations", "30", "--max-held", max_held, "-o", p(&exc), "--json", p(&report)]]
                .concat(),
        );
        ok(&out);
        assert!(String::from_utf8_lossy(&out.stdout).contains("held [%]"));
        let d = json(&report);
        assert_eq!(d["limits"]["max_held"].as_f64(), Some(max_held.parse().unwrap()));
        let reported = d["signals"]["designed"]["reached"]["held"].as_f64().unwrap();
        // The response simulated from the table, hanging at rest: the arm's speed below 2ε at
        // the reported fraction of the samples.
        let sim = dir.path().join(format!("sim{max_held}.csv"));
        ok(&furuta(&[
            "simulate",
            "--params",
            friction,
            "--input",
            p(&exc),
            "--theta1",
            &PI.to_string(),
            "-o",
            p(&sim),
        ]));
        let omega0 = column(&sim, "omega0");
        assert_eq!(omega0.len(), 10001);
        let slow = omega0.iter().filter(|w| w.abs() < 2.0 * eps).count() as f64 / omega0.len() as f64;
        assert!((slow - reported).abs() < 2e-3, "{max_held}: simulated {slow}, reported {reported}");
        held.push(slow);
    }
    // Limited, the arm is held at no more than 5 % of the samples; unlimited, the design holds it
    // more than twice as often (11.9 % against 3.9 % when written).
    assert!(held[0] <= 0.05, "held at {:.3} of the samples with --max-held 0.05", held[0]);
    assert!(held[1] > 2.0 * held[0], "held {held:?}");
    let o = dir.path().join("bad.csv");
    let out = furuta(&["design", "--max-held", "2", "-o", p(&o)]);
    assert!(!out.status.success() && text(&out).contains("--max-held"), "{}", text(&out));
    assert!(!o.exists());
}

#[test]
fn the_flat_multisine_at_the_limits_is_reported_and_synth_plays_it_within_them() {
    // On the friction rig in ±3 rad the flat multisine of the designed signal's RMS runs the arm
    // past the range; the report adds the flat multisine at the largest RMS that keeps the limits,
    // which `synth --excitation multisine --amplitude RMS` plays.
    let dir = tempfile::tempdir().unwrap();
    let friction = concat!(env!("CARGO_MANIFEST_DIR"), "/resources/rigs/table1-friction.toml");
    let (exc, report) = (dir.path().join("excitation.csv"), dir.path().join("design.json"));
    let args = ["design", "--params", friction, "--duration", "10", "--evaluations", "5"];
    let out = furuta(&[&args[..], &["-o", p(&exc), "--json", p(&report)]].concat());
    ok(&out);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("flat at limits"), "{stdout}");
    let d = json(&report);
    let same_rms = &d["signals"]["default_multisine"]["reached"];
    assert!(same_rms["arm_range"][1].as_f64().unwrap() > 3.0, "the same-RMS multisine keeps the range: {same_rms}");
    assert!(stdout.contains("flat multisine breaks: arm angle"), "{stdout}");
    let limited = &d["signals"]["limited_multisine"];
    assert_eq!(limited["reached"]["violations"].as_array().map(Vec::len), Some(0), "{limited}");
    assert!(limited["relative_std"]["b1"].as_f64().unwrap() > 0.0);
    let rms_limited = limited["reached"]["rms_input"].as_f64().unwrap();
    let rms_designed = d["signals"]["designed"]["reached"]["rms_input"].as_f64().unwrap();
    assert!(rms_limited < rms_designed, "at the limits {rms_limited} N·m, designed {rms_designed} N·m");
    // Its arm uses the range to within the design's margin (0.9 of 3 rad) and 2 % of it.
    let arm = limited["reached"]["arm_range"].as_array().unwrap();
    let used = arm.iter().map(|v| v.as_f64().unwrap().abs()).fold(0.0, f64::max) / 3.0;
    assert!((0.88..=0.9).contains(&used), "the arm uses {used} of its range");
    for seed in ["1", "2", "3"] {
        let log = dir.path().join(format!("flat{seed}.csv"));
        let amplitude = rms_limited.to_string();
        ok(&furuta(&[
            "synth",
            "--params",
            friction,
            "--excitation",
            "multisine",
            "--amplitude",
            &amplitude,
            "--duration",
            "10",
            "--seed",
            seed,
            "-o",
            p(&log),
        ]));
        let (tau, theta0) = (column(&log, "tau"), column(&log, "theta0"));
        assert!(tau.iter().all(|v| v.abs() <= 0.1), "seed {seed}: torque above 0.1 N·m");
        assert!(theta0.iter().all(|v| v.abs() <= 3.0), "seed {seed}: arm outside ±3 rad");
    }
}

#[test]
fn a_designed_log_of_the_friction_rig_fits_from_its_encoder_counts_near_the_truth() {
    // The design for the friction rig holds the arm by its friction at times: there its encoder
    // shows one count over a long run of samples, one quantisation error held, which the fit
    // weighs as a few samples only. Counting them as independent errors made this noise-free
    // log fit b1 +1.70 % and fc1 −1.68 % from the truth (now +0.12 % and −0.07 %, with the RK4
    // steps refined where a joint rate crosses the Coulomb band).
    let dir = tempfile::tempdir().unwrap();
    let friction = concat!(env!("CARGO_MANIFEST_DIR"), "/resources/rigs/table1-friction.toml");
    let exc = dir.path().join("excitation.csv");
    ok(&furuta(&["design", "--params", friction, "-o", p(&exc)]));
    let log = dir.path().join("log.csv");
    ok(&furuta(&["synth", "--params", friction, "--input", p(&exc), "--torque-noise", "0", "-o", p(&log)]));
    let names = ["b1", "fc1", "b0", "fc0"];
    let fit = identify(dir.path(), &log, &names);
    // b1 and fc1 within a third of the bound of a noisy log of this design (0.90 % and 0.61 %
    // with 1 mN·m), b0 and fc0 within 0.1 %.
    for (j, (name, truth, within)) in
        [("b1", 2e-5, 0.3), ("fc1", 1e-4, 0.3), ("b0", 4e-4, 0.1), ("fc0", 3e-3, 0.1)].into_iter().enumerate()
    {
        let error = (fit[j] / truth - 1.0) * 100.0;
        assert!(error.abs() < within, "{name}: {error:+.3} % from the truth");
    }
}

/// Table I with the example rig's friction on an ideal current loop (km = 0.05 N·m/A, ±2 A).
const CURRENT_RIG: &str = "b0 = 4e-4\nfc0 = 3e-3\nb1 = 2e-5\nfc1 = 1e-4\ncpr0 = 500\ncpr1 = 1024\n\
                           drive = \"current\"\nkm = 0.05\ni_max = 2.0\n";

/// A drive rig's design through the command line: `design --params RIG` writes the drive's
/// command (`t,NAME`) within `max` [A or V]; `synth --input` plays it on `seeds` seeded logs,
/// which keep the limits; `identify` fits each, and its reported standard errors of b1 and fc1
/// (the estimator's own linearisation) agree with the design's prediction (the Cramér–Rao bound of
/// the drive log, its drive parameters `fitted` as nuisance), and the fit's estimates `drive`
/// of the drive have standard errors. Returns the design's JSON.
fn drive_design_is_played_and_fitted_as_predicted(
    dir: &Path,
    rig: &Path,
    (name, max): (&str, f64),
    (fitted, drive): (&[&str], &[&str]),
    seeds: u64,
) -> serde_json::Value {
    let exc = dir.join("excitation.csv");
    let report = dir.join("design.json");
    let limit = max.to_string();
    let out = furuta(&[
        "design",
        "--params",
        p(rig),
        "--max-command",
        &limit,
        "--evaluations",
        "40",
        "-o",
        p(&exc),
        "--json",
        p(&report),
    ]);
    ok(&out);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("the signal its") && stdout.contains("nuisance"), "{stdout}");
    let (header, rows) = table(&exc);
    assert_eq!(header, ["t", name]);
    assert!(rows.iter().all(|r| r[1].abs() <= max), "a command above {max}");
    let d = json(&report);
    assert_eq!(d["input"]["name"], name);
    assert_eq!(d["limits"]["max_command"].as_f64(), Some(max));
    assert_eq!(d["design_point"]["drive"]["fitted"], serde_json::json!(fitted));
    let designed = &d["signals"]["designed"];
    assert_eq!(designed["reached"]["violations"].as_array().map(Vec::len), Some(0), "{designed}");
    for target in ["b1", "fc1"] {
        // The design predicts its targets better than the flat multisine of its RMS.
        let (a, b) = (&designed["relative_std"][target], &d["signals"]["default_multisine"]["relative_std"][target]);
        assert!(a.as_f64().unwrap() < b.as_f64().unwrap(), "{target}: designed {a}, flat {b}");
    }
    for seed in 1..=seeds {
        let log = dir.join(format!("log{seed}.csv"));
        let s = seed.to_string();
        ok(&furuta(&["synth", "--params", p(rig), "--input", p(&exc), "--seed", &s, "-o", p(&log)]));
        assert_eq!(column(&log, name), column(&exc, name), "seed {seed}: the log's command is the table");
        let theta0 = column(&log, "theta0");
        assert!(theta0.iter().all(|v| v.abs() <= 3.0), "seed {seed}: arm outside ±3 rad");
        let fit = dir.join("fit.json");
        ok(&furuta(&["identify", p(&log), "--params", p(rig), "--json", p(&fit), "-q"]));
        let f = json(&fit);
        for target in ["b1", "fc1"] {
            let reported = f["parameters"][target]["stderr"].as_f64().unwrap();
            let predicted = designed["std"][target].as_f64().unwrap();
            // Measured on the default designs (150 evaluations), seeds 1–20: 1.00–1.08 on the current
            // rigs, 1.08–1.32 on the QUBE.
            assert!((0.8..1.35).contains(&(reported / predicted)), "seed {seed} {target}: {reported} vs {predicted}");
        }
        for drive in drive {
            assert!(f["parameters"][drive]["stderr"].as_f64().is_some_and(|v| v > 0.0), "{drive} not fitted: {f}");
        }
    }
    d
}

#[test]
fn a_current_drive_rigs_design_is_its_current_command_and_fits_as_predicted() {
    let dir = tempfile::tempdir().unwrap();
    let rig = dir.path().join("current.toml");
    std::fs::write(&rig, CURRENT_RIG).unwrap();
    let d = drive_design_is_played_and_fitted_as_predicted(
        dir.path(),
        &rig,
        ("current_command", 1.0),
        (&["km"], &["km"]),
        3,
    );
    // The paper's pulse on this rig is the command of 0.17 N·m at rest, 3.4 A, above ±1 A.
    let pulse = &d["signals"]["paper_pulse"];
    assert!(pulse["name"].as_str().unwrap().contains("3.4000 A"), "{pulse}");
    assert!(pulse["reached"]["violations"][0].as_str().unwrap().contains("--max-command 1"), "{pulse}");
}

#[test]
fn a_voltage_drive_rigs_design_is_its_voltage_and_fits_as_predicted() {
    // QUBE-Servo 2 (its v_max = 10 V by default) with friction to learn.
    let dir = tempfile::tempdir().unwrap();
    let qube = std::fs::read_to_string(QUBE).unwrap();
    let friction: String = qube
        .lines()
        .map(|l| match l.split_whitespace().next() {
            Some("b0") => "b0 = 5e-5".to_string(),
            Some("fc0") => "fc0 = 1e-3".to_string(),
            Some("b1") => "b1 = 5e-6".to_string(),
            Some("fc1") => "fc1 = 2e-5".to_string(),
            _ => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n");
    let rig = dir.path().join("qube-friction.toml");
    std::fs::write(&rig, friction).unwrap();
    // Without a logged current the fit gives km/Rm (km the given one).
    drive_design_is_played_and_fitted_as_predicted(dir.path(), &rig, ("voltage", 10.0), (&["Rm"], &["km/Rm"]), 2);
    // A voltage drive's fit leads to its next design: the fit's Rm, the drive's limit given again.
    let log = dir.path().join("log1.csv");
    let fit = dir.path().join("fit.json");
    ok(&furuta(&["identify", p(&log), "--params", p(&rig), "--json", p(&fit), "-q"]));
    let next = dir.path().join("next.csv");
    let report = dir.path().join("next.json");
    // The fit carries the rig's limit (v_max = 10 V of the rig's file): no option retyped.
    let args = ["design", "--from-fit", p(&fit), "--evaluations", "2", "-o", p(&next)];
    ok(&furuta(&[&args[..], &["--json", p(&report)]].concat()));
    let (d, f) = (json(&report), json(&fit));
    assert_eq!(f["drive"]["parameters"]["v_max"]["value"].as_f64(), Some(10.0));
    assert_eq!(d["limits"]["max_command"].as_f64(), Some(10.0), "{}", d["limits"]);
    assert_eq!(d["design_point"]["drive"]["kind"], "voltage");
    // Without a logged current the fit determines km/Rm and b0 + km²/Rm, km the given one.
    let value = |name: &str| f["parameters"][name]["value"].as_f64().unwrap();
    let (km, gain) = (value("km"), value("km/Rm"));
    let rm = d["design_point"]["drive"]["Rm"].as_f64().unwrap();
    assert!((rm - km / gain).abs() <= 1e-12 * rm, "Rm {rm} from km {km} and km/Rm {gain}");
    let b0 = d["design_point"]["parameters"]["b0"].as_f64().unwrap();
    assert!((b0 - (value("b0+km2/Rm") - km * gain).max(0.0)).abs() <= 1e-12, "b0 {b0}");
    assert_eq!(d["design_point"]["parameters"]["b1"], f["parameters"]["b1"]["value"]);
    assert_eq!(table(&next).0, ["t", "voltage"]);
}
