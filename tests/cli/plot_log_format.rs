//! `furuta plot` and `furuta animate` as processes read logs as `identify` does: a lab's log
//! (time in ms, angles in degrees, its own column names, the pendulum 0 hanging, the arm
//! counted the other way, `;` between fields) is drawn with the options `identify` reads it
//! with, as the converted angles; a log without a torque column, the arm-locked drop test, and
//! logs `identify` reads without options (numpy's `# t,…` header, `;`) are drawn too.

use super::{DROP_TEST, DROP_TEST_FORMAT, furuta, ok, p, text};
use std::f64::consts::PI;
use std::path::Path;

/// The options that read the lab log [`lab_log`] writes (with `--tau-column` given or not).
const LAB: [&str; 12] = [
    "--time-column",
    "ms",
    "--time-scale",
    "0.001",
    "--theta0-column",
    "arm_deg",
    "--theta1-column",
    "pend_deg",
    "--degrees",
    "--theta1-zero-hanging",
    "--reverse-theta0",
    "--tau-column",
];

/// The rows (t [s], τ [N·m], θ0 [rad], θ1 [rad]) of a log in the default layout.
fn rows(log: &Path) -> Vec<[f64; 4]> {
    let text = std::fs::read_to_string(log).unwrap();
    text.lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|c| c.parse().unwrap()).collect();
            [v[0], v[1], v[2], v[3]]
        })
        .collect()
}

/// Writes `rows` as a lab records them: `;`-separated, time in ms, angles in degrees, the arm
/// angle reversed, the pendulum angle from hanging; with the torque column `torque` or without.
fn lab_log(path: &Path, rows: &[[f64; 4]], with_tau: bool) {
    let mut out = String::from(if with_tau { "ms;torque;arm_deg;pend_deg\n" } else { "ms;arm_deg;pend_deg\n" });
    for [t, tau, a, b] in rows {
        let tau = if with_tau { format!("{tau};") } else { String::new() };
        out += &format!("{:.3};{tau}{:.9};{:.9}\n", t * 1e3, -a.to_degrees(), (b - PI).to_degrees());
    }
    std::fs::write(path, out).unwrap();
}

/// The JSON the animation page embeds.
fn embedded(page: &Path) -> serde_json::Value {
    let html = std::fs::read_to_string(page).unwrap();
    let mark = r#"<script type="application/json" id="furuta-data">"#;
    let start = html.find(mark).expect("data element") + mark.len();
    let end = start + html[start..].find("</script>").expect("end of data");
    serde_json::from_str(&html[start..end]).unwrap()
}

/// The numbers of `key` in the page's first trajectory.
fn series(data: &serde_json::Value, key: &str) -> Vec<f64> {
    let v = data["trajectories"][0][key].as_array().unwrap_or_else(|| panic!("{key} is an array"));
    v.iter().map(|x| x.as_f64().unwrap()).collect()
}

/// The `points` of every polyline of an SVG that is not black (the curves and legend samples).
fn curve_points(svg: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(svg).unwrap();
    text.split("<polyline ")
        .skip(1)
        .map(|rest| rest.split('>').next().unwrap())
        .filter(|tag| !tag.contains(r##"stroke="#000000""##))
        .map(|tag| tag.split("points=\"").nth(1).unwrap().split('"').next().unwrap().to_string())
        .collect()
}

#[test]
fn a_lab_log_that_identifies_with_options_is_plotted_and_animated_with_them() {
    let dir = tempfile::tempdir().unwrap();
    let si = dir.path().join("si");
    let lab = dir.path().join("lab");
    std::fs::create_dir_all(&si).unwrap();
    std::fs::create_dir_all(&lab).unwrap();
    // The same stem in both folders: the figures differ only where the data would.
    let (si_log, lab_log_path) = (si.join("run.csv"), lab.join("run.csv"));
    ok(&furuta(&["synth", "--duration", "4", "-o", p(&si_log)]));
    let rows = rows(&si_log);
    lab_log(&lab_log_path, &rows, true);
    let mut options: Vec<&str> = LAB.to_vec();
    options.push("torque");

    let identified = furuta(&[&["identify", p(&lab_log_path), "--method", "ls", "-q"][..], &options].concat());
    ok(&identified);
    assert!(text(&identified).contains("I0"), "identify reads the lab log: {}", text(&identified));

    // Plotted with the options, the lab log is the SI log's figure, point for point.
    let (si_fig, lab_fig) = (si.join("fig.svg"), lab.join("fig.svg"));
    ok(&furuta(&["plot", p(&si_log), "-o", p(&si_fig)]));
    ok(&furuta(&[&["plot", p(&lab_log_path), "-o", p(&lab_fig)][..], &options].concat()));
    let (a, b) = (curve_points(&si_fig), curve_points(&lab_fig));
    assert!(a.len() >= 3, "θ0, θ1 and τ curves: {}", a.len());
    assert_eq!(a, b, "the lab log drawn with its options is the SI log's figure");

    // Animated with the options, the page holds the converted angles and times.
    let page = lab.join("page.html");
    ok(&furuta(&[&["animate", p(&lab_log_path), "-o", p(&page)][..], &options].concat()));
    let data = embedded(&page);
    let (t, theta0, theta1, tau) =
        (series(&data, "t"), series(&data, "theta0"), series(&data, "theta1"), series(&data, "tau"));
    assert_eq!(t.len(), rows.len(), "every row is a frame");
    for (k, row) in rows.iter().enumerate() {
        assert!((t[k] - row[0]).abs() < 1e-6, "t at row {k}: {} s against {} s", t[k], row[0]);
        assert!((tau[k] - row[1]).abs() < 1e-6, "τ at row {k}");
        assert!((theta0[k] - row[2]).abs() < 1e-5, "θ0 at row {k}: {} rad against {} rad", theta0[k], row[2]);
        assert!((theta1[k] - row[3]).abs() < 1e-5, "θ1 at row {k}: {} rad against {} rad", theta1[k], row[3]);
    }

    // Without the options the lab log is not guessed at: the error names the options to give.
    let refused = furuta(&["animate", p(&lab_log_path), "-o", p(&page)]);
    assert_eq!(refused.status.code(), Some(2));
    let e = text(&refused);
    assert!(e.contains("run.csv: line 1") && e.contains("`ms`") && e.contains("--time-column"), "{e}");

    // A lab log without a torque column is drawn without τ.
    let no_tau = lab.join("no_tau.csv");
    lab_log(&no_tau, &rows, false);
    let options = &LAB[..LAB.len() - 1];
    let fig = lab.join("no_tau.svg");
    ok(&furuta(&[&["plot", p(&no_tau), "-o", p(&fig)][..], options].concat()));
    assert_eq!(curve_points(&fig).len(), a.len() - 2, "θ0 and θ1, each with its legend sample, no τ");
    ok(&furuta(&[&["animate", p(&no_tau), "-o", p(&page)][..], options].concat()));
    let data = embedded(&page);
    assert!(data["trajectories"][0]["tau"].is_null(), "no torque on the page");
    let theta1 = series(&data, "theta1");
    assert!(theta1.iter().zip(&rows).all(|(v, r)| (v - r[3]).abs() < 1e-5), "θ1 converted without τ too");
    // A torque column asked for by name and missing is an error, not a figure without τ.
    let e = text(&furuta(&[&["plot", p(&no_tau), "-o", p(&fig)][..], options, &["--tau-column", "torque"]].concat()));
    assert!(e.contains("no_tau.csv") && e.contains("`torque`"), "{e}");
}

#[test]
fn the_drop_test_and_logs_identify_reads_without_options_are_drawn() {
    let dir = tempfile::tempdir().unwrap();
    // The real drop test, arm held: θ1 from hanging in degrees, the arm at rest on the page.
    let page = dir.path().join("drop.html");
    ok(&furuta(&[&["animate", DROP_TEST, "-o", p(&page)][..], &DROP_TEST_FORMAT].concat()));
    let data = embedded(&page);
    let first: f64 =
        std::fs::read_to_string(DROP_TEST).unwrap().lines().next().unwrap().split(',').nth(1).unwrap().parse().unwrap();
    let (theta0, theta1, t) = (series(&data, "theta0"), series(&data, "theta1"), series(&data, "t"));
    assert!((theta1[0] - (PI + first.to_radians())).abs() < 1e-5, "θ1 = π + {first}° at the start: {}", theta1[0]);
    assert!(theta0.iter().all(|&v| v == 0.0), "the arm held at rest");
    assert!((t[1] - t[0] - 0.01).abs() < 1e-9, "10 ms a sample");
    let fig = dir.path().join("drop.svg");
    ok(&furuta(&[&["plot", DROP_TEST, "-o", p(&fig)][..], &DROP_TEST_FORMAT].concat()));
    assert_eq!(curve_points(&fig).len(), 2, "one θ1 curve and its legend sample");

    // Logs `identify` reads without options: numpy's `# t,…` header, `;` between fields.
    let log = dir.path().join("log.csv");
    ok(&furuta(&["synth", "--duration", "1", "-o", p(&log)]));
    let si_rows = rows(&log);
    let body = std::fs::read_to_string(&log).unwrap();
    let (_, data_lines) = body.split_once('\n').unwrap();
    let numpy = dir.path().join("numpy.csv");
    std::fs::write(&numpy, format!("# t,tau,theta0,theta1\n{data_lines}")).unwrap();
    let semicolon = dir.path().join("semicolon.csv");
    std::fs::write(&semicolon, body.replace(',', ";")).unwrap();
    for file in [&numpy, &semicolon] {
        ok(&furuta(&["plot", p(file), "-o", p(&fig)]));
        ok(&furuta(&["animate", p(file), "-o", p(&page)]));
        let theta0 = series(&embedded(&page), "theta0");
        assert_eq!(theta0.len(), si_rows.len(), "{}", file.display());
        assert!(theta0.iter().zip(&si_rows).all(|(v, r)| (v - r[2]).abs() < 1e-6), "{}", file.display());
    }
    // FMPy's result layout, `time` and no torque, as before.
    let fmpy = dir.path().join("fmpy.csv");
    std::fs::write(&fmpy, "time,theta0,theta1\n0,0,3\n0.1,0.1,3.1\n0.2,0.2,3.2\n").unwrap();
    ok(&furuta(&["plot", p(&fmpy), "-o", p(&fig)]));
    ok(&furuta(&["animate", p(&fmpy), "-o", p(&page)]));
    assert_eq!(series(&embedded(&page), "theta1"), vec![3.0, 3.1, 3.2]);
}

#[test]
fn a_drive_log_draws_its_voltage_and_current_in_their_own_units_never_as_a_torque() {
    let dir = tempfile::tempdir().unwrap();
    let qube = concat!(env!("CARGO_MANIFEST_DIR"), "/resources/rigs/qube-servo-2.toml");
    let log = dir.path().join("qube.csv");
    ok(&furuta(&["synth", "--params", qube, "--amplitude", "3", "--duration", "1", "--current-column", "-o", p(&log)]));
    let semicolon = dir.path().join("semicolon.csv");
    std::fs::write(&semicolon, std::fs::read_to_string(&log).unwrap().replace(',', ";")).unwrap();
    // The trajectory reader (comma, header) and the log reader (`;`) draw the same panels.
    for file in [&log, &semicolon] {
        let fig = dir.path().join("fig.svg");
        ok(&furuta(&["plot", p(file), "-o", p(&fig)]));
        let svg = std::fs::read_to_string(&fig).unwrap();
        assert!(svg.contains("voltage v [V]") && svg.contains("current i [A]"), "{}", file.display());
        assert!(!svg.contains("τ [N·m]"), "{}: a voltage drawn as a torque", file.display());
        assert_eq!(curve_points(&fig).len(), 8, "{}: θ0, θ1, v, i, each a curve and its legend sample", file.display());
    }
}
