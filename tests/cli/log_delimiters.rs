//! Whitespace-separated logs (numpy's `savetxt` default, aligned columns) are detected,
//! `--delimiter` overrides detection, and a parse error quotes the line it names.

use crate::log_common::{assert_same_fit, fit, rows, synth, write};
use crate::{furuta, p};

#[test]
fn whitespace_separated_logs_read_as_the_comma_separated_one() {
    let dir = tempfile::tempdir().unwrap();
    let log = synth(dir.path(), "log.csv", &["--duration", "2"]);
    let data = rows(&log);
    let (reference, _) = fit(&[&log], &["--method", "ls"]);
    // numpy.savetxt(f, a, header="t tau theta0 theta1"): `# ` header, `%.18e` fields, one space.
    let numpy = write(dir.path(), "numpy.txt", "# t tau theta0 theta1", &data, |r| {
        r.iter().map(|x| format!("{x:.18e}")).collect::<Vec<_>>().join(" ")
    });
    // Aligned columns, spaces and tabs, leading and trailing white space.
    let aligned = write(dir.path(), "aligned.dat", "  t        tau \ttheta0   theta1 ", &data, |r| {
        format!("  {:<10} {:>24}\t {:>24}  {:>24}  ", r[0], r[1], r[2], r[3])
    });
    for (path, extra) in [(&numpy, None), (&aligned, None), (&numpy, Some("space")), (&aligned, Some("whitespace"))] {
        let mut args = vec!["--method", "ls"];
        if let Some(d) = extra {
            args.extend(["--delimiter", d]);
        }
        let (b, _) = fit(&[path], &args);
        assert_same_fit(&reference, &b, 1e-12, &format!("{} --delimiter {extra:?}", path.display()));
    }
    // A given delimiter overrides detection: the tab-separated file read as `;` has one column.
    let tabs = write(dir.path(), "tabs.tsv", "t\ttau\ttheta0\ttheta1", &data, |r| {
        r.iter().map(f64::to_string).collect::<Vec<_>>().join("\t")
    });
    let (b, _) = fit(&[&tabs], &["--method", "ls", "--delimiter", "tab"]);
    assert_same_fit(&reference, &b, 1e-12, "--delimiter tab");
    for (path, d) in [(&tabs, ";"), (&log, "space")] {
        let out = furuta(&["identify", p(path), "--delimiter", d, "--quiet"]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && err.contains("no column `t` (time)") && err.contains("--time-column"),
            "{err}"
        );
    }
}

#[test]
fn every_parse_error_quotes_its_line_and_names_an_option_that_exists() {
    let dir = tempfile::tempdir().unwrap();
    let log = synth(dir.path(), "log.csv", &["--duration", "1"]);
    let text = std::fs::read_to_string(&log).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    // A cell that is not a number, on a line longer than a quotation.
    let fields: Vec<&str> = lines[6].split(',').collect();
    lines[6] = format!("{},oops,{},{}", fields[0], "1".repeat(120), fields[3]);
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, lines.join("\n")).unwrap();
    let out = furuta(&["identify", p(&bad), "--quiet"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("line 7, column 2: torque `oops` is not a number"), "{err}");
    let quoted = err.lines().find(|l| l.starts_with("     7 | ")).unwrap_or_else(|| panic!("{err}"));
    assert!(quoted.ends_with('…') && quoted.chars().count() == "     7 | ".len() + 80, "{quoted}");
    // Options, not internal names: a named column without a header, a missing column.
    let out = furuta(&["identify", p(&log), "--no-header", "--quiet"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("invalid option `tau-column`") && err.contains("--no-header"), "{err}");
    let out = furuta(&["identify", p(&log), "--theta1-column", "phi", "--quiet"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no column `phi`") && err.contains("give --theta1-column"), "{err}");
    assert!(err.contains("     1 | t,tau,theta0,theta1"), "{err}");
    for (args, option) in
        [(["--jitter", "0"], "`jitter`"), (["--lines0", "0"], "`lines0`"), (["--counts1", "0"], "`counts1`")]
    {
        let mut all = vec!["identify", p(&log), "--quiet"];
        all.extend(args);
        let err = String::from_utf8_lossy(&furuta(&all).stderr).into_owned();
        assert!(err.contains(&format!("invalid option {option}")), "{args:?}: {err}");
    }
}
