//! Reconstruction of a smooth angle from a quantised (encoder) signal.
//!
//! An incremental encoder read as floor(θ/Δ)·Δ says only which cell
//! [qΔ, (q+1)Δ) the angle is in. When the angle moves slowly, many samples in
//! a row share a cell and the staircase error is far from white: it biases an
//! output-error fit and makes its standard errors too small. The instants at
//! which the count changes carry the information: between samples k−1 and k the
//! angle crossed the cell edge(s) between the two readings. The reconstruction
//! places a point at the middle of each such sample interval, at the middle of
//! the crossed edges, and interpolates linearly between those points (the
//! principle of edge-timing velocity and position estimation for encoders,
//! e.g. Merry, van de Molengraft & Steinbuch, "Velocity and acceleration
//! estimation for optical incremental encoders", Mechatronics 20, 2010).
//! Where the count changes at every sample, the result is the cell centre
//! shifted by half a sample, the best a single reading says.

/// The reconstructed signal for readings `y` quantised with step `delta` by `floor`
/// (same units as `y`). Leaves `y` unchanged when no reading ever changes.
pub(crate) fn dequantise(y: &[f64], delta: f64) -> Vec<f64> {
    let n = y.len();
    // (fractional sample index, value) of every edge crossing
    let mut points: Vec<(f64, f64)> = Vec::new();
    for k in 1..n {
        if y[k] != y[k - 1] {
            points.push((k as f64 - 0.5, 0.5 * (y[k] + y[k - 1] + delta)));
        }
    }
    if points.is_empty() {
        return y.iter().map(|v| v + 0.5 * delta).collect();
    }
    let mut out = Vec::with_capacity(n);
    let mut j = 0;
    for (k, &yk) in y.iter().enumerate() {
        let s = k as f64;
        while j + 1 < points.len() && points[j + 1].0 < s {
            j += 1;
        }
        let v = if s < points[0].0 || s > points[points.len() - 1].0 {
            // before the first or after the last crossing: the cell centre
            yk + 0.5 * delta
        } else {
            let (s0, v0) = points[j];
            let (s1, v1) = points[(j + 1).min(points.len() - 1)];
            if s1 > s0 { v0 + (v1 - v0) * (s - s0) / (s1 - s0) } else { v0 }
        };
        // never leave the cell the reading names
        out.push(v.clamp(yk, yk + delta));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rms(a: &[f64], b: &[f64]) -> f64 {
        (a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / a.len() as f64).sqrt()
    }

    #[test]
    fn a_slow_sine_is_reconstructed_far_better_than_the_staircase() {
        let delta = 2.0 * std::f64::consts::PI / 4096.0;
        let truth: Vec<f64> = (0..5000).map(|k| 0.05 * (k as f64 * 1e-3 * 2.0).sin()).collect();
        let q: Vec<f64> = truth.iter().map(|v| (v / delta).floor() * delta).collect();
        let centre: Vec<f64> = q.iter().map(|v| v + 0.5 * delta).collect();
        let r = dequantise(&q, delta);
        let (e_stair, e_rec) = (rms(&centre, &truth), rms(&r, &truth));
        assert!(e_stair > 0.25 * delta, "staircase error {e_stair}");
        assert!(e_rec < 0.6 * e_stair, "reconstruction error {e_rec} vs staircase {e_stair}");
        // every point stays in the cell its reading names
        for (v, qv) in r.iter().zip(&q) {
            assert!(*v >= *qv && *v <= qv + delta);
        }
    }

    #[test]
    fn a_constant_reading_gives_the_cell_centre() {
        let r = dequantise(&[1.0, 1.0, 1.0], 0.5);
        assert_eq!(r, vec![1.25, 1.25, 1.25]);
    }
}
