//! The rig-log reader in process on malformed and unusual input (the command
//! line's answers to malformed logs are in `tests/cli/ident_malformed.rs`): the
//! variations a user expects to be read (CRLF line ends, a UTF-8 byte-order
//! mark, extra columns, no line end after the last row) read back as the same
//! log, and a bounded random-mutation fuzz of the reader finds no input that
//! panics or an error that does not name its source.

#[path = "../../../fuzz/src/mutate.rs"]
mod mutate;

use crate::support::join_lines;
use furuta_ident::log::{LogFormat, parse_log, read_log};
use furuta_ident::synth::{SynthSettings, synthesize};

/// A valid log: one second at 1 kHz of the synthetic rig's default excitation.
fn valid_log_text() -> String {
    synthesize(&SynthSettings { duration: 1.0, ..SynthSettings::default() }).unwrap().to_csv_string()
}

/// The lines of a valid log, without line ends.
fn valid_lines() -> Vec<String> {
    valid_log_text().lines().map(str::to_string).collect()
}

#[test]
fn crlf_bom_extra_columns_and_no_final_line_end_read_as_the_plain_log() {
    let dir = tempfile::tempdir().unwrap();
    let plain = dir.path().join("plain.csv");
    std::fs::write(&plain, valid_log_text()).unwrap();
    let reference = read_log(&plain, &LogFormat::default()).unwrap();

    let lines = valid_lines();
    let extra: Vec<String> = lines
        .iter()
        .enumerate()
        .map(|(k, l)| if k == 0 { format!("note,{l},current") } else { format!("x{k},{l},{}", k % 7) })
        .collect();
    let variants: [(&str, Vec<u8>); 5] = [
        ("crlf.csv", lines.join("\r\n").into_bytes()),
        ("bom.csv", [b"\xef\xbb\xbf".as_slice(), &join_lines(&lines)].concat()),
        ("extra.csv", join_lines(&extra)),
        ("no_final_end.csv", lines.join("\n").into_bytes()),
        ("all.csv", [b"\xef\xbb\xbf".as_slice(), extra.join("\r\n").as_bytes()].concat()),
    ];
    for (name, bytes) in variants {
        let path = dir.path().join(name);
        std::fs::write(&path, &bytes).unwrap();
        let mut log = read_log(&path, &LogFormat::default()).unwrap_or_else(|e| panic!("{name}: {e}"));
        log.source = reference.source.clone();
        assert_eq!(log, reference, "{name}");
    }
}

/// Random mutations of a valid log (seeded, a fixed count of executions):
/// `parse_log` never panics, and every error names the log.
#[test]
fn fuzz_log_reader_never_panics_and_names_the_source() {
    let seed_text: String = valid_lines()[..40].join("\n");
    let seeds =
        [seed_text.clone().into_bytes(), seed_text.replace('\n', "\r\n").into_bytes(), b"t,theta1\n0,3\n".to_vec()];
    let formats = [LogFormat::default(), LogFormat::arm_locked(), LogFormat { min_samples: 2, ..LogFormat::default() }];
    let stats = mutate::run(0x5eed_1065, 100_000, &seeds, |input, round| {
        let text = String::from_utf8_lossy(input);
        let format = &formats[round % formats.len()];
        match parse_log(&text, "fuzz.csv", format) {
            Ok(log) => {
                assert!(log.validate().is_ok() && log.len() >= format.min_samples);
                true
            }
            Err(e) => {
                let message = e.to_string();
                assert!(message.starts_with("fuzz.csv: "), "error without its source: {message}");
                false
            }
        }
    });
    eprintln!("log reader fuzz: {stats}");
    assert_eq!(stats.executions, 100_000);
}
