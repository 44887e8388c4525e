//! The energy-based swing-up of Åström and Furuta ("Swinging up a pendulum by energy
//! control", Automatica 36, 2000), handing over to the LQR near upright with hysteresis.
//!
//! Through a drive (the LQR's [`Lqr::drive`]) the swing-up's torque τ, limited to ±τ_max, is
//! turned into the drive's command by [`Drive::command_for_torque`](crate::Drive::command_for_torque)
//! (i = τ/km for a current command, v = Rm·τ/km + km·θ̇0 for a voltage) and the command, the
//! swing-up's and the LQR's alike, limited to the drive's ±i_max or ±v_max
//! ([`Drive::command_limit`](crate::Drive::command_limit)); τ_max limits the LQR's torque on
//! a torque rig only.

use super::controller::{Controller, saturate};
use super::lqr::{Lqr, wrap_angle};
use crate::drive::DriveKind;
use crate::dynamics::{accelerations, energy, mass_matrix};
use crate::error::ModelError;
use crate::params::Parameters;
use crate::state::{N as N_STATES, OMEGA0, OMEGA1, State, THETA0, THETA1};

/// The settings of the energy-based swing-up and its hand-over to the LQR.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwingUpSettings {
    /// The torque limit τ_max [N·m]: on the swing-up's torque, and on a torque rig on the LQR's
    /// too (through a drive the LQR's command is limited by the drive's command limit).
    pub max_torque: f64,
    /// The arm acceleration limit of the energy law, a_max [rad/s²] (Åström and Furuta's
    /// n·g at the pivot, divided by L0).
    pub max_acceleration: f64,
    /// The energy gain k [rad/(s²·J)]: a = sat(k (E − E0) sign(θ̇1 cos θ1)).
    pub energy_gain: f64,
    /// The energy target E0 \[J\] (0: upright at rest).
    pub target_energy: f64,
    /// The arm's position gain k_θ [1/s²] of the term −k_θ θ0 − k_ω θ̇0 that keeps the arm
    /// from drifting (θ0 wrapped to the nearest turn).
    pub arm_position_gain: f64,
    /// The arm's rate gain k_ω [1/s] of that term.
    pub arm_rate_gain: f64,
    /// The LQR takes over when |θ1| (wrapped) falls below this angle \[rad\].
    pub catch_angle: f64,
    /// The swing-up takes over again when |θ1| (wrapped) exceeds this angle \[rad\]
    /// (above `catch_angle`: the hysteresis).
    pub release_angle: f64,
}

impl SwingUpSettings {
    /// The defaults for the rig with parameters `p` and the torque limit `max_torque` [N·m]:
    /// a_max = 0.3 g / L0 (a few swings, the arm within half a turn), k such that the law
    /// saturates until the energy error is 10 % of the hanging pendulum's 2 m1 g l1, arm gains
    /// k_θ = 2 s⁻², k_ω = 2 s⁻¹, catch at 0.35 rad, release at 0.7 rad.
    pub fn for_rig(p: &Parameters, max_torque: f64) -> SwingUpSettings {
        let max_acceleration = 0.3 * p.g / p.l0;
        let depth = -energy(p, &[0.0, 0.0, core::f64::consts::PI, 0.0]);
        SwingUpSettings {
            max_torque,
            max_acceleration,
            energy_gain: max_acceleration / (0.1 * depth),
            target_energy: 0.0,
            arm_position_gain: 2.0,
            arm_rate_gain: 2.0,
            catch_angle: 0.35,
            release_angle: 0.7,
        }
    }

    fn validate(&self) -> Result<(), ModelError> {
        let positive = [
            ("max_torque", self.max_torque),
            ("max_acceleration", self.max_acceleration),
            ("energy_gain", self.energy_gain),
            ("catch_angle", self.catch_angle),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(ModelError::InvalidSetting { name, value: v, reason: "must be > 0" });
            }
        }
        for (name, v) in [("arm_position_gain", self.arm_position_gain), ("arm_rate_gain", self.arm_rate_gain)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ModelError::InvalidSetting { name, value: v, reason: "must be >= 0" });
            }
        }
        if !self.target_energy.is_finite() {
            return Err(ModelError::InvalidSetting {
                name: "target_energy",
                value: self.target_energy,
                reason: "must be finite",
            });
        }
        if !(self.release_angle.is_finite() && self.release_angle > self.catch_angle) {
            return Err(ModelError::InvalidSetting {
                name: "release_angle",
                value: self.release_angle,
                reason: "must be above catch_angle",
            });
        }
        Ok(())
    }
}

/// The pendulum's energy E = ½ (J1 + m1 l1²) θ̇1² + m1 g l1 (cos θ1 − 1) \[J\] in the state
/// `x`: the model's [`energy`] with the arm at rest (zero upright at rest, −2 m1 g l1 hanging).
pub fn pendulum_energy(p: &Parameters, x: &State) -> f64 {
    let mut pendulum = [0.0; N_STATES];
    pendulum[THETA1] = x[THETA1];
    pendulum[OMEGA1] = x[OMEGA1];
    energy(p, &pendulum)
}

/// The torque τ [N·m] that gives the arm the acceleration `a` [rad/s²] in the state `x`,
/// through the model's dynamics: its θ̈0 is affine in τ, θ̈0(τ) = θ̈0(0) + (M⁻¹)₀₀ τ, with
/// M the model's mass matrix (friction, Coriolis, the pendulum's reaction and the arm's spring
/// and bias where they are on included).
pub fn arm_torque(p: &Parameters, x: &State, a: f64) -> f64 {
    let others = crate::dynamics::arm_torque(p, x[THETA0], 0.0);
    let (free, _) = accelerations(p, x[THETA1], x[OMEGA0], x[OMEGA1], others);
    let per_torque = mass_matrix(p, x[THETA1]).solve(1.0, 0.0).0;
    (a - free) / per_torque
}

/// Åström and Furuta's energy swing-up, handing over to an LQR near upright (with hysteresis).
#[derive(Debug, Clone, PartialEq)]
pub struct SwingUp {
    /// The model's parameters (energy, mass matrix, dynamics).
    pub params: Parameters,
    /// The swing-up's settings.
    pub settings: SwingUpSettings,
    /// The regulator that catches and balances the pendulum.
    pub lqr: Lqr,
    /// Whether the LQR acts (set when |θ1| < catch_angle, cleared when |θ1| > release_angle).
    balancing: bool,
}

impl SwingUp {
    /// A swing-up for the model with parameters `p` handing over to `lqr`, starting in the
    /// swing-up mode.
    ///
    /// # Errors
    /// [`ModelError::InvalidSetting`] for settings out of range (a limit, gain or angle
    /// not positive, the release angle not above the catch angle);
    /// [`ModelError::InvalidParameter`] for invalid parameters.
    pub fn new(p: &Parameters, settings: SwingUpSettings, lqr: Lqr) -> Result<SwingUp, ModelError> {
        p.validate()?;
        settings.validate()?;
        Ok(SwingUp { params: *p, settings, lqr, balancing: false })
    }

    /// The arm acceleration a [rad/s²] of the energy law with the arm term, in the state `x`:
    /// sat_{a_max}(k (E − E0) sign(θ̇1 cos θ1)) − k_θ θ0 − k_ω θ̇0. At exact rest the sign is
    /// taken as +1, so the law starts the pendulum itself (the kick) with a full push.
    pub fn arm_acceleration(&self, x: &State) -> f64 {
        let s = &self.settings;
        let e = pendulum_energy(&self.params, x) - s.target_energy;
        let sign = if x[OMEGA1] * x[THETA1].cos() >= 0.0 { 1.0 } else { -1.0 };
        let pump = (s.energy_gain * e * sign).clamp(-s.max_acceleration, s.max_acceleration);
        pump - s.arm_position_gain * wrap_angle(x[THETA0]) - s.arm_rate_gain * x[OMEGA0]
    }
}

impl SwingUp {
    /// The limit of the input: τ_max [N·m] on a torque rig, the drive's command limit through a drive.
    fn input_limit(&self) -> f64 {
        match self.lqr.drive.kind {
            DriveKind::Torque => self.settings.max_torque,
            _ => self.lqr.drive.command_limit(),
        }
    }
}

impl Controller for SwingUp {
    fn input(&mut self, x: &State) -> f64 {
        let off = wrap_angle(x[THETA1]).abs();
        if self.balancing && off > self.settings.release_angle {
            self.balancing = false;
        } else if !self.balancing && off < self.settings.catch_angle {
            self.balancing = true;
        }
        let u = if self.balancing {
            self.lqr.input(x)
        } else {
            let tau = saturate(arm_torque(&self.params, x, self.arm_acceleration(x)), self.settings.max_torque);
            self.lqr.drive.command_for_torque(tau, x[OMEGA0])
        };
        saturate(u, self.input_limit())
    }

    fn limit(&self) -> f64 {
        self.input_limit()
    }

    fn balancing(&self) -> bool {
        self.balancing
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::lqr::tests::with_friction;
    use crate::control::lqr::{Balance, LqrWeights};
    use crate::dynamics::state_derivative;
    use crate::params::table1;

    /// The torque that arm_torque asks for gives the arm that acceleration in the model.
    #[test]
    fn arm_torque_makes_the_asked_acceleration() {
        let p = with_friction();
        for x in [[0.3, 2.0, 2.5, -3.0], [-1.0, -8.0, 0.4, 5.0], [0.0, 0.0, core::f64::consts::PI, 0.0]] {
            for a in [-120.0, 0.0, 35.0] {
                let tau = arm_torque(&p, &x, a);
                let got = state_derivative(&p, &x, tau)[OMEGA0];
                assert!((got - a).abs() <= 1e-9 * a.abs().max(1.0), "{got} vs {a}");
            }
        }
    }

    /// The energy law raises the pendulum's energy while it pumps: dE/dt > 0 below the
    /// target (with the arm term off and no friction, dE/dt = −m1 L0 l1 cos θ1 θ̇1 θ̈0 plus
    /// the arm's centrifugal share, which is zero with the arm at rest).
    #[test]
    fn the_energy_law_pumps_energy_in() {
        let p = table1();
        let lqr = Lqr::design(&p, &LqrWeights::default(), 1e-3).unwrap();
        let settings =
            SwingUpSettings { arm_position_gain: 0.0, arm_rate_gain: 0.0, ..SwingUpSettings::for_rig(&p, 10.0) };
        let mut c = SwingUp::new(&p, settings, lqr).unwrap();
        for x in [[0.0, 0.0, 2.5, 1.0], [0.0, 0.0, 2.5, -1.0], [0.0, 0.0, -2.0, 3.0], [0.0, 0.0, 3.0, 0.0]] {
            let tau = c.input(&x);
            let d = state_derivative(&p, &x, tau);
            let h = 1e-6;
            let e = |s: f64| pendulum_energy(&p, &core::array::from_fn(|i| x[i] + s * d[i]));
            let rate = (e(h) - e(-h)) / (2.0 * h);
            if x[OMEGA1] == 0.0 {
                // At rest dE/dt = 0 whatever the torque: the law kicks with the full push.
                let a = c.arm_acceleration(&x);
                assert!((a.abs() - settings.max_acceleration).abs() <= 1e-12 * a.abs(), "{x:?}: kick {a}");
                assert!(tau != 0.0, "{x:?}");
            } else {
                assert!(rate > 0.0, "{x:?}: dE/dt = {rate}");
            }
            assert!(!c.balancing());
        }
    }

    #[test]
    fn hand_over_has_hysteresis() {
        let p = table1();
        let lqr = Lqr::design(&p, &LqrWeights::default(), 1e-3).unwrap();
        let s = SwingUpSettings::for_rig(&p, 0.2);
        let mut c = SwingUp::new(&p, s, lqr).unwrap();
        let at = |theta1: f64| [0.0, 0.0, theta1, 0.0];
        c.input(&at(0.5 * (s.catch_angle + s.release_angle)));
        assert!(!c.balancing(), "between the angles, swinging up stays swinging up");
        c.input(&at(2.0 * core::f64::consts::PI - 0.5 * s.catch_angle));
        assert!(c.balancing(), "within the catch angle (one turn on) the LQR takes over");
        c.input(&at(0.5 * (s.catch_angle + s.release_angle)));
        assert!(c.balancing(), "between the angles, balancing stays balancing");
        c.input(&at(-1.1 * s.release_angle));
        assert!(!c.balancing(), "beyond the release angle the swing-up takes over again");
    }

    #[test]
    fn torque_is_saturated() {
        let p = with_friction();
        let lqr = Lqr::design(&p, &LqrWeights::default(), 1e-3).unwrap();
        let mut c = SwingUp::new(&p, SwingUpSettings::for_rig(&p, 0.05), lqr.clone()).unwrap();
        let mut b = Balance { lqr, limit: 0.05 };
        for x in [[0.0, 0.0, core::f64::consts::PI, 0.0], [0.0, 30.0, 0.2, 5.0], [2.0, -30.0, 1.0, -9.0]] {
            assert!(c.input(&x).abs() <= 0.05);
            assert!(b.input(&x).abs() <= 0.05);
        }
    }
}
