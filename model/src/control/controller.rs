//! What the closed loop samples: a controller that, given the measured state, holds an input
//! until its next sample.

use crate::drive::{Drive, LOOP_INITIAL_CURRENT};
use crate::state::State;

/// A controller sampled in the loop: given the measured state, the input to hold until its
/// next sample.
pub trait Controller {
    /// The model's input u to hold from now until the next sample, for the state `x`
    /// (θ0 \[rad\], θ̇0 [rad/s], θ1 \[rad\], θ̇1 [rad/s]): the torque τ [N·m] on a torque rig,
    /// the drive's command (current command \[A\], voltage \[V\]) through a drive.
    fn input(&mut self, x: &State) -> f64;
    /// The limit |u| ≤ this the controller holds its input to (in u's unit; may be infinite).
    fn limit(&self) -> f64;
    /// Whether the controller is balancing the pendulum (the LQR acts) after its last sample.
    fn balancing(&self) -> bool;
}

/// The input `u` clamped to ±`max` (same unit).
pub(super) fn saturate(u: f64, max: f64) -> f64 {
    u.clamp(-max, max)
}

/// A controller that asks for a motor current, in front of a current loop of finite bandwidth
/// (wc > 0): each sample it sends the command that brings the loop's current to the current
/// `inner` asks for by the next sample (the inverse of the loop's closed form over one period,
/// u = (i* − e·i)/(1 − e) with e = e^{−wc·h}), limited to ±i_max. The loop's current i is
/// predicted by the drive's own closed form ([`Drive::loop_current`]), from rest at the first
/// sample: the loop is a filter of the command alone, so the prediction needs no measurement.
/// Without it a quasi-static design lags by the loop's time constant 1/wc (5 ms at 200 rad/s),
/// which loses the balance of Table I's pendulum.
#[derive(Debug, Clone, PartialEq)]
pub struct ThroughCurrentLoop<C> {
    /// The controller asking for the current \[A\] (designed on the ideal loop).
    pub inner: C,
    /// The current drive with its loop (wc [rad/s] > 0, i_max \[A\]).
    pub drive: Drive,
    /// The controller's sample period h \[s\].
    pub period: f64,
    /// The loop's predicted current i \[A\] now.
    current: f64,
}

impl<C> ThroughCurrentLoop<C> {
    /// `inner` in front of `drive`'s current loop, sampled every `period` \[s\], the loop at rest.
    pub fn new(inner: C, drive: Drive, period: f64) -> Self {
        ThroughCurrentLoop { inner, drive, period, current: LOOP_INITIAL_CURRENT }
    }
}

impl<C: Controller> Controller for ThroughCurrentLoop<C> {
    fn input(&mut self, x: &State) -> f64 {
        let target = self.inner.input(x);
        let e = self.drive.loop_decay(self.period);
        let u = saturate((target - e * self.current) / (1.0 - e), self.limit());
        self.current = self.drive.loop_current(self.current, u, self.period);
        u
    }

    fn limit(&self) -> f64 {
        self.drive.command_limit()
    }

    fn balancing(&self) -> bool {
        self.inner.balancing()
    }
}
