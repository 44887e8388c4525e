//! `furuta identify` as a process on malformed rig logs: every case of the
//! catalogue of issue #5 ends with exit code 2 and a message naming the file
//! (and, for a problem at a place, its line and column), and leaves neither the
//! `--json` nor the `--params-out` target nor any temporary file behind. The
//! variations a user expects to be read (CRLF line ends, a UTF-8 byte-order
//! mark, extra columns, no line end after the last row, timestamps with
//! sub-tolerance jitter) are identified.
//!
//! That those variations read back as the same log, and a bounded
//! random-mutation fuzz of the log reader, are tested in process in
//! `ident/tests/identifier/log_malformed.rs`.

use crate::support::join_lines;
use furuta_ident::log::MAX_SAMPLES;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

/// A valid log: one second of the default multisine at 1 kHz, written by `furuta synth`.
fn valid_log_text() -> String {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("valid.csv");
    let out = Command::new(env!("CARGO_BIN_EXE_furuta"))
        .args(["synth", "--duration", "1", "-o", path.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    std::fs::read_to_string(&path).unwrap()
}

/// The lines of a valid log, without line ends.
fn valid_lines() -> Vec<String> {
    valid_log_text().lines().map(str::to_string).collect()
}

/// The outcome of `furuta identify` on one file.
struct Run {
    out: Output,
    log: PathBuf,
    stderr: String,
}

/// Runs `furuta identify --method ls` on `bytes` written as `name` in a fresh
/// directory, with `--json` and `--params-out` in that directory, and checks
/// that the directory holds nothing but the log afterwards when the run fails.
fn identify_bytes(name: &str, bytes: &[u8], extra: &[&str]) -> Run {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join(name);
    std::fs::write(&log, bytes).unwrap();
    run_in(dir.path(), &log, extra)
}

fn run_in(dir: &Path, log: &Path, extra: &[&str]) -> Run {
    let json = dir.join("fit.json");
    let params = dir.join("fit.toml");
    let mut args = vec!["identify", "-q", "--method", "ls", log.to_str().unwrap()];
    args.extend_from_slice(extra);
    args.extend_from_slice(&["--json", json.to_str().unwrap(), "--params-out", params.to_str().unwrap()]);
    let out = Command::new(env!("CARGO_BIN_EXE_furuta")).args(&args).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!stderr.contains("panicked"), "{stderr}");
    if !out.status.success() {
        let left: Vec<_> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name()).collect();
        let expected: Vec<_> = log.exists().then(|| log.file_name().unwrap().to_owned()).into_iter().collect();
        assert_eq!(left, expected, "files left after a failure: {stderr}");
    }
    Run { out, log: log.to_path_buf(), stderr }
}

impl Run {
    /// Exit code 2, and the message starts with the file and, if given, `line L, column C:`.
    fn fails_at(&self, place: Option<(usize, usize)>, words: &str) {
        assert_eq!(self.out.status.code(), Some(2), "{}", self.stderr);
        let head = match place {
            Some((line, column)) => format!("error: {}: line {line}, column {column}: ", self.log.display()),
            None => format!("error: {}: ", self.log.display()),
        };
        assert!(self.stderr.starts_with(&head), "expected `{head}…`, got: {}", self.stderr);
        assert!(self.stderr.contains(words), "expected `{words}` in: {}", self.stderr);
    }
}

#[test]
fn empty_file_is_an_empty_log() {
    identify_bytes("empty.csv", b"", &[]).fails_at(None, "empty");
}

#[test]
fn header_only_has_no_samples() {
    identify_bytes("header.csv", b"t,tau,theta0,theta1\n", &[]).fails_at(None, "0 samples");
    identify_bytes("header_no_end.csv", b"t,tau,theta0,theta1", &[]).fails_at(None, "0 samples");
}

#[test]
fn two_samples_are_too_few() {
    let lines = valid_lines();
    identify_bytes("two.csv", &join_lines(&lines[..3]), &[]).fails_at(None, "2 samples");
}

#[test]
fn missing_column_names_the_columns_present() {
    let mut lines = valid_lines();
    lines[0] = lines[0].replace("theta0", "arm");
    identify_bytes("missing.csv", &join_lines(&lines), &[]).fails_at(Some((1, 1)), "no column `theta0`");
}

#[test]
fn duplicated_column_is_refused_at_the_second() {
    let mut lines = valid_lines();
    lines[0].push_str(",tau");
    for l in &mut lines[1..] {
        l.push_str(",0");
    }
    identify_bytes("dup.csv", &join_lines(&lines), &[]).fails_at(Some((1, 5)), "appears twice");
}

#[test]
fn non_numeric_cell_is_located() {
    let mut lines = valid_lines();
    let fields: Vec<&str> = lines[7].split(',').collect();
    lines[7] = format!("{},{},zero,{}", fields[0], fields[1], fields[3]);
    identify_bytes("text.csv", &join_lines(&lines), &[]).fails_at(Some((8, 3)), "`zero` is not a number");
}

#[test]
fn nan_inf_and_overflowing_numbers_are_located() {
    for (cell, words) in [("NaN", "finite"), ("inf", "finite"), ("-infinity", "finite"), ("1e400", "finite")] {
        let mut lines = valid_lines();
        let fields: Vec<&str> = lines[12].split(',').collect();
        lines[12] = format!("{},{},{},{cell}", fields[0], fields[1], fields[2]);
        identify_bytes("nan.csv", &join_lines(&lines), &[]).fails_at(Some((13, 4)), words);
    }
}

#[test]
fn time_decreasing_is_located() {
    let mut lines = valid_lines();
    lines.swap(20, 21);
    identify_bytes("back.csv", &join_lines(&lines), &[]).fails_at(Some((22, 1)), "does not increase");
}

#[test]
fn repeated_time_stamp_is_located() {
    let mut lines = valid_lines();
    let t = lines[30].split(',').next().unwrap().to_string();
    let rest: Vec<&str> = lines[31].split(',').skip(1).collect();
    lines[31] = format!("{t},{}", rest.join(","));
    identify_bytes("repeat.csv", &join_lines(&lines), &[]).fails_at(Some((32, 1)), "does not increase");
}

#[test]
fn jitter_beyond_tolerance_is_located_and_within_it_is_read() {
    let lines = valid_lines();
    let with_time = |k: usize, shift: f64| -> Vec<String> {
        let mut lines = lines.clone();
        let fields: Vec<&str> = lines[k].split(',').collect();
        let t: f64 = fields[0].parse().unwrap();
        lines[k] = format!("{},{}", t + shift, fields[1..].join(","));
        lines
    };
    // 0.3 ms late on a 1 ms grid: the interval before is 30 % long
    identify_bytes("jitter.csv", &join_lines(&with_time(40, 3e-4)), &[]).fails_at(Some((41, 1)), "not uniform");
    // 5 µs late is within the 2 % tolerance: read, on the uniform grid
    let run = identify_bytes("small_jitter.csv", &join_lines(&with_time(40, 5e-6)), &[]);
    assert!(run.out.status.success(), "{}", run.stderr);
}

#[test]
fn binary_file_is_not_utf8_text() {
    // a PNG signature and some high bytes: not UTF-8 on line 1
    let bytes: Vec<u8> = [0x89, b'P', b'N', b'G', b'\r', b'\n', 0x1a, b'\n'].into_iter().chain(0x80..=0xffu8).collect();
    identify_bytes("image.csv", &bytes, &[]).fails_at(Some((1, 1)), "not UTF-8");
    // valid UTF-8 but control bytes: no header of the expected columns
    identify_bytes("controls.csv", &[0u8, 1, 2, 3, b'\n', 4, 5].repeat(20), &[]).fails_at(Some((1, 1)), "no column");
}

#[test]
fn line_longer_than_the_limit_is_refused_before_it_is_buffered() {
    let mut bytes = join_lines(&valid_lines()[..50]);
    bytes.extend(std::iter::repeat_n(b'7', 200_000));
    identify_bytes("long.csv", &bytes, &[]).fails_at(Some((51, 1)), "longer than");
}

#[test]
fn truncated_last_line_is_a_short_row() {
    let lines = valid_lines();
    let mut text = join_lines(&lines[..500]);
    let cut = &lines[500][..lines[500].find(',').unwrap() + 3];
    text.extend_from_slice(cut.as_bytes()); // time and part of the torque, no line end
    // the pendulum angle (field 4) is read before the torque and the arm angle
    identify_bytes("cut.csv", &text, &[]).fails_at(Some((501, 4)), "missing pendulum angle");
}

#[test]
fn nonexistent_file_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("nothing-here.csv");
    let run = run_in(dir.path(), &log, &[]);
    assert_eq!(run.out.status.code(), Some(2), "{}", run.stderr);
    assert!(run.stderr.starts_with(&format!("error: {}: ", log.display())), "{}", run.stderr);
}

#[test]
fn crlf_bom_extra_columns_and_no_final_line_end_are_identified() {
    let dir = tempfile::tempdir().unwrap();
    let lines = valid_lines();
    let extra: Vec<String> = lines
        .iter()
        .enumerate()
        .map(|(k, l)| if k == 0 { format!("note,{l},current") } else { format!("x{k},{l},{}", k % 7) })
        .collect();
    let path = dir.path().join("all.csv");
    std::fs::write(&path, [b"\xef\xbb\xbf".as_slice(), extra.join("\r\n").as_bytes()].concat()).unwrap();
    let run = run_in(dir.path(), &path, &[]);
    assert!(run.out.status.success(), "{}", run.stderr);
    assert!(dir.path().join("fit.json").exists() && dir.path().join("fit.toml").exists());
}

/// A log one row over the limit, [`MAX_SAMPLES`] + 1 rows (39 MB), followed by a
/// sparse tail of 1 GiB of NUL bytes (no disk space, no time to write): refused
/// at row [`MAX_SAMPLES`] + 1 by the streaming reader, which never reaches the
/// tail. Measured here with `/usr/bin/time -v` (where it exists). The bounds
/// asserted (30 s, 400 MB peak resident set) leave room for slower machines and
/// still catch a reader that holds the file in memory (the file is 1.05 GB) or
/// reads past the limit (it would meet the tail: a line longer than the limit,
/// not the message asserted).
#[test]
fn log_over_the_sample_limit_is_refused_in_bounded_time_and_memory() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("huge.csv");
    let mut w = std::io::BufWriter::new(std::fs::File::create(&log).unwrap());
    writeln!(w, "t,tau,theta0,theta1").unwrap();
    for k in 0..MAX_SAMPLES as u64 + 1 {
        writeln!(w, "{}.{:03},0.01,0.1,3", k / 1000, k % 1000).unwrap();
    }
    let file = w.into_inner().unwrap();
    let rows_bytes = file.metadata().unwrap().len();
    file.set_len(rows_bytes + (1 << 30)).unwrap();
    drop(file);
    let time_v = Path::new("/usr/bin/time");
    let started = Instant::now();
    let run = if time_v.exists() {
        let json = dir.path().join("fit.json");
        let out = Command::new(time_v)
            .args(["-v", env!("CARGO_BIN_EXE_furuta"), "identify", "-q", "--method", "ls"])
            .args([log.as_os_str(), "--json".as_ref(), json.as_os_str()])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
        assert!(!json.exists());
        Run { out, log: log.clone(), stderr }
    } else {
        run_in(dir.path(), &log, &[])
    };
    let elapsed = started.elapsed();
    assert_eq!(run.out.status.code(), Some(2), "{}", run.stderr);
    let head = format!("error: {}: line {}, column 1: ", log.display(), MAX_SAMPLES + 2);
    assert!(run.stderr.starts_with(&head), "{}", run.stderr);
    assert!(run.stderr.contains(&format!("more than {MAX_SAMPLES} samples")), "{}", run.stderr);
    assert!(elapsed < Duration::from_secs(30), "took {elapsed:?}");
    if let Some(kb) = run.stderr.lines().find_map(|l| l.trim().strip_prefix("Maximum resident set size (kbytes): ")) {
        let kb: u64 = kb.trim().parse().unwrap();
        eprintln!("log over the sample limit: refused in {elapsed:?}, peak RSS {} MB", kb / 1024);
        assert!(kb < 400 * 1024, "peak RSS {kb} kB");
    }
}
