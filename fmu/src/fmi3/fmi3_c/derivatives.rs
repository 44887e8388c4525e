//! The FMI 3.0 directional and adjoint derivatives, exact by the model's dual numbers.

use crate::fmi3::boundary::{self, Derivative3};
use crate::fmi3::types::*;

/// `fmi3GetDirectionalDerivative`: `sensitivity[i]` = Σ_j ∂unknown_i/∂known_j · `seed[j]`,
/// exact, by the model's dual numbers; knowns the input τ \[N·m\] and the states
/// (θ \[rad\], ω \[rad/s\]), unknowns der(...) and the Float64 outputs, each sensitivity in
/// the unknown's unit per the seed's known unit. `nSeed` = `nKnowns`, `nSensitivity` = `nUnknowns`.
///
/// # Safety
/// `instance` from an fmi3Instantiate function; each array valid for its length.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
    instance: Fmi3Instance,
    unknowns: *const Fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const Fmi3ValueReference,
    nKnowns: usize,
    seed: *const Fmi3Float64,
    nSeed: usize,
    sensitivity: *mut Fmi3Float64,
    nSensitivity: usize,
) -> Fmi3Status {
    let a = Derivative3 {
        adjoint: false,
        unknowns,
        n_unknowns: nUnknowns,
        knowns,
        n_knowns: nKnowns,
        seed,
        n_seed: nSeed,
        sensitivity,
        n_sensitivity: nSensitivity,
    };
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::derivative(instance, &a) }
}

/// `fmi3GetAdjointDerivative`: the transposed Jacobian of [`fmi3GetDirectionalDerivative`]
/// applied to `seed`; `nSeed` = `nUnknowns`, `nSensitivity` = `nKnowns`.
///
/// # Safety
/// `instance` from an fmi3Instantiate function; each array valid for its length.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetAdjointDerivative(
    instance: Fmi3Instance,
    unknowns: *const Fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const Fmi3ValueReference,
    nKnowns: usize,
    seed: *const Fmi3Float64,
    nSeed: usize,
    sensitivity: *mut Fmi3Float64,
    nSensitivity: usize,
) -> Fmi3Status {
    let a = Derivative3 {
        adjoint: true,
        unknowns,
        n_unknowns: nUnknowns,
        knowns,
        n_knowns: nKnowns,
        seed,
        n_seed: nSeed,
        sensitivity,
        n_sensitivity: nSensitivity,
    };
    // SAFETY: the caller's contract is the helper's.
    unsafe { boundary::derivative(instance, &a) }
}
