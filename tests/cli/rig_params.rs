//! `furuta rig-params`: parameters from a rig's geometry. The paper's dimensions give Table I
//! to the digits Table I gives; tubes, densities and point masses follow the rigid-body
//! formulas; the file written is read by `simulate`, `fmu` and `identify`; every mistake in a
//! geometry file is exit 2 naming file, line and column, with nothing written; an output that
//! is the geometry file is refused.

use super::{furuta, mutate, ok, p, text};
use furuta_model::{ParameterFile, Parameters};
use std::path::Path;

/// A file of the repository.
fn repo(path: &str) -> String {
    format!("{}/{path}", env!("CARGO_MANIFEST_DIR"))
}

/// Runs `rig-params geometry -o out` and reads the parameter file it wrote.
fn derive(geometry: &Path, out: &Path) -> (Parameters, String) {
    let run = furuta(&["rig-params", p(geometry), "-o", p(out)]);
    ok(&run);
    let written = std::fs::read_to_string(out).unwrap();
    (ParameterFile::from_toml_str(&written).unwrap().parameters, written)
}

/// The value of `key` in `written` (a `key = value  # comment` line) and its comment.
fn line_of<'a>(written: &'a str, key: &str) -> &'a str {
    written.lines().find(|l| l.starts_with(&format!("{key} = "))).unwrap_or_else(|| panic!("no {key} in\n{written}"))
}

/// Significant digits of a decimal literal (`0.4592e-3` → 4, `0.1414` → 4, `9.81` → 3).
fn significant_digits(literal: &str) -> usize {
    let mantissa = literal.split(['e', 'E']).next().unwrap();
    mantissa.chars().filter(char::is_ascii_digit).skip_while(|c| *c == '0').count()
}

#[test]
fn the_papers_geometry_gives_table1_to_the_digits_table1_gives() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("rig.toml");
    let (derived, written) = derive(Path::new(&repo("resources/rigs/table1-geometry.toml")), &out);
    // Table I as resources/rigs/table1.toml writes it, each value with the digits it gives.
    let table1 = std::fs::read_to_string(repo("resources/rigs/table1.toml")).unwrap();
    let mut compared = Vec::new();
    for line in table1.lines().filter(|l| !l.starts_with('#') && l.contains('=')) {
        let (name, rest) = line.split_once('=').unwrap();
        let (name, literal) = (name.trim(), rest.split('#').next().unwrap().trim());
        let table: f64 = literal.parse().unwrap();
        let value = derived.get(name).unwrap();
        if table == 0.0 {
            assert_eq!(value, 0.0, "{name}");
            continue;
        }
        // One unit in the last digit Table I gives; the derived value must show Table I's digits
        // (Table I truncates: J1 = 2.75579e-4 kg·m² is given as 0.2755e-3).
        let digits = significant_digits(literal) as i32;
        let unit = 10f64.powi(table.abs().log10().floor() as i32 - digits + 1);
        assert!(
            value >= table - 1e-9 * unit && value < table + unit,
            "{name}: derived {value:e}, Table I {literal} ({digits} digits)"
        );
        compared.push(name.to_string());
    }
    for name in ["I0", "L0", "m1", "l1", "J1", "g"] {
        assert!(compared.iter().any(|c| c == name), "{name} not compared: {compared:?}");
    }
    // Each derived value says how it was derived.
    assert!(
        line_of(&written, "I0").contains("m·L²/3") && line_of(&written, "I0").contains("rotor 2.6e-5"),
        "{written}"
    );
    assert!(line_of(&written, "J1").contains("m·L²/12"), "{written}");
    assert!(line_of(&written, "l1").contains("L/2"), "{written}");
    assert!(line_of(&written, "b0").contains("not geometric"), "{written}");
}

#[test]
fn tubes_densities_and_point_masses_follow_the_rigid_body_formulas() {
    let dir = tempfile::tempdir().unwrap();
    let geometry = dir.path().join("geometry.toml");
    std::fs::write(
        &geometry,
        "rotor_inertia = 4e-6  # [kg.m2]\nhub_inertia = 1e-6\ng = 9.8\n\
         [arm]\nlength = 0.12\ndensity = 2700\nouter_diameter = 0.012\ninner_diameter = 0.008\naxis = \"centre\"\n\
         pivot = 0.06\n\
         [[arm.point_mass]]\nname = \"encoder\"\nmass = 0.02\ndistance = 0.06\n\
         [[arm.point_mass]]\nmass = 0.01\ndistance = -0.05\n\
         [pendulum]\nlength = 0.25\nmass = 0.03\nouter_diameter = 0.01\ninner_diameter = 0.007\n\
         [[pendulum.point_mass]]\nname = \"bob\"\nmass = 0.015\ndistance = 0.24\n",
    )
    .unwrap();
    let (p, written) = derive(&geometry, &dir.path().join("rig.toml"));
    // The arm: a tube about its centre, ρ·π/4·(D² − d²)·L, m·(3(R² + r²) + L²)/12.
    let (l, ro, ri) = (0.12f64, 0.006f64, 0.004f64);
    let m_arm = 2700.0 * std::f64::consts::PI * (ro * ro - ri * ri) * l;
    let i_arm = m_arm * (3.0 * (ro * ro + ri * ri) + l * l) / 12.0;
    let i0 = 4e-6 + 1e-6 + i_arm + 0.02 * 0.06f64.powi(2) + 0.01 * 0.05f64.powi(2);
    assert!((p.i0 - i0).abs() < 1e-12 * i0, "I0 {} vs {i0}", p.i0);
    assert_eq!((p.l0, p.g), (0.06, 9.8));
    // The pendulum: a tube about its end and a bob; J1 about the centre of mass is the pivot
    // inertia less m1·l1².
    let (lp, rpo, rpi) = (0.25f64, 0.005f64, 0.0035f64);
    let m1 = 0.03 + 0.015;
    let l1 = (0.03 * lp / 2.0 + 0.015 * 0.24) / m1;
    let pivot =
        0.03 * (3.0 * (rpo * rpo + rpi * rpi) + lp * lp) / 12.0 + 0.03 * (lp / 2.0).powi(2) + 0.015 * 0.24f64.powi(2);
    let j1 = pivot - m1 * l1 * l1;
    assert!((p.m1 - m1).abs() < 1e-15 && (p.l1 - l1).abs() < 1e-15, "m1 {} l1 {}", p.m1, p.l1);
    assert!((p.j1 - j1).abs() < 1e-10 * j1, "J1 {} vs {j1}", p.j1);
    assert!(line_of(&written, "I0").contains("encoder") && line_of(&written, "I0").contains("ρ = 2700"), "{written}");
    assert!(line_of(&written, "m1").contains("bob"), "{written}");
}

#[test]
fn the_file_written_is_read_by_simulate_fmu_and_identify() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let rig = d.join("rig.toml");
    let (params, _) = derive(Path::new(&repo("resources/rigs/qube-servo-2-geometry.toml")), &rig);
    // The QUBE-Servo 2's published values pass through: m1 and the lengths as given.
    assert_eq!((params.m1, params.l0, params.l1), (0.024, 0.085, 0.129 / 2.0));
    let sim = d.join("sim.csv");
    ok(&furuta(&["simulate", "--params", p(&rig), "--stop", "0.2", "--amplitude", "0.01", "-o", p(&sim)]));
    assert!(std::fs::read_to_string(&sim).unwrap().lines().count() > 100);
    let fmu = d.join("rig.fmu");
    ok(&furuta(&["fmu", "--params", p(&rig), "-o", p(&fmu)]));
    let log = d.join("log.csv");
    ok(&furuta(&["synth", "--params", p(&rig), "--duration", "2", "--amplitude", "0.01", "-o", p(&log)]));
    let json = d.join("fit.json");
    let run = furuta(&["identify", "-q", "--method", "ls", p(&log), "--params", p(&rig), "--json", p(&json)]);
    ok(&run);
    let fit: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    for (name, value) in [("m1", params.m1), ("L0", params.l0), ("g", params.g)] {
        assert_eq!(fit["parameters"][name]["value"].as_f64(), Some(value), "{name}: {}", text(&run));
        assert_eq!(fit["parameters"][name]["fixed"].as_bool(), Some(true), "{name}");
    }
    // The table shows the geometric value beside the identified one.
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(stdout.contains(&format!("given: the values of {}", p(&rig))), "{stdout}");
    let header = stdout.lines().find(|l| l.starts_with("parameter")).unwrap();
    let given_at = header.find("given").unwrap_or_else(|| panic!("no given column: {header}"));
    for (name, value) in [("I0", params.i0), ("J1", params.j1), ("l1", params.l1), ("m1", params.m1)] {
        let row = stdout.lines().find(|l| l.split_whitespace().next() == Some(name)).unwrap();
        let identified: f64 = fit["parameters"][name]["value"].as_f64().unwrap();
        let cells: Vec<&str> = row.split_whitespace().collect();
        assert_eq!(cells[1].parse::<f64>().unwrap(), identified_rounded(identified), "{row}");
        let given: f64 = row[..given_at + "given".len()].split_whitespace().last().unwrap().parse().unwrap();
        assert!((given - value).abs() <= 1e-6 * value, "{name}: given {given} vs {value} in {row}");
    }
    // Without --params there is no such column.
    let run = furuta(&["identify", "-q", "--method", "ls", p(&log), "--known", "m1=0.024,L0=0.085"]);
    let stdout = String::from_utf8_lossy(&run.stdout);
    let header = stdout.lines().find(|l| l.starts_with("parameter")).unwrap_or_else(|| panic!("{}", text(&run)));
    assert!(!header.contains("given") && !stdout.contains("given: the values of"), "{stdout}");
}

/// A value as the table prints it (seven significant digits).
fn identified_rounded(v: f64) -> f64 {
    format!("{v:.6e}").parse().unwrap()
}

#[test]
fn without_output_the_file_goes_to_standard_output() {
    let run = furuta(&["rig-params", &repo("resources/rigs/table1-geometry.toml")]);
    ok(&run);
    let file = ParameterFile::from_toml_str(&String::from_utf8(run.stdout).unwrap()).unwrap();
    assert!((file.parameters.i0 - 0.4592e-3).abs() < 1e-7, "{}", file.parameters.i0);
}

#[test]
fn each_geometry_mistake_is_exit_2_at_its_line_and_column_and_writes_nothing() {
    let base_pendulum = "[pendulum]\nlength = 0.3\nmass = 0.04\n";
    let cases: Vec<(String, (usize, usize), &str)> = vec![
        (format!("[arm]\nmass = 0.065\n{base_pendulum}"), (1, 1), "no `length`"),
        (
            format!("[arm]\nlength = 0.14\nmass = 0.065\ndensity = 2700\n{base_pendulum}"),
            (4, 11),
            "both `mass` (line 3)",
        ),
        (format!("[arm]\nlength = 0.14\n{base_pendulum}"), (1, 1), "neither `mass`"),
        (format!("[arm]\nlength = 0.14\nmass = 0.065\nouter_diameter = -0.01\n{base_pendulum}"), (4, 18), "-0.01"),
        (
            format!(
                "[arm]\nlength = 0.14\nmass = 0.065\n{base_pendulum}outer_diameter = 0.01\ninner_diameter = 0.012\n"
            ),
            (8, 18),
            "not below `outer_diameter`",
        ),
        (
            format!(
                "[arm]\nlength = 0.14\nmass = 0.065\n{base_pendulum}outer_diameter = 0.01\ninner_diameter = 0.01\n"
            ),
            (8, 18),
            "not below",
        ),
        (format!("[arm]\nlength = 0.14\nmass = 0.065\nlenght = 0.2\n{base_pendulum}"), (4, 1), "unknown key `lenght`"),
        (format!("hub = 1e-6\n[arm]\nlength = 0.14\nmass = 0.065\n{base_pendulum}"), (1, 1), "`hub_inertia`"),
        (format!("[arm]\nlength = 0.14\ndensity = 2700\n{base_pendulum}"), (3, 11), "needs `outer_diameter`"),
        (format!("[arm]\nlength = 0\nmass = 0.065\n{base_pendulum}"), (2, 10), "must be > 0"),
        (
            format!("[arm]\nlength = 0.14\nmass = 0.065\naxis = \"middle\"\n{base_pendulum}"),
            (4, 8),
            "\"end\" or \"centre\"",
        ),
        (format!("rotor_inertia = -1e-6\n[arm]\nlength = 0.14\nmass = 0.065\n{base_pendulum}"), (1, 17), ">= 0"),
        ("[arm]\nlength = 0.14\nmass = 0.065\n".to_string(), (1, 1), "no [pendulum]"),
        (format!("[arm]\nlength = 0.14\nmass = 0.065\n{base_pendulum}axis = \"centre\"\n"), (4, 1), "l1 > 0"),
        (
            format!("[arm]\nlength = 0.14\nmass = 0.065\n[[arm.point_mass]]\nmass = 0.01\n{base_pendulum}"),
            (4, 1),
            "no `distance`",
        ),
        (format!("[arm]\nlength = 0.14\nmass = 0.065\n{base_pendulum}pivot = 0.1\n"), (7, 9), "belongs in [arm]"),
        (format!("[arm]\nlength = \"long\"\nmass = 0.065\n{base_pendulum}"), (2, 10), ""),
        ("[arm\nlength = 0.14\n".to_string(), (1, 5), ""),
    ];
    let dir = tempfile::tempdir().unwrap();
    let geometry = dir.path().join("bad-geometry.toml");
    let out = dir.path().join("rig.toml");
    let fresh = dir.path().join("fresh.toml");
    std::fs::write(&out, "# an earlier parameter file\n").unwrap();
    for (text_in, (line, column), words) in &cases {
        std::fs::write(&geometry, text_in).unwrap();
        for target in [&out, &fresh] {
            let run = furuta(&["rig-params", p(&geometry), "-o", p(target)]);
            let err = String::from_utf8_lossy(&run.stderr);
            assert_eq!(run.status.code(), Some(2), "{text_in:?}: {}", text(&run));
            let at = format!("bad-geometry.toml: geometry file, line {line}, column {column}: ");
            assert!(err.contains(&at) && err.contains(words), "{text_in:?}: wanted {at}…{words}, got {err}");
        }
        assert_eq!(std::fs::read_to_string(&out).unwrap(), "# an earlier parameter file\n", "{text_in:?}");
        assert!(!fresh.exists(), "{text_in:?} wrote {}", fresh.display());
    }
}

#[test]
fn an_output_that_is_the_geometry_file_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let geometry = dir.path().join("geometry.toml");
    std::fs::copy(repo("resources/rigs/table1-geometry.toml"), &geometry).unwrap();
    let before = std::fs::read(&geometry).unwrap();
    let mut spellings = vec![geometry.clone(), dir.path().join(".").join("geometry.toml")];
    #[cfg(unix)]
    {
        let link = dir.path().join("link.toml");
        std::os::unix::fs::symlink(&geometry, &link).unwrap();
        spellings.push(link);
    }
    for out in &spellings {
        let run = furuta(&["rig-params", p(&geometry), "-o", p(out)]);
        let err = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{}: {err}", out.display());
        assert!(err.contains("is an input of this command"), "{err}");
        assert_eq!(std::fs::read(&geometry).unwrap(), before, "{}", out.display());
    }
    let missing = furuta(&["rig-params", p(&dir.path().join("none.toml")), "-o", p(&dir.path().join("rig.toml"))]);
    assert_eq!(missing.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("none.toml"), "{}", text(&missing));
    assert!(!dir.path().join("rig.toml").exists());
}

/// Random mutations of valid geometry files (seeded, a fixed count of executions): no panic;
/// an accepted file gives valid parameters, and a rejected one a located error within the text.
#[test]
fn fuzz_geometry_reader_never_panics_and_locates_errors() {
    use furuta_model::{Geometry, GeometryError};
    let seeds = [
        std::fs::read(repo("resources/rigs/table1-geometry.toml")).unwrap(),
        std::fs::read(repo("resources/rigs/qube-servo-2-geometry.toml")).unwrap(),
        b"rotor_inertia = 1e-6\n[arm]\nlength = 0.1\ndensity = 2700\nouter_diameter = 0.01\ninner_diameter = 0.006\n\
          axis = \"centre\"\n[[arm.point_mass]]\nmass = 0.01\ndistance = -0.05\n[pendulum]\nlength = 0.2\nmass = 0.02\n\
          [[pendulum.point_mass]]\nname = \"bob\"\nmass = 0.01\ndistance = 0.2\n"
            .to_vec(),
    ];
    let stats = mutate::run(0x6e0_0010, 30_000, &seeds, |input, _| {
        let text = String::from_utf8_lossy(input);
        match Geometry::from_toml_str(&text) {
            Ok(g) => {
                let p = g.parameters();
                assert!(p.validate().is_ok(), "accepted invalid parameters {p:?} from {text:?}");
                let file = g.to_parameter_file("fuzz");
                assert_eq!(Parameters::from_toml_str(&file).unwrap(), p, "{file}");
                true
            }
            Err(GeometryError { line, column, message }) => {
                let lines = text.split('\n').count();
                assert!((1..=lines).contains(&line) && column >= 1, "line {line}, column {column}: {message}");
                assert!(!message.is_empty());
                false
            }
        }
    });
    eprintln!("geometry file fuzz: {stats}");
    assert_eq!(stats.executions, 30_000);
    assert!(stats.accepted > 0, "{stats}");
}
