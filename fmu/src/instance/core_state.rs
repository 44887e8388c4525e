//! The dynamic state of an instance and its invariants: what fmi2GetFMUstate
//! captures and fmi2SetFMUstate / fmi2DeSerializeFMUstate must check.

use crate::error::FmiError;
use crate::mode::{Interface, Mode};
use crate::variables::Structure;
use crate::variables::{DEFAULT_CPR, DEFAULT_ENCODER_PERIOD, DEFAULT_STATE, ENCODERS};
use furuta_model::state::N_JOINTS;
use furuta_model::{DormandPrince, Drive, LOOP_INITIAL_CURRENT, Parameters, State, Tolerances};

/// Relative tolerance for comparing times: a communication point within
/// 1e-9·|t| s of the instance's time is that time. Relative only: an absolute
/// floor would swallow whole communication steps near t = 0 (a 1e-12 s step
/// past the stop time would pass as a step of length zero).
pub(super) const TIME_EPS: f64 = 1e-9;

pub(super) fn time_close(a: f64, b: f64) -> bool {
    (a - b).abs() <= TIME_EPS * a.abs().max(b.abs())
}

/// The first encoder sample k·T (k an integer) strictly after time `t` \[s\], for the sampling
/// period `period` T \[s\] (> 0); a sample within [`TIME_EPS`]·|t| of `t` is `t`'s own. `None` where
/// k·T no longer grows past `t` (|t|/T beyond 2⁵³).
pub(super) fn next_sample_after(t: f64, period: f64) -> Option<f64> {
    let k = (t / period).floor();
    [k + 1.0, k + 2.0].into_iter().map(|k| k * period).find(|&s| s.is_finite() && s > t && !time_close(s, t))
}

/// The dynamic state of an instance: everything fmi2GetFMUstate captures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Core {
    /// State-machine mode.
    pub mode: Mode,
    /// Model parameters.
    pub params: Parameters,
    /// Encoder resolutions [counts per revolution], one encoder per joint.
    pub cpr: [i32; N_JOINTS],
    /// State x = (θ0 \[rad\], θ̇0 [rad/s], θ1 \[rad\], θ̇1 [rad/s]).
    pub x: State,
    /// The input u: motor torque τ [N·m] (torque FMU), current command [A] or voltage [V] (drive FMUs).
    pub tau: f64,
    /// The drive between the input and the arm, with its parameters (km, Rm, Lm, wc, i_max, v_max).
    pub drive: Drive,
    /// Motor current i \[A\]: the fifth continuous state of an FMU whose drive has one (wc > 0
    /// or Lm > 0, [`Core::structure`]); [`LOOP_INITIAL_CURRENT`] and unused in the others.
    pub current: f64,
    /// Current time \[s\].
    pub time: f64,
    /// Start time from fmi2SetupExperiment \[s\].
    pub start_time: f64,
    /// Stop time from fmi2SetupExperiment, if defined \[s\].
    pub stop_time: Option<f64>,
    /// Tolerance from fmi2SetupExperiment, if defined.
    pub tolerance: Option<f64>,
    /// The adaptive integrator, with its step-size estimate.
    pub integrator: DormandPrince,
    /// Time at which the current run of equal communication steps began \[s\].
    pub grid_origin: f64,
    /// Communication steps taken since `grid_origin`.
    pub grid_steps: u64,
    /// Communication step size of the current run \[s\] (0 before the first step).
    pub grid_step: f64,
    /// End of the last successfully completed communication step \[s\].
    pub last_successful_time: f64,
    /// Sampling period of the encoders in Model Exchange T_enc \[s\] (> 0): the counts are
    /// sampled at the time events t = k·T_enc.
    pub encoder_period: f64,
    /// The angles (θ0, θ1) \[rad\] at the last encoder sample in Model Exchange: the counts
    /// read between events are ⌊θ·4·cpr/(2π)⌋ of these.
    pub sampled: [f64; N_JOINTS],
    /// The next encoder sample, the next time event of Model Exchange \[s\] (`None` before
    /// initialization, or where k·T_enc no longer grows past the time).
    pub next_sample: Option<f64>,
    /// Time of the last entry into event mode, initialization's included \[s\]: Model
    /// Exchange's time may not go back before it (FMI 3.0 fmi3SetTime).
    pub event_time: f64,
    /// Times of the second-last and the last fmi2CompletedIntegratorStep \[s\] (the start
    /// time before there are any): Model Exchange's time may not go back before the first.
    pub step_times: [f64; 2],
}

impl Core {
    /// A freshly instantiated core with parameters `params`.
    pub fn new(params: Parameters) -> Self {
        Self {
            mode: Mode::Instantiated,
            params,
            cpr: DEFAULT_CPR,
            x: DEFAULT_STATE,
            tau: 0.0,
            drive: Drive::TORQUE,
            current: LOOP_INITIAL_CURRENT,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            tolerance: None,
            integrator: DormandPrince::new(Tolerances::default()),
            grid_origin: 0.0,
            grid_steps: 0,
            grid_step: 0.0,
            last_successful_time: 0.0,
            encoder_period: DEFAULT_ENCODER_PERIOD,
            sampled: [0.0; N_JOINTS],
            next_sample: None,
            event_time: 0.0,
            step_times: [0.0; 2],
        }
    }

    /// A freshly instantiated core with the parameters and encoder resolutions of `defaults`.
    pub fn with_defaults(defaults: &crate::variables::Defaults) -> Self {
        Self { cpr: defaults.cpr, drive: defaults.drive, ..Self::new(defaults.parameters) }
    }

    /// Samples the encoders (Model Exchange, at a time event or at initialization): the angles
    /// now become the counts' until the next sample, and the next sample time follows.
    pub(super) fn sample_encoders(&mut self) {
        self.sampled = core::array::from_fn(|j| self.x[furuta_model::state::angle(j)]);
        self.next_sample = next_sample_after(self.time, self.encoder_period);
    }

    /// The structure of the FMU this core belongs to: its drive, and whether the motor current
    /// is a state.
    #[inline]
    pub fn structure(&self) -> Structure {
        Structure::from(&self.drive)
    }

    /// The state with the motor current, (θ0, θ̇0, θ1, θ̇1, i).
    #[inline]
    pub fn state_with_current(&self) -> furuta_model::StateWithCurrent {
        furuta_model::state::join(&self.x, self.current)
    }

    /// Checks the invariants every core must satisfy (used on deserialized bytes).
    ///
    /// # Errors
    /// The first violated invariant.
    pub fn validate(&self) -> Result<(), FmiError> {
        self.params.validate()?;
        self.drive.validate_with_current()?;
        for (i, &c) in self.cpr.iter().enumerate() {
            if c <= 0 {
                return Err(FmiError::InvalidCpr { name: ENCODERS[i].cpr, value: c });
            }
        }
        let reals = [
            self.tau,
            self.current,
            self.time,
            self.start_time,
            self.grid_origin,
            self.grid_step,
            self.last_successful_time,
            self.encoder_period,
            self.event_time,
            self.step_times[0],
            self.step_times[1],
            self.next_sample.unwrap_or(0.0),
        ];
        if !self.x.iter().chain(&reals).chain(&self.sampled).all(|v| v.is_finite()) {
            return Err(FmiError::InvalidSetting {
                name: "FMU state",
                value: f64::NAN,
                reason: "holds a non-finite value",
            });
        }
        if !(self.encoder_period > 0.0) {
            return Err(FmiError::InvalidSetting {
                name: "encoder_period",
                value: self.encoder_period,
                reason: "must be > 0",
            });
        }
        if let Some(tol) = self.tolerance {
            Tolerances::uniform(tol)?;
        }
        if let Some(stop) = self.stop_time {
            if !stop.is_finite() {
                return Err(FmiError::InvalidSetting { name: "stopTime", value: f64::NAN, reason: "must be finite" });
            }
            // In Model Exchange the importer's solver sets the time (fmi2SetTime) and may look past the stop time.
            let past_stop = self.time > stop && !time_close(self.time, stop);
            if stop < self.start_time || (past_stop && self.mode.interface() != Some(Interface::ModelExchange)) {
                return Err(FmiError::InvalidSetting {
                    name: "stopTime",
                    value: stop,
                    reason: "lies before the start or the current time",
                });
            }
        }
        let grid_end = self.grid_origin + self.grid_steps as f64 * self.grid_step;
        if self.grid_steps > 0 && !time_close(grid_end, self.time) {
            return Err(FmiError::InvalidSetting {
                name: "FMU state",
                value: grid_end,
                reason: "communication step grid does not end at the time",
            });
        }
        Ok(())
    }
}
