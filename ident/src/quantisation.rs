//! Recognising encoder quantisation in angles recorded in radians or degrees.
//!
//! A log written in radians from ×4 encoder counts (as `furuta synth` writes
//! it, or a rig's logger that converts counts) says nothing of the encoder's
//! resolution, yet the output-error stage needs it to reconstruct the angle
//! between count edges. When every sample of an angle is a whole multiple of
//! one step 2π/(4·CPR) with CPR a whole number, that step is the resolution.

use core::f64::consts::PI;

/// Largest encoder line count considered [counts per revolution].
const MAX_CPR: f64 = 1_048_576.0;

/// The angle step [rad] of an incremental encoder of `cpr` lines per revolution
/// decoded ×4 (quadrature): 2π/(4·CPR).
pub fn encoder_resolution(cpr: f64) -> f64 {
    2.0 * PI / (4.0 * cpr)
}

/// The line count of the ×4-decoded encoder whose step is `resolution` [rad]:
/// CPR = 2π/(4·step), the inverse of [`encoder_resolution`] (the map is its own inverse).
pub fn encoder_lines(resolution: f64) -> f64 {
    encoder_resolution(resolution)
}

/// Most encoder steps the smallest change between consecutive samples is taken to span
/// (an arm turning fast moves two or more steps between samples) [1].
const MAX_STEPS_PER_CHANGE: u32 = 8;

/// The quantisation step [rad] of `theta`, if every value is a whole multiple
/// (to 1e-9 of the step) of 2π/(4·CPR) for a whole CPR ≤ 2²⁰, and at least
/// two distinct values occur. The step is the smallest change between
/// consecutive samples divided by the fewest whole steps (1 to 8) that puts
/// every value on the grid.
pub fn infer_resolution(theta: &[f64]) -> Option<f64> {
    // The smallest non-zero difference between consecutive samples is a whole
    // number of steps; a busy log contains single-step differences, a fast one
    // may not.
    let dmin = theta
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .filter(|d| *d > 0.0 && d.is_finite())
        .fold(f64::INFINITY, f64::min);
    if !dmin.is_finite() {
        return None;
    }
    (1..=MAX_STEPS_PER_CHANGE).find_map(|m| {
        let cpr = encoder_lines(dmin / f64::from(m)).round();
        if !(1.0..=MAX_CPR).contains(&cpr) {
            return None;
        }
        let q = encoder_resolution(cpr);
        let on_grid = theta.iter().all(|v| {
            let n = v / q;
            (n - n.round()).abs() < 1e-9 * n.abs().max(1.0)
        });
        on_grid.then_some(q)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recognises_x4_encoders() {
        for cpr in [500.0, 1024.0, 2048.0] {
            let q = encoder_resolution(cpr);
            let theta: Vec<f64> = (0..1000).map(|k| ((k as f64 * 0.01).sin() * 3.0 / q).floor() * q).collect();
            let r = infer_resolution(&theta).unwrap();
            assert!((r - q).abs() < 1e-15, "cpr {cpr}");
        }
    }

    #[test]
    fn recognises_an_encoder_that_never_moves_a_single_step_between_samples() {
        // A fast arm: two or three steps between samples, never one.
        let q = encoder_resolution(500.0);
        let theta: Vec<f64> = (0..1000).map(|k| f64::from(5 * k / 2) * q).collect();
        assert!(theta.windows(2).all(|w| w[1] - w[0] >= 2.0 * q - 1e-15));
        assert!((infer_resolution(&theta).unwrap() - q).abs() < 1e-15);
    }

    #[test]
    fn leaves_continuous_angles_alone() {
        let theta: Vec<f64> = (0..1000).map(|k| (k as f64 * 0.01).sin() * 3.0).collect();
        assert_eq!(infer_resolution(&theta), None);
        assert_eq!(infer_resolution(&[1.0, 1.0, 1.0]), None);
        assert_eq!(infer_resolution(&[]), None);
    }
}
