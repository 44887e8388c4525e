//! The RK4 steps a sample needs where a joint rate passes through the Coulomb band of the smooth
//! friction law: the one rule of the fit's steps and of the Cramér–Rao bound's linearisation
//! ([`sample_substeps`]).

use furuta_model::state::N_JOINTS;

/// Largest change of a joint rate per RK4 step of the fit inside the Coulomb band, in units of
/// eps [1]. Measured on table1-friction.toml: a noise-free 10 s pulse train at 1 kHz (`furuta
/// synth --excitation pulse-train --amplitude 0.08 --width 0.15 --lines0 0 --lines1 0
/// --torque-noise 0`) fits every parameter within 0.0001 % of the truth at 1, as at 0.25 (0.005 %
/// at 2; b1 −0.79 % and fc1 +1.21 % with one step per sample); on the 12 s multisine of the
/// identify bench, 1.4 % of the samples are refined and the fit's RK4 steps grow by 10 % (34 % at
/// 0.25).
pub(crate) const BAND_STEP: f64 = 1.0;
/// Half-width of the Coulomb band in units of eps [1]: tanh(5) = 0.9999.
const BAND: f64 = 5.0;
/// Most RK4 steps per sample.
const MAX_SUBSTEPS: usize = 400;

/// The RK4 steps a sample of `dt` [s] needs (at least `substeps`) where the rates of the arm and
/// the pendulum go from `rates[j].0` to `rates[j].1` [rad/s], their Coulomb friction `fc` [N·m]:
/// [`band_substeps`] of each joint, the arm's but for a drop test (`locked`). The one rule of the
/// fit's steps and of the Cramér–Rao bound's linearisation (with their own `per_step`).
pub(crate) fn sample_substeps(
    eps: f64,
    fc: [f64; N_JOINTS],
    rates: [(f64, f64); N_JOINTS],
    dt: f64,
    substeps: usize,
    per_step: f64,
    locked: bool,
) -> usize {
    let pendulum = band_substeps(eps, fc[1], rates[1], dt, substeps, per_step);
    if locked { pendulum } else { pendulum.max(band_substeps(eps, fc[0], rates[0], dt, substeps, per_step)) }
}

/// The RK4 steps a sample of `dt` [s] needs (at least `substeps`) where a joint rate goes from
/// `rate.0` to `rate.1` [rad/s] through the band |θ̇| ≲ 5·`eps` of the smooth Coulomb law
/// `fc`·tanh(θ̇/eps) [N·m]: steps of at most `per_step`·eps in the rate, at most
/// [`MAX_SUBSTEPS`]; none more for a joint without Coulomb friction (fc = 0).
///
/// There the friction torque changes by up to 2·fc over a rate change of a few eps, and the
/// arm held by its friction is stiff (rate −fc/(eps·I)): at one RK4 step of 1 ms per sample a
/// noise-free designed log of `table1-friction.toml` (20 s, exact angles) fitted b1 −0.44 % and
/// fc1 +0.34 % from the truth, the exact-angle error floor of the estimator; refined here, within
/// 0.001 % (and the same log with its encoders' counts, +0.12 % and −0.07 %, from −0.21 % and
/// +0.16 %).
pub(super) fn band_substeps(eps: f64, fc: f64, rate: (f64, f64), dt: f64, substeps: usize, per_step: f64) -> usize {
    let (lo, hi) = (rate.0.min(rate.1), rate.0.max(rate.1));
    if !(fc != 0.0 && eps > 0.0 && hi > -BAND * eps && lo < BAND * eps && dt > 0.0) {
        return substeps;
    }
    let need = ((hi - lo) / (per_step * eps)).ceil();
    if need.is_finite() { substeps.max((need as usize).min(MAX_SUBSTEPS)) } else { substeps }
}

#[cfg(test)]
mod tests {
    use super::{BAND_STEP, MAX_SUBSTEPS, band_substeps};

    #[test]
    fn a_sample_whose_rate_crosses_the_coulomb_band_is_cut_into_steps_of_a_fraction_of_eps() {
        let (eps, fc, dt) = (0.01, 3e-3, 1e-3);
        // Far from the band, or without Coulomb friction: the steps given.
        assert_eq!(band_substeps(eps, fc, (1.0, 0.9), dt, 1, BAND_STEP), 1);
        assert_eq!(band_substeps(eps, fc, (-1.0, -0.06), dt, 2, BAND_STEP), 2);
        assert_eq!(band_substeps(eps, 0.0, (0.05, -0.05), dt, 1, BAND_STEP), 1);
        // Through it: one step per BAND_STEP·eps of the rate's change, either way.
        assert_eq!(band_substeps(eps, fc, (0.05, -0.05), dt, 1, 1.0), 10);
        assert_eq!(band_substeps(eps, -fc, (-0.05, 0.05), dt, 1, 0.25), 40);
        // Into it from outside (the rate ends in the band), and never fewer than given.
        assert_eq!(band_substeps(eps, fc, (0.2, 0.04), dt, 1, 1.0), 16);
        assert_eq!(band_substeps(eps, fc, (0.001, 0.002), dt, 4, 1.0), 4);
        // A fast reversal: at most MAX_SUBSTEPS.
        assert_eq!(band_substeps(eps, fc, (30.0, -30.0), dt, 1, 1.0), MAX_SUBSTEPS);
        // No sample length or no band: untouched.
        assert_eq!(band_substeps(0.0, fc, (0.05, -0.05), dt, 3, 1.0), 3);
        assert_eq!(band_substeps(eps, fc, (f64::NAN, 0.0), dt, 3, 1.0), 3);
    }
}
