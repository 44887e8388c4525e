//! The candidate signals of a design: sums of sines over the band from log-amplitudes and
//! phases, faded in, held over the hold period and scaled to unit RMS ([`Shapes`]).

use core::f64::consts::PI;

/// Length of the raised-cosine fade-in of a designed signal [s] (a quarter of a shorter
/// log): the arm then starts without the drift an abrupt start gives it.
pub(super) const FADE_IN: f64 = 1.0;

/// The candidate signals: unit-RMS shapes from log-amplitudes and phases.
pub(super) struct Shapes {
    /// The frequencies f_k [Hz].
    pub(super) f: Vec<f64>,
    /// The sample times [s].
    pub(super) t: Vec<f64>,
    /// Hold period in samples (1 for a multisine).
    pub(super) hold: usize,
    /// Length of the fade-in [s]: [`FADE_IN`], or a quarter of a shorter log.
    pub(super) fade: f64,
}

impl Shapes {
    /// The sines (f_k [Hz], a_k [N·m], φ_k in [0, 2π) [rad]) of the parameters `z` at `scale`
    /// [N·m RMS]: the signal `scale`·[`Shapes::shape`] is their sum, faded in and held.
    pub(super) fn sines(&self, z: &[f64], scale: f64) -> Vec<[f64; 3]> {
        let k = self.f.len();
        let (_, rms) = self.raw(z);
        let gain = if rms > 0.0 { scale / rms } else { 0.0 };
        (0..k).map(|j| [self.f[j], gain * z[j].exp(), z[k + j].rem_euclid(2.0 * PI)]).collect()
    }

    /// The sum of sines of the parameters `z` (2·count: log-amplitudes, then phases), faded in
    /// and held, at the samples, and its RMS over the samples the log applies (all but the last).
    fn raw(&self, z: &[f64]) -> (Vec<f64>, f64) {
        let k = self.f.len();
        let n = self.t.len();
        let mut u = vec![0.0; n];
        for i in (0..n).step_by(self.hold) {
            let t = self.t[i];
            let fade = if t < self.fade { 0.5 * (1.0 - (PI * t / self.fade).cos()) } else { 1.0 };
            let v: f64 = fade * (0..k).map(|j| z[j].exp() * (2.0 * PI * self.f[j] * t + z[k + j]).sin()).sum::<f64>();
            for slot in u.iter_mut().skip(i).take(self.hold) {
                *slot = v;
            }
        }
        let applied = &u[..n - 1];
        let rms = (applied.iter().map(|v| v * v).sum::<f64>() / applied.len() as f64).sqrt();
        (u, rms)
    }

    /// The shape of the parameters `z` at the samples, scaled to unit RMS over the samples
    /// the log applies.
    pub(super) fn shape(&self, z: &[f64]) -> Vec<f64> {
        let (mut u, rms) = self.raw(z);
        if rms > 0.0 {
            u.iter_mut().for_each(|v| *v /= rms);
        }
        u
    }
}
