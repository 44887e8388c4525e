//! A forward-mode dual number along one direction, for fmi2GetDirectionalDerivative.
//!
//! The model's dynamics and energy are generic over [`Real`]; evaluated in
//! [`Dual`] with the importer's seed as the derivative part of the knowns, they
//! give the directional derivative exactly (to rounding), not by differences
//! (Griewank & Walther, *Evaluating Derivatives*, 2nd ed., ch. 3). One direction
//! is all a seeded directional derivative needs; the identification crate keeps
//! its own many-direction dual, which the FMU does not depend on.

use core::ops::{Add, Div, Mul, Neg, Sub};
use furuta_model::Real;

/// A value `re` and its derivative `du` along the seeded direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Dual {
    /// The value.
    pub re: f64,
    /// The derivative along the seed.
    pub du: f64,
}

impl Dual {
    /// A value with derivative `du` along the seed.
    pub fn new(re: f64, du: f64) -> Self {
        Self { re, du }
    }
}

impl Add for Dual {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        Self { re: self.re + o.re, du: self.du + o.du }
    }
}

impl Sub for Dual {
    type Output = Self;
    #[inline]
    fn sub(self, o: Self) -> Self {
        Self { re: self.re - o.re, du: self.du - o.du }
    }
}

impl Mul for Dual {
    type Output = Self;
    #[inline]
    fn mul(self, o: Self) -> Self {
        Self { re: self.re * o.re, du: self.du * o.re + self.re * o.du }
    }
}

impl Div for Dual {
    type Output = Self;
    #[inline]
    fn div(self, o: Self) -> Self {
        let q = self.re / o.re;
        Self { re: q, du: (self.du - q * o.du) / o.re }
    }
}

impl Neg for Dual {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        Self { re: -self.re, du: -self.du }
    }
}

impl Real for Dual {
    #[inline]
    fn cst(x: f64) -> Self {
        Self { re: x, du: 0.0 }
    }
    #[inline]
    fn re(self) -> f64 {
        self.re
    }
    #[inline]
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = self.re.sin_cos();
        (Self { re: s, du: self.du * c }, Self { re: c, du: -self.du * s })
    }
    #[inline]
    fn tanh(self) -> Self {
        let t = self.re.tanh();
        Self { re: t, du: self.du * (1.0 - t * t) }
    }
    #[inline]
    fn scale(self, k: f64) -> Self {
        Self { re: self.re * k, du: self.du * k }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rules_match_central_differences() {
        let f = |x: Dual| {
            let (s, c) = x.sin_cos();
            (s * x + c.scale(3.0)) / (x * x + Dual::cst(1.0)) - x.tanh()
        };
        let fx = |x: f64| (x.sin() * x + 3.0 * x.cos()) / (x * x + 1.0) - x.tanh();
        for x in [-2.0, -0.3, 0.0, 0.7, 4.0] {
            let d = f(Dual::new(x, 1.0));
            let h = 1e-6;
            let fd = (fx(x + h) - fx(x - h)) / (2.0 * h);
            assert_eq!(d.re, fx(x));
            assert!((d.du - fd).abs() < 1e-8 * (1.0 + fd.abs()), "{x}: {} vs {fd}", d.du);
        }
    }
}
