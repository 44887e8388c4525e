//! The part of reading a log that every format shares (CSV text in `csv`, MAT-files in
//! `mat`): the samples as read ([`Samples`]), angle units and encoder counts
//! ([`Angle`]), and [`finish`]: the checks of time and length, the split at gaps, `--tau-acts`,
//! unwrapping, reversal and offsets, with the notes of what was done ([`LogRead`]).

use std::f64::consts::PI;

use super::format::{AngleUnit, GAP_PERIODS, LogFormat, TauActs};
use super::rig_log::RigLog;
use crate::IdentError;
use furuta_model::DriveKind;

/// What reading one log file gives: the log (or its pieces between gaps in time) and what the
/// reader noticed and did about it.
#[derive(Debug, Clone, PartialEq)]
pub struct LogRead {
    /// The log, or the pieces between its gaps in time order, each a log of its own (its own
    /// initial state in a fit). A piece's [`RigLog::source`] is the file and the piece's time
    /// span, e.g. `log.csv [t 0–4.2 s]`.
    pub logs: Vec<RigLog>,
    /// Sentences, each naming the file, on what the reader did that changes the data: angles
    /// unwrapped, the log split at gaps, short pieces dropped, a resolution taken from the data.
    pub notes: Vec<String>,
}

/// An angle column being read, in the unit the log records it in.
pub(super) struct Angle {
    /// 0 for the arm, 1 for the pendulum.
    axis: usize,
    /// The recorded unit.
    unit: AngleUnit,
    /// Radians per recorded unit [rad].
    pub(super) scale: f64,
    /// The previous sample's raw count (counts units only).
    previous: Option<i64>,
    /// Greatest common divisor of the nonzero differences of consecutive counts so far [counts].
    step: u64,
    /// How many consecutive counts differed.
    moves: usize,
}

/// Fewest changes between consecutive counts before their common step is taken as the
/// data's resolution: with 20, a step of 2 arising by chance is one in a million.
const MIN_MOVES: usize = 20;

/// Largest count (in magnitude) read exactly as a whole number: 2⁵³.
const MAX_COUNT: f64 = 9_007_199_254_740_992.0;

impl Angle {
    /// The angle of `axis` (0 arm, 1 pendulum) recorded in `unit`.
    pub(super) fn new(axis: usize, unit: AngleUnit) -> Self {
        Self { axis, unit, scale: unit.scale(), previous: None, step: 0, moves: 0 }
    }

    /// θ0 or θ1.
    fn symbol(&self) -> &'static str {
        if self.axis == 0 { "θ0" } else { "θ1" }
    }

    /// Takes a recorded value `v` [recorded unit]: for counts, checks that it is a whole number
    /// and follows the step between counts. `Err` with the message if it is not whole.
    pub(super) fn take(&mut self, v: f64) -> Result<(), String> {
        let Some(option) = self.unit.option(self.axis) else { return Ok(()) };
        if v.fract() != 0.0 || v.abs() > MAX_COUNT {
            return Err(format!(
                "{} `{v}` is not a whole number of counts, but `{option}` declares raw encoder counts: if \
                 the column holds radians, drop `{}`; if degrees, give --degrees instead",
                self.symbol(),
                option.split(' ').next().unwrap_or_default()
            ));
        }
        let count = v as i64;
        if let Some(p) = self.previous {
            let d = count.abs_diff(p);
            if d != 0 {
                self.step = gcd(self.step, d);
                self.moves += 1;
            }
        }
        self.previous = Some(count);
        Ok(())
    }

    /// The resolution [rad] of the counts read, with a note when the data step by more than one
    /// count; `Err` with the message when their step does not divide a revolution.
    fn resolution(&self, source: &str) -> Result<(Option<f64>, Option<String>), String> {
        let (Some(per_rev), Some(option)) = (self.unit.counts_per_rev(), self.unit.option(self.axis)) else {
            return Ok((None, None));
        };
        if self.moves < MIN_MOVES || self.step <= 1 {
            return Ok((Some(self.scale), None));
        }
        let k = self.step as f64;
        let lines = per_rev / (4.0 * k);
        if per_rev % k != 0.0 {
            let a = self.axis;
            return Err(format!(
                "`{option}` declares {per_rev} counts/rev, but {} only takes multiples of {k} counts, which do \
                 not divide a revolution: the column does not hold counts of that encoder (raw ×4 counts of an \
                 N-line encoder step by one count, 4·N of them per revolution: `--lines{a} N`, or `--counts{a} 4N`)",
                self.symbol()
            ));
        }
        let q = self.scale * k;
        let encoder = if lines.fract() == 0.0 { format!(", a {lines}-line encoder's ×4 step") } else { String::new() };
        Ok((
            Some(q),
            Some(format!(
                "{} of {source} only takes multiples of {k} of the {per_rev} counts/rev that `{option}` declares: \
                 read at {per_rev} counts/rev, with a resolution of {k} counts ({q:.6e} rad{encoder})",
                self.symbol()
            )),
        ))
    }
}

/// Greatest common divisor.
fn gcd(mut a: u64, mut b: u64) -> u64 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

/// What [`unwrap`] found in an angle.
enum Wrap {
    /// No jump larger than π between samples.
    None,
    /// Wrapped into one turn and unwrapped: at this many points, the lowest value [rad].
    Unwrapped(usize, f64),
    /// A jump larger than π at this sample, but not a wrap (the data move fast, or span more than a turn).
    Unclear(usize),
}

/// Largest motion between samples [rad] of an angle that is recognised as wrapped: a wrap is a
/// jump larger than π where the data otherwise move less than π/4 per sample, and that is a
/// whole turn to within π/4.
const WRAP_MOTION: f64 = PI / 4.0;

/// Unwraps `v` [rad] in place if a logger wrapped it into one turn.
fn unwrap(v: &mut [f64]) -> Wrap {
    let jumps: Vec<usize> = (1..v.len()).filter(|&k| (v[k] - v[k - 1]).abs() > PI).collect();
    let Some(&first) = jumps.first() else { return Wrap::None };
    let motion = (1..v.len()).map(|k| (v[k] - v[k - 1]).abs()).filter(|d| *d <= PI).fold(0.0, f64::max);
    let turns = |d: f64| (d / (2.0 * PI)).round();
    let whole = jumps.iter().all(|&k| {
        let d = v[k] - v[k - 1];
        (d - 2.0 * PI * turns(d)).abs() <= WRAP_MOTION
    });
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if motion > WRAP_MOTION || !whole || hi - lo > 2.0 * PI * (1.0 + 1e-9) {
        return Wrap::Unclear(first);
    }
    let mut offset = 0.0;
    let mut previous = v[0];
    for x in v.iter_mut().skip(1) {
        let d = *x - previous;
        previous = *x;
        if d.abs() > PI {
            offset -= 2.0 * PI * turns(d);
        }
        *x += offset;
    }
    Wrap::Unwrapped(jumps.len(), lo)
}

/// A time [s] in a piece's name: to the millisecond, without trailing zeros.
fn seconds(t: f64) -> String {
    let s = format!("{t:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".to_string() } else { s.to_string() }
}

/// The samples of a log as read, before the checks and the splitting that every log format
/// shares ([`finish`]): times [s] and torques [N·m] in SI units, angles [rad] as recorded
/// (not yet reversed, offset or unwrapped), and the angles' counts followed.
pub(super) struct Samples {
    /// Sample times [s], in the order read.
    pub(super) t: Vec<f64>,
    /// Torque τ [N·m], or the drive's command (A or V), of each sample (0 for an arm-locked log).
    pub(super) tau: Vec<f64>,
    /// The drive whose input `tau` is.
    pub(super) drive: DriveKind,
    /// The logged motor current [A] of each sample, if the log has one.
    pub(super) current: Option<Vec<f64>>,
    /// Arm angle θ0 [rad] as recorded (0 for an arm-locked log).
    pub(super) theta0: Vec<f64>,
    /// Pendulum angle θ1 [rad] as recorded.
    pub(super) theta1: Vec<f64>,
    /// The arm angle's unit and counts.
    pub(super) angle0: Angle,
    /// The pendulum angle's unit and counts.
    pub(super) angle1: Angle,
}

/// The checks, pieces and notes that every log format shares: enough samples, resolutions of
/// counts, time increasing and uniform (with `period` [s] none is read: t = k·period), gaps,
/// `--tau-acts`, unwrapping, reversal and offsets. `at_time(k, message)` is the error at sample
/// k's time (0-based, in the order read); `place(k)` names sample k in notes (`line 12`).
pub(super) fn finish(
    samples: Samples,
    source: &str,
    format: &LogFormat,
    period: Option<f64>,
    split: bool,
    at_time: &dyn Fn(usize, String) -> IdentError,
    place: &dyn Fn(usize) -> String,
) -> Result<LogRead, IdentError> {
    let Samples { t: raw_t, tau, drive, current, theta0, theta1, angle0, angle1 } = samples;
    let file_error = |message: String| IdentError::LogFile { file: source.to_string(), message };
    let n = theta1.len();
    let min = format.min_samples.max(2);
    let window = match (format.start, format.stop) {
        (None, None) => String::new(),
        (Some(a), None) => format!(" from --start {a} s on"),
        (None, Some(b)) => format!(" up to --stop {b} s"),
        (Some(a), Some(b)) => format!(" between --start {a} s and --stop {b} s"),
    };
    if n < min {
        return Err(file_error(format!("the log has {n} samples{window}; at least {min} are needed")));
    }
    let mut notes = Vec::new();
    let mut resolutions = [None, None];
    for a in [&angle0, &angle1] {
        if a.axis == 0 && format.arm_locked {
            continue;
        }
        let (q, note) = a.resolution(source).map_err(file_error)?;
        resolutions[a.axis] = q;
        notes.extend(note);
    }

    // Pieces between gaps: [start, end) sample ranges.
    let mut pieces = vec![(0, n)];
    let mut dt = period.unwrap_or(0.0);
    if period.is_none() {
        for k in 1..n {
            if raw_t[k] <= raw_t[k - 1] {
                return Err(at_time(
                    k,
                    format!("time does not increase: {} s after {} s ({})", raw_t[k], raw_t[k - 1], place(k - 1)),
                ));
            }
        }
        // Intervals are checked against their median, so that one missed sample is reported
        // where it is; the grid uses the mean period.
        let mut intervals: Vec<f64> = raw_t.windows(2).map(|w| w[1] - w[0]).collect();
        intervals.sort_by(f64::total_cmp);
        let h = intervals[intervals.len() / 2];
        let tolerance = format.jitter_tolerance;
        let gap = h * GAP_PERIODS.max(1.0 + tolerance);
        let (mut sum, mut count) = (0.0, 0usize);
        pieces.clear();
        let mut start = 0;
        for k in 1..n {
            let d = raw_t[k] - raw_t[k - 1];
            if d > gap {
                if !split {
                    return Err(at_time(
                        k,
                        format!(
                            "time jumps from {} s to {} s, a gap of {:.1} sample periods: a log read as one piece \
                             must have none (`furuta identify` and `furuta validate` read the pieces on either \
                             side of a gap as logs of their own)",
                            raw_t[k - 1],
                            raw_t[k],
                            d / h
                        ),
                    ));
                }
                pieces.push((start, k));
                start = k;
            } else if (d - h).abs() > tolerance * h {
                return Err(at_time(
                    k,
                    format!(
                        "time is not uniform: interval {d} s against a median period of {h} s (tolerance {} %, \
                         --jitter {tolerance}); resample the log, check for missed samples, or allow more jitter \
                         with --jitter",
                        tolerance * 100.0
                    ),
                ));
            } else {
                sum += d;
                count += 1;
            }
        }
        pieces.push((start, n));
        dt = if count > 0 { sum / count as f64 } else { h };
        if pieces.len() > 1 {
            let gaps: Vec<String> = pieces[1..]
                .iter()
                .map(|&(a, _)| format!("{} s to {} s ({})", seconds(raw_t[a - 1]), seconds(raw_t[a]), place(a)))
                .collect();
            notes.push(format!(
                "{source}: time jumps by more than {GAP_PERIODS} sample periods from {}: read as {} pieces, each with \
                 its own initial state",
                gaps.join(", "),
                pieces.len()
            ));
        }
    }
    let named = pieces.len() > 1;
    let s0 = if format.theta0_reversed { -1.0 } else { 1.0 };
    let s1 = if format.theta1_reversed { -1.0 } else { 1.0 };
    let off1 = if format.theta1_hanging_zero { PI } else { 0.0 };
    let mut logs = Vec::new();
    let mut dropped = Vec::new();
    // Per angle: points unwrapped, lowest value [rad], the sample of a jump that is not a wrap.
    let mut wraps = [(0usize, f64::INFINITY, None::<usize>); 2];
    for (a, b) in pieces {
        // The torque a row acts with: its own, or (FMPy) the next row's.
        let (tau_p, b) = match format.tau_acts {
            TauActs::After => (tau[a..b].to_vec(), b),
            TauActs::Before => (tau[(a + 1).min(b)..b].to_vec(), b.saturating_sub(1).max(a)),
        };
        let name = match (named, b > a) {
            (true, true) => format!("{source} [t {}–{} s]", seconds(raw_t[a]), seconds(raw_t[b - 1])),
            (true, false) => format!("{source} [t {} s]", seconds(raw_t[a])),
            (false, _) => source.to_string(),
        };
        let len = b - a;
        if len < min {
            if !named {
                return Err(file_error(format!(
                    "the log has {len} samples{window} (the last row dropped by --tau-acts before); at least {min} \
                     are needed"
                )));
            }
            dropped.push(name);
            continue;
        }
        let mut th = [theta0[a..b].to_vec(), theta1[a..b].to_vec()];
        for (axis, v) in th.iter_mut().enumerate() {
            if axis == 0 && format.arm_locked {
                continue;
            }
            match unwrap(v) {
                Wrap::None => {}
                Wrap::Unwrapped(points, lo) => {
                    wraps[axis].0 += points;
                    wraps[axis].1 = wraps[axis].1.min(lo);
                }
                Wrap::Unclear(k) => {
                    wraps[axis].2.get_or_insert(a + k);
                }
            }
        }
        let [th0, th1] = th;
        let log = RigLog {
            source: name,
            dt,
            t: (0..len).map(|k| raw_t[a] + k as f64 * dt).collect(),
            tau: tau_p,
            drive,
            current: current.as_ref().map(|i| i[a..b].to_vec()),
            theta0: th0.into_iter().map(|x| s0 * x).collect(),
            theta1: th1.into_iter().map(|x| s1 * x + off1).collect(),
            arm_locked: format.arm_locked,
            resolution0: resolutions[0],
            resolution1: resolutions[1],
        };
        log.validate()?;
        logs.push(log);
    }
    if !dropped.is_empty() {
        notes.push(format!(
            "{source}: {} dropped, shorter than {min} samples: {}",
            if dropped.len() == 1 { "1 piece" } else { "pieces" },
            dropped.join(", ")
        ));
    }
    if logs.is_empty() {
        return Err(file_error(format!(
            "no piece between the gaps in time has {min} samples or more: the log is too broken to read"
        )));
    }
    let degrees = |axis: usize| matches!([format.angle0, format.angle1][axis], AngleUnit::Degrees);
    for (axis, (points, lo, unclear)) in wraps.into_iter().enumerate() {
        let symbol = if axis == 0 { "θ0" } else { "θ1" };
        if points > 0 {
            let range = match (lo >= -1e-9, degrees(axis)) {
                (true, false) => "[0, 2π)",
                (true, true) => "[0°, 360°)",
                (false, false) => "(−π, π]",
                (false, true) => "(−180°, 180°]",
            };
            notes.push(format!(
                "{symbol} of {source} was wrapped into {range} by the logger: unwrapped at {points} point{}",
                if points == 1 { "" } else { "s" }
            ));
        }
        if let Some(k) = unclear {
            notes.push(format!(
                "{symbol} of {source} jumps by more than π between two samples ({}) and is not unwrapped: \
                 the angle moves too fast between samples to tell a logger's wrap from motion",
                place(k)
            ));
        }
    }
    Ok(LogRead { logs, notes })
}
