//! `furuta identify --plot` draws every log of the fit: up to four in one figure, each log's
//! panels titled with its path; more, one figure each, named after the plot's path.

use super::{furuta, ok, p};
use std::path::{Path, PathBuf};

/// A 3 s synthetic log of the default rig, 500 Hz, noise of `seed`, at `dir/name`.
fn synth(dir: &Path, name: &str, seed: u32) -> PathBuf {
    let path = dir.join(name);
    let seed = seed.to_string();
    ok(&furuta(&["synth", "--duration", "3", "--rate", "500", "--seed", &seed, "-o", p(&path)]));
    path
}

#[test]
fn every_log_is_drawn_and_titled_with_its_path() {
    let dir = tempfile::tempdir().unwrap();
    let logs: Vec<PathBuf> = ["first_run.csv", "second_run.csv", "third_run.csv"]
        .iter()
        .zip(1..)
        .map(|(n, s)| synth(dir.path(), n, s))
        .collect();
    let figure = dir.path().join("fit.svg");
    let mut args = vec!["identify", "--quiet", "--plot", p(&figure)];
    args.extend(logs.iter().map(|l| p(l)));
    ok(&furuta(&args));
    let svg = std::fs::read_to_string(&figure).unwrap();
    assert!(svg.contains("3 logs: measured and simulated (free run)"), "the figure's title");
    for log in &logs {
        assert_eq!(svg.matches(p(log)).count(), 1, "{} titled once", log.display());
    }
    // Each log's four panels: θ0, θ1 and their errors.
    assert_eq!(svg.matches("|θ1e − θ1sm|").count(), 3, "an e1 panel per log");
    assert_eq!(svg.matches("θ0 [rad]").count(), 3, "a θ0 panel per log");
    // One log: its own figure, as before.
    let one = dir.path().join("one.svg");
    ok(&furuta(&["identify", "--quiet", "--plot", p(&one), p(&logs[0])]));
    let svg = std::fs::read_to_string(&one).unwrap();
    assert!(svg.contains(&format!("{}: measured and simulated", p(&logs[0]))), "titled with its log");
    assert_eq!(svg.matches("|θ1e − θ1sm|").count(), 1);
}

#[test]
fn more_logs_than_a_figure_holds_get_a_figure_each() {
    let dir = tempfile::tempdir().unwrap();
    let logs: Vec<PathBuf> = (1..=5).map(|s| synth(dir.path(), &format!("run {s}.csv"), s)).collect();
    let figure = dir.path().join("fit.svg");
    let mut args = vec!["identify", "--quiet", "--plot", p(&figure)];
    args.extend(logs.iter().map(|l| p(l)));
    let out = furuta(&args);
    ok(&out);
    assert!(!figure.exists(), "no figure of five logs at the plot's own path");
    let stderr = String::from_utf8_lossy(&out.stderr);
    for (k, log) in logs.iter().enumerate() {
        let file = dir.path().join(format!("fit-{}-run_{}.svg", k + 1, k + 1));
        let svg = std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{}: {e}; {stderr}", file.display()));
        assert!(svg.contains(&format!("{} (log {} of 5)", p(log), k + 1)), "{}", file.display());
        assert!(stderr.contains(&format!("wrote {}", file.display())), "{stderr}");
        for other in logs.iter().filter(|o| *o != log) {
            assert!(!svg.contains(p(other)), "{} draws only its log", file.display());
        }
    }
}
