//! The one CSV writer of time series: rig logs (`furuta synth`, `RigLog::to_csv_string`)
//! and simulated trajectories (`furuta simulate`, `furuta demo`).
//!
//! A header row, then one row per sample. The first column is the time [s], printed rounded to
//! the nanosecond (k·h prints as 0.8999999999999999 otherwise; a rig log read back rebuilds the
//! same uniform grid t0 + k·h); every other value is printed in the shortest digits that read
//! back to the same `f64`: positional (`0.0125`, `-3.5`) from 1e-5 up to 1e16, in exponent form
//! (`7.620414258763055e-244`) beyond, where positional form runs to hundreds of zeros (the
//! decayed current of a current loop).

use std::fmt::Write as _;

/// The time `t` [s] rounded to the nanosecond, as written in the first column.
pub fn time_to_nanosecond(t: f64) -> f64 {
    (t * 1e9).round() / 1e9
}

/// `v` in the shortest digits that read back to the same `f64` ([`str::parse`], as the log
/// reader reads a number): positional for 1e-5 ≤ |v| < 1e16 and 0, exponent form otherwise.
pub fn number(v: f64, out: &mut String) {
    let a = v.abs();
    let _ =
        if v != 0.0 && a.is_finite() && !(1e-5..1e16).contains(&a) { write!(out, "{v:e}") } else { write!(out, "{v}") };
}

/// The table as CSV text: `header`, then one line per row of `rows`, whose first value is the
/// time [s] and the others any quantities (in the units their header names).
pub fn time_series<R: AsRef<[f64]>>(header: &[&str], rows: impl IntoIterator<Item = R>) -> String {
    let mut out = Vec::new();
    if let Err(e) = write_time_series(&mut out, header, rows) {
        unreachable!("writing CSV to memory cannot fail: {e}");
    }
    // Numbers are ASCII and the header's names UTF-8: the bytes are text, taken without a copy.
    String::from_utf8(out).unwrap_or_else(|e| String::from_utf8_lossy(e.as_bytes()).into_owned())
}

/// Writes the table of [`time_series`] to `out`.
///
/// # Errors
/// The errors of writing to `out`.
pub fn write_time_series<R: AsRef<[f64]>>(
    out: impl std::io::Write,
    header: &[&str],
    rows: impl IntoIterator<Item = R>,
) -> csv::Result<()> {
    let mut w = csv::WriterBuilder::new().flexible(true).from_writer(out);
    w.write_record(header)?;
    let mut cell = String::new();
    for row in rows {
        for (i, &v) in row.as_ref().iter().enumerate() {
            cell.clear();
            let v = if i == 0 { time_to_nanosecond(v) } else { v };
            number(v, &mut cell);
            w.write_field(&cell)?;
        }
        w.write_record(None::<&[u8]>)?;
    }
    w.flush()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_to_the_nanosecond_values_exact() {
        let rows = [[0.9 - 1e-16, 1.0 / 3.0, -2e-7], [9.0 * 0.001, 1.5e10, 0.0]];
        let s = time_series(&["t", "a", "b"], rows);
        assert_eq!(s, "t,a,b\n0.9,0.3333333333333333,-2e-7\n0.009,15000000000,0\n");
        let back: Vec<f64> = s.lines().nth(1).unwrap().split(',').map(|c| c.parse().unwrap()).collect();
        assert_eq!(back[1], 1.0 / 3.0);
    }

    #[test]
    fn tiny_and_huge_values_are_compact_and_read_back_bit_for_bit() {
        let values = [
            7.620414258763055e-244,
            -1e-243,
            f64::MIN_POSITIVE,
            5e-324,
            9.99999e-6,
            1e-5,
            0.0125,
            -3.5,
            1e16,
            -1.2345678901234567e300,
            f64::MAX,
            0.0,
            -0.0,
        ];
        let mut cell = String::new();
        for v in values {
            cell.clear();
            number(v, &mut cell);
            assert!(cell.len() <= 24, "{v:e} printed as {cell}");
            let back: f64 = cell.parse().unwrap();
            assert_eq!(back.to_bits(), v.to_bits(), "{v:e} printed as {cell}");
        }
        cell.clear();
        number(7.620414258763055e-244, &mut cell);
        assert_eq!(cell, "7.620414258763055e-244");
    }
}
