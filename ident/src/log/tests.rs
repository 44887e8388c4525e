//! Tests of reading, validating and writing rig logs.

use super::*;
use crate::IdentError;
use std::f64::consts::PI;
use std::path::Path;

fn default_text(n: usize) -> String {
    let mut s = String::from("t,tau,theta0,theta1\n");
    for k in 0..n {
        s.push_str(&format!("{},{},{},{}\n", k as f64 * 0.001, 0.01 * k as f64, 0.1, 3.0));
    }
    s
}

fn log_error(e: IdentError) -> (usize, usize, String) {
    match e {
        IdentError::Log { line, column, message, .. } => (line, column, message),
        other => panic!("expected a located error, got {other:?}"),
    }
}

#[test]
fn reads_the_default_format() {
    let log = parse_log(&default_text(20), "a.csv", &LogFormat::default()).unwrap();
    assert_eq!(log.len(), 20);
    assert!((log.dt - 0.001).abs() < 1e-15);
    assert!((log.tau[3] - 0.03).abs() < 1e-15);
    assert_eq!(log.theta1[5], 3.0);
    assert_eq!(log.resolution0, None);
    assert!(!log.arm_locked);
}

#[test]
fn accepts_crlf_bom_blank_lines_and_reordered_columns() {
    let mut s = String::from("\u{feff}theta1,t,theta0,tau\r\n");
    for k in 0..12 {
        s.push_str(&format!("{},{},0.5,{}\r\n", 3.1, k as f64 * 0.01, 0.2));
    }
    s.push_str("\r\n\r\n");
    let log = parse_log(&s, "crlf.csv", &LogFormat::default()).unwrap();
    assert_eq!(log.len(), 12);
    assert_eq!(log.theta0[0], 0.5);
    assert_eq!(log.tau[11], 0.2);
    assert!((log.dt - 0.01).abs() < 1e-15);
}

#[test]
fn missing_column_names_line_1_and_the_columns_present() {
    let s = default_text(20).replacen("theta1", "phi", 1);
    let (line, column, message) = log_error(parse_log(&s, "m.csv", &LogFormat::default()).unwrap_err());
    assert_eq!((line, column), (1, 1));
    assert!(message.contains("`theta1`") && message.contains("`phi`"), "{message}");
}

#[test]
fn non_numeric_cell_names_line_and_column() {
    let s = default_text(20).replacen("0.1,3", "0.1,abc", 1);
    let e = parse_log(&s, "n.csv", &LogFormat::default()).unwrap_err();
    assert!(e.to_string().starts_with("n.csv: line 2, column 4:"), "{e}");
    let (_, _, message) = log_error(e);
    assert!(message.contains("abc"), "{message}");
}

#[test]
fn nan_and_inf_are_rejected_with_their_position() {
    let mut lines: Vec<String> = default_text(20).lines().map(str::to_string).collect();
    lines[5] = "0.004,NaN,0.1,3".into();
    let (line, column, _) = log_error(parse_log(&lines.join("\n"), "x", &LogFormat::default()).unwrap_err());
    assert_eq!((line, column), (6, 2));
    lines[5] = "0.004,0,inf,3".into();
    let (line, column, message) = log_error(parse_log(&lines.join("\n"), "x", &LogFormat::default()).unwrap_err());
    assert_eq!((line, column), (6, 3));
    assert!(message.contains("finite"), "{message}");
}

#[test]
fn time_not_increasing_or_not_uniform_is_located() {
    let mut lines: Vec<String> = default_text(20).lines().map(str::to_string).collect();
    lines[8] = "0.006,0,0.1,3".into(); // same time as the line before
    let (line, column, message) = log_error(parse_log(&lines.join("\n"), "x", &LogFormat::default()).unwrap_err());
    assert_eq!((line, column), (9, 1));
    assert!(message.contains("does not increase"), "{message}");
    let mut lines: Vec<String> = default_text(20).lines().map(str::to_string).collect();
    lines[10] = "0.0093,0,0.1,3".into(); // 1.3 periods after the line before: neither jitter nor a gap
    let (line, column, message) = log_error(parse_log(&lines.join("\n"), "x", &LogFormat::default()).unwrap_err());
    assert_eq!((line, column), (11, 1));
    assert!(message.contains("not uniform") && message.contains("--jitter"), "{message}");
    assert!(message.ends_with("    11 | 0.0093,0,0.1,3"), "the line is quoted: {message}");
    // A missed sample: line 11 now jumps two periods. One piece cannot have it; pieces can.
    let mut lines: Vec<String> = default_text(40).lines().map(str::to_string).collect();
    lines.remove(10);
    let (line, column, message) = log_error(parse_log(&lines.join("\n"), "x", &LogFormat::default()).unwrap_err());
    assert_eq!((line, column), (11, 1));
    assert!(message.contains("gap of 2.0 sample periods"), "{message}");
    let read = parse_logs(&lines.join("\n"), "x", &LogFormat::default()).unwrap();
    assert_eq!(read.logs.iter().map(RigLog::len).collect::<Vec<_>>(), [30]);
    assert_eq!(read.logs[0].source, "x [t 0.01–0.039 s]");
    assert!((read.logs[0].t[0] - 0.010).abs() < 1e-12 && (read.logs[0].dt - 0.001).abs() < 1e-12);
    assert!(read.notes.iter().any(|n| n.contains("read as 2 pieces")), "{:?}", read.notes);
    // A piece shorter than min_samples is dropped, with a note.
    assert!(read.notes.iter().any(|n| n.contains("dropped") && n.contains("x [t 0–0.008 s]")), "{:?}", read.notes);
}

#[test]
fn whitespace_a_given_delimiter_fmpy_time_and_a_window() {
    let text = default_text(30);
    let spaced = text.replace(',', "   ").replace('\n', " \n\t");
    let reference = parse_log(&text, "a", &LogFormat::default()).unwrap();
    assert_eq!(parse_log(&spaced, "a", &LogFormat::default()).unwrap(), reference);
    let given = LogFormat { delimiter: Delimiter::Whitespace, ..LogFormat::default() };
    assert_eq!(parse_log(&text.replace(',', "\t \t"), "a", &given).unwrap(), reference);
    // Names with spaces in a tab-separated header: the rows show the tabs.
    let named =
        LogFormat { time: TimeBase::Column { column: Column::name("t [s]"), scale: 1.0 }, ..LogFormat::default() };
    let tabs = text.replace(',', "\t").replacen("t\t", "t [s]\t", 1);
    assert_eq!(parse_log(&tabs, "a", &named).unwrap(), reference);
    // A given delimiter overrides detection: `;` reads a comma file as one column.
    let semicolon = LogFormat { delimiter: Delimiter::Byte(b';'), ..LogFormat::default() };
    let (_, _, message) = log_error(parse_log(&text, "a", &semicolon).unwrap_err());
    assert!(message.contains("no column `t`"), "{message}");
    // FMPy's `time`.
    assert_eq!(parse_log(&text.replacen("t,", "time,", 1), "a", &LogFormat::default()).unwrap(), reference);
    let window = LogFormat { start: Some(0.0045), stop: Some(0.02), ..LogFormat::default() };
    let log = parse_log(&text, "a", &window).unwrap();
    assert_eq!(log.len(), 16); // 5 ms to 20 ms
    assert!((log.t[0] - 0.005).abs() < 1e-12);
}

#[test]
fn torque_recorded_after_its_step_is_moved_back_a_row() {
    let format = LogFormat { tau_acts: TauActs::Before, ..LogFormat::default() };
    let log = parse_log(&default_text(20), "f", &format).unwrap();
    assert_eq!(log.len(), 19);
    assert!((log.tau[0] - 0.01).abs() < 1e-15 && (log.tau[18] - 0.19).abs() < 1e-15);
    assert!((log.t[18] - 0.018).abs() < 1e-12);
}

#[test]
fn wrapped_angles_are_unwrapped_with_a_note() {
    let mut s = String::from("t,tau,theta0,theta1\n");
    let angle = |k: usize| 3.0 + 0.5 * (k as f64 * 0.05).sin() + 0.002 * k as f64;
    let wrap = |x: f64| x - 2.0 * PI * ((x + PI) / (2.0 * PI)).ceil() + 2.0 * PI;
    for k in 0..400 {
        s.push_str(&format!("{},0,{},{}\n", k as f64 * 0.01, 0.01 * k as f64, wrap(angle(k))));
    }
    let read = parse_logs(&s, "w.csv", &LogFormat::default()).unwrap();
    let log = &read.logs[0];
    for k in 0..400 {
        assert!((log.theta1[k] - angle(k)).abs() < 1e-9, "{k}: {}", log.theta1[k]);
    }
    assert_eq!(read.notes.len(), 1, "{:?}", read.notes);
    assert!(
        read.notes[0].starts_with("θ1 of w.csv was wrapped into (−π, π] by the logger: unwrapped at"),
        "{:?}",
        read.notes
    );
}

#[test]
fn counts_must_be_whole_and_a_coarser_step_is_the_resolution() {
    let mut s = String::from("t,tau,theta0,theta1\n");
    for k in 0..100 {
        s.push_str(&format!("{},0,{},3\n", k as f64 * 0.01, 4 * (k % 7)));
    }
    let format = LogFormat { angle0: AngleUnit::Counts { per_rev: 8000 }, ..LogFormat::default() };
    let read = parse_logs(&s, "c", &format).unwrap();
    assert!((read.logs[0].resolution0.unwrap() - 2.0 * PI / 2000.0).abs() < 1e-15);
    assert!(read.notes[0].contains("multiples of 4") && read.notes[0].contains("--counts0 8000"), "{:?}", read.notes);
    let format = LogFormat { angle0: AngleUnit::Counts { per_rev: 8001 }, ..LogFormat::default() };
    let e = parse_logs(&s, "c", &format).unwrap_err().to_string();
    assert!(e.contains("do not divide a revolution"), "{e}");
    let format = LogFormat { angle0: AngleUnit::Lines { lines: 500 }, ..LogFormat::default() };
    let (line, column, message) = log_error(parse_log(&default_text(20), "r", &format).unwrap_err());
    assert_eq!((line, column), (2, 3));
    assert!(
        message.contains("`0.1` is not a whole number of counts") && message.contains("drop `--lines0`"),
        "{message}"
    );
}

#[test]
fn small_jitter_is_accepted_and_regularised() {
    let mut s = String::from("t,tau,theta0,theta1\n");
    for k in 0..20 {
        let jitter = if k % 3 == 1 { 5e-6 } else { 0.0 };
        s.push_str(&format!("{},0,0,3\n", k as f64 * 0.001 + jitter));
    }
    let log = parse_log(&s, "j", &LogFormat::default()).unwrap();
    // the grid runs through the first and last time stamps (the last is 5 µs late)
    assert!((log.t[7] - (0.007 + 7.0 * 5e-6 / 19.0)).abs() < 1e-12);
}

#[test]
fn too_short_is_a_log_file_error() {
    let e = parse_log(&default_text(3), "short.csv", &LogFormat::default()).unwrap_err();
    assert!(matches!(e, IdentError::LogFile { ref file, .. } if file == "short.csv"), "{e:?}");
    let e = parse_log("t,tau,theta0,theta1\n", "empty.csv", &LogFormat::default()).unwrap_err();
    assert!(matches!(e, IdentError::LogFile { .. }), "{e:?}");
}

#[test]
fn short_row_names_the_missing_field() {
    let mut lines: Vec<String> = default_text(20).lines().map(str::to_string).collect();
    lines[3] = "0.002,0,0.1".into();
    let (line, column, message) = log_error(parse_log(&lines.join("\n"), "x", &LogFormat::default()).unwrap_err());
    assert_eq!((line, column), (4, 4));
    assert!(message.contains("missing"), "{message}");
}

#[test]
fn encoder_counts_degrees_and_milliseconds() {
    let format = LogFormat {
        time: TimeBase::Column { column: Column::name("ms"), scale: 1e-3 },
        theta0: Column::name("enc0"),
        theta1: Column::name("deg"),
        angle0: AngleUnit::Lines { lines: 500 },
        angle1: AngleUnit::Degrees,
        ..LogFormat::default()
    };
    let mut s = String::from("ms,tau,enc0,deg\n");
    for k in 0..10 {
        s.push_str(&format!("{},0,{},{}\n", 100 + 2 * k, 500 * k, 90));
    }
    let log = parse_log(&s, "enc", &format).unwrap();
    assert!((log.dt - 0.002).abs() < 1e-15);
    assert!((log.t[0] - 0.1).abs() < 1e-15);
    // 500 counts of a ×4-decoded 500 CPR encoder are a quarter turn
    assert!((log.theta0[1] - PI / 2.0).abs() < 1e-12);
    assert!((log.theta1[0] - PI / 2.0).abs() < 1e-12);
    assert!((log.resolution0.unwrap() - 2.0 * PI / 2000.0).abs() < 1e-15);
    assert_eq!(log.resolution1, None);
}

#[test]
fn headerless_period_hanging_zero_and_reversed() {
    let format = LogFormat {
        header: false,
        time: TimeBase::Period { period: 0.01 },
        theta1: Column::Index(1),
        angle1: AngleUnit::Degrees,
        theta1_hanging_zero: true,
        theta1_reversed: true,
        arm_locked: true,
        ..LogFormat::default()
    };
    let s: String = (0..15).map(|k| format!("{}\n", k as f64)).collect();
    let log = parse_log(&s, "drop", &format).unwrap();
    assert!(log.arm_locked);
    assert!((log.theta1[2] - (PI - 2f64.to_radians())).abs() < 1e-12);
    assert!(log.tau.iter().all(|&x| x == 0.0) && log.theta0.iter().all(|&x| x == 0.0));
    assert!((log.t[14] - 0.14).abs() < 1e-12);
}

#[test]
fn column_by_name_without_header_is_an_option_error() {
    let format = LogFormat { header: false, ..LogFormat::default() };
    let e = parse_log("1,2,3,4\n", "x", &format).unwrap_err();
    assert!(matches!(&e, IdentError::InvalidOption { name, .. } if name == "tau-column"), "{e:?}");
    assert!(e.to_string().contains("--no-header"), "{e}");
    let format = LogFormat { angle1: AngleUnit::Lines { lines: 0 }, ..LogFormat::default() };
    assert!(matches!(parse_log(&default_text(20), "x", &format), Err(IdentError::InvalidOption { .. })));
}

#[test]
fn reads_the_real_drop_test() {
    // The copy in resources/ (kept with its provenance), else the shared original.
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let candidates =
        [root.join("resources/real/drop_test_data.csv"), root.join("../shared/data/real/drop_test_data.csv")];
    let Some(text) = candidates.iter().find_map(|p| std::fs::read_to_string(p).ok()) else {
        eprintln!("skipped: drop_test_data.csv is not in resources/ nor in ../shared");
        return;
    };
    let text = text.as_str();
    let format = LogFormat {
        header: false,
        time: TimeBase::Column { column: Column::Index(1), scale: 0.01 },
        theta1: Column::Index(2),
        angle1: AngleUnit::Degrees,
        theta1_hanging_zero: true,
        arm_locked: true,
        ..LogFormat::default()
    };
    let log = parse_log(text, "drop_test_data.csv", &format).unwrap();
    // 1281 rows, CRLF line ends, no line end after the last
    assert_eq!(log.len(), 1281);
    assert!((log.dt - 0.01).abs() < 1e-12);
    assert!((log.theta1[0] - (PI + 91.63f64.to_radians())).abs() < 1e-12);
}

#[test]
fn write_then_read_round_trip_is_exact() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("log.csv");
    let mut log = parse_log(&default_text(30), "a", &LogFormat::default()).unwrap();
    log.theta1[4] = 3.0 + 1.0 / 3.0;
    log.write_csv(&path).unwrap();
    let mut back = read_log(&path, &LogFormat::default()).unwrap();
    back.source = "a".into();
    assert_eq!(back, log);
    // nothing else left in the directory (no temporary file)
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn validate_catches_broken_logs() {
    let mut log = parse_log(&default_text(20), "a", &LogFormat::default()).unwrap();
    log.tau.pop();
    assert!(log.validate().is_err());
    let mut log = parse_log(&default_text(20), "a", &LogFormat::default()).unwrap();
    log.t[5] += 1e-4;
    assert!(log.validate().is_err());
    let mut log = parse_log(&default_text(20), "a", &LogFormat::default()).unwrap();
    log.theta0[2] = f64::NAN;
    assert!(log.validate().is_err());
}

#[test]
fn regression_duplicated_column_was_silently_read_as_the_first() {
    let s = default_text(20).replacen("theta1", "theta1,theta1", 1).replace(",3\n", ",3,4\n");
    let (line, column, message) = log_error(parse_log(&s, "d", &LogFormat::default()).unwrap_err());
    assert_eq!((line, column), (1, 5));
    assert!(message.contains("twice"), "{message}");
    // an extra column of another name is read past
    let s = default_text(20).replacen("theta1", "theta1,note", 1).replace(",3\n", ",3,x\n");
    assert_eq!(parse_log(&s, "e", &LogFormat::default()).unwrap().len(), 20);
}

#[test]
fn regression_binary_file_was_an_unlocated_io_error() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bin.csv");
    let text = default_text(20);
    let line3 = text.match_indices('\n').nth(1).unwrap().0 + 1;
    let mut bytes = text.into_bytes();
    bytes[line3 + "0.001,0.01,".len()] = 0xff; // line 3, the third field
    std::fs::write(&path, &bytes).unwrap();
    let e = read_log(&path, &LogFormat::default()).unwrap_err();
    assert!(e.to_string().starts_with(&format!("{}: line 3, column 3:", path.display())), "{e}");
    assert!(e.to_string().contains("UTF-8"), "{e}");
}

#[test]
fn regression_a_line_without_end_was_buffered_whole() {
    let mut s = default_text(20);
    s.push_str(&"7".repeat(MAX_LINE_BYTES + 1));
    let (line, column, message) = log_error(parse_log(&s, "long", &LogFormat::default()).unwrap_err());
    assert_eq!((line, column), (22, 1));
    assert!(message.contains(&MAX_LINE_BYTES.to_string()), "{message}");
}

#[test]
fn regression_rows_beyond_max_samples_were_read_without_bound() {
    let format = LogFormat { max_samples: 15, ..LogFormat::default() };
    assert_eq!(parse_log(&default_text(15), "a", &format).unwrap().len(), 15);
    let (line, column, message) = log_error(parse_log(&default_text(16), "a", &format).unwrap_err());
    assert_eq!((line, column), (17, 1));
    assert!(message.contains("more than 15 samples"), "{message}");
}

#[test]
fn regression_overflow_when_scaling_was_reported_without_a_line() {
    let format =
        LogFormat { time: TimeBase::Column { column: Column::name("t"), scale: 10.0 }, ..LogFormat::default() };
    let s = default_text(20).replacen("\n0.003,", "\n1e308,", 1);
    let (line, column, message) = log_error(parse_log(&s, "o", &format).unwrap_err());
    assert_eq!((line, column), (5, 1));
    assert!(message.contains("out of range"), "{message}");
}

#[test]
fn read_log_skips_a_bom_and_reads_crlf_and_a_last_line_without_end() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bom.csv");
    let text = default_text(20).replace('\n', "\r\n");
    let bytes = [b"\xef\xbb\xbf".as_slice(), text.trim_end().as_bytes()].concat();
    std::fs::write(&path, bytes).unwrap();
    let log = read_log(&path, &LogFormat::default()).unwrap();
    assert_eq!(log.len(), 20);
    assert_eq!(log.theta1[19], 3.0);
}

#[test]
fn the_csv_writer_numbers_read_back_bit_for_bit() {
    // A current drive's log as the one CSV writer prints it: a loop current decayed to 1e-243 A
    // and the like, in exponent form, read back to the same bits.
    let n = 20;
    let current: Vec<f64> = (0..n).map(|k| 7.620414258763055e-244 * (k as f64 + 1.0).powi(7) - 1e-300).collect();
    let rows: Vec<[f64; 5]> = (0..n)
        .map(|k| [k as f64 * 0.001, -3.2e-17 * k as f64, 1e-7 * k as f64, PI + 1e-9 * k as f64, current[k]])
        .collect();
    let text = crate::csv_out::time_series(&["t", "current_command", "theta0", "theta1", "current"], rows.iter());
    assert!(text.lines().all(|l| l.len() < 120), "{text}");
    let log = parse_log(&text, "loop.csv", &LogFormat::default()).unwrap();
    let read = log.current.as_ref().unwrap();
    for k in 0..n {
        assert_eq!(read[k].to_bits(), current[k].to_bits(), "row {k}");
        assert_eq!(log.tau[k].to_bits(), rows[k][1].to_bits(), "row {k}");
    }
}
