//! `furuta simulate --controller lqr|swing-up` and the demo's swing-up page as processes:
//! the LQR holds the pendulum from 0.1 rad off upright, its printed gain is the discrete
//! Riccati gain of the sampled linearisation (checked by an independent discretisation and
//! Lyapunov solution), the swing-up from hanging at rest is caught within 10 s with
//! |τ| ≤ 0.2 N·m in every row, bad option combinations are refused, and `furuta demo`
//! writes `swing_up.html` with the trajectory in it.

#![allow(clippy::unwrap_used)] // a test fails loudly on purpose

use super::{furuta, ok, p, text};
use nalgebra::{SMatrix, SVector};
use std::path::{Path, PathBuf};

/// Table I with joint friction, the plant of these tests.
fn friction_rig() -> String {
    concat!(env!("CARGO_MANIFEST_DIR"), "/resources/rigs/table1-friction.toml").to_string()
}

/// The rows of a CSV that `simulate` wrote: t, tau, theta0, omega0, theta1, omega1.
fn rows(path: &Path) -> Vec<[f64; 6]> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,tau,theta0,omega0,theta1,omega1"));
    lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|c| c.parse().unwrap()).collect();
            v.try_into().unwrap()
        })
        .collect()
}

/// θ wrapped into (−π, π], computed here from the definition.
fn wrapped(theta: f64) -> f64 {
    let two_pi = 2.0 * std::f64::consts::PI;
    let w = theta.rem_euclid(two_pi);
    if w > std::f64::consts::PI { w - two_pi } else { w }
}

/// Runs `simulate` with `args` into a CSV in `dir`; returns its rows and what was printed on stderr.
fn simulate(dir: &Path, name: &str, args: &[&str]) -> (Vec<[f64; 6]>, String) {
    let csv: PathBuf = dir.join(name);
    let out = furuta(&[&["simulate"], args, &["-o", p(&csv)]].concat());
    ok(&out);
    (rows(&csv), String::from_utf8(out.stderr).unwrap())
}

/// The number printed after `key` in `text` (up to the next space, comma, bracket or `s`/`rad` unit).
fn figure_after(text: &str, key: &str) -> f64 {
    let start = text.find(key).unwrap_or_else(|| panic!("no `{key}` in {text}")) + key.len();
    let rest = &text[start..];
    let end = rest.find([' ', ',', ']', ')', '\n']).unwrap_or(rest.len());
    rest[..end].parse().unwrap_or_else(|e| panic!("`{}` after `{key}`: {e}", &rest[..end]))
}

/// The list of numbers printed between `key` and the next `]` or `)`.
fn list_after(text: &str, key: &str) -> Vec<f64> {
    let start = text.find(key).unwrap_or_else(|| panic!("no `{key}` in {text}")) + key.len();
    let rest = &text[start..];
    let end = rest.find([']', ')']).unwrap();
    rest[..end].split(',').map(|v| v.trim().parse().unwrap()).collect()
}

#[test]
fn lqr_from_a_tenth_of_a_radian_holds_within_a_milliradian_after_2_s() {
    let dir = tempfile::tempdir().unwrap();
    let rig = friction_rig();
    for (name, args) in [
        ("friction.csv", vec!["--controller", "lqr", "--params", &rig, "--theta1", "0.1"]),
        ("table1_default_start.csv", vec!["--controller", "lqr"]),
    ] {
        let (rows, summary) = simulate(dir.path(), name, &args);
        assert_eq!(rows[0][4], 0.1, "{name}: starts 0.1 rad off upright");
        assert_eq!(rows.last().unwrap()[0], 3.0, "{name}: --stop defaults to 3 s");
        let after: Vec<f64> = rows.iter().filter(|r| r[0] >= 2.0).map(|r| r[4].abs()).collect();
        assert!(after.len() > 900);
        let worst = after.iter().fold(0.0f64, |m, v| m.max(*v));
        assert!(worst <= 1e-3, "{name}: |theta1| up to {worst} rad after 2 s");
        let peak = rows.iter().fold(0.0f64, |m, r| m.max(r[1].abs()));
        assert!(peak <= 0.2, "{name}: |tau| up to {peak}");
        // The summary's figures are those of the CSV.
        assert_eq!(figure_after(&summary, "peak |tau| = "), peak, "{summary}");
        assert_eq!(figure_after(&summary, "final |theta1| = "), rows.last().unwrap()[4].abs(), "{summary}");
        assert!(summary.contains("caught: the LQR acts from t = 0 s to the end"), "{summary}");
    }
}

/// A start the torque limit cannot recover: the summary says so, as the CSV shows.
#[test]
fn a_pendulum_the_lqr_cannot_hold_is_reported_not_caught() {
    let dir = tempfile::tempdir().unwrap();
    let (rows, summary) = simulate(dir.path(), "fall.csv", &["--controller", "lqr", "--theta1", "0.5"]);
    let last = rows.last().unwrap();
    assert!(wrapped(last[4]).abs() > 0.1, "the pendulum fell: {last:?}");
    assert!(summary.contains("not caught: the pendulum is not upright at the end"), "{summary}");
    assert!(summary.contains("not upright at the end"), "{summary}");
    assert!(!summary.contains("note: --theta1"), "0.5 rad is within the swing-up's release angle: {summary}");
    // Far from upright (beyond the swing-up's release angle) the command points to the swing-up.
    let (rows, summary) = simulate(dir.path(), "far.csv", &["--controller", "lqr", "--theta1", "3"]);
    assert_eq!(rows[0][4], 3.0);
    assert!(summary.contains("note: --theta1 3 rad") && summary.contains("--controller swing-up"), "{summary}");
}

/// e^{M} by its Taylor series (‖M‖ is below 1 here: 40 terms are exact in f64).
fn exp_series<const N: usize>(m: &SMatrix<f64, N, N>) -> SMatrix<f64, N, N> {
    let mut sum = SMatrix::<f64, N, N>::identity();
    let mut term = SMatrix::<f64, N, N>::identity();
    for k in 1..40 {
        term = term * m / k as f64;
        sum += term;
    }
    sum
}

#[test]
fn the_printed_gain_is_the_discrete_riccati_gain_of_the_sampled_linearisation() {
    let dir = tempfile::tempdir().unwrap();
    // The design linearises without the Coulomb friction, viscous friction kept: the rig's
    // file without its fc0 and fc1 lines.
    let rig = friction_rig();
    let design = dir.path().join("design.toml");
    let without_coulomb: String = std::fs::read_to_string(&rig)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with("fc0") && !l.starts_with("fc1"))
        .map(|l| format!("{l}\n"))
        .collect();
    assert!(without_coulomb.contains("b0 =") && !without_coulomb.contains("fc0"), "{without_coulomb}");
    std::fs::write(&design, without_coulomb).unwrap();
    let json = dir.path().join("lin.json");
    ok(&furuta(&["linearize", "--params", p(&design), "--json", p(&json)]));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let entry = |m: &str, i: usize, j: usize| v[m][i][j].as_f64().unwrap();
    let a = SMatrix::<f64, 4, 4>::from_fn(|i, j| entry("A", i, j));
    let b = SVector::<f64, 4>::from_fn(|i, _| entry("B", i, 0));
    for rate in ["1000", "200"] {
        let (_, summary) =
            simulate(dir.path(), "lqr.csv", &["--controller", "lqr", "--params", &rig, "--controller-rate", rate]);
        let h = figure_after(&summary, "h = ");
        assert_eq!(h, 1.0 / rate.parse::<f64>().unwrap(), "{summary}");
        let q = SMatrix::<f64, 4, 4>::from_diagonal(&SVector::from_column_slice(&list_after(&summary, "Q = diag(")));
        let r = figure_after(&summary, "R = ");
        let k = SMatrix::<f64, 1, 4>::from_row_slice(&list_after(&summary, "K = ["));
        // The zero-order hold: [[Ad, Bd], [0, 1]] = exp([[A, B], [0, 0]] h).
        let mut m = SMatrix::<f64, 5, 5>::zeros();
        m.fixed_view_mut::<4, 4>(0, 0).copy_from(&(a * h));
        m.fixed_view_mut::<4, 1>(0, 4).copy_from(&(b * h));
        let e = exp_series(&m);
        let ad: SMatrix<f64, 4, 4> = e.fixed_view::<4, 4>(0, 0).into();
        let bd: SVector<f64, 4> = e.fixed_view::<4, 1>(0, 4).into();
        // The loop Ad − Bd K is stable.
        let ac = ad - bd * k;
        let radius = ac.complex_eigenvalues().iter().fold(0.0f64, |m, z| m.max(z.norm()));
        assert!(radius < 1.0, "rate {rate}: spectral radius {radius}");
        // The cost of K, P = Q + Kᵀ R K + Acᵀ P Ac, by the Kronecker form of the Lyapunov equation.
        let c = q + k.transpose() * k * r;
        let mut lhs = SMatrix::<f64, 16, 16>::identity();
        for (i, j, k2, l) in itertools(4) {
            // vec(Acᵀ P Ac)[i + 4 j] = Σ Ac[k2, i] P[k2, l] Ac[l, j]
            lhs[(i + 4 * j, k2 + 4 * l)] -= ac[(k2, i)] * ac[(l, j)];
        }
        let rhs = SVector::<f64, 16>::from_fn(|n, _| c[(n % 4, n / 4)]);
        let pv = lhs.lu().solve(&rhs).unwrap();
        let pm = SMatrix::<f64, 4, 4>::from_fn(|i, j| pv[i + 4 * j]);
        // K is optimal for that P exactly when P solves the Riccati equation.
        let s = r + (bd.transpose() * pm * bd)[(0, 0)];
        let riccati = q + ad.transpose() * pm * ad - ad.transpose() * pm * bd * (bd.transpose() * pm * ad) / s - pm;
        assert!(
            riccati.norm() <= 1e-7 * pm.norm(),
            "rate {rate}: residual {:e} of |P| = {:e}",
            riccati.norm(),
            pm.norm()
        );
        let optimal = (bd.transpose() * pm * ad) / s;
        assert!((optimal - k).norm() <= 1e-7 * k.norm(), "rate {rate}: K = {k} vs {optimal}");
    }
}

/// Every (i, j, k, l) in 0..n.
fn itertools(n: usize) -> impl Iterator<Item = (usize, usize, usize, usize)> {
    (0..n).flat_map(move |i| (0..n).flat_map(move |j| (0..n).flat_map(move |k| (0..n).map(move |l| (i, j, k, l)))))
}

#[test]
fn swing_up_from_hanging_at_rest_is_caught_within_10_s_with_the_torque_limited() {
    let dir = tempfile::tempdir().unwrap();
    let rig = friction_rig();
    for (name, args) in [
        ("friction.csv", vec!["--controller", "swing-up", "--params", &rig, "--stop", "14"]),
        ("table1.csv", vec!["--controller", "swing-up", "--stop", "14"]),
    ] {
        let (rows, summary) = simulate(dir.path(), name, &args);
        assert_eq!(&rows[0][2..], &[0.0, 0.0, std::f64::consts::PI, 0.0], "{name}: hanging at rest");
        assert!(rows[0][1] != 0.0, "{name}: from exact rest the controller starts the swing");
        let peak = rows.iter().fold(0.0f64, |m, r| m.max(r[1].abs()));
        assert!(peak <= 0.2, "{name}: |tau| up to {peak}");
        // Upright (within 0.1 rad) from some time on to the end, 14 s, and that time before 10 s.
        let last_out = rows.iter().rposition(|r| wrapped(r[4]).abs() > 0.1).unwrap();
        let upright_from = rows[last_out + 1][0];
        assert!(upright_from <= 10.0, "{name}: upright only from {upright_from} s");
        let final_off = wrapped(rows.last().unwrap()[4]).abs();
        assert!(final_off < 1e-3, "{name}: |theta1| = {final_off} at 14 s");
        assert_eq!(figure_after(&summary, "upright (|theta1| <= 0.1 rad) from t = "), upright_from, "{summary}");
        let caught = figure_after(&summary, "caught: the LQR acts from t = ");
        assert!(caught <= upright_from, "{summary}");
        assert_eq!(figure_after(&summary, "peak |tau| = "), peak, "{summary}");
    }
    // --stop defaults to 10 s for the swing-up.
    let (rows, _) = simulate(dir.path(), "default.csv", &["--controller", "swing-up"]);
    assert_eq!(rows.last().unwrap()[0], 10.0);
    assert!(wrapped(rows.last().unwrap()[4]).abs() <= 0.1);
}

#[test]
fn bad_combinations_are_refused_naming_the_options() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("out.csv");
    let log = dir.path().join("log.csv");
    std::fs::write(&log, "t,tau,theta0,theta1\n0,0,0,3.14\n0.001,0,0,3.14\n").unwrap();
    let voltage = concat!(env!("CARGO_MANIFEST_DIR"), "/resources/rigs/qube-servo-2.toml");
    for (args, words) in [
        (vec!["--controller", "lqr", "--input", p(&log)], vec!["--controller", "--input"]),
        (vec!["--controller", "swing-up", "--amplitude", "0.1"], vec!["--controller", "--amplitude"]),
        (vec!["--controller", "lqr", "--duration", "0.1"], vec!["--controller", "--duration"]),
        (vec!["--max-torque", "0.1"], vec!["--controller", "--max-torque"]),
        (vec!["--controller-rate", "500"], vec!["--controller", "--controller-rate"]),
        (vec!["--controller", "pid"], vec!["pid", "lqr", "swing-up"]),
        (vec!["--controller", "lqr", "--max-torque", "0"], vec!["--max-torque", "0"]),
        (vec!["--controller", "lqr", "--controller-rate", "-5"], vec!["--controller-rate", "-5"]),
        (vec!["--controller", "lqr", "--controller-rate", "0.1"], vec!["--controller-rate 0.1 Hz", "10 s"]),
        (vec!["--controller", "lqr", "--stop", "1e3", "--controller-rate", "1e6"], vec!["--stop", "--controller-rate"]),
        (vec!["--controller", "swing-up", "--params", voltage, "--max-torque", "-1"], vec!["--max-torque", "-1"]),
    ] {
        let out = furuta(&[&["simulate"], &args[..], &["-o", p(&csv)]].concat());
        assert!(!out.status.success(), "{args:?} accepted");
        let shown = text(&out);
        for w in words {
            assert!(shown.contains(w), "{args:?}: `{w}` not in {shown}");
        }
        assert!(!csv.exists(), "{args:?}: wrote {}", csv.display());
    }
}

/// An output the command cannot write, or its own parameter file, is refused before the
/// controller is designed or run, naming --output.
#[test]
fn an_unwritable_output_is_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let rig = dir.path().join("rig.toml");
    std::fs::copy(friction_rig(), &rig).unwrap();
    let before = std::fs::read_to_string(&rig).unwrap();
    let missing = dir.path().join("no_such_folder").join("run.csv");
    for (out, words) in [(p(&missing), vec!["--output", "does not exist"]), (p(&rig), vec!["--output", "is an input"])]
    {
        let run = furuta(&["simulate", "--controller", "swing-up", "--params", p(&rig), "-o", out]);
        assert!(!run.status.success(), "{out} accepted");
        let shown = text(&run);
        for w in words {
            assert!(shown.contains(w), "{out}: `{w}` not in {shown}");
        }
        assert!(!shown.contains("LQR:"), "{out}: the controller was designed first: {shown}");
    }
    assert_eq!(std::fs::read_to_string(&rig).unwrap(), before);
    assert!(!missing.parent().unwrap().exists());
}

/// The page's embedded data.
fn embedded(page: &Path) -> serde_json::Value {
    let html = std::fs::read_to_string(page).unwrap();
    let mark = r#"<script type="application/json" id="furuta-data">"#;
    let start = html.find(mark).unwrap() + mark.len();
    let end = start + html[start..].find("</script>").unwrap();
    serde_json::from_str(&html[start..end]).unwrap()
}

#[test]
fn the_demo_writes_the_swing_up_page_with_its_trajectory() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let run = furuta(&["demo", "--out", p(&out)]);
    ok(&run);
    let page = out.join("swing_up.html");
    assert!(String::from_utf8_lossy(&run.stdout).contains(&page.display().to_string()), "{}", text(&run));
    let data = embedded(&page);
    let tr = &data["trajectories"][0];
    let series = |k: &str| -> Vec<f64> { tr[k].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect() };
    let (t, theta0, theta1, tau) = (series("t"), series("theta0"), series("theta1"), series("tau"));
    // The same run from the command line (Table I, hanging at rest, 10 s): the page's frames are its rows.
    let (rows, _) = simulate(dir.path(), "swing_up.csv", &["--controller", "swing-up"]);
    assert_eq!(tr["source_rows"], rows.len());
    assert_eq!(*t.last().unwrap(), 10.0, "the last row is kept");
    // The page keeps angles to the microradian and torques to 0.1 µN·m.
    for (f, &tf) in t.iter().enumerate() {
        let row = rows.iter().find(|r| (r[0] - tf).abs() < 1e-9).unwrap_or_else(|| panic!("no row at {tf}"));
        assert!((theta0[f] - row[2]).abs() <= 5e-7 && (theta1[f] - row[4]).abs() <= 5e-7, "frame {f} at {tf} s");
        assert!((tau[f] - row[1]).abs() <= 5e-8, "frame {f}: {} vs {}", tau[f], row[1]);
    }
    assert!((theta1[0] - std::f64::consts::PI).abs() <= 5e-7, "from hanging");
    assert!(wrapped(*theta1.last().unwrap()).abs() <= 0.1, "upright at the end");
}
