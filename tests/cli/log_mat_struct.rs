//! MAT-file logs as Simulink writes them: the fields of structs selected by their path
//! (`simout.time`, `simout.signals.values(:,2)`, nested to any depth, an element of a Scope's
//! struct array as `ScopeData.signals(2).values`), read as the same log as the CSV; the
//! "Structure" format's empty time, missing fields, struct arrays and objects (a timeseries,
//! a Simulink Dataset) refused with exit 2, the file, the path and what to do named; and the
//! missing input asked for by the parameter file's drive. The fixtures are written by
//! `scipy.io.savemat` (tests/data/mat/make_struct_fixtures.py).

use super::{furuta, ok, p, text};
use std::path::{Path, PathBuf};

/// The fixtures' folder.
fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/mat").join(name)
}

/// A rig's parameter file of resources/rigs.
fn rig(name: &str) -> String {
    format!("{}/resources/rigs/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// `furuta validate`'s JSON (Table I) for `log` read with the options `extra`, its path replaced by `LOG`.
fn validated(log: &Path, extra: &[&str], json: &Path) -> String {
    let params = rig("table1.toml");
    let mut args = vec!["validate", "--params", &params, p(log), "--json", p(json)];
    args.extend(extra);
    let out = furuta(&args);
    ok(&out);
    std::fs::read_to_string(json).unwrap().replace(p(log), "LOG")
}

/// The first 200 samples of the synthetic log (the fixtures' contents), as a CSV file in `dir`.
fn csv_head(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(data("synth.csv")).unwrap();
    let head: String = text.lines().take(201).map(|l| format!("{l}\n")).collect();
    let path = dir.join("head.csv");
    std::fs::write(&path, head).unwrap();
    path
}

/// A failing command's standard error, asserting exit code 2 and no panic.
fn refused(args: &[&str]) -> String {
    let out = furuta(args);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(2), "{args:?}: {}", text(&out));
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    stderr
}

/// The selection of a To Workspace block's "Structure With Time" `s`.
fn to_workspace(s: &str) -> String {
    format!("t={s}.time,tau={s}.signals.values(:,1),theta0={s}.signals.values(:,2),theta1={s}.signals.values(:,3)")
}

#[test]
fn simulink_structs_read_as_the_csv_log() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("v.json");
    let csv = csv_head(dir.path());
    let reference = validated(&csv, &[], &json);
    let nested = "t=rig.run.log.t,tau=rig.run.log.y(1,:),theta0=rig.run.log.y(2,:),theta1=rig.run.log.y(3,:)";
    let scope = "t=ScopeData.time,tau=ScopeData.signals(1).values,theta0=ScopeData.signals(2).values(:,1),\
                 theta1=ScopeData.signals(2).values(:,2)";
    let array = "t=simout_array(:,1),tau=simout_array(:,2),theta0=simout_array(:,3),theta1=simout_array(:,4)";
    let cases: &[(&str, String)] = &[
        // Structure With Time, compressed.
        ("simulink.mat", to_workspace("simout")),
        // Array: a plain matrix, its columns time and signals.
        ("simulink.mat", array.to_string()),
        // Three structs deep, compressed and not.
        ("simulink.mat", nested.to_string()),
        ("simulink_plain.mat", nested.to_string()),
        // A Scope's struct array of signals, one element per port.
        ("scope.mat", scope.to_string()),
    ];
    for (name, selection) in cases {
        assert_eq!(validated(&data(name), &["--mat", selection], &json), reference, "{name} {selection}");
    }
    // Another column is another log: the comparison can fail.
    let swapped = "t=simout.time,tau=simout.signals.values(:,1),theta0=simout.signals.values(:,3),\
                   theta1=simout.signals.values(:,2)";
    assert_ne!(validated(&data("simulink.mat"), &["--mat", swapped], &json), reference);
    // Structure: no time, the sample period given instead.
    let period = ["--sample-period", "0.005"];
    let structure = to_workspace("simout_structure");
    let selection = structure.split_once(',').unwrap().1;
    let mut args = vec!["--mat", selection];
    args.extend(period);
    assert_eq!(validated(&data("simulink.mat"), &args, &json), validated(&csv, &period, &json));
}

#[test]
fn a_missing_field_a_struct_array_and_an_empty_time_are_named_with_what_to_select() {
    let file = data("simulink.mat");
    let params = rig("table1.toml");
    let good = to_workspace("simout");
    // (the time's selection in place of simout.time, what the message must say)
    let cases: &[(&str, &[&str])] = &[
        (
            "simout.tim",
            &["t = simout.tim", "`simout` has no field `tim`", "`time` (200×1 double)", "`signals` (1×1 struct)"],
        ),
        ("simout.signals", &["`simout.signals` is a struct", "simout.signals.FIELD", "`values` (200×3 double)"]),
        ("simout.signals.values", &["200×3", "not a vector", "simout.signals.values(:,1)"]),
        ("simout.time.x", &["`simout.time` is a 200×1 double, not a struct", "no field `x`"]),
        ("simout.blockName", &["`simout.blockName` is a char array"]),
        ("simout_structure.time", &["`simout_structure.time` is empty (0×0)", "Structure format", "--sample-period"]),
        ("simout(2).time", &["element 2 is out of range", "`simout` is a 1×1 struct array"]),
        ("simout_array.time", &["`simout_array` is a 200×4 double, not a struct"]),
        ("time", &["no variable `time`", "`simout` (1×1 struct)", "STRUCT.FIELD"]),
    ];
    for (time, expected) in cases {
        let selection = good.replace("t=simout.time", &format!("t={time}"));
        let stderr = refused(&["validate", "--params", &params, p(&file), "--mat", &selection]);
        assert!(stderr.contains("simulink.mat"), "{time}: {stderr}");
        for e in *expected {
            assert!(stderr.contains(e), "{time}: `{e}` not in {stderr}");
        }
    }
    // A struct array of more than one element: its element is chosen by index.
    let scope = "t=ScopeData.time,tau=ScopeData.signals.values,theta0=ScopeData.signals(2).values(:,1),\
                 theta1=ScopeData.signals(2).values(:,2)";
    let stderr = refused(&["validate", "--params", &params, p(&data("scope.mat")), "--mat", scope]);
    for e in ["`ScopeData.signals` is a 1×2 struct array", "ScopeData.signals(1).values"] {
        assert!(stderr.contains(e), "`{e}` not in {stderr}");
    }
    let stderr = refused(&["identify", p(&file), "--mat", "t=simout..time"]);
    assert!(stderr.contains("--mat") && stderr.contains("simout..time"), "{stderr}");
}

#[test]
fn timeseries_and_dataset_objects_are_refused_with_how_to_save_them() {
    let params = rig("table1.toml");
    let vectors = "tau=t,theta0=theta0,theta1=theta1";
    // MATLAB's save of a timeseries (an opaque MCOS object), and of an old-style class object;
    // (file, the time's selection, what the message must say).
    let cases: &[(&str, &str, &[&str])] = &[
        (
            "timeseries.mat",
            "simout.time",
            &["`simout` is a timeseries object", "t = simout.Time", "Structure With Time"],
        ),
        ("timeseries.mat", "simout", &["`simout` is a timeseries object", "save(f, 't', 'y')"]),
        (
            "timeseries.mat",
            "logsout.signals",
            &["`logsout` is a Simulink.SimulationData.Dataset object", "Structure With Time"],
        ),
        ("timeseries_object.mat", "ts.Time", &["`ts` is a timeseries object", "t = ts.Time; y = ts.Data"]),
    ];
    for (name, time, expected) in cases {
        let file = data(name);
        let selection = format!("t={time},tau=theta1,theta0=theta1,theta1=theta1");
        let stderr = refused(&["validate", "--params", &params, p(&file), "--mat", &selection]);
        assert!(stderr.contains(name), "{name}: {stderr}");
        for e in *expected {
            assert!(stderr.contains(e), "{name} {time}: `{e}` not in {stderr}");
        }
    }
    // The file's listing names the objects' classes, and the file's own vectors still read.
    let stderr = refused(&["identify", p(&data("timeseries.mat"))]);
    assert!(stderr.contains("`simout` (1×1 timeseries object)"), "{stderr}");
    let out = furuta(&["validate", "--params", &params, p(&data("timeseries.mat")), "--mat", vectors]);
    ok(&out);
}

#[test]
fn a_log_without_its_input_is_asked_for_the_parameter_files_drive_input() {
    let dir = tempfile::tempdir().unwrap();
    let (qube, current) = (rig("qube-servo-2.toml"), rig("table1-current.toml"));
    // A MAT-file with the time and angles only.
    let mat = data("timeseries.mat");
    let stderr = refused(&["identify", "--params", &qube, p(&mat)]);
    for e in ["no variable `voltage`", "--mat voltage=VARIABLE", "current=VARIABLE"] {
        assert!(stderr.contains(e), "`{e}` not in {stderr}");
    }
    assert!(!stderr.contains("tau=VARIABLE"), "{stderr}");
    let stderr = refused(&["identify", "--params", &current, p(&mat)]);
    assert!(stderr.contains("--mat current_command=VARIABLE"), "{stderr}");
    // Without a drive in the parameter file the torque is asked for, as before.
    let stderr = refused(&["identify", p(&mat)]);
    assert!(stderr.contains("--mat tau=VARIABLE") && !stderr.contains("voltage=VARIABLE"), "{stderr}");
    // A CSV log with no input column.
    let text = std::fs::read_to_string(data("synth.csv")).unwrap();
    let csv: String = text
        .lines()
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            format!("{},{},{}\n", f[0], f[2], f[3])
        })
        .collect();
    let log = dir.path().join("angles.csv");
    std::fs::write(&log, csv).unwrap();
    let stderr = refused(&["identify", "--params", &qube, p(&log)]);
    for e in ["no column `voltage`", "voltage drive of the parameter file", "--voltage-column", "--current-column"] {
        assert!(stderr.contains(e), "`{e}` not in {stderr}");
    }
    assert!(!stderr.contains("--tau-column"), "{stderr}");
    let stderr = refused(&["validate", "--params", &current, p(&log)]);
    assert!(stderr.contains("no column `current_command`") && !stderr.contains("--tau-column"), "{stderr}");
    let stderr = refused(&["identify", p(&log)]);
    assert!(stderr.contains("no column `tau`") && stderr.contains("--tau-column"), "{stderr}");
}

#[test]
fn truncated_struct_and_object_files_exit_2_with_the_file_named() {
    let dir = tempfile::tempdir().unwrap();
    let nested = "t=rig.run.log.t,tau=rig.run.log.y(1,:),theta0=rig.run.log.y(2,:),theta1=rig.run.log.y(3,:)";
    for (name, selection) in [("simulink_plain.mat", nested), ("timeseries.mat", "t=simout.time")] {
        let bytes = std::fs::read(data(name)).unwrap();
        // Every 97th cut inside the variables, and the last bytes.
        let cuts = (129..bytes.len()).step_by(97).chain([bytes.len() - 9, bytes.len() - 1]);
        for cut in cuts {
            let path = dir.path().join(format!("cut{cut}_{name}"));
            std::fs::write(&path, &bytes[..cut]).unwrap();
            let stderr = refused(&["identify", p(&path), "--method", "ls", "--mat", selection]);
            assert!(stderr.contains(&format!("cut{cut}_{name}")), "{cut}: {stderr}");
        }
    }
}
