//! The rig's limits on a design's simulated response: the [`Limits`] a design keeps, the
//! extremes a response [`Reached`], the limits it breaks, and the room it leaves.

use core::f64::consts::PI;
use furuta_model::state::{OMEGA0, THETA0, THETA1};
use furuta_model::{DriveKind, State};

/// Fraction of the response limits (arm speed, arm range, pendulum swing) a design uses [1].
pub const LIMIT_MARGIN: f64 = 0.9;

/// The arm counts as held by its Coulomb friction below this multiple of the friction law's
/// velocity scale ε, |θ̇0| < `HELD_SPEED`·ε [1]: there fc0·tanh(θ̇0/ε) is far from its
/// saturation and the arm sticks and slips. Its encoder then shows the same count over many
/// samples (at 2ε = 0.02 rad/s a 500-line encoder's step of 3.1 mrad takes 157 ms), so the
/// quantisation error is one error held over them, where the bound counts a new error of
/// variance Δ²/12 at every sample and so overstates what those samples tell (the estimator
/// weighs such a run as at most [`crate::oe::RUN_SAMPLES`] samples).
pub const HELD_SPEED: f64 = 2.0;

/// The unit of the input of a rig with a drive of `kind`, for reports: N·m (where
/// [`DriveKind::input_unit`] spells FMI's N.m), A or V.
pub fn input_unit(kind: DriveKind) -> &'static str {
    if kind == DriveKind::Torque { "N·m" } else { kind.input_unit() }
}

/// The command-line option that limits the input of a rig with a drive of `kind`:
/// `max-torque` (the torque drive) or `max-command` (a drive's current command or voltage).
pub fn input_limit_option(kind: DriveKind) -> &'static str {
    if kind == DriveKind::Torque { "max-torque" } else { "max-command" }
}

/// The rig's limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Largest input magnitude |u|: the torque [N·m], or a drive's current command [A] or
    /// voltage [V].
    pub max_input: f64,
    /// Largest arm speed |θ̇0| [rad/s].
    pub max_arm_speed: f64,
    /// The arm's range [θ0 min, θ0 max] [rad], around its start at 0.
    pub arm_range: [f64; 2],
    /// Keep the pendulum from swinging over the top (|θ1 − π| < π).
    pub keep_hanging: bool,
}

/// The extremes of a simulated response.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reached {
    /// Largest input magnitude [N·m, or the drive's A or V].
    pub peak_input: f64,
    /// Root-mean-square input over the log's samples [N·m, or the drive's A or V].
    pub rms_input: f64,
    /// Largest arm speed |θ̇0| [rad/s].
    pub peak_arm_speed: f64,
    /// Smallest and largest arm angle θ0 [rad].
    pub arm: [f64; 2],
    /// Largest swing of the pendulum from hanging, |θ1 − π| [rad].
    pub peak_swing: f64,
    /// Whether the pendulum went over the top (|θ1 − π| ≥ π at a sample).
    pub over_the_top: bool,
    /// Fraction of the samples at which the arm is held by its friction, |θ̇0| below the
    /// speed given to [`Reached::of`] [1].
    pub held: f64,
}

impl Reached {
    /// The extremes of the states `x` and the inputs `u` [N·m, A or V] (one per sample, or one fewer),
    /// the arm counted as held below `held_speed` [rad/s].
    pub fn of(x: &[State], u: &[f64], held_speed: f64) -> Self {
        let peak_input = u.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let rms_input = if u.is_empty() { 0.0 } else { (u.iter().map(|v| v * v).sum::<f64>() / u.len() as f64).sqrt() };
        let mut r = Reached {
            peak_input,
            rms_input,
            peak_arm_speed: 0.0,
            arm: [f64::INFINITY, f64::NEG_INFINITY],
            peak_swing: 0.0,
            over_the_top: false,
            held: 0.0,
        };
        let mut held = 0usize;
        for s in x {
            held += usize::from(s[OMEGA0].abs() < held_speed);
            r.peak_arm_speed = r.peak_arm_speed.max(s[OMEGA0].abs());
            r.arm = [r.arm[0].min(s[THETA0]), r.arm[1].max(s[THETA0])];
            r.peak_swing = r.peak_swing.max((s[THETA1] - PI).abs());
        }
        r.over_the_top = r.peak_swing >= PI;
        r.held = if x.is_empty() { 0.0 } else { held as f64 / x.len() as f64 };
        r
    }

    /// The limits `limits` of a rig with a drive of `kind` this response breaks, in words
    /// (none: it keeps them all).
    pub fn violations(&self, limits: &Limits, kind: DriveKind) -> Vec<String> {
        let mut v = Vec::new();
        if self.peak_input > limits.max_input * (1.0 + 1e-12) {
            v.push(format!(
                "peak input {:.4} {} above --{} {}",
                self.peak_input,
                input_unit(kind),
                input_limit_option(kind),
                limits.max_input
            ));
        }
        if self.peak_arm_speed > limits.max_arm_speed {
            v.push(format!(
                "arm speed {:.3} rad/s above --max-arm-speed {}",
                self.peak_arm_speed, limits.max_arm_speed
            ));
        }
        if self.arm[0] < limits.arm_range[0] || self.arm[1] > limits.arm_range[1] {
            v.push(format!(
                "arm angle [{:.3}, {:.3}] rad outside --arm-range {},{}",
                self.arm[0], self.arm[1], limits.arm_range[0], limits.arm_range[1]
            ));
        }
        if limits.keep_hanging && self.over_the_top {
            v.push("the pendulum went over the top (--keep-hanging)".into());
        }
        v
    }

    /// The held-arm limit `max_held` [1] this response breaks, in words (none: it keeps it).
    pub fn held_violation(&self, max_held: Option<f64>) -> Option<String> {
        max_held.filter(|&m| self.held > m).map(|m| {
            format!(
                "arm held (|θ̇0| < {HELD_SPEED} ε) at {:.1} % of the samples, above --max-held {m}",
                100.0 * self.held
            )
        })
    }

    /// min over the response limits of limit·margin / reached: ≥ 1 when the response keeps
    /// `margin` [1] of every limit.
    pub(super) fn room(&self, limits: &Limits, margin: f64) -> f64 {
        let ratio = |limit: f64, reached: f64| if reached > 0.0 { margin * limit / reached } else { f64::INFINITY };
        let mut r = ratio(limits.max_arm_speed, self.peak_arm_speed);
        r = r.min(ratio(limits.arm_range[1], self.arm[1].max(0.0)));
        r = r.min(ratio(-limits.arm_range[0], (-self.arm[0]).max(0.0)));
        if limits.keep_hanging {
            r = r.min(ratio(PI, self.peak_swing));
        }
        r
    }
}
