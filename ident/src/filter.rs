//! Zero-phase low-pass filtering and derivatives of sampled signals.
//!
//! The filter is a Butterworth low-pass of even order (2 or 4) designed by the
//! bilinear transform with pre-warped cut-off (Oppenheim & Schafer,
//! *Discrete-Time Signal Processing*, 3rd ed., §7.2), realised as second-order
//! sections, run forwards and then backwards over the signal (`filtfilt`):
//! the phase cancels, and the magnitude response is |H|², −6 dB at the cut-off.
//! Edges are handled as in Gustafsson, "Determining the initial states in
//! forward-backward filtering", IEEE Trans. Signal Processing 44(4), 1996, in
//! the simplified form of `scipy.signal.filtfilt`: the signal is extended at
//! each end by its odd reflection about the end value, and every section
//! starts in its steady state for the first extended sample, so a signal that
//! starts with a ramp or a step produces no start-up transient.
//!
//! Derivatives are second-order central differences of the filtered signal
//! (one-sided second-order formulas at the two end samples).
//!
//! # Defaults
//! Order 4, cut-off 20 Hz ([`FilterSettings::default`]). The rig's motion has
//! its energy below about 5 Hz (pendulum ≈ 1.3 Hz, its swinging harmonics and
//! a multisine up to a few Hz); the ×4 encoders quantise θ1 to 1.5 mrad and θ0
//! to 3.1 mrad, white noise that a second difference at 1 kHz amplifies by
//! (2π f)² up to the Nyquist frequency. At 20 Hz the squared 4th-order
//! response passes 5 Hz with a loss of 1.5e-5 and has fallen to 1e-4 (−80 dB)
//! by 63 Hz, which leaves θ̈ noise of a few rad/s² against signal
//! accelerations of tens to hundreds of rad/s². A lower cut-off (10 Hz)
//! starts to bend the signal; a higher one (40 Hz) lets 8 times more
//! acceleration noise through (noise power grows as fc⁵).

use crate::IdentError;

/// One second-order section (biquad) in transposed direct form II.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Biquad {
    b: [f64; 3],
    /// a1, a2 (a0 = 1).
    a: [f64; 2],
}

impl Biquad {
    /// Runs the section over `x` in place, starting in the steady state for input `x[0]`.
    fn run(&self, x: &mut [f64]) {
        let Some(&u) = x.first() else { return };
        let [b0, b1, b2] = self.b;
        let [a1, a2] = self.a;
        // Steady state for a constant input u: y = G u, with the DC gain G.
        let g = (b0 + b1 + b2) / (1.0 + a1 + a2);
        let y = g * u;
        let mut z2 = b2 * u - a2 * y;
        let mut z1 = y - b0 * u;
        for v in x.iter_mut() {
            let xi = *v;
            let yi = b0 * xi + z1;
            z1 = b1 * xi - a1 * yi + z2;
            z2 = b2 * xi - a2 * yi;
            *v = yi;
        }
    }
}

/// Largest cut-off as a fraction of the sample rate. Lab rigs log at 10–100 Hz, where a fixed
/// 20 Hz cut-off reaches or passes the Nyquist frequency. A fifth keeps the filter well inside
/// it, and the edges it drops (2·rate/cutoff samples) at 10 samples.
pub const MAX_CUTOFF_FRACTION: f64 = 0.2;

/// Settings of the zero-phase filter shared by both sides of the regression.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FilterSettings {
    /// Butterworth order, 2 or 4. Default 4.
    pub order: usize,
    /// Cut-off frequency fc [Hz] of the one-way filter (−3 dB one way, −6 dB forward–backward),
    /// at most a fifth of the log's sample rate ([`MAX_CUTOFF_FRACTION`]): a log at 50 Hz is
    /// filtered at 10 Hz. Default 20.
    pub cutoff: f64,
}

impl Default for FilterSettings {
    fn default() -> Self {
        Self { order: 4, cutoff: 20.0 }
    }
}

/// A zero-phase Butterworth low-pass filter for one sample rate.
#[derive(Debug, Clone, PartialEq)]
pub struct LowPass {
    sections: Vec<Biquad>,
    cutoff: f64,
    sample_rate: f64,
}

impl LowPass {
    /// Designs a Butterworth low-pass of `order` 2 or 4 with cut-off `cutoff`
    /// [Hz] for signals sampled at `sample_rate` [Hz].
    ///
    /// # Errors
    /// [`IdentError::InvalidOption`] for another order, or a cut-off not in (0, sample_rate/2).
    pub fn butterworth(order: usize, cutoff: f64, sample_rate: f64) -> Result<Self, IdentError> {
        if order != 2 && order != 4 {
            return Err(IdentError::InvalidOption {
                name: "filter-order".into(),
                message: format!("{order} is not a supported order (2 or 4)"),
            });
        }
        if !(sample_rate.is_finite() && sample_rate > 0.0 && cutoff.is_finite() && cutoff > 0.0)
            || cutoff >= 0.5 * sample_rate
        {
            return Err(IdentError::InvalidOption {
                name: "cutoff".into(),
                message: format!(
                    "a cut-off of {cutoff} Hz needs to lie between 0 and half the sample rate ({} Hz)",
                    0.5 * sample_rate
                ),
            });
        }
        // Pre-warped analogue cut-off; each conjugate pole pair of the analogue
        // Butterworth prototype has quality factor Q = 1/(2 cos((2k−1)π/(2N))).
        let k = (std::f64::consts::PI * cutoff / sample_rate).tan();
        let sections = (1..=order / 2)
            .map(|i| {
                let q = 1.0 / (2.0 * ((2 * i - 1) as f64 * std::f64::consts::PI / (2 * order) as f64).cos());
                let norm = 1.0 / (1.0 + k / q + k * k);
                let b0 = k * k * norm;
                Biquad { b: [b0, 2.0 * b0, b0], a: [2.0 * (k * k - 1.0) * norm, (1.0 - k / q + k * k) * norm] }
            })
            .collect();
        Ok(Self { sections, cutoff, sample_rate })
    }

    /// The filter of `settings` for the sample period `dt` [s].
    ///
    /// # Errors
    /// As [`LowPass::butterworth`].
    pub fn new(settings: &FilterSettings, dt: f64) -> Result<Self, IdentError> {
        let rate = 1.0 / dt;
        Self::butterworth(settings.order, settings.cutoff.min(MAX_CUTOFF_FRACTION * rate), rate)
    }

    /// Cut-off frequency fc [Hz].
    pub fn cutoff(&self) -> f64 {
        self.cutoff
    }

    /// Samples at each end that the regression drops: two periods of the
    /// cut-off, ⌈2·fs/fc⌉ (100 samples for 20 Hz at 1 kHz), over which the
    /// impulse response has decayed and the reflected extension no longer shows.
    pub fn edge_samples(&self) -> usize {
        (2.0 * self.sample_rate / self.cutoff).ceil() as usize
    }

    /// Filters `x` forwards and backwards (zero phase), with odd-reflection padding at both ends.
    /// Signals shorter than 2 samples are returned unchanged.
    pub fn filtfilt(&self, x: &[f64]) -> Vec<f64> {
        let n = x.len();
        if n < 2 {
            return x.to_vec();
        }
        // Padding of six cut-off periods (longer than scipy's 3 filter lengths, which is short for a low cut-off), limited by the signal.
        let pad = (3 * self.edge_samples()).max(6).min(n - 1);
        let mut ext = Vec::with_capacity(n + 2 * pad);
        ext.extend((1..=pad).rev().map(|i| 2.0 * x[0] - x[i]));
        ext.extend_from_slice(x);
        ext.extend((1..=pad).map(|i| 2.0 * x[n - 1] - x[n - 1 - i]));
        for s in &self.sections {
            s.run(&mut ext);
        }
        ext.reverse();
        for s in &self.sections {
            s.run(&mut ext);
        }
        ext.reverse();
        ext[pad..pad + n].to_vec()
    }
}

/// First derivative of `x` sampled every `h` [s]: central differences
/// (x[k+1] − x[k−1])/(2h), and one-sided second-order differences at the ends.
/// Signals shorter than 3 samples get zeros.
pub fn derivative(x: &[f64], h: f64) -> Vec<f64> {
    let n = x.len();
    if n < 3 {
        return vec![0.0; n];
    }
    let mut d = Vec::with_capacity(n);
    d.push((-3.0 * x[0] + 4.0 * x[1] - x[2]) / (2.0 * h));
    d.extend(x.windows(3).map(|w| (w[2] - w[0]) / (2.0 * h)));
    d.push((3.0 * x[n - 1] - 4.0 * x[n - 2] + x[n - 3]) / (2.0 * h));
    d
}

/// Second derivative of `x` sampled every `h` [s]: central differences
/// (x[k+1] − 2x[k] + x[k−1])/h², and one-sided second-order differences at the
/// ends. Signals shorter than 4 samples get zeros.
pub fn second_derivative(x: &[f64], h: f64) -> Vec<f64> {
    let n = x.len();
    if n < 4 {
        return vec![0.0; n];
    }
    let h2 = h * h;
    let mut d = Vec::with_capacity(n);
    d.push((2.0 * x[0] - 5.0 * x[1] + 4.0 * x[2] - x[3]) / h2);
    d.extend(x.windows(3).map(|w| (w[2] - 2.0 * w[1] + w[0]) / h2));
    d.push((2.0 * x[n - 1] - 5.0 * x[n - 2] + 4.0 * x[n - 3] - x[n - 4]) / h2);
    d
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    const FS: f64 = 1000.0;

    fn sine(f: f64, n: usize) -> Vec<f64> {
        (0..n).map(|k| (2.0 * PI * f * k as f64 / FS).sin()).collect()
    }

    fn max_err(a: &[f64], b: &[f64], skip: usize) -> f64 {
        a.iter().zip(b).skip(skip).take(a.len() - 2 * skip).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
    }

    #[test]
    fn passband_sine_keeps_its_phase_and_amplitude() {
        let f = LowPass::butterworth(4, 20.0, FS).unwrap();
        let x = sine(2.0, 3000);
        let y = f.filtfilt(&x);
        // |H(2 Hz)|² = 1/(1 + (2/20)^8) ≈ 1 − 1e-8, and no phase shift at all.
        assert!(max_err(&x, &y, f.edge_samples()) < 1e-6, "{}", max_err(&x, &y, f.edge_samples()));
    }

    #[test]
    fn magnitude_at_cutoff_is_minus_6_db_and_stopband_is_suppressed() {
        for order in [2, 4] {
            let f = LowPass::butterworth(order, 20.0, FS).unwrap();
            let y = f.filtfilt(&sine(20.0, 4000));
            let amp = y[1000..3000].iter().fold(0.0f64, |m, v| m.max(v.abs()));
            assert!((amp - 0.5).abs() < 0.01, "order {order}: {amp}");
            let y = f.filtfilt(&sine(200.0, 4000));
            let amp = y[1000..3000].iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let bound = if order == 4 { 1e-6 } else { 2e-3 };
            assert!(amp < bound, "order {order}: {amp}");
        }
    }

    #[test]
    fn ramps_and_offsets_pass_without_edge_transients() {
        let f = LowPass::butterworth(4, 20.0, FS).unwrap();
        let x: Vec<f64> = (0..500).map(|k| 3.0 + 0.5 * k as f64 / FS).collect();
        let y = f.filtfilt(&x);
        assert!(max_err(&x, &y, 0) < 1e-4, "{}", max_err(&x, &y, 0));
        assert!(max_err(&x, &y, f.edge_samples()) < 1e-8, "{}", max_err(&x, &y, f.edge_samples()));
    }

    #[test]
    fn derivatives_of_filtered_analytic_signal_are_accurate() {
        // x = sin(2π·1.5 t) + 0.3 t²: x' and x'' known exactly.
        let f = LowPass::butterworth(4, 20.0, FS).unwrap();
        let w = 2.0 * PI * 1.5;
        let t: Vec<f64> = (0..4000).map(|k| k as f64 / FS).collect();
        let x: Vec<f64> = t.iter().map(|t| (w * t).sin() + 0.3 * t * t).collect();
        let d1: Vec<f64> = t.iter().map(|t| w * (w * t).cos() + 0.6 * t).collect();
        let d2: Vec<f64> = t.iter().map(|t| -w * w * (w * t).sin() + 0.6).collect();
        let y = f.filtfilt(&x);
        let e1 = max_err(&derivative(&y, 1.0 / FS), &d1, f.edge_samples());
        let e2 = max_err(&second_derivative(&y, 1.0 / FS), &d2, f.edge_samples());
        assert!(e1 < 1e-4 * w, "first derivative error {e1}");
        assert!(e2 < 1e-3 * w * w, "second derivative error {e2}");
    }

    #[test]
    fn differences_are_exact_on_quadratics_including_the_ends() {
        let x: Vec<f64> = (0..10).map(|k| 1.0 + 2.0 * k as f64 * 0.1 + 3.0 * (k as f64 * 0.1).powi(2)).collect();
        for (k, d) in derivative(&x, 0.1).iter().enumerate() {
            assert!((d - (2.0 + 6.0 * k as f64 * 0.1)).abs() < 1e-10, "k={k}: {d}");
        }
        for d in second_derivative(&x, 0.1) {
            assert!((d - 6.0).abs() < 1e-9, "{d}");
        }
    }

    #[test]
    fn quantisation_noise_is_reduced() {
        let q = 2.0 * PI / 4096.0;
        let w = 2.0 * PI * 1.3;
        let x: Vec<f64> = (0..5000).map(|k| ((0.8 * (w * k as f64 / FS).sin()) / q).floor() * q).collect();
        let f = LowPass::new(&FilterSettings::default(), 1.0 / FS).unwrap();
        let a = second_derivative(&f.filtfilt(&x), 1.0 / FS);
        let exact: Vec<f64> = (0..5000).map(|k| -0.8 * w * w * (w * k as f64 / FS).sin()).collect();
        let e = max_err(&a, &exact, 100);
        // the raw second difference of a 1.5 mrad staircase reaches q/h² ≈ 1500 rad/s²
        assert!(e < 5.0, "acceleration error {e} rad/s² (signal {} rad/s²)", 0.8 * w * w);
    }

    #[test]
    fn rejects_bad_designs() {
        assert!(LowPass::butterworth(3, 20.0, FS).is_err());
        assert!(LowPass::butterworth(4, 600.0, FS).is_err());
        assert!(LowPass::butterworth(4, f64::NAN, FS).is_err());
    }
}
