//! `furuta simulate --controller lqr|swing-up` on drive rigs as a process: the QUBE-Servo 2
//! (voltage, with and without its inductance) and Table I on a current loop balance from the
//! default start and swing up from hanging and are caught; the CSV holds the command, the
//! torque (and the current where it is a state), the command never beyond the drive's limit,
//! and the summary's peak command and share of samples at the limit are the CSV's.

#![allow(clippy::unwrap_used)] // a test fails loudly on purpose

use super::{furuta, ok, p};
use std::path::Path;

fn rig(name: &str) -> String {
    format!("{}/resources/rigs/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// The CSV's header and rows.
fn table(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(str::to_string).collect();
    (header, lines.map(|l| l.split(',').map(|c| c.parse().unwrap()).collect()).collect())
}

fn wrapped(theta: f64) -> f64 {
    let two_pi = 2.0 * std::f64::consts::PI;
    let w = theta.rem_euclid(two_pi);
    if w > std::f64::consts::PI { w - two_pi } else { w }
}

/// The number printed after `key` in `text`.
fn figure_after(text: &str, key: &str) -> f64 {
    let start = text.find(key).unwrap_or_else(|| panic!("no `{key}` in {text}")) + key.len();
    let rest = &text[start..];
    let end = rest.find([' ', ',', '\n']).unwrap_or(rest.len());
    rest[..end].parse().unwrap_or_else(|e| panic!("`{}` after `{key}`: {e}", &rest[..end]))
}

struct Case {
    file: &'static str,
    input: &'static str,
    unit: &'static str,
    limit: f64,
    current: bool,
}

const CASES: [Case; 3] = [
    Case { file: "qube-servo-2.toml", input: "voltage", unit: "V", limit: 10.0, current: false },
    Case { file: "qube-servo-2-inductance.toml", input: "voltage", unit: "V", limit: 10.0, current: true },
    Case { file: "table1-current.toml", input: "current_command", unit: "A", limit: 2.0, current: true },
];

/// Runs the controller on the case's rig; checks the CSV's layout and limit and the summary's
/// command figures against it; returns the rows and the summary.
fn run(dir: &Path, case: &Case, args: &[&str]) -> (Vec<Vec<f64>>, String) {
    let csv = dir.join("run.csv");
    let params = rig(case.file);
    let out = furuta(&[&["simulate", "--params", &params, "-o", p(&csv)], args].concat());
    ok(&out);
    let summary = String::from_utf8(out.stderr).unwrap();
    let (header, rows) = table(&csv);
    let mut want = vec!["t", case.input, "theta0", "omega0", "theta1", "omega1"];
    if case.current {
        want.push("current");
    }
    want.push("tau");
    assert_eq!(header, want, "{}", case.file);
    let peak = rows.iter().fold(0.0f64, |m, r| m.max(r[1].abs()));
    assert!(peak <= case.limit, "{}: |{}| up to {peak}", case.file, case.input);
    let key = format!("peak |{}| = ", case.input);
    assert_eq!(figure_after(&summary, &key), peak, "{summary}");
    assert!(summary.contains(&format!("at the command limit +-{} {}", case.limit, case.unit)), "{summary}");
    // The output grid is the controller's (1 ms both): the share at the limit is the CSV's.
    let at_limit = rows.iter().filter(|r| r[1].abs() >= case.limit).count() as f64 / rows.len() as f64;
    let reported = figure_after(&summary, &format!("+-{} {}: ", case.limit, case.unit));
    assert!((reported - 100.0 * at_limit).abs() < 0.01, "{reported} % vs {} %", 100.0 * at_limit);
    (rows, summary)
}

#[test]
fn the_lqr_balances_drive_rigs_from_the_default_start() {
    let dir = tempfile::tempdir().unwrap();
    for case in &CASES {
        let (rows, summary) = run(dir.path(), case, &["--controller", "lqr"]);
        assert_eq!(rows[0][4], 0.1, "{}: the default start", case.file);
        assert!(summary.contains("caught: the LQR acts from t = 0 s"), "{}: {summary}", case.file);
        for r in rows.iter().filter(|r| r[0] >= 2.0) {
            assert!(wrapped(r[4]).abs() <= 1e-3, "{}: theta1 = {} at {} s", case.file, r[4], r[0]);
        }
        assert!(summary.contains("R_u = "), "{summary}");
    }
}

#[test]
fn the_swing_up_through_the_drive_is_caught() {
    let dir = tempfile::tempdir().unwrap();
    for case in &CASES {
        let (rows, summary) = run(dir.path(), case, &["--controller", "swing-up", "--stop", "14"]);
        assert_eq!(&rows[0][2..6], &[0.0, 0.0, std::f64::consts::PI, 0.0], "{}: hanging at rest", case.file);
        assert!(rows[0][1] != 0.0, "{}: the first command starts the swing", case.file);
        let caught = figure_after(&summary, "caught: the LQR acts from t = ");
        assert!(caught <= 10.0, "{}: caught at {caught} s", case.file);
        let final_off = wrapped(rows.last().unwrap()[4]).abs();
        assert!(final_off < 1e-3, "{}: |theta1| = {final_off} at 14 s", case.file);
        // The torque column: τ = km·i where the current is a state.
        let km = if case.input == "voltage" { 0.042 } else { 0.05 };
        if case.current {
            for r in &rows {
                assert!(
                    (r[7] - km * r[6]).abs() <= 1e-15 + 1e-12 * r[7].abs(),
                    "{}: tau = {} vs km i",
                    case.file,
                    r[7]
                );
            }
        }
    }
}

/// On the QUBE the voltage follows the swing-up's torque through the motor, v = Rm tau/km +
/// km omega0 (within the limit), before the catch.
#[test]
fn the_swing_ups_torque_goes_through_the_motor() {
    let dir = tempfile::tempdir().unwrap();
    let (rows, _) = run(dir.path(), &CASES[0], &["--controller", "swing-up", "--stop", "1"]);
    let (km, rm) = (0.042, 8.4);
    for r in rows.iter().filter(|r| r[1].abs() < 10.0) {
        let tau = km * (r[1] - km * r[3]) / rm;
        assert!((r[6] - tau).abs() <= 1e-12 * tau.abs().max(1e-9), "t = {}: tau {} vs {tau}", r[0], r[6]);
    }
}
