//! `furuta simulate` on drives whose motor current is a state, as a process: a current loop of
//! bandwidth wc > 0 (resources/rigs/table1-current.toml) and the QUBE-Servo 2's motor with its
//! published inductance Lm = 1.16 mH, under the default pulse and replaying a log (`--input`);
//! the output gains the motor current as a column `current` [A].

use crate::{furuta, ok, p, text};
use std::path::{Path, PathBuf};

/// The paper's rig on a current drive: km = 0.05 N·m/A, i_max = 2 A, wc = 200 rad/s.
const CURRENT_RIG: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/resources/rigs/table1-current.toml");
/// The QUBE-Servo 2 (voltage drive, km = 0.042 V·s/rad, Rm = 8.4 Ω, Lm = 0 in the file).
const QUBE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/resources/rigs/qube-servo-2.toml");
/// The QUBE-Servo 2's published motor inductance [H].
const LM: f64 = 1.16e-3;
const KM: f64 = 0.042;
const RM: f64 = 8.4;

/// The QUBE-Servo 2's parameter file with Lm = `lm` [H], written into `dir`.
pub(crate) fn qube_with_inductance(dir: &Path, lm: f64) -> PathBuf {
    let text: String = std::fs::read_to_string(QUBE)
        .unwrap()
        .lines()
        .map(|l| if l.starts_with("Lm =") { format!("Lm = {lm:e}\n") } else { format!("{l}\n") })
        .collect();
    assert!(text.contains(&format!("Lm = {lm:e}")), "the file has an Lm line");
    let path = dir.join(format!("qube-lm-{lm:e}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

/// The header and the rows of a CSV file.
fn csv(path: &Path) -> (String, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_string();
    (header, lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect())
}

#[test]
fn the_default_pulse_through_a_current_loop_logs_its_first_order_current() {
    let dir = tempfile::tempdir().unwrap();
    let out_csv = dir.path().join("loop.csv");
    ok(&furuta(&["simulate", "--params", CURRENT_RIG, "--tolerance", "1e-10", "-o", p(&out_csv)]));
    let (header, rows) = csv(&out_csv);
    assert_eq!(header, "t,current_command,theta0,omega0,theta1,omega1,current");
    // The pulse 0.17 A over [0, 0.2) s through di/dt = wc (u − i) from i = 0:
    // i = 0.17 (1 − e^{−wc t}) during it, i(0.2) e^{−wc (t − 0.2)} after.
    let (wc, u, width) = (200.0f64, 0.17, 0.2);
    let during = |t: f64| u * (1.0 - (-wc * t).exp());
    for r in &rows {
        let t = r[0];
        let expected = if t <= width { during(t) } else { during(width) * (-wc * (t - width)).exp() };
        assert!((r[6] - expected).abs() < 1e-8, "t = {t}: current {} vs {expected}", r[6]);
    }
    // The torque lags the command: at 5 ms the arm has moved less than with the ideal loop.
    let ideal = dir.path().join("ideal.toml");
    let text = std::fs::read_to_string(CURRENT_RIG).unwrap().replace("wc = 200.0", "wc = 0");
    std::fs::write(&ideal, text).unwrap();
    let ideal_csv = dir.path().join("ideal.csv");
    ok(&furuta(&["simulate", "--params", p(&ideal), "--tolerance", "1e-10", "-o", p(&ideal_csv)]));
    let (header, ideal_rows) = csv(&ideal_csv);
    assert_eq!(header, "t,current_command,theta0,omega0,theta1,omega1", "the ideal loop has no current state");
    assert!(rows[5][3] < 0.99 * ideal_rows[5][3], "{} vs {}", rows[5][3], ideal_rows[5][3]);
    // 1/wc = 5 ms of lag is small beside the 3 s swing: the arms end within 2 % of each other.
    let (a, b) = (rows.last().unwrap()[2], ideal_rows.last().unwrap()[2]);
    assert!((a - b).abs() < 0.02 * b.abs(), "{a} vs {b}");
}

#[test]
fn the_default_pulse_through_a_motor_with_inductance_runs_on_the_five_state_model() {
    let dir = tempfile::tempdir().unwrap();
    let mut runs = Vec::new();
    for lm in [LM, 0.0] {
        let rig = qube_with_inductance(dir.path(), lm);
        let out_csv = dir.path().join(format!("pulse-{lm:e}.csv"));
        let out = furuta(&[
            "simulate",
            "--params",
            p(&rig),
            "--amplitude",
            "5",
            "--duration",
            "0.2",
            "--stop",
            "1",
            "--tolerance",
            "1e-10",
            "-o",
            p(&out_csv),
        ]);
        ok(&out);
        runs.push(csv(&out_csv));
    }
    let ((header, with_lm), (header0, quasi_static)) = (&runs[0], &runs[1]);
    assert_eq!(header, "t,voltage,theta0,omega0,theta1,omega1,current");
    assert_eq!(header0, "t,voltage,theta0,omega0,theta1,omega1");
    // i starts at rest and rises with the time constant Lm/Rm = 0.14 ms to the quasi-static
    // (v − km θ̇0)/Rm, which it then follows to within O(Lm): at t_k, 7 time constants after
    // the voltage held from t_(k−1) was applied.
    assert_eq!(with_lm[0][6], 0.0);
    let mut worst = 0.0f64;
    for w in with_lm.windows(2) {
        let quasi = (w[0][1] - KM * w[1][3]) / RM;
        worst = worst.max((w[1][6] - quasi).abs());
    }
    assert!(worst > 0.0 && worst < 0.01, "current off the quasi-static one by {worst} A");
    assert!(with_lm[100][6] > 0.3, "5 V drives some 0.5 A: {}", with_lm[100][6]);
    // The angles are those of the quasi-static motor to within the 0.14 ms lag's effect.
    for (a, b) in with_lm.iter().zip(quasi_static) {
        assert!((a[2] - b[2]).abs() < 2e-3 && (a[4] - b[4]).abs() < 2e-3, "t = {}: {a:?} vs {b:?}", a[0]);
    }
    assert!(with_lm.last().unwrap()[2].abs() > 0.5, "the pulse moved the arm");
}

#[test]
fn input_replays_a_current_loop_log_carrying_the_loop_current_from_the_logs_first() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("loop.csv");
    // No torque noise, exact angles, the exact current: the log is the model's own response.
    let mut args = vec!["synth", "--params", CURRENT_RIG, "--amplitude", "0.5", "--duration", "2"];
    args.extend(["--lines0", "0", "--lines1", "0", "--torque-noise", "0", "--current-column", "--current-noise", "0"]);
    ok(&furuta(&[&args[..], &["-o", p(&log)]].concat()));
    let sim = dir.path().join("sim.csv");
    let out = furuta(&["simulate", "--params", CURRENT_RIG, "--input", p(&log), "--tolerance", "1e-10", "-o", p(&sim)]);
    ok(&out);
    assert!(text(&out).contains("it starts at 0 A (the log's first current)"), "{}", text(&out));
    let ((_, logged), (header, replayed)) = (csv(&log), csv(&sim));
    assert_eq!(header, "t,current_command,theta0,omega0,theta1,omega1,current");
    assert_eq!(replayed.len(), logged.len());
    for (l, s) in logged.iter().zip(&replayed) {
        assert_eq!((s[0], s[1]), (l[0], l[1]), "the log's time and command");
        assert!((s[6] - l[4]).abs() < 1e-8, "t = {}: current {} vs {}", l[0], s[6], l[4]);
        assert!((s[2] - l[2]).abs() < 1e-6 && (s[4] - l[3]).abs() < 1e-6, "t = {}: {s:?} vs {l:?}", l[0]);
    }
    assert!(replayed.iter().any(|s| s[2].abs() > 0.1), "the command moved the arm");
    // A log without a current column starts the loop at rest and says so.
    let bare = dir.path().join("bare.csv");
    let text_of_log: String = std::fs::read_to_string(&log)
        .unwrap()
        .lines()
        .map(|l| format!("{}\n", l.rsplit_once(',').unwrap().0))
        .collect();
    std::fs::write(&bare, text_of_log).unwrap();
    let out = furuta(&["simulate", "--params", CURRENT_RIG, "--input", p(&bare), "-o", p(&sim)]);
    ok(&out);
    assert!(text(&out).contains("it starts at 0 A (at rest: the log has no current)"), "{}", text(&out));
}

#[test]
fn a_decayed_loop_current_is_printed_compactly_and_replays_bit_for_bit() {
    // After the 0.2 s pulse the loop's current decays as e^(−wc·t): about 1e-243 A at 3 s,
    // which positional form prints as 250 characters.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("loop.csv");
    ok(&furuta(&["simulate", "--params", CURRENT_RIG, "--amplitude", "1", "-o", p(&out)]));
    let csv = std::fs::read_to_string(&out).unwrap();
    let last = csv.lines().last().unwrap();
    let current: f64 = last.rsplit(',').next().unwrap().parse().unwrap();
    assert!(current.abs() < 1e-200 && current != 0.0, "{last}");
    let longest = csv.lines().flat_map(|l| l.split(',')).map(str::len).max().unwrap();
    assert!(longest <= 24, "a field of {longest} characters: {last}");
    // Replayed as a log, its first current is read to the bit: the replay from row 2000 on
    // (t = 2 s, a decayed current) starts from the current printed there.
    let tail: String =
        csv.lines().enumerate().filter(|(k, _)| *k == 0 || *k > 2000).map(|(_, l)| format!("{l}\n")).collect();
    let log = dir.path().join("tail.csv");
    std::fs::write(&log, tail).unwrap();
    let first: f64 = csv.lines().nth(2001).unwrap().rsplit(',').next().unwrap().parse().unwrap();
    let replay = dir.path().join("replay.csv");
    let run = furuta(&["simulate", "--params", CURRENT_RIG, "--input", p(&log), "-o", p(&replay)]);
    ok(&run);
    assert!(text(&run).contains(&format!("it starts at {first:e} A")), "{}", text(&run));
    let again: f64 =
        std::fs::read_to_string(&replay).unwrap().lines().nth(1).unwrap().rsplit(',').next().unwrap().parse().unwrap();
    assert_eq!(again.to_bits(), first.to_bits(), "{again:e} against {first:e}");
}
