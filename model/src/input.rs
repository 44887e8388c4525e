//! Excitation signals for the model's input: the motor torque τ [N·m], or with a drive
//! ([`Drive`](crate::Drive)) the drive's command, a current [A] or a voltage [V]; the
//! signals' amplitudes are then in that unit.

use core::f64::consts::PI;

/// A rectangular torque pulse: `amplitude` on [start, start + duration), 0 elsewhere.
/// The paper's experiment is `Pulse { amplitude: 0.17, start: 0.0, duration: 0.2 }`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pulse {
    /// Torque during the pulse [N·m]. Paper: 0.17.
    pub amplitude: f64,
    /// Start time [s]. Paper: 0.
    pub start: f64,
    /// Length of the pulse [s]. Paper: 0.2.
    pub duration: f64,
}

impl Pulse {
    /// The paper's experiment: 0.17 N·m for the first 0.2 s.
    pub const PAPER: Pulse = Pulse { amplitude: 0.17, start: 0.0, duration: 0.2 };
}

/// An input signal τ(t) [N·m].
#[derive(Debug, Clone, PartialEq)]
pub enum Excitation {
    /// No torque.
    Zero,
    /// One rectangular pulse.
    Pulse(Pulse),
    /// Rectangular pulses of alternating sign: +amplitude on [kT, kT + width), then
    /// −amplitude on [(k + ½)T, (k + ½)T + width), and 0 between.
    PulseTrain {
        /// Pulse height [N·m].
        amplitude: f64,
        /// Period T of one positive and one negative pulse [s].
        period: f64,
        /// Width of each pulse [s]; at most T/2.
        width: f64,
    },
    /// A sum of `count` sines with Schroeder phases, evenly spaced in [f_min, f_max].
    Multisine {
        /// Root-mean-square torque [N·m].
        rms: f64,
        /// Lowest frequency [Hz].
        f_min: f64,
        /// Highest frequency [Hz].
        f_max: f64,
        /// Number of sines (≥ 1).
        count: usize,
    },
    /// A linear chirp amplitude·sin(2π(f0 t + (f1 − f0) t²/(2 T))), repeated every T.
    Chirp {
        /// Peak torque [N·m].
        amplitude: f64,
        /// Start frequency [Hz].
        f0: f64,
        /// End frequency [Hz].
        f1: f64,
        /// Sweep length T [s].
        duration: f64,
    },
    /// A table of samples held from each time to the next (zero-order hold, as a rig's DAC
    /// and the logs hold them): `values[i]` on [times[i], times[i+1]), the last value from
    /// the last time on, 0 before the first. Built by [`Excitation::from_table`].
    Table {
        /// Sample times t_i [s], strictly increasing, more than 2·[`TABLE_TIME_TOLERANCE`] apart.
        times: Vec<f64>,
        /// Input u_i held from t_i [N·m, or the drive's command unit].
        values: Vec<f64>,
    },
}

/// Times of a table [`Excitation`] closer than this to a query time count as reached [s]:
/// tables written with times to the nanosecond then hold the same samples as the sample grid
/// k/rate they were written from.
pub const TABLE_TIME_TOLERANCE: f64 = 1e-9;

/// Why a table of samples is not an [`Excitation`]: the row (0-based, in the order given) and
/// what is wrong there.
#[derive(Debug, Clone, PartialEq)]
pub struct TableError {
    /// The 0-based index of the offending sample.
    pub row: usize,
    /// What is wrong with it.
    pub message: String,
}

impl core::fmt::Display for TableError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "sample {}: {}", self.row, self.message)
    }
}

impl Excitation {
    /// The zero-order-hold table of `values` [N·m, or the drive's unit] at `times` [s] (see
    /// [`Excitation::Table`]).
    ///
    /// # Errors
    /// [`TableError`] at the first sample whose time or value is not finite, or whose time is
    /// not more than 2·[`TABLE_TIME_TOLERANCE`] after the one before; at sample 0 for an empty
    /// table or one with fewer values than times (or more).
    pub fn from_table(times: Vec<f64>, values: Vec<f64>) -> Result<Self, TableError> {
        if times.is_empty() {
            return Err(TableError { row: 0, message: "an input table needs at least one sample".into() });
        }
        if times.len() != values.len() {
            return Err(TableError { row: 0, message: format!("{} times but {} values", times.len(), values.len()) });
        }
        for (i, (&t, &u)) in times.iter().zip(&values).enumerate() {
            if !t.is_finite() {
                return Err(TableError { row: i, message: format!("the time {t} is not a finite number") });
            }
            if !u.is_finite() {
                return Err(TableError { row: i, message: format!("the value {u} is not a finite number") });
            }
            if i > 0 && !(t - times[i - 1] > 2.0 * TABLE_TIME_TOLERANCE) {
                return Err(TableError {
                    row: i,
                    message: format!("the time {t} s does not follow the one before ({} s)", times[i - 1]),
                });
            }
        }
        Ok(Excitation::Table { times, values })
    }

    /// The torque at time `t` [s]. Rectangular signals take the value of the
    /// interval [edge, next edge) that `t` falls in.
    pub fn torque(&self, t: f64) -> f64 {
        match *self {
            Excitation::Zero => 0.0,
            Excitation::Pulse(p) => {
                if t >= p.start && t < p.start + p.duration {
                    p.amplitude
                } else {
                    0.0
                }
            }
            Excitation::PulseTrain { amplitude, period, width } => {
                let phase = t.rem_euclid(period);
                if phase < width {
                    amplitude
                } else if phase >= 0.5 * period && phase < 0.5 * period + width {
                    -amplitude
                } else {
                    0.0
                }
            }
            Excitation::Multisine { rms, f_min, f_max, count } => {
                let n = count.max(1);
                let a = rms * (2.0 / n as f64).sqrt();
                (0..n)
                    .map(|k| {
                        let f = if n == 1 { f_min } else { f_min + (f_max - f_min) * k as f64 / (n - 1) as f64 };
                        let phi = -PI * (k * (k + 1)) as f64 / n as f64;
                        a * (2.0 * PI * f * t + phi).sin()
                    })
                    .sum()
            }
            Excitation::Chirp { amplitude, f0, f1, duration } => {
                let tt = t.rem_euclid(duration);
                amplitude * (2.0 * PI * (f0 * tt + (f1 - f0) * tt * tt / (2.0 * duration))).sin()
            }
            Excitation::Table { ref times, ref values } => {
                let reached = times.partition_point(|&ti| ti <= t + TABLE_TIME_TOLERANCE);
                if reached == 0 { 0.0 } else { values[reached - 1] }
            }
        }
    }

    /// The first discontinuity of a rectangular signal in (t0, t1), if any [s].
    /// Continuous signals have none (they are held by the sampler instead).
    pub fn next_edge(&self, t0: f64, t1: f64) -> Option<f64> {
        let inside = |e: f64| (e > t0 + 1e-12 && e < t1 - 1e-12).then_some(e);
        match *self {
            Excitation::Pulse(p) => inside(p.start).or_else(|| inside(p.start + p.duration)),
            Excitation::PulseTrain { period, width, .. } => {
                let k = (t0 / period).floor();
                let mut edges = [0.0; 8];
                for (j, e) in edges.iter_mut().enumerate() {
                    let base = (k + (j / 4) as f64) * period;
                    *e = base + [0.0, width, 0.5 * period, 0.5 * period + width][j % 4];
                }
                edges.into_iter().filter_map(inside).reduce(f64::min)
            }
            Excitation::Table { ref times, .. } => {
                let i = times.partition_point(|&ti| ti <= t0 + TABLE_TIME_TOLERANCE);
                times.get(i).copied().filter(|&e| e < t1 - TABLE_TIME_TOLERANCE)
            }
            _ => None,
        }
    }

    /// Whether the signal is piecewise constant (exact edges) rather than continuous.
    pub fn is_rectangular(&self) -> bool {
        matches!(
            self,
            Excitation::Zero | Excitation::Pulse(_) | Excitation::PulseTrain { .. } | Excitation::Table { .. }
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_pulse_has_its_edge_at_0_2() {
        let e = Excitation::Pulse(Pulse::PAPER);
        assert_eq!(e.torque(0.0), 0.17);
        assert_eq!(e.torque(0.1999999), 0.17);
        assert_eq!(e.torque(0.2), 0.0);
        assert_eq!(e.next_edge(0.15, 0.25), Some(0.2));
        assert_eq!(e.next_edge(0.2, 0.25), None);
    }

    #[test]
    fn pulse_train_alternates() {
        let e = Excitation::PulseTrain { amplitude: 0.1, period: 1.0, width: 0.1 };
        assert_eq!(e.torque(0.05), 0.1);
        assert_eq!(e.torque(0.3), 0.0);
        assert_eq!(e.torque(0.55), -0.1);
        assert_eq!(e.next_edge(0.05, 0.6), Some(0.1));
        assert_eq!(e.next_edge(0.11, 0.6), Some(0.5));
    }

    #[test]
    fn a_table_holds_each_sample_until_the_next() {
        let e = Excitation::from_table(vec![0.0, 0.001, 0.002], vec![1.0, -2.0, 3.0]).unwrap();
        assert_eq!(e.torque(-0.5), 0.0);
        assert_eq!(e.torque(0.0), 1.0);
        assert_eq!(e.torque(0.0009), 1.0);
        // The grid time k·h reaches the sample written at it, up to rounding.
        assert_eq!(e.torque(0.001 - 1e-12), -2.0);
        assert_eq!(e.torque(0.0015), -2.0);
        assert_eq!(e.torque(7.0), 3.0);
        assert_eq!(e.next_edge(0.0, 0.0015), Some(0.001));
        assert_eq!(e.next_edge(0.001, 0.002), None);
        assert_eq!(e.next_edge(0.0015, 1.0), Some(0.002));
        assert!(e.is_rectangular());
        let err = Excitation::from_table(vec![0.0, 0.1, 0.1], vec![0.0; 3]).unwrap_err();
        assert_eq!(err.row, 2);
        assert!(Excitation::from_table(vec![0.0], vec![f64::NAN]).unwrap_err().message.contains("value"));
        assert!(Excitation::from_table(vec![], vec![]).is_err());
        assert!(Excitation::from_table(vec![0.0], vec![]).is_err());
    }

    #[test]
    fn multisine_has_the_stated_rms() {
        let e = Excitation::Multisine { rms: 0.05, f_min: 0.5, f_max: 5.0, count: 10 };
        // the frequencies are multiples of 0.5 Hz, so 2 s is a whole period
        let n = 20000;
        let ms: f64 = (0..n).map(|i| e.torque(2.0 * i as f64 / n as f64).powi(2)).sum::<f64>() / n as f64;
        assert!((ms.sqrt() - 0.05).abs() < 1e-3, "{}", ms.sqrt());
    }
}
