//! Integrators: classical fixed-step RK4 and the error-controlled Dormand–Prince 5(4) pair.
//!
//! The input is held constant over a call (zero-order hold): the right-hand
//! side passed in is autonomous over the interval.

use crate::error::ModelError;
use crate::scalar::Real;

/// One classical fourth-order Runge–Kutta step of size `h` [s] for ẋ = f(x).
///
/// Generic over the scalar so that a step taken in dual numbers carries the
/// exact derivatives of the discrete map.
#[inline]
pub fn rk4_step<T: Real, const N: usize>(f: impl Fn(&[T; N]) -> [T; N], x: &[T; N], h: f64) -> [T; N] {
    let k1 = f(x);
    let k2 = f(&add(x, &k1, 0.5 * h));
    let k3 = f(&add(x, &k2, 0.5 * h));
    let k4 = f(&add(x, &k3, h));
    let mut out = *x;
    for i in 0..N {
        out[i] = x[i] + (k1[i] + (k2[i] + k3[i]).scale(2.0) + k4[i]).scale(h / 6.0);
    }
    out
}

/// a + c·k, component by component: one RK4 stage's argument.
///
/// A plain loop marked for inlining, so that the dual-number steps of the
/// identification compile to straight-line code in every crate that uses them.
#[inline(always)]
fn add<T: Real, const N: usize>(a: &[T; N], k: &[T; N], c: f64) -> [T; N] {
    let mut out = *a;
    for i in 0..N {
        out[i] = a[i] + k[i].scale(c);
    }
    out
}

/// Relative and absolute tolerances of the adaptive integrator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// Relative tolerance [1]. Default 1e-8 (the FMU's default experiment tolerance).
    pub rtol: f64,
    /// Absolute tolerance, in the units of each state component. Default 1e-8.
    pub atol: f64,
}

impl Tolerances {
    /// Equal relative and absolute tolerance, as an FMI importer's single `tolerance` means.
    ///
    /// # Errors
    /// [`ModelError::InvalidSetting`] unless `0 < tol < 1` and finite.
    pub fn uniform(tol: f64) -> Result<Self, ModelError> {
        if !(tol.is_finite() && tol > 0.0 && tol < 1.0) {
            return Err(ModelError::InvalidSetting { name: "tolerance", value: tol, reason: "must be in (0, 1)" });
        }
        Ok(Self { rtol: tol, atol: tol })
    }
}

impl Default for Tolerances {
    fn default() -> Self {
        Self { rtol: 1e-8, atol: 1e-8 }
    }
}

/// Counters of the adaptive integrator's work.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StepStats {
    /// Accepted steps.
    pub accepted: u64,
    /// Rejected steps.
    pub rejected: u64,
    /// Right-hand side evaluations.
    pub evaluations: u64,
}

// Dormand, J. R.; Prince, P. J. (1980), "A family of embedded Runge–Kutta formulae",
// J. Comp. Appl. Math. 6(1), 19–26. Coefficients as in Hairer, Nørsett & Wanner,
// Solving ODEs I, Table 5.2.
// The nodes c_i are not needed: the right-hand side is autonomous over a call
// (the input is held), so only the a_ij, b_i and error weights appear.
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
// E = B (5th order) − B̂ (4th order).
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

/// Dormand–Prince 5(4) with local extrapolation and step-size control.
///
/// Keeps its step-size estimate between calls, so a co-simulation that calls
/// [`DormandPrince::integrate`] once per communication step does not restart
/// the step-size search each time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DormandPrince {
    tol: Tolerances,
    /// Step size to try next [s]; 0 until the first step has been chosen.
    h: f64,
    stats: StepStats,
    /// Largest number of steps (accepted or rejected) one call may take. Default 1e6.
    max_steps: u64,
}

impl DormandPrince {
    /// A new integrator with the given tolerances.
    pub fn new(tol: Tolerances) -> Self {
        Self { tol, h: 0.0, stats: StepStats::default(), max_steps: 1_000_000 }
    }

    /// The tolerances in use.
    pub fn tolerances(&self) -> Tolerances {
        self.tol
    }

    /// Work counters since creation or the last [`DormandPrince::reset`].
    pub fn stats(&self) -> StepStats {
        self.stats
    }

    /// The step size the next call will try first [s] (0 when not yet known).
    pub fn step_hint(&self) -> f64 {
        self.h
    }

    /// Sets the step size to try first [s] (for restoring a saved integrator).
    pub fn set_step_hint(&mut self, h: f64) {
        self.h = if h.is_finite() && h > 0.0 { h } else { 0.0 };
    }

    /// Forgets the step-size estimate and the counters.
    pub fn reset(&mut self) {
        self.h = 0.0;
        self.stats = StepStats::default();
    }

    fn weight(&self, a: f64, b: f64) -> f64 {
        self.tol.atol + self.tol.rtol * a.abs().max(b.abs())
    }

    /// Integrates ẋ = f(x) from `t0` to `t1` [s], overwriting `x`.
    ///
    /// Allocates nothing. On error `x` holds the last accepted state.
    ///
    /// # Errors
    /// [`ModelError::StepSizeTooSmall`] when the step size collapses or the step
    /// budget runs out, [`ModelError::NonFiniteState`] when the solution stops
    /// being finite, [`ModelError::InvalidSetting`] if `t1 < t0`.
    pub fn integrate<const N: usize>(
        &mut self,
        mut f: impl FnMut(&[f64; N]) -> [f64; N],
        x: &mut [f64; N],
        t0: f64,
        t1: f64,
    ) -> Result<(), ModelError> {
        if !(t1 >= t0) {
            return Err(ModelError::InvalidSetting { name: "t1 - t0", value: t1 - t0, reason: "must be >= 0" });
        }
        if t1 == t0 {
            return Ok(());
        }
        let mut k1 = f(x);
        self.stats.evaluations += 1;
        if !k1.iter().all(|v| v.is_finite()) {
            return Err(ModelError::NonFiniteState { time: t0 });
        }
        if self.h <= 0.0 {
            self.h = self.initial_step(&mut f, x, &k1, t1 - t0);
        }
        let mut t = t0;
        let mut h = self.h;
        let mut steps = 0u64;
        let mut last_rejected = false;
        loop {
            let remaining = t1 - t;
            let last = h >= remaining * (1.0 - 1e-12);
            let hs = if last { remaining } else { h };
            let at = |k: &[&[f64; N]], c: &[f64]| -> [f64; N] {
                core::array::from_fn(|i| x[i] + hs * k.iter().zip(c).map(|(kk, cc)| cc * kk[i]).sum::<f64>())
            };
            let k2 = f(&at(&[&k1], &[A21]));
            let k3 = f(&at(&[&k1, &k2], &[A31, A32]));
            let k4 = f(&at(&[&k1, &k2, &k3], &[A41, A42, A43]));
            let k5 = f(&at(&[&k1, &k2, &k3, &k4], &[A51, A52, A53, A54]));
            let k6 = f(&at(&[&k1, &k2, &k3, &k4, &k5], &[A61, A62, A63, A64, A65]));
            let y = at(&[&k1, &k3, &k4, &k5, &k6], &[B1, B3, B4, B5, B6]);
            let k7 = f(&y);
            self.stats.evaluations += 6;
            let mut err = 0.0;
            for i in 0..N {
                let e = hs * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
                let w = self.weight(x[i], y[i]);
                err += (e / w) * (e / w);
            }
            let err = (err / N as f64).sqrt();
            steps += 1;
            if !err.is_finite() {
                // A step so large that the stages overflowed: shrink and retry.
                self.stats.rejected += 1;
                h = hs * 0.1;
                last_rejected = true;
            } else if err <= 1.0 {
                *x = y;
                k1 = k7; // first same as last
                self.stats.accepted += 1;
                let mut fac = (0.9 * err.max(1e-10).powf(-0.2)).clamp(0.2, 5.0);
                if last_rejected {
                    fac = fac.min(1.0);
                }
                last_rejected = false;
                // A final step shortened to land on t1 says nothing about the next step size.
                if !last || hs >= h * 0.5 {
                    h = hs * fac;
                }
                if last {
                    self.h = h;
                    return Ok(());
                }
                t += hs;
            } else {
                self.stats.rejected += 1;
                h = hs * (0.9 * err.powf(-0.2)).clamp(0.2, 1.0);
                last_rejected = true;
            }
            if h < 1e-14 * t.abs().max(1.0) || steps >= self.max_steps {
                self.h = 0.0;
                return Err(ModelError::StepSizeTooSmall { time: t, step: h });
            }
        }
    }

    /// Starting step size, after Hairer, Nørsett & Wanner, Solving ODEs I, II.4.
    fn initial_step<const N: usize>(
        &mut self,
        f: &mut impl FnMut(&[f64; N]) -> [f64; N],
        x: &[f64; N],
        k1: &[f64; N],
        span: f64,
    ) -> f64 {
        let tol = self.tol;
        let norm = |v: &[f64; N]| -> f64 {
            let w = |b: f64| tol.atol + tol.rtol * b.abs();
            (v.iter().zip(x).map(|(a, b)| (a / w(*b)).powi(2)).sum::<f64>() / N as f64).sqrt()
        };
        let d0 = norm(x);
        let d1 = norm(k1);
        let h0 = if d0 < 1e-5 || d1 < 1e-5 { 1e-6 } else { 0.01 * d0 / d1 }.min(span);
        let x1: [f64; N] = core::array::from_fn(|i| x[i] + h0 * k1[i]);
        let k2 = f(&x1);
        self.stats.evaluations += 1;
        let diff: [f64; N] = core::array::from_fn(|i| k2[i] - k1[i]);
        let d2 = norm(&diff) / h0;
        let h1 = if d1.max(d2) <= 1e-15 { (h0 * 1e-3).max(1e-6) } else { (0.01 / d1.max(d2)).powf(0.2) };
        let h = (100.0 * h0).min(h1).min(span);
        if h.is_finite() && h > 0.0 { h } else { span }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rk4_is_fourth_order_on_the_harmonic_oscillator() {
        let f = |x: &[f64; 2]| [x[1], -x[0]];
        let err = |n: usize| {
            let h = 1.0 / n as f64;
            let mut x = [1.0, 0.0];
            for _ in 0..n {
                x = rk4_step(f, &x, h);
            }
            (x[0] - 1f64.cos()).abs()
        };
        let ratio = err(20) / err(40);
        assert!((ratio - 16.0).abs() < 1.0, "ratio {ratio}");
    }

    #[test]
    fn dopri_meets_its_tolerance_on_the_harmonic_oscillator() {
        for tol in [1e-6, 1e-9, 1e-12] {
            let mut dp = DormandPrince::new(Tolerances::uniform(tol).unwrap());
            let mut x = [1.0, 0.0];
            for k in 0..100 {
                dp.integrate(|x: &[f64; 2]| [x[1], -x[0]], &mut x, k as f64 * 0.1, (k + 1) as f64 * 0.1).unwrap();
            }
            let e = (x[0] - 10f64.cos()).abs() + (x[1] + 10f64.sin()).abs();
            assert!(e < 100.0 * tol, "tol {tol}: error {e}");
        }
    }

    #[test]
    fn dopri_is_exact_on_a_polynomial() {
        let mut dp = DormandPrince::new(Tolerances::default());
        let mut x = [0.0];
        // ẋ = 1 → x = t
        dp.integrate(|_: &[f64; 1]| [1.0], &mut x, 0.0, 2.5).unwrap();
        assert!((x[0] - 2.5).abs() < 1e-14);
    }

    #[test]
    fn dopri_reports_a_blow_up() {
        let mut dp = DormandPrince::new(Tolerances::default());
        let mut x = [1.0];
        // ẋ = x², blows up at t = 1.
        let e = dp.integrate(|x: &[f64; 1]| [x[0] * x[0]], &mut x, 0.0, 2.0).unwrap_err();
        assert!(matches!(e, ModelError::StepSizeTooSmall { .. } | ModelError::NonFiniteState { .. }), "{e:?}");
    }

    #[test]
    fn rejects_bad_tolerance() {
        assert!(Tolerances::uniform(0.0).is_err());
        assert!(Tolerances::uniform(f64::NAN).is_err());
        assert!(Tolerances::uniform(2.0).is_err());
    }
}
