//! Stage 1: the base parameters by ordinary least squares, solved by SVD.
//!
//! The columns of Φ are first scaled to unit norm (their units differ: rad/s²,
//! rad/s, 1), so that the singular values, the numerical rank and the
//! condition number describe the excitation rather than the choice of units.
//! Directions whose scaled singular value is below
//! [`LsqSettings::rank_tolerance`] times the largest, and columns that are
//! zero, are *not excited*: the solution is the minimum-norm one, and the
//! parameters those directions involve are reported as not identifiable,
//! never as numbers. Standard errors are σ²(ΦᵀΦ)⁻¹ on the excited subspace,
//! with σ² the residual variance.
//!
//! With m1, L0 and g known the physical values follow: l1 = p5/(m1 g),
//! I0 = p1 − m1L0², J1 = p4 − m1l1²; p2 and p3 predict l1 again and are
//! reported as consistency checks.
//!
//! The module is in three parts: the solve itself (`solve`), the physical reading of its base
//! parameters with its checks (`physical`: physical values, identifiability, status, the p2/p3
//! consistency checks) and the pendulum's zero offset from the regression (`offset`).

mod offset;
mod physical;
mod solve;
#[cfg(test)]
mod tests;

pub use offset::{OffsetEstimate, refined_theta1_offsets, theta1_offsets};
pub use physical::{
    Implausible, L1_SPREAD_RATIO, L1_SPREAD_SIGMAS, L1Estimate, PHYSICAL_FITTED, Physical, SIGN_SIGMAS,
    fixed_base_parameters,
};
pub(crate) use solve::correlation;
pub use solve::{Direction, LeastSquares, LsqSettings, POOR_FIT_EXPLAINED, solve, solve_with};
