//! Initial states of shooting segments from the measured angles.

use nalgebra::{Matrix3, Vector3};

/// Value and slope at sample `k` of a least-squares quadratic through the samples
/// `k − w ..= k + w` (clipped to the log), with sample period `dt` [s].
/// Returns (y [unit], ẏ [unit/s]).
pub(crate) fn local_quadratic(y: &[f64], k: usize, w: usize, dt: f64) -> (f64, f64) {
    let lo = k.saturating_sub(w);
    let hi = (k + w).min(y.len().saturating_sub(1));
    // Fit y ≈ a + b s + c s² with s = (i − k)·dt, via the 3×3 normal equations.
    let mut m = [[0.0f64; 3]; 3];
    let mut v = [0.0f64; 3];
    for (i, &yi) in y.iter().enumerate().take(hi + 1).skip(lo) {
        let s = (i as f64 - k as f64) * dt;
        let basis = [1.0, s, s * s];
        for a in 0..3 {
            v[a] += basis[a] * yi;
            for b in 0..3 {
                m[a][b] += basis[a] * basis[b];
            }
        }
    }
    match solve3(m, v) {
        Some([a, b, _]) => (a, b),
        None => (y[k], 0.0),
    }
}

/// The solution of m·x = v by Cramer's rule with nalgebra's closed-form 3×3 determinant, or
/// `None` when m is singular. Not an LU solve: LU's rounding moves the segments' starting
/// states, and with them every output-error fit, by about 1e-5 relative (the demo's fc1
/// 1.006025e-4 → 1.006036e-4 N·m), where Cramer's rule keeps the fits as they were.
fn solve3(m: [[f64; 3]; 3], v: [f64; 3]) -> Option<[f64; 3]> {
    let m = Matrix3::from_fn(|r, c| m[r][c]);
    let d = m.determinant();
    if !(d.abs() > 1e-300) {
        return None;
    }
    let mut out = [0.0; 3];
    for (c, o) in out.iter_mut().enumerate() {
        let mut mc = m;
        mc.set_column(c, &Vector3::from(v));
        *o = mc.determinant() / d;
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_value_and_slope_of_a_parabola() {
        let dt = 1e-3;
        let y: Vec<f64> = (0..100).map(|i| 1.0 + 2.0 * (i as f64 * dt) - 3.0 * (i as f64 * dt).powi(2)).collect();
        for k in [0, 50, 99] {
            let (v, s) = local_quadratic(&y, k, 10, dt);
            let t = k as f64 * dt;
            assert!((v - (1.0 + 2.0 * t - 3.0 * t * t)).abs() < 1e-9);
            assert!((s - (2.0 - 6.0 * t)).abs() < 1e-6);
        }
    }
}
