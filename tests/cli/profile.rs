//! `furuta identify --profile NAMES [--plot-profile FILE]` as a process: the 95 %
//! profile-likelihood intervals in the table and the JSON (`parameters.NAME.interval95`),
//! the figure (SVG or PNG), and the options refused before the fit.

use crate::{furuta, p, text};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// A 4 s multisine log of the synthetic rig (quantised encoders, torque noise: `furuta synth`'s defaults).
fn synth(dir: &Path) -> PathBuf {
    let path = dir.join("log.csv");
    let set: Vec<String> = crate::support::RIG_TRUTH.iter().map(|(n, v)| format!("{n}={v}")).collect();
    let out = furuta(&["synth", "--set", &set.join(","), "--duration", "4", "-o", p(&path)]);
    assert!(out.status.success(), "{}", text(&out));
    path
}

#[test]
fn profile_intervals_are_in_the_table_the_json_and_the_figure() {
    let dir = tempfile::tempdir().unwrap();
    let log = synth(dir.path());
    let json = dir.path().join("fit.json");
    let svg = dir.path().join("profile.svg");
    let out =
        furuta(&["identify", p(&log), "-q", "--profile", "fc1,J1", "--json", p(&json), "--plot-profile", p(&svg)]);
    assert!(out.status.success(), "{}", text(&out));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("profile likelihood: 95 % intervals"), "{stdout}");
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    crate::support::assert_finite_json(&v, "fit");
    for name in ["fc1", "J1"] {
        let value = v["parameters"][name]["value"].as_f64().unwrap();
        let interval = v["parameters"][name]["interval95"].as_array().unwrap_or_else(|| panic!("{name}: {v}"));
        assert_eq!(interval.len(), 2, "{name}: {interval:?}");
        let lo = interval[0].as_f64().unwrap_or(f64::NEG_INFINITY);
        let hi = interval[1].as_f64().unwrap_or(f64::INFINITY);
        assert!(lo <= value && value <= hi && lo < hi, "{name} = {value:e} outside [{lo:e}, {hi:e}]");
        // The table's line of the profile shows the same ends.
        let line =
            stdout.lines().find(|l| l.starts_with(name) && l.contains('[')).unwrap_or_else(|| panic!("{stdout}"));
        for end in &interval[..] {
            let shown = end.as_f64().map_or("open".to_string(), |x| format!("{x:.6e}"));
            assert!(line.contains(&shown), "{name}: {shown} not in `{line}`");
        }
        let points = v["profiles"][name]["points"].as_array().unwrap();
        assert!(points.len() >= 10, "{name}: {} points", points.len());
    }
    // J1 is well determined: both ends found, about the estimate.
    let j1 = &v["parameters"]["J1"]["interval95"];
    assert!(j1[0].is_number() && j1[1].is_number(), "{j1}");
    assert!(v["parameters"]["I0"].get("interval95").is_none(), "not profiled: no interval95 key");
    let figure = std::fs::read_to_string(&svg).unwrap();
    assert!(figure.starts_with("<svg"), "{}", &figure[..figure.len().min(200)]);
    assert!(figure.contains("fc1 [N.m]") && figure.contains("J1 [kg.m2]") && figure.contains("3.84"));
    assert!(figure.trim_end().ends_with("</svg>"));
}

#[test]
fn the_profile_figure_is_a_png_by_its_extension() {
    let dir = tempfile::tempdir().unwrap();
    let log = synth(dir.path());
    let png = dir.path().join("profile.png");
    let out = furuta(&["identify", p(&log), "-q", "--profile", "b1", "--plot-profile", p(&png)]);
    assert!(out.status.success(), "{}", text(&out));
    let bytes = std::fs::read(&png).unwrap();
    assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n"), "not a PNG");
    assert!(bytes.len() > 5000, "{} bytes", bytes.len());
}

/// Each refused before the fit: exit code 2, a message naming the parameter (or option) and
/// why, no table printed and no output file written.
#[test]
fn options_that_cannot_be_profiled_are_refused_before_the_fit() {
    let dir = tempfile::tempdir().unwrap();
    let log = synth(dir.path());
    let json = dir.path().join("fit.json");
    let svg = dir.path().join("profile.svg");
    let cases: [(&[&str], &[&str]); 5] = [
        (&["--profile", "fc1,J2"], &["J2", "unknown parameter"]),
        (&["--profile", "m1"], &["m1", "not fitted"]),
        (&["--fix", "b1", "--profile", "b1"], &["b1", "not fitted"]),
        (&["--method", "ls", "--profile", "b1"], &["b1", "--method ls"]),
        (&["--plot-profile", p(&svg)], &["--plot-profile", "--profile"]),
    ];
    for (extra, words) in cases {
        let mut args = vec!["identify", p(&log), "-q", "--json", p(&json)];
        args.extend_from_slice(extra);
        let out = furuta(&args);
        let all = text(&out);
        assert_eq!(out.status.code(), Some(2), "{extra:?}: {all}");
        for w in words {
            assert!(all.contains(w), "{extra:?}: `{w}` not in {all}");
        }
        assert!(!all.contains("method: "), "{extra:?}: the fit ran: {all}");
        assert!(!json.exists() && !svg.exists(), "{extra:?}: an output was written");
    }
    // A figure name that is neither .svg nor .png is refused before the fit too.
    let pdf = dir.path().join("profile.pdf");
    let out = furuta(&["identify", p(&log), "-q", "--profile", "b1", "--plot-profile", p(&pdf), "--json", p(&json)]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    assert!(text(&out).contains(".svg or .png") && !json.exists());
}
