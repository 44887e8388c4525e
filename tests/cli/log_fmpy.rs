//! FMPy's result files: the time column named `time`, quoted header names, and an input
//! recorded at the end of the step it acted on, read with `--tau-acts before`.

use crate::furuta;
use crate::log_common::{assert_same_fit, fit, rows, synth, value, write};

#[test]
fn an_fmpy_result_file_identifies_with_tau_acts_before() {
    let dir = tempfile::tempdir().unwrap();
    let log = synth(dir.path(), "log.csv", &["--duration", "4"]);
    let data = rows(&log);
    // As fmpy.util.write_csv lays out simulate_fmu's result: quoted names, `time` first, the
    // outputs then the input; the row at t_k holds the torque that acted on [t_k−1, t_k)
    // (the first row the initial input).
    let mut previous = data[0][1];
    let fmpy = write(dir.path(), "result.csv", "\"time\",\"theta0\",\"theta1\",\"tau\"", &data, |r| {
        let tau = previous;
        previous = r[1];
        format!("{},{},{},{}", r[0], r[2], r[3], tau)
    });
    // The same experiment in the default convention ends one row earlier: the last row's torque
    // acted after the file ends.
    let short = write(dir.path(), "short.csv", "t,tau,theta0,theta1", &data[..data.len() - 1], |r| {
        format!("{},{},{},{}", r[0], r[1], r[2], r[3])
    });
    let (reference, _) = fit(&[&short], &["--method", "ls"]);
    let (before, _) = fit(&[&fmpy], &["--method", "ls", "--tau-acts", "before"]);
    assert_same_fit(&reference, &before, 1e-12, "--tau-acts before");
    // Read in the default convention, the torque is a sample late and the fit differs.
    let (after, _) = fit(&[&fmpy], &["--method", "ls"]);
    assert!((value(&after, "I0") - value(&reference, "I0")).abs() > 1e-9 * value(&reference, "I0"));
    // The output-error fit of the FMPy file is the default one's.
    let (oe_ref, _) = fit(&[&short], &[]);
    let (oe, _) = fit(&[&fmpy], &["--tau-acts", "before"]);
    assert_same_fit(&oe_ref, &oe, 1e-9, "output error, --tau-acts before");
    let help = String::from_utf8_lossy(&furuta(&["identify", "--help"]).stdout).into_owned();
    assert!(help.contains("--tau-acts") && help.contains("FMPy's result files record"), "{help}");
    assert!(help.contains("`time` in a log"), "{help}");
}
