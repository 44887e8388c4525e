//! Stepping: fmi2DoStep over the model's integrator, and the Co-Simulation
//! status inquiries about the last step.

use super::core_state::{TIME_EPS, time_close};
use super::lifecycle::Instance;
use crate::error::FmiError;
use crate::mode::{Interface, Mode};
use crate::status::Status;
use furuta_model::state;
use furuta_model::{DriveKind, advance_state_with_current, advance_with_current, driven_derivative, state_derivative};

impl Instance {
    /// fmi2DoStep: integrates from the current time over one communication step
    /// of `h` \[s\] with the input held constant, the motor current with the mechanics where it
    /// is a state. Allocates nothing on success.
    ///
    /// The end time is computed as origin + n·h over a run of equal steps, so
    /// that a long run of 1 ms steps lands on k·1 ms without accumulating
    /// rounding; a step whose end lies past the stop time is refused.
    ///
    /// # Errors
    /// Wrong mode; a non-positive or non-finite `h`; `current` not the
    /// instance's time; a step past the stop time (all fmi2Error, nothing
    /// changes); the integrator failing (fmi2Discard, see the module doc).
    pub fn do_step(&mut self, current: f64, h: f64) -> Result<(), FmiError> {
        self.require_interface("fmi2DoStep", Interface::CoSimulation)?;
        self.require("fmi2DoStep", &[Mode::StepComplete])?;
        let c = &mut self.core;
        if !(h.is_finite() && h > 0.0) {
            return Err(FmiError::InvalidSetting {
                name: "communicationStepSize",
                value: h,
                reason: "must be > 0 and finite",
            });
        }
        if !(current.is_finite() && time_close(current, c.time)) {
            return Err(FmiError::CommunicationPoint { expected: c.time, got: current });
        }
        let same_step = c.grid_steps > 0 && (h - c.grid_step).abs() <= TIME_EPS * c.grid_step;
        let next = c.grid_steps.checked_add(1).filter(|_| same_step);
        let (origin, steps, step) = match next {
            Some(n) => (c.grid_origin, n, c.grid_step),
            None => (c.time, 1, h),
        };
        let mut end = origin + steps as f64 * step;
        if let Some(stop) = c.stop_time {
            if end > stop && !time_close(end, stop) {
                return Err(FmiError::PastStopTime { end, stop });
            }
            end = end.min(stop);
        }
        let (p, u) = (c.params, c.tau);
        let mut x = c.x;
        let mut current = c.current;
        // The torque drive's right-hand side without the drive in it: the step of a torque FMU
        // stays the model's own (through the drive, criterion's `fmi2DoStep 1 ms` took 376 ns
        // instead of 257 ns).
        let stepped = match c.drive.kind {
            DriveKind::Torque => c.integrator.integrate(|x| state_derivative(&p, x, u), &mut x, c.time, end),
            _ if !c.drive.has_current_state() => {
                let drive = c.drive;
                c.integrator.integrate(|x| driven_derivative(&p, &drive, x, u), &mut x, c.time, end)
            }
            // A current loop of bandwidth wc > 0: the model's closed form of the loop's current
            // (exact under the held command) drives the mechanics.
            _ if c.drive.has_current_loop() => {
                let drive = c.drive;
                let hold = furuta_model::Hold { t0: c.time, t1: end, u };
                advance_with_current(&mut c.integrator, &p, &drive, &mut x, &mut current, hold)
            }
            // A motor with inductance Lm > 0: the five states (θ0, θ̇0, θ1, θ̇1, i) together.
            _ => {
                let drive = c.drive;
                let mut y = c.state_with_current();
                let hold = furuta_model::Hold { t0: c.time, t1: end, u };
                let r = advance_state_with_current(&mut c.integrator, &p, &drive, &mut y, hold);
                (x, current) = state::split(&y);
                r
            }
        };
        match stepped {
            Ok(()) => {
                c.x = x;
                c.current = current;
                c.time = end;
                (c.grid_origin, c.grid_steps, c.grid_step) = (origin, steps, step);
                c.last_successful_time = end;
                Ok(())
            }
            Err(source) => {
                c.mode = Mode::StepFailed;
                c.last_successful_time = c.time;
                c.integrator.reset();
                Err(FmiError::Integration { time: c.time, source })
            }
        }
    }

    /// fmi2CancelStep: there is never an asynchronous step to cancel.
    ///
    /// # Errors
    /// Always: no step is in progress.
    pub fn cancel_step(&self) -> Result<(), FmiError> {
        Err(FmiError::WrongState { function: "fmi2CancelStep", mode: self.core.mode })
    }

    fn require_status(&self, function: &'static str) -> Result<(), FmiError> {
        self.require_interface(function, Interface::CoSimulation)?;
        self.require(function, &[Mode::StepComplete, Mode::StepFailed, Mode::Terminated])
    }

    /// fmi2GetStatus: fmi2DoStepStatus is only defined after fmi2Pending, which this FMU never returns.
    ///
    /// # Errors
    /// Wrong mode; otherwise always [`FmiError::StatusUnavailable`] (fmi2Discard).
    pub fn status(&self, kind: i32) -> Result<Status, FmiError> {
        self.require_status("fmi2GetStatus")?;
        Err(FmiError::StatusUnavailable {
            function: "fmi2GetStatus",
            kind,
            reason: "fmi2DoStep never returns fmi2Pending",
        })
    }

    /// fmi2GetRealStatus: fmi2LastSuccessfulTime \[s\].
    ///
    /// # Errors
    /// Wrong mode; another kind (fmi2Discard).
    pub fn real_status(&self, kind: i32) -> Result<f64, FmiError> {
        self.require_status("fmi2GetRealStatus")?;
        if kind == 2 {
            Ok(self.core.last_successful_time)
        } else {
            Err(FmiError::StatusUnavailable {
                function: "fmi2GetRealStatus",
                kind,
                reason: "only fmi2LastSuccessfulTime (2)",
            })
        }
    }

    /// fmi2GetIntegerStatus: no integer status exists in FMI 2.0.
    ///
    /// # Errors
    /// Wrong mode; otherwise always (fmi2Discard).
    pub fn integer_status(&self, kind: i32) -> Result<i32, FmiError> {
        self.require_status("fmi2GetIntegerStatus")?;
        Err(FmiError::StatusUnavailable { function: "fmi2GetIntegerStatus", kind, reason: "FMI 2.0 defines none" })
    }

    /// fmi2GetBooleanStatus: fmi2Terminated, true once a step has failed.
    ///
    /// # Errors
    /// Wrong mode; another kind (fmi2Discard).
    pub fn boolean_status(&self, kind: i32) -> Result<bool, FmiError> {
        self.require_status("fmi2GetBooleanStatus")?;
        if kind == 3 {
            Ok(self.core.mode == Mode::StepFailed)
        } else {
            Err(FmiError::StatusUnavailable {
                function: "fmi2GetBooleanStatus",
                kind,
                reason: "only fmi2Terminated (3)",
            })
        }
    }

    /// fmi2GetStringStatus: fmi2PendingStatus is only defined after fmi2Pending.
    ///
    /// # Errors
    /// Wrong mode; otherwise always (fmi2Discard).
    pub fn string_status(&self, kind: i32) -> Result<(), FmiError> {
        self.require_status("fmi2GetStringStatus")?;
        Err(FmiError::StatusUnavailable {
            function: "fmi2GetStringStatus",
            kind,
            reason: "fmi2DoStep never returns fmi2Pending",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::instance::core_state::Core;
    use crate::instance::lifecycle::DEFAULT_TOLERANCE;
    use crate::instance::lifecycle::tests::{Collect, initialized, new_instance, vr};
    use furuta_model::Tolerances;

    #[test]
    fn steps_land_on_the_grid_and_check_the_communication_point() {
        let log = Collect::default();
        let mut inst = initialized(&log);
        let h = 1e-3;
        for k in 0..1000 {
            inst.do_step(k as f64 * h, h).unwrap();
        }
        assert_eq!(inst.core().time, 1000.0 * h);
        let e = inst.do_step(0.5, h).unwrap_err();
        assert!(matches!(e, FmiError::CommunicationPoint { .. }));
        assert!(inst.do_step(1.0, 0.0).is_err());
        assert!(inst.do_step(1.0, -1e-3).is_err());
        assert!(inst.do_step(1.0, f64::INFINITY).is_err());
        assert_eq!(inst.mode(), Mode::StepComplete, "rejected arguments leave the instance usable");
        inst.do_step(1.0 + 1e-13, 0.25).unwrap();
        assert_eq!(inst.core().time, 1.25);
    }

    #[test]
    fn stop_time_is_never_passed() {
        let log = Collect::default();
        let mut inst = new_instance(&log);
        inst.setup_experiment(None, 0.0, Some(0.0105)).unwrap();
        inst.enter_initialization_mode().unwrap();
        inst.exit_initialization_mode().unwrap();
        for k in 0..10 {
            inst.do_step(k as f64 * 1e-3, 1e-3).unwrap();
        }
        assert!(matches!(inst.do_step(0.01, 1e-3), Err(FmiError::PastStopTime { .. })));
        inst.do_step(0.01, 5e-4).unwrap();
        assert_eq!(inst.core().time, 0.0105);
    }

    #[test]
    fn regression_tiny_step_past_stop_time_is_refused() {
        // With an absolute 1e-9 s floor on the time tolerance, a 1e-12 s step past a stop
        // time of 5e-12 s returned fmi2OK and left the time where it was.
        let log = Collect::default();
        let mut inst = new_instance(&log);
        inst.setup_experiment(None, 0.0, Some(5e-12)).unwrap();
        inst.enter_initialization_mode().unwrap();
        inst.exit_initialization_mode().unwrap();
        for k in 0..5 {
            inst.do_step(k as f64 * 1e-12, 1e-12).unwrap();
        }
        assert_eq!(inst.core().time, 5e-12);
        assert!(matches!(inst.do_step(5e-12, 1e-12), Err(FmiError::PastStopTime { .. })));
        assert!(matches!(inst.do_step(4.5e-12, 1e-13), Err(FmiError::CommunicationPoint { .. })));
    }

    #[test]
    fn regression_grid_counter_overflow_starts_a_new_run() {
        // A step counter at its maximum (from a crafted FMU state) overflowed on the next
        // equal step: a panic with overflow checks, a wrapped counter and a backwards step without.
        let log = Collect::default();
        let mut inst = initialized(&log);
        inst.do_step(0.0, 1e-3).unwrap();
        inst.core.grid_steps = u64::MAX;
        inst.core.grid_origin = 1e-3 - u64::MAX as f64 * 1e-3;
        inst.do_step(1e-3, 1e-3).unwrap();
        assert_eq!((inst.core().time, inst.core().grid_steps, inst.core().grid_origin), (2e-3, 1, 1e-3));
        assert!(inst.core().validate().is_ok());
    }

    #[test]
    fn regression_states_past_their_stop_time_are_invalid() {
        let log = Collect::default();
        let mut inst = new_instance(&log);
        inst.setup_experiment(None, 0.0, Some(1.0)).unwrap();
        inst.enter_initialization_mode().unwrap();
        inst.exit_initialization_mode().unwrap();
        inst.do_step(0.0, 0.5).unwrap();
        let good = *inst.core();
        assert!(good.validate().is_ok());
        for edit in [
            (|c: &mut Core| c.stop_time = Some(0.25)) as fn(&mut Core),
            |c| c.start_time = 2.0,
            |c| c.grid_steps = 7,
            |c| c.time = 0.75,
        ] {
            let mut bad = good;
            edit(&mut bad);
            assert!(bad.validate().is_err(), "{bad:?}");
            assert!(inst.set_state(&bad).is_err());
        }
        assert_eq!(*inst.core(), good, "a refused state changes nothing");
    }

    #[test]
    fn a_failing_integration_is_a_discard_with_the_step_start_kept() {
        let log = Collect::default();
        let mut inst = new_instance(&log);
        // An absurd torque makes the arm spin so fast that the step budget runs out.
        inst.set_real(&[vr("tau")], &[1e300]).unwrap();
        inst.setup_experiment(None, 0.0, None).unwrap();
        inst.enter_initialization_mode().unwrap();
        inst.exit_initialization_mode().unwrap();
        let before = inst.core().x;
        let e = inst.do_step(0.0, 1.0).unwrap_err();
        assert_eq!(e.status(), Status::Discard, "{e}");
        assert_eq!(inst.mode(), Mode::StepFailed);
        assert_eq!(inst.core().x, before);
        assert_eq!(inst.real_status(2).unwrap(), 0.0);
        assert!(inst.boolean_status(3).unwrap());
        assert!(inst.do_step(0.0, 1.0).is_err());
        inst.terminate().unwrap();
    }

    #[test]
    fn statuses_follow_the_standard() {
        let log = Collect::default();
        let mut inst = initialized(&log);
        inst.do_step(0.0, 0.1).unwrap();
        assert_eq!(inst.real_status(2).unwrap(), 0.1);
        assert!(!inst.boolean_status(3).unwrap());
        assert_eq!(inst.status(0).unwrap_err().status(), Status::Discard);
        assert_eq!(inst.real_status(0).unwrap_err().status(), Status::Discard);
        assert_eq!(inst.integer_status(0).unwrap_err().status(), Status::Discard);
        assert_eq!(inst.string_status(1).unwrap_err().status(), Status::Discard);
        assert_eq!(inst.cancel_step().unwrap_err().status(), Status::Error);
    }

    #[test]
    fn tolerance_reaches_the_integrator() {
        let log = Collect::default();
        let mut inst = new_instance(&log);
        assert!(inst.setup_experiment(Some(0.0), 0.0, None).is_err());
        inst.setup_experiment(Some(1e-5), 0.0, None).unwrap();
        inst.enter_initialization_mode().unwrap();
        assert_eq!(inst.core().integrator.tolerances(), Tolerances::uniform(1e-5).unwrap());
        inst.reset().unwrap();
        inst.setup_experiment(None, 0.0, None).unwrap();
        inst.enter_initialization_mode().unwrap();
        assert_eq!(inst.core().integrator.tolerances(), Tolerances::uniform(DEFAULT_TOLERANCE).unwrap());
    }
}
