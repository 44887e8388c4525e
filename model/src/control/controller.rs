//! What the closed loop samples: a controller that, given the measured state, holds a torque
//! until its next sample.

use crate::state::State;

/// A controller sampled in the loop: given the measured state, the torque to hold until its
/// next sample.
pub trait Controller {
    /// The torque τ [N·m] to hold from now until the next sample, for the state `x`
    /// (θ0 \[rad\], θ̇0 [rad/s], θ1 \[rad\], θ̇1 [rad/s]).
    fn torque(&mut self, x: &State) -> f64;
    /// Whether the controller is balancing the pendulum (the LQR acts) after its last sample.
    fn balancing(&self) -> bool;
}

/// The torque `tau` [N·m] clamped to ±`max` [N·m].
pub(super) fn saturate(tau: f64, max: f64) -> f64 {
    tau.clamp(-max, max)
}
