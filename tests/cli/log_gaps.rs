//! Gaps and jitter in the time column: a gap splits a log into pieces fitted as separate logs,
//! short pieces are dropped with a note, `--jitter` sets the tolerance, `--start`/`--stop` a window.

use crate::log_common::{assert_same_fit, fit, rows, synth, write};
use crate::{furuta, p};

fn line(r: &[f64; 4]) -> String {
    format!("{},{},{},{}", r[0], r[1], r[2], r[3])
}

const HEADER: &str = "t,tau,theta0,theta1";

#[test]
fn a_gap_splits_the_log_into_pieces_fitted_as_separate_logs() {
    let dir = tempfile::tempdir().unwrap();
    let log = synth(dir.path(), "log.csv", &["--duration", "6"]);
    let data = rows(&log);
    // The logger missed 2.5–2.8 s and 4.000–4.004 s.
    let kept = |r: &&[f64; 4]| !(2.5..2.8).contains(&r[0]) && !(3.9995..4.0045).contains(&r[0]);
    let first: Vec<[f64; 4]> = data.iter().filter(|r| r[0] < 2.5).copied().collect();
    let second: Vec<[f64; 4]> = data.iter().filter(|r| r[0] >= 2.8 && r[0] < 3.9995).copied().collect();
    let third: Vec<[f64; 4]> = data.iter().filter(|r| r[0] >= 4.0045).copied().collect();
    let gappy: Vec<[f64; 4]> = data.iter().filter(kept).copied().collect();
    let gap = write(dir.path(), "gap.csv", HEADER, &gappy, line);
    let a = write(dir.path(), "a.csv", HEADER, &first, line);
    let b = write(dir.path(), "b.csv", HEADER, &second, line);
    let c = write(dir.path(), "c.csv", HEADER, &third, line);
    // Refused by the old reader ("time is not uniform"); now three pieces, as three logs would be.
    let (pieces, printed) = fit(&[&gap], &["--method", "ls"]);
    let (separate, _) = fit(&[&a, &b, &c], &["--method", "ls"]);
    assert_same_fit(&separate, &pieces, 1e-12, "pieces of gap.csv against three files");
    // The output-error fit too, to its convergence tolerance (the pieces share one mean period,
    // the files have one each).
    let (pieces_oe, _) = fit(&[&gap], &[]);
    let (separate_oe, _) = fit(&[&a, &b, &c], &[]);
    assert_eq!(pieces_oe["status"], "converged");
    assert_same_fit(&separate_oe, &pieces_oe, 1e-5, "output error, pieces against files");
    let g = p(&gap);
    assert!(
        printed.contains(&format!("note: {g}: time jumps by more than 1.5 sample periods from 2.499 s to 2.8 s")),
        "{printed}"
    );
    assert!(printed.contains("read as 3 pieces, each with its own initial state"), "{printed}");
    assert!(
        printed.contains(&format!("{g} [t 0–2.499 s]")) && printed.contains(&format!("{g} [t 4.005–6 s]")),
        "{printed}"
    );
    // Every piece keeps the encoder resolution, also one where the arm turns fast, never a
    // single step between samples.
    for piece in ["0–2.499", "2.8–3.999", "4.005–6"] {
        let note = format!("{g} [t {piece} s]: θ0 is quantised in steps of 3.141593e-3 rad");
        assert!(printed.contains(&note), "{note}: {printed}");
    }
    // A sample missed twice, 1 ms apart, leaves a one-sample piece: dropped with a note.
    let mut holes = data.clone();
    holes.retain(|r| !(1.0..1.0015).contains(&r[0]) && !(1.0025..1.0035).contains(&r[0]));
    let holes = write(dir.path(), "holes.csv", HEADER, &holes, line);
    let (_, printed) = fit(&[&holes], &["--method", "ls"]);
    assert!(
        printed.contains(&format!(
            "{}: 1 piece dropped, shorter than 10 samples: {} [t 1.002–1.002 s]",
            p(&holes),
            p(&holes)
        )),
        "{printed}"
    );
}

#[test]
fn jitter_is_an_option_and_start_stop_select_a_window() {
    let dir = tempfile::tempdir().unwrap();
    let log = synth(dir.path(), "log.csv", &["--duration", "4"]);
    let data = rows(&log);
    // Time stamps rounded to a coarse clock: ±4 % of the period.
    let mut k = 0usize;
    let jittery = write(dir.path(), "jitter.csv", HEADER, &data, |r| {
        k += 1;
        let j = if k % 5 == 2 { 4e-5 } else { 0.0 };
        format!("{},{},{},{}", r[0] + j, r[1], r[2], r[3])
    });
    let out = furuta(&["identify", p(&jittery), "--method", "ls", "--quiet"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("time is not uniform") && err.contains("--jitter"), "{err}");
    let (reference, _) = fit(&[&log], &["--method", "ls"]);
    let (loose, _) = fit(&[&jittery], &["--method", "ls", "--jitter", "0.1"]);
    assert_same_fit(&reference, &loose, 1e-9, "--jitter 0.1");
    // A window of the log is the log cut to it.
    let window: Vec<[f64; 4]> = data.iter().filter(|r| (1.0..=3.5).contains(&r[0])).copied().collect();
    let cut = write(dir.path(), "cut.csv", HEADER, &window, line);
    let (a, _) = fit(&[&cut], &["--method", "ls"]);
    let (b, _) = fit(&[&log], &["--method", "ls", "--start", "1", "--stop", "3.5"]);
    assert_same_fit(&a, &b, 1e-12, "--start 1 --stop 3.5");
    let out = furuta(&["identify", p(&log), "--start", "3", "--stop", "1", "--quiet"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("invalid option `stop`") && err.contains("--start 3"), "{err}");
}
