//! MAT-file logs (issue 10, item 4): Level 5 files written by `scipy.io.savemat`
//! (tests/data/mat/make_fixtures.py, from the `furuta synth` log tests/data/mat/synth.csv) in
//! every layout — vectors, rows, columns, a 3-D array, compressed and not, big-endian, integer
//! and single classes — read as the same log as the CSV, and malformed files refused with exit 2, the file
//! and the variable named.

use super::{furuta, ok, p, text};
use std::path::{Path, PathBuf};

/// The fixtures' folder.
fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/mat").join(name)
}

/// The parameter file the logs are validated against.
fn table1() -> String {
    concat!(env!("CARGO_MANIFEST_DIR"), "/resources/rigs/table1.toml").to_string()
}

/// The JSON that `args` (a command writing `--json json`) writes, with `log`'s path replaced by `LOG`.
fn json_of(args: &[&str], json: &Path, log: &Path) -> String {
    let mut all: Vec<&str> = args.to_vec();
    all.extend(["--json", p(json)]);
    let out = furuta(&all);
    ok(&out);
    std::fs::read_to_string(json).unwrap().replace(p(log), "LOG")
}

/// `furuta validate`'s JSON for `log` read with the options `extra`.
fn validated(log: &Path, extra: &[&str], json: &Path) -> String {
    let params = table1();
    let mut args = vec!["validate", "--params", &params, p(log)];
    args.extend(extra);
    json_of(&args, json, log)
}

/// The first `n` samples of the synthetic log, as CSV text.
fn csv_head(n: usize) -> String {
    let text = std::fs::read_to_string(data("synth.csv")).unwrap();
    text.lines().take(n + 1).map(|l| format!("{l}\n")).collect()
}

/// A failing command's standard error, asserting exit code 2 and no panic.
fn refused(args: &[&str]) -> String {
    let out = furuta(args);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(2), "{args:?}: {}", text(&out));
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    stderr
}

#[test]
fn synth_log_converted_to_mat_identifies_to_the_same_numbers_as_its_csv() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("fit.json");
    let csv = data("synth.csv");
    let mat = data("synth.mat");
    let from_csv = json_of(&["identify", p(&csv), "--quiet"], &json, &csv);
    let selection = "t=time,tau=u(1,:),theta0=y(1,:),theta1=y(2,:)";
    let from_mat = json_of(&["identify", p(&mat), "--quiet", "--mat", selection], &json, &mat);
    assert_eq!(from_mat, from_csv);
    // The fit is a real one: the log determines I0.
    let fit: serde_json::Value = serde_json::from_str(&from_mat).unwrap();
    assert!(fit["parameters"]["I0"]["value"].as_f64().unwrap() > 0.0, "{from_mat}");
}

#[test]
fn every_layout_and_class_reads_as_the_csv_log() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("v.json");
    let csv = dir.path().join("head.csv");
    std::fs::write(&csv, csv_head(200)).unwrap();
    let reference = validated(&csv, &[], &json);
    let cases: &[(&str, &[&str])] = &[
        // Row vectors named as the channels, uncompressed: no --mat.
        ("vectors_row.mat", &[]),
        // Column vectors, the time named `time`, compressed: no --mat.
        ("vectors_column.mat", &[]),
        ("rows.mat", &["--mat", "t=time,tau=u(1,:),theta0=y(1,:),theta1=y(2,:)"]),
        ("columns.mat", &["--mat", "t=Y(:,1),tau=Y(:,2),theta0=Y(:,3),theta1=Y(:,4)"]),
        // The same, big-endian (as a big-endian machine writes it).
        ("columns_be.mat", &["--mat", "t=Y(:,1),tau=Y(:,2),theta0=Y(:,3),theta1=Y(:,4)"]),
        ("array3d.mat", &["--mat", "t=tout,tau=y_all(1,1,:),theta0=y_all(2,1,:),theta1=y_all(3,1,:)"]),
        // Run 2 of the 3-D array is the log negated: the CSV reader's options undo it.
        (
            "array3d.mat",
            &[
                "--mat",
                "t=tout,tau=y_all(1,2,:),theta0=y_all(2,2,:),theta1=y_all(3,2,:)",
                "--tau-scale",
                "-1",
                "--reverse-theta0",
                "--reverse-theta1",
            ],
        ),
    ];
    for (name, extra) in cases {
        let mat = data(name);
        assert_eq!(validated(&mat, extra, &json), reference, "{name} {extra:?}");
    }
    // A wrong row is another log: the comparison can fail.
    let wrong = validated(&data("rows.mat"), &["--mat", "t=time,tau=u(2,:),theta0=y(1,:),theta1=y(2,:)"], &json);
    assert_ne!(wrong, reference);
}

#[test]
fn sample_period_window_and_integer_classes_apply_as_for_csv() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("v.json");
    let csv = dir.path().join("head.csv");
    std::fs::write(&csv, csv_head(200)).unwrap();
    // No time vector: --sample-period, and `t=` omitted.
    let period = ["--sample-period", "0.005"];
    let mut mat_args = vec!["--mat", "tau=Y(:,2),theta0=Y(:,3),theta1=Y(:,4)"];
    mat_args.extend(period);
    assert_eq!(validated(&data("columns.mat"), &mat_args, &json), validated(&csv, &period, &json));
    // A window of the log.
    let window = ["--start", "0.2", "--stop", "0.8"];
    let mut mat_args = vec!["--mat", "t=time,tau=u(1,:),theta0=y(1,:),theta1=y(2,:)"];
    mat_args.extend(window);
    let windowed = validated(&data("rows.mat"), &mat_args, &json);
    assert_eq!(windowed, validated(&csv, &window, &json));
    assert_ne!(windowed, validated(&csv, &[], &json));
    // int32 milliseconds, single-precision torque, int32 and int16 encoder counts: the same
    // numbers as a CSV of those raw values read with the same options.
    let head = csv_head(200);
    let mut raw = String::from("t,tau,theta0,theta1\n");
    for line in head.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let counts = |x: f64, per_rev: f64| (x / (2.0 * std::f64::consts::PI / per_rev)).round();
        raw += &format!(
            "{},{},{},{}\n",
            (v[0] * 1000.0).round(),
            f64::from(v[1] as f32),
            counts(v[2], 2000.0),
            counts(v[3], 4096.0)
        );
    }
    let raw_csv = dir.path().join("raw.csv");
    std::fs::write(&raw_csv, raw).unwrap();
    let units = ["--time-scale", "0.001", "--lines0", "500", "--lines1", "1024"];
    let mut mat_args = vec!["--mat", "t=t_ms,theta0=enc0,theta1=enc1"];
    mat_args.extend(units);
    assert_eq!(validated(&data("types.mat"), &mat_args, &json), validated(&raw_csv, &units, &json));
}

#[test]
fn malformed_variables_are_named_with_the_file() {
    let file = data("malformed.mat");
    let params = table1();
    // (selection, what the message must say)
    let cases: &[(&str, &[&str])] = &[
        ("theta1=missing", &["no variable `missing`", "`Y` (200×4 double)", "`meta` (1×1 struct)"]),
        ("theta1=meta", &["`meta` is a struct, not a numeric array"]),
        ("theta1=notes", &["`notes` is a cell array"]),
        ("theta1=label", &["`label` is a char array"]),
        ("theta1=z", &["`z` is complex"]),
        ("theta1=S", &["`S` is a sparse matrix"]),
        ("theta1=Y", &["theta1 = Y", "200×4", "not a vector", "Y(:,1)"]),
        ("theta1=Y(:,5)", &["theta1 = Y(:,5)", "index 5 of dimension 2 is out of range", "200×4"]),
        ("theta1=Y(201,1)", &["index 201 of dimension 1 is out of range"]),
        ("theta1=Y(:,:)", &["not a vector"]),
        ("theta1=Y(1)", &["theta1 = Y(1)", "linear indexing", "one index per dimension", "Y(:,1)"]),
        ("theta1=Y(205)", &["theta1 = Y(205)", "linear indexing", "200×4"]),
        ("theta1=short", &["different numbers of samples", "theta1 = short has 199", "t = t has 200"]),
        ("theta1=nan_theta1", &["theta1 = nan_theta1, sample 37", "NaN"]),
    ];
    for (selection, expected) in cases {
        let stderr = refused(&["validate", "--params", &params, p(&file), "--mat", selection]);
        assert!(stderr.contains("malformed.mat"), "{selection}: {stderr}");
        for e in *expected {
            assert!(stderr.contains(e), "{selection}: `{e}` not in {stderr}");
        }
    }
    // A channel the reader does not know: the known ones are listed.
    let stderr = refused(&["identify", p(&file), "--mat", "omega0=Y(:,1)"]);
    for e in [
        "--mat",
        "unknown channel `omega0`",
        "t (time",
        "tau (torque",
        "voltage (voltage",
        "theta0 (arm",
        "theta1 (pendulum",
    ] {
        assert!(stderr.contains(e), "`{e}` not in {stderr}");
    }
    // A CSV layout option for a MAT-file names itself and --mat.
    let stderr = refused(&["identify", p(&data("vectors_row.mat")), "--tau-column", "u"]);
    assert!(stderr.contains("--tau-column") && stderr.contains("--mat"), "{stderr}");
    // A time vector and --sample-period both: which is meant cannot be guessed.
    let stderr = refused(&["identify", p(&data("rows.mat")), "--mat", "t=time", "--sample-period", "0.005"]);
    assert!(stderr.contains("--mat t=time") && stderr.contains("--sample-period"), "{stderr}");
    // The defaults missing: the time's variables are named, with --sample-period as the way out.
    let stderr = refused(&["identify", p(&data("columns.mat"))]);
    assert!(stderr.contains("`t` or `time`") && stderr.contains("--sample-period"), "{stderr}");
}

#[test]
fn corrupt_truncated_and_foreign_files_exit_2_with_the_file_named() {
    let dir = tempfile::tempdir().unwrap();
    let mut files: Vec<(String, Vec<u8>)> = Vec::new();
    for name in ["rows.mat", "columns.mat", "types.mat"] {
        let bytes = std::fs::read(data(name)).unwrap();
        for cut in [0, 60, 127, 128, 140, 200, bytes.len() / 2, bytes.len() - 9, bytes.len() - 1] {
            files.push((format!("cut{cut}_{name}"), bytes[..cut].to_vec()));
        }
        // Bytes overwritten inside the variables.
        let mut x: u64 = 0x2545_f491_4f6c_dd1d;
        for k in 0..10 {
            let mut damaged = bytes.clone();
            for _ in 0..4 {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                let at = 128 + (x as usize) % (bytes.len() - 128);
                damaged[at] = (x >> 32) as u8;
            }
            files.push((format!("damaged{k}_{name}"), damaged));
        }
    }
    let mut x: u64 = 88172645463325252;
    let random: Vec<u8> = (0..5000)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x as u8
        })
        .collect();
    files.push(("random.mat".into(), random));
    files.push(("text.mat".into(), std::fs::read(data("synth.csv")).unwrap()));
    let mut hdf5 = b"MATLAB 7.3 MAT-file, Platform: GLNXA64, HDF5 schema 1.00 .".to_vec();
    hdf5.resize(124, b' ');
    hdf5.extend_from_slice(&[0, 2, b'I', b'M']);
    hdf5.resize(512, 0);
    hdf5.extend_from_slice(b"\x89HDF\r\n\x1a\n");
    files.push(("v73.mat".into(), hdf5));
    let selection = "t=time,tau=u(1,:),theta0=y(1,:),theta1=y(2,:)";
    let (mut refusals, mut messages) = (0, std::collections::BTreeSet::new());
    for (name, bytes) in &files {
        let path = dir.path().join(name);
        std::fs::write(&path, bytes).unwrap();
        let out = furuta(&["identify", p(&path), "--method", "ls", "--mat", selection]);
        let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
        assert!(!stderr.contains("panicked"), "{name}: {stderr}");
        // A damaged byte may fall on a number that still reads (exit 0, or 3 for a poor fit).
        if name.starts_with("damaged") && out.status.code() != Some(2) {
            continue;
        }
        assert_eq!(out.status.code(), Some(2), "{name}: {}", text(&out));
        assert!(stderr.contains(name.as_str()), "{name}: {stderr}");
        refusals += 1;
        messages.insert(stderr.lines().last().unwrap_or_default().replace(name.as_str(), "F"));
    }
    assert!(refusals > files.len() / 2, "{refusals} of {}", files.len());
    let all: Vec<&String> = messages.iter().collect();
    for e in ["truncated", "not a MAT-file", "MATLAB 7.3 (HDF5)", "text"] {
        assert!(all.iter().any(|m| m.contains(e)), "no message with `{e}`: {all:#?}");
    }
}

#[test]
fn plot_draws_a_mat_log() {
    let dir = tempfile::tempdir().unwrap();
    let figure = dir.path().join("rows.svg");
    let out = furuta(&[
        "plot",
        p(&data("rows.mat")),
        "--mat",
        "t=time,tau=u(1,:),theta0=y(1,:),theta1=y(2,:)",
        "-o",
        p(&figure),
    ]);
    ok(&out);
    let svg = std::fs::read_to_string(&figure).unwrap();
    assert!(svg.contains("<svg") && svg.contains("rows"), "{}", &svg[..svg.len().min(500)]);
    assert!(svg.contains("τ"), "the torque is drawn");
    // No torque given and none named `tau` in the file: drawn without it.
    let out =
        furuta(&["plot", p(&data("columns.mat")), "--mat", "t=Y(:,1),theta0=Y(:,3),theta1=Y(:,4)", "-o", p(&figure)]);
    ok(&out);
    let svg = std::fs::read_to_string(&figure).unwrap();
    assert!(svg.contains("θ1") && !svg.contains("τ"), "drawn without the torque");
}

#[test]
fn a_matlab_7_3_file_is_refused_naming_it_and_the_save_that_writes_a_readable_one() {
    let dir = tempfile::tempdir().unwrap();
    // The 128-byte header MATLAB writes before the HDF5 superblock at byte 512.
    let mut hdf5 =
        b"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: Mon Jan  5 10:00:00 2026 HDF5 schema 1.00 .".to_vec();
    hdf5.resize(124, b' ');
    hdf5.extend_from_slice(&[0, 2, b'I', b'M']);
    hdf5.resize(512, 0);
    hdf5.extend_from_slice(b"\x89HDF\r\n\x1a\n");
    hdf5.resize(4096, 0);
    let path = dir.path().join("run_v73.mat");
    std::fs::write(&path, &hdf5).unwrap();
    let selection = "t=time,tau=u(1,:),theta0=y(1,:),theta1=y(2,:)";
    let (params, figure) = (table1(), dir.path().join("unused.svg"));
    for args in [
        vec!["identify", p(&path), "--mat", selection],
        vec!["validate", "--params", &params, p(&path), "--mat", selection],
        vec!["plot", p(&path), "--mat", selection, "-o", p(&figure)],
    ] {
        let stderr = refused(&args);
        for w in ["run_v73.mat", "MATLAB 7.3", "-v7"] {
            assert!(stderr.contains(w), "{args:?}: lacks {w}: {stderr}");
        }
    }
    assert!(!figure.exists(), "no figure drawn");
}
