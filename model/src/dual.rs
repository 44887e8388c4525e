//! Forward-mode dual numbers: a value and its derivatives along N directions.
//!
//! Running the model's generic dynamics and the RK4 step in `Dual<N>` yields the
//! exact derivatives of the discrete simulation with respect to the seeded
//! parameters and initial states (forward sensitivities of the integrator's
//! map, with no finite-difference error). Griewank & Walther, *Evaluating
//! Derivatives*, 2nd ed., ch. 3.

use crate::scalar::Real;
use core::ops::{Add, Div, Mul, Neg, Sub};

/// A value `re` and its partial derivatives `du[i]` along N directions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dual<const N: usize> {
    /// The value.
    pub re: f64,
    /// The derivatives.
    pub du: [f64; N],
}

impl<const N: usize> Dual<N> {
    /// A constant: zero derivatives.
    #[inline]
    pub fn constant(re: f64) -> Self {
        Self { re, du: [0.0; N] }
    }

    /// The independent variable number `i`: derivative 1 along direction `i`.
    #[inline]
    pub fn variable(re: f64, i: usize) -> Self {
        let mut du = [0.0; N];
        du[i] = 1.0;
        Self { re, du }
    }

    #[inline]
    fn chain(self, re: f64, d: f64) -> Self {
        Self { re, du: self.du.map(|x| x * d) }
    }
}

impl<const N: usize> Add for Dual<N> {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        Self { re: self.re + o.re, du: core::array::from_fn(|i| self.du[i] + o.du[i]) }
    }
}

impl<const N: usize> Sub for Dual<N> {
    type Output = Self;
    #[inline]
    fn sub(self, o: Self) -> Self {
        Self { re: self.re - o.re, du: core::array::from_fn(|i| self.du[i] - o.du[i]) }
    }
}

#[allow(clippy::suspicious_arithmetic_impl)] // the product rule adds
impl<const N: usize> Mul for Dual<N> {
    type Output = Self;
    #[inline]
    fn mul(self, o: Self) -> Self {
        Self { re: self.re * o.re, du: core::array::from_fn(|i| self.du[i] * o.re + self.re * o.du[i]) }
    }
}

#[allow(clippy::suspicious_arithmetic_impl)] // the quotient rule subtracts
impl<const N: usize> Div for Dual<N> {
    type Output = Self;
    #[inline]
    fn div(self, o: Self) -> Self {
        let inv = 1.0 / o.re;
        let re = self.re * inv;
        Self { re, du: core::array::from_fn(|i| (self.du[i] - re * o.du[i]) * inv) }
    }
}

impl<const N: usize> Neg for Dual<N> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        Self { re: -self.re, du: self.du.map(|x| -x) }
    }
}

impl<const N: usize> Real for Dual<N> {
    #[inline]
    fn cst(x: f64) -> Self {
        Self::constant(x)
    }
    #[inline]
    fn re(self) -> f64 {
        self.re
    }
    #[inline]
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = self.re.sin_cos();
        (self.chain(s, c), self.chain(c, -s))
    }
    #[inline]
    fn tanh(self) -> Self {
        let t = self.re.tanh();
        self.chain(t, 1.0 - t * t)
    }
    #[inline]
    fn exp(self) -> Self {
        let e = self.re.exp();
        self.chain(e, e)
    }
    #[inline]
    fn scale(self, k: f64) -> Self {
        self.chain(self.re * k, k)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivatives_of_a_composite_match_calculus() {
        // f(x, y) = tanh(x·y) / (1 + sin²x) + exp(x − y²) at (0.7, -1.3)
        let (x0, y0) = (0.7, -1.3);
        let x = Dual::<2>::variable(x0, 0);
        let y = Dual::<2>::variable(y0, 1);
        let (s, _) = x.sin_cos();
        let f = (x * y).tanh() / (Dual::cst(1.0) + s * s) + (x - y * y).exp();
        let g = |x: f64, y: f64| (x * y).tanh() / (1.0 + x.sin().powi(2)) + (x - y * y).exp();
        let h = 1e-6;
        let fx = (g(x0 + h, y0) - g(x0 - h, y0)) / (2.0 * h);
        let fy = (g(x0, y0 + h) - g(x0, y0 - h)) / (2.0 * h);
        assert!((f.re - g(x0, y0)).abs() < 1e-15);
        assert!((f.du[0] - fx).abs() < 1e-8, "{} vs {fx}", f.du[0]);
        assert!((f.du[1] - fy).abs() < 1e-8, "{} vs {fy}", f.du[1]);
    }
}
