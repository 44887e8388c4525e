//! The cargo examples run and print what they promise, so they cannot rot:
//! `examples/paper_experiment.rs` reproduces the reference solution and
//! `examples/identify_log.rs` recovers the synthetic rig's parameters. Each runs in an
//! empty working folder and writes nothing there; given a figure path, it writes the
//! figure there and nothing else.
//!
//! `cargo test` builds the examples beside the test binaries
//! (target/<profile>/examples/); this test runs them from there.

use furuta_model::reference::PAPER_EXPERIMENT;
use std::path::PathBuf;
use std::process::Command;

/// Runs the built example `name` with `args` in an empty working folder, checks that
/// nothing lands there, and returns its standard output.
fn run_example(name: &str, args: &[&std::ffi::OsStr]) -> String {
    let exe = std::env::current_exe().expect("test executable");
    // target/<profile>/deps/examples_run-… → target/<profile>/examples/<name>
    let path: PathBuf = exe
        .parent()
        .and_then(|deps| deps.parent())
        .map(|profile| profile.join("examples").join(name))
        .expect("target directory layout");
    assert!(
        path.is_file(),
        "{} is not built: `cargo test` builds the examples (or `cargo build --examples`)",
        path.display()
    );
    // `cargo test --test cli` alone does not rebuild the examples: refuse a stale one.
    let source = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples").join(format!("{name}.rs"));
    let modified = |p: &PathBuf| {
        std::fs::metadata(p).and_then(|m| m.modified()).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
    };
    assert!(
        modified(&source) <= modified(&path),
        "{} is older than {}: run `cargo test` without --test, or `cargo build --examples` (same profile)",
        path.display(),
        source.display()
    );
    let cwd = tempfile::tempdir().unwrap();
    let out = Command::new(&path)
        .args(args)
        .current_dir(cwd.path())
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", path.display()));
    assert!(out.status.success(), "{name} failed: {}", String::from_utf8_lossy(&out.stderr));
    let left: Vec<_> = std::fs::read_dir(cwd.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert!(left.is_empty(), "{name} wrote {left:?} into its working folder");
    String::from_utf8(out.stdout).expect("UTF-8 output")
}

#[test]
fn paper_experiment_example_prints_the_reference_states() {
    let text = run_example("paper_experiment", &[]);
    let rows: Vec<Vec<f64>> =
        text.lines().skip(1).map(|l| l.split_whitespace().map(|v| v.parse().expect("number")).collect()).collect();
    assert_eq!(rows.len(), PAPER_EXPERIMENT.len(), "{text}");
    for (row, (t, x)) in rows.iter().zip(PAPER_EXPERIMENT) {
        assert_eq!(row.len(), 5, "{text}");
        assert!((row[0] - t).abs() < 1e-9, "time {} vs {t}", row[0]);
        for i in 0..4 {
            let tol = if i % 2 == 0 { 1e-6 } else { 1e-5 };
            assert!((row[i + 1] - x[i]).abs() < tol, "t = {t}, state {i}: {} vs {}", row[i + 1], x[i]);
        }
    }
}

#[test]
fn identify_log_example_recovers_the_rig_within_five_percent() {
    let text = run_example("identify_log", &[]);
    assert!(text.contains("status: converged"), "{text}");
    let mut seen = Vec::new();
    for line in text.lines() {
        let cols: Vec<&str> = line.split_whitespace().collect();
        let [name, truth, value, _stderr, _unit] = cols[..] else { continue };
        let (Ok(truth), Ok(value)) = (truth.parse::<f64>(), value.parse::<f64>()) else { continue };
        assert!((value - truth).abs() <= 0.05 * truth.abs(), "{name}: identified {value}, true {truth}\n{text}");
        seen.push(name.to_string());
    }
    assert_eq!(seen, ["I0", "l1", "J1", "b0", "fc0", "b1", "fc1"], "{text}");
}

/// Asserts that `path` holds an SVG document with the `words` in it.
fn assert_svg(path: &std::path::Path, words: &[&str]) {
    let svg = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"), "{}", path.display());
    for w in words {
        assert!(svg.contains(w), "{} lacks {w}", path.display());
    }
}

#[test]
fn the_examples_write_their_figures_where_they_are_told() {
    let out = tempfile::tempdir().unwrap();
    let figure = out.path().join("figures").join("paper.svg");
    std::fs::create_dir(figure.parent().unwrap()).unwrap();
    let text = run_example("paper_experiment", &[figure.as_os_str()]);
    assert!(text.contains("56.438953"), "{text}");
    assert_svg(&figure, &["The paper", "θ1 [rad]", "<polyline"]);
    let figure = out.path().join("fit.svg");
    let text = run_example("identify_log", &[figure.as_os_str()]);
    assert!(text.contains(&format!("wrote {}", figure.display())), "{text}");
    assert_svg(&figure, &["identified model", "θ0 [rad]", "<polyline"]);
    let names: Vec<_> = std::fs::read_dir(out.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names.len(), 2, "only the figures: {names:?}");
}
