//! The scalar type the dynamics are generic over.

use core::ops::{Add, Div, Mul, Neg, Sub};

/// A real scalar: `f64`, or a dual number carrying derivatives.
///
/// The dynamics only need field arithmetic and `sin`, `cos`, `tanh`, `exp`; a
/// forward-mode dual number that implements this trait gets exact derivatives
/// of everything the model computes.
pub trait Real:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + Neg<Output = Self>
{
    /// A constant (zero derivative).
    fn cst(x: f64) -> Self;
    /// The value, without derivatives.
    fn re(self) -> f64;
    /// Sine and cosine at once.
    fn sin_cos(self) -> (Self, Self);
    /// Hyperbolic tangent.
    fn tanh(self) -> Self;
    /// Exponential (the Stribeck law's fall from static to Coulomb friction).
    fn exp(self) -> Self;
    /// Multiplication by a constant.
    #[inline]
    fn scale(self, k: f64) -> Self {
        self * Self::cst(k)
    }
}

impl Real for f64 {
    #[inline]
    fn cst(x: f64) -> Self {
        x
    }
    #[inline]
    fn re(self) -> f64 {
        self
    }
    #[inline]
    fn sin_cos(self) -> (Self, Self) {
        f64::sin_cos(self)
    }
    #[inline]
    fn tanh(self) -> Self {
        f64::tanh(self)
    }
    #[inline]
    fn exp(self) -> Self {
        f64::exp(self)
    }
    #[inline]
    fn scale(self, k: f64) -> Self {
        self * k
    }
}
