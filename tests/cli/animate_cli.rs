//! `furuta animate` as a process: the page it writes (self-contained, data
//! embedded, decimated when long, geometry from a parameter file) and its
//! errors, which name the file, line and column.

use std::path::Path;
use std::process::{Command, Output};

fn furuta(args: &[&Path]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_furuta")).args(args).output().expect("run furuta")
}

fn ok(out: Output) -> String {
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stderr).expect("UTF-8")
}

fn fails(out: Output) -> String {
    assert_eq!(out.status.code(), Some(2), "exit code; stdout {}", String::from_utf8_lossy(&out.stdout));
    String::from_utf8(out.stderr).expect("UTF-8")
}

/// The JSON the page embeds.
fn embedded(page: &Path) -> serde_json::Value {
    let html = std::fs::read_to_string(page).expect("page written");
    let mark = r#"<script type="application/json" id="furuta-data">"#;
    let start = html.find(mark).expect("data element") + mark.len();
    let end = start + html[start..].find("</script>").expect("end of data");
    serde_json::from_str(&html[start..end]).expect("JSON")
}

#[test]
fn a_synthetic_log_is_decimated_and_the_page_says_so() {
    let dir = tempfile::tempdir().expect("temp dir");
    let log = dir.path().join("log.csv");
    let page = dir.path().join("page.html");
    ok(furuta(&[Path::new("synth"), Path::new("-o"), &log, Path::new("--duration"), Path::new("12")]));
    let msg = ok(furuta(&[Path::new("animate"), &log, Path::new("-o"), &page]));
    assert!(msg.contains("wrote"), "{msg}");
    let data = embedded(&page);
    let tr = &data["trajectories"][0];
    assert_eq!(tr["source_rows"], 12_001);
    let frames = tr["t"].as_array().expect("t").len();
    assert!((2000..=5000).contains(&frames), "{frames} frames");
    assert_eq!(tr["t"][frames - 1], 12.0, "the last row is kept");
    assert_eq!(tr["tau"].as_array().expect("the log has tau").len(), frames);
    assert_eq!(tr["stride"].as_u64().expect("stride") as usize, 12_000usize.div_ceil(4999));
    let html = std::fs::read_to_string(&page).expect("page");
    assert!(html.contains("decimated from"), "the page tells when it shows fewer frames than the file has");
    for network in ["http://", "https://", "<link ", "src=\""] {
        assert!(!html.contains(network), "the page loads nothing ({network})");
    }
}

#[test]
fn the_geometry_comes_from_a_parameter_file() {
    let dir = tempfile::tempdir().expect("temp dir");
    let run = dir.path().join("run.csv");
    let params = dir.path().join("rig.toml");
    let page = dir.path().join("page.html");
    std::fs::write(&params, "L0 = 0.2\nl1 = 0.1\n").expect("write params");
    ok(furuta(&[Path::new("simulate"), Path::new("-o"), &run, Path::new("--stop"), Path::new("0.5")]));
    ok(furuta(&[Path::new("animate"), &run, Path::new("--params"), &params, Path::new("-o"), &page]));
    let g = &embedded(&page)["geometry"];
    assert_eq!(g["arm_length"], 0.2);
    assert_eq!(g["pendulum_length"], 0.2);
    ok(furuta(&[Path::new("animate"), &run, Path::new("-o"), &page]));
    assert_eq!(embedded(&page)["geometry"]["arm_length"], 0.1414, "Table I without --params");
}

#[test]
fn two_files_with_ghost_make_a_ghosted_page() {
    let dir = tempfile::tempdir().expect("temp dir");
    let run = dir.path().join("run.csv");
    let page = dir.path().join("page.html");
    ok(furuta(&[Path::new("simulate"), Path::new("-o"), &run, Path::new("--stop"), Path::new("0.5")]));
    ok(furuta(&[Path::new("animate"), &run, &run, Path::new("--ghost"), Path::new("-o"), &page]));
    let data = embedded(&page);
    assert_eq!(data["layout"], "ghost");
    assert_eq!(data["trajectories"].as_array().expect("trajectories").len(), 2);
    assert_ne!(data["trajectories"][0]["name"], data["trajectories"][1]["name"], "same stems get told apart");
    let e = fails(furuta(&[Path::new("animate"), &run, Path::new("--ghost"), Path::new("-o"), &page]));
    assert!(e.contains("SECOND"), "--ghost without a second file: {e}");
}

#[test]
fn errors_name_the_file_line_and_column() {
    let dir = tempfile::tempdir().expect("temp dir");
    let page = dir.path().join("page.html");
    let no_theta1 = dir.path().join("no_theta1.csv");
    std::fs::write(&no_theta1, "t,theta0\n0,1\n0.1,2\n").expect("write");
    let e = fails(furuta(&[Path::new("animate"), &no_theta1, Path::new("-o"), &page]));
    assert!(e.contains("no_theta1.csv: line 1: no `theta1` column") && e.contains("t, theta0"), "{e}");

    let bad_number = dir.path().join("bad_number.csv");
    std::fs::write(&bad_number, "t,theta0,theta1\n0,1,3\n0.1,x,3\n").expect("write");
    let e = fails(furuta(&[Path::new("animate"), &bad_number, Path::new("-o"), &page]));
    assert!(e.contains("bad_number.csv: line 3, column 2: `x` is not a number"), "{e}");

    let backwards = dir.path().join("backwards.csv");
    std::fs::write(&backwards, "t,theta0,theta1\n0,1,3\n0.2,1,3\n0.1,1,3\n").expect("write");
    let e = fails(furuta(&[Path::new("animate"), &backwards, Path::new("-o"), &page]));
    assert!(e.contains("backwards.csv") && e.contains("data row 3") && e.contains("column `t`"), "{e}");

    let missing = dir.path().join("missing.csv");
    let e = fails(furuta(&[Path::new("animate"), &missing, Path::new("-o"), &page]));
    assert!(e.contains("cannot read") && e.contains("missing.csv"), "{e}");
    assert!(!page.exists(), "no page is written on an error");
}
