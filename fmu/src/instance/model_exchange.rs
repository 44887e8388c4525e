//! Model Exchange (FMI 2.0 §3): the importer's solver integrates the state
//! derivatives this instance evaluates with the model's `state_derivative`.
//!
//! The model is smooth and has no state events (numberOfEventIndicators = 0). Its time events
//! are the encoders' samples at t = k·T_enc (`encoder_period`, 1 ms by default): as the rig's
//! data acquisition reads them, the counts are those of the angles at the last sample, taken at
//! initialization and in fmi2NewDiscreteStates at or after the announced nextEventTime (so
//! `counts0`, `counts1` change only at events, as variability="discrete" says). Event mode
//! also hands over new inputs and tunable parameters; fmi2NewDiscreteStates never asks for
//! another iteration, and fmi2CompletedIntegratorStep never asks for event mode. Time only
//! moves forward: fmi2SetTime refuses a time before the start time, the second-last completed
//! integrator step or the last event mode (FMI 3.0 §3.2.1 bounds fmi3SetTime so). The continuous states are x = (θ0, θ̇0, θ1, θ̇1), the state
//! outputs of the variable table, in the order of the model's state table, and for a
//! drive whose motor current is a state (wc > 0, Lm > 0) the current i \[A\] fifth
//! (the model's [`derivative_with_current`]).

use super::core_state::time_close;
use super::lifecycle::Instance;
use crate::error::FmiError;
use crate::mode::{Interface, Mode};
use furuta_model::{CURRENT, N_STATES, StateWithCurrent, derivative_with_current};

/// What fmi2NewDiscreteStates reports (fmi2EventInfo).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EventInfo {
    /// Another event iteration is needed (never: the model has no discrete states).
    pub new_discrete_states_needed: bool,
    /// The simulation should stop (never).
    pub terminate_simulation: bool,
    /// The nominal values of the states changed (never: they are constant).
    pub nominals_of_continuous_states_changed: bool,
    /// The values of the states changed at the event (never: no reinitialisation).
    pub values_of_continuous_states_changed: bool,
    /// `next_event_time` holds the time of the next time event: the next encoder sample.
    pub next_event_time_defined: bool,
    /// Time of the next time event \[s\], the next k·T_enc (0: none defined).
    pub next_event_time: f64,
}

/// Nominal magnitude of every state component, 1 rad or 1 rad/s: the angles and
/// rates of the paper's experiment are of order 1 to 60.
pub const STATE_NOMINAL: f64 = 1.0;

/// Nominal magnitude of the motor current i as a state, 1 A: the currents of the reference
/// rigs' drives are a fraction of an ampere to about one (i_max = 1.5 A, 10 V/8.4 Ω = 1.2 A).
pub const CURRENT_NOMINAL: f64 = 1.0;

/// Modes in which the continuous states and their derivatives can be read.
const READ: [Mode; 4] = [Mode::InitializationMode, Mode::EventMode, Mode::ContinuousTimeMode, Mode::Terminated];

impl Instance {
    fn require_me(&self, function: &'static str, allowed: &[Mode]) -> Result<(), FmiError> {
        self.require_interface(function, Interface::ModelExchange)?;
        self.require(function, allowed)
    }

    /// The state derivative ẋ = f(x, u) at the instance's state and input, from the model
    /// (eqs. (10)–(11) of the paper with friction, through the drive; with the motor current
    /// as a state its rate di/dt \[A/s\] fifth, 0 and unused in an FMU without).
    ///
    /// # Errors
    /// A component that is not finite (states or a torque so large that the
    /// accelerations overflow): never NaN or infinity handed out with fmi2OK.
    pub(super) fn derivatives(&self) -> Result<StateWithCurrent, FmiError> {
        let c = &self.core;
        let dx = derivative_with_current(&c.params, &c.drive, &c.state_with_current(), c.tau);
        match dx[..self.n_states()].iter().position(|d| !d.is_finite()) {
            Some(i) => Err(FmiError::NonFinite { name: crate::variables::derivative_name(i), value: dx[i] }),
            None => Ok(dx),
        }
    }

    /// The number of continuous states nx: 4, or 5 with the motor current as a state.
    #[inline]
    pub(super) fn n_states(&self) -> usize {
        self.core.structure().n_states()
    }

    /// fmi2SetTime: the time t \[s\] at which the importer evaluates the model next.
    ///
    /// # Errors
    /// Another interface or mode; a non-finite time; a time before the start time, the
    /// second-last completed integrator step or the last event mode (by more than 1e-9·|t|).
    pub fn set_time(&mut self, time: f64) -> Result<(), FmiError> {
        self.require_me("fmi2SetTime", &[Mode::EventMode, Mode::ContinuousTimeMode])?;
        if !time.is_finite() {
            return Err(FmiError::InvalidSetting { name: "time", value: time, reason: "must be finite" });
        }
        let c = &self.core;
        let bounds = [
            (c.start_time, "the start time"),
            (c.step_times[0], "the second-last completed integrator step"),
            (c.event_time, "the last event mode"),
        ];
        if let Some(&(earliest, bound)) = bounds.iter().find(|&&(t, _)| time < t && !time_close(time, t)) {
            return Err(FmiError::TimeBackwards { time, earliest, bound });
        }
        self.core.time = time;
        Ok(())
    }

    /// fmi2SetContinuousStates: x = (θ0 \[rad\], θ̇0 [rad/s], θ1 \[rad\], θ̇1 [rad/s]), and the
    /// motor current i \[A\] fifth where it is a state. All or nothing.
    ///
    /// # Errors
    /// Another interface or mode; `x` not of length nx (4 or 5); a non-finite component.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), FmiError> {
        const F: &str = "fmi2SetContinuousStates";
        self.require_me(F, &[Mode::ContinuousTimeMode])?;
        let x = states(F, "x", x, self.n_states())?;
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            let name = if i == CURRENT { "current" } else { furuta_model::state::STATES[i].name };
            return Err(FmiError::NonFinite { name, value: x[i] });
        }
        self.core.x.copy_from_slice(&x[..N_STATES]);
        if let Some(&i) = x.get(CURRENT) {
            self.core.current = i;
        }
        Ok(())
    }

    /// fmi2GetContinuousStates.
    ///
    /// # Errors
    /// Another interface or mode; `x` not of length nx (4 or 5).
    pub fn get_continuous_states(&self, x: &mut [f64]) -> Result<(), FmiError> {
        const F: &str = "fmi2GetContinuousStates";
        self.require_me(F, &READ)?;
        let n = self.n_states();
        states_mut(F, "x", x, n)?.copy_from_slice(&self.core.state_with_current()[..n]);
        Ok(())
    }

    /// fmi2GetDerivatives: ẋ = f(x, u) [rad/s, rad/s², rad/s, rad/s², and A/s for the current].
    ///
    /// # Errors
    /// Another interface or mode; `dx` not of length nx (4 or 5); a derivative that is not finite.
    pub fn get_derivatives(&self, dx: &mut [f64]) -> Result<(), FmiError> {
        const F: &str = "fmi2GetDerivatives";
        self.require_me(F, &READ)?;
        let n = self.n_states();
        let out = states_mut(F, "derivatives", dx, n)?;
        out.copy_from_slice(&self.derivatives()?[..n]);
        Ok(())
    }

    /// fmi2GetEventIndicators: the model has none (nz = 0).
    ///
    /// # Errors
    /// Another interface or mode; any indicator asked for.
    pub fn get_event_indicators(&self, z: &[f64]) -> Result<(), FmiError> {
        const F: &str = "fmi2GetEventIndicators";
        self.require_me(F, &READ)?;
        if !z.is_empty() {
            return Err(FmiError::WrongLength { function: F, argument: "eventIndicators", expected: 0, got: z.len() });
        }
        Ok(())
    }

    /// fmi2GetNominalsOfContinuousStates: [`STATE_NOMINAL`] for the mechanical states,
    /// [`CURRENT_NOMINAL`] for the motor current.
    ///
    /// # Errors
    /// Another interface or mode (fatal only); `nominals` not of length nx (4 or 5).
    pub fn get_nominals_of_continuous_states(&self, nominals: &mut [f64]) -> Result<(), FmiError> {
        const F: &str = "fmi2GetNominalsOfContinuousStates";
        self.require_me(
            F,
            &[
                Mode::Instantiated,
                Mode::InitializationMode,
                Mode::EventMode,
                Mode::ContinuousTimeMode,
                Mode::Terminated,
            ],
        )?;
        let out = states_mut(F, "x_nominal", nominals, self.n_states())?;
        out.fill(STATE_NOMINAL);
        if let Some(i) = out.get_mut(CURRENT) {
            *i = CURRENT_NOMINAL;
        }
        Ok(())
    }

    /// fmi2EnterEventMode: from continuous-time mode, e.g. at a step of the input.
    ///
    /// # Errors
    /// Another interface or mode.
    pub fn enter_event_mode(&mut self) -> Result<(), FmiError> {
        self.require_me("fmi2EnterEventMode", &[Mode::ContinuousTimeMode])?;
        self.core.mode = Mode::EventMode;
        self.core.event_time = self.core.time;
        Ok(())
    }

    /// fmi2NewDiscreteStates: at or after the announced sample time the encoders are sampled
    /// (the counts become those of the angles now); one iteration settles the event. The next
    /// sample k·T_enc is announced as the next time event.
    ///
    /// # Errors
    /// Another interface or mode.
    pub fn new_discrete_states(&mut self) -> Result<EventInfo, FmiError> {
        self.require_me("fmi2NewDiscreteStates", &[Mode::EventMode])?;
        let c = &mut self.core;
        if c.next_sample.is_some_and(|s| c.time >= s || time_close(c.time, s)) {
            c.sample_encoders();
        }
        Ok(EventInfo {
            next_event_time_defined: c.next_sample.is_some(),
            next_event_time: c.next_sample.unwrap_or(0.0),
            ..EventInfo::default()
        })
    }

    /// fmi2EnterContinuousTimeMode.
    ///
    /// # Errors
    /// Another interface or mode.
    pub fn enter_continuous_time_mode(&mut self) -> Result<(), FmiError> {
        self.require_me("fmi2EnterContinuousTimeMode", &[Mode::EventMode])?;
        self.core.mode = Mode::ContinuousTimeMode;
        Ok(())
    }

    /// fmi2CompletedIntegratorStep: returns (enterEventMode, terminateSimulation),
    /// both false (no step events, nothing to stop for).
    ///
    /// # Errors
    /// Another interface or mode.
    pub fn completed_integrator_step(&mut self) -> Result<(bool, bool), FmiError> {
        self.require_me("fmi2CompletedIntegratorStep", &[Mode::ContinuousTimeMode])?;
        let c = &mut self.core;
        c.step_times = [c.step_times[1], c.time];
        Ok((false, false))
    }
}

fn states<'a>(function: &'static str, argument: &'static str, x: &'a [f64], n: usize) -> Result<&'a [f64], FmiError> {
    if x.len() == n { Ok(x) } else { Err(FmiError::WrongLength { function, argument, expected: n, got: x.len() }) }
}

fn states_mut<'a>(
    function: &'static str,
    argument: &'static str,
    x: &'a mut [f64],
    n: usize,
) -> Result<&'a mut [f64], FmiError> {
    if x.len() == n { Ok(x) } else { Err(FmiError::WrongLength { function, argument, expected: n, got: x.len() }) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::instance::core_state::next_sample_after;
    use crate::instance::lifecycle::tests::{Collect, initialized, new_me_instance, vr};
    use core::f64::consts::TAU;
    use furuta_model::state::{OMEGA0, THETA1};

    fn me_running(log: &Collect) -> Instance {
        let mut inst = new_me_instance(log);
        inst.setup_experiment(None, 0.0, None).unwrap();
        inst.enter_initialization_mode().unwrap();
        inst.exit_initialization_mode().unwrap();
        assert_eq!(inst.mode(), Mode::EventMode);
        let first = EventInfo { next_event_time_defined: true, next_event_time: 1e-3, ..EventInfo::default() };
        assert_eq!(inst.new_discrete_states().unwrap(), first);
        inst.enter_continuous_time_mode().unwrap();
        inst
    }

    fn counts(inst: &Instance) -> [i32; 2] {
        let mut c = [0; 2];
        inst.get_integer(&[vr("counts0"), vr("counts1")], &mut c).unwrap();
        c
    }

    #[test]
    fn counts_change_only_at_the_encoders_time_events() {
        let log = Collect::default();
        let mut inst = me_running(&log);
        let at_init = counts(&inst);
        assert_eq!(at_init, [0, 2048], "sampled at initialization: theta = (0, pi)");
        // Between events the counts keep their sample, whatever the states.
        inst.set_time(0.5e-3).unwrap();
        inst.set_continuous_states(&[0.1, 0.0, 3.0, 0.0]).unwrap();
        assert_eq!(counts(&inst), at_init);
        inst.completed_integrator_step().unwrap();
        inst.set_time(1e-3).unwrap();
        assert_eq!(counts(&inst), at_init, "at the event time, before event mode");
        inst.enter_event_mode().unwrap();
        let e = inst.new_discrete_states().unwrap();
        let sample = [(0.1 / TAU * 2000.0).floor() as i32, (3.0 / TAU * 4096.0).floor() as i32];
        assert_eq!(counts(&inst), sample);
        assert!(e.next_event_time_defined && (e.next_event_time - 2e-3).abs() < 1e-15, "{e:?}");
        // A second iteration, or an event that is no sample (an input's step), changes nothing.
        assert_eq!(inst.new_discrete_states().unwrap(), e);
        inst.enter_continuous_time_mode().unwrap();
        inst.set_time(1.5e-3).unwrap();
        inst.set_continuous_states(&[0.2, 0.0, 3.1, 0.0]).unwrap();
        inst.enter_event_mode().unwrap();
        assert_eq!(inst.new_discrete_states().unwrap(), e);
        assert_eq!(counts(&inst), sample);
        // The saved state carries the sample and the next event.
        let saved = inst.get_state().unwrap();
        let mut bytes = vec![0; crate::instance::SERIALIZED_SIZE];
        crate::instance::serialize(&saved, &mut bytes).unwrap();
        let back = crate::instance::deserialize(&bytes).unwrap();
        assert_eq!((back.sampled, back.next_sample, back.event_time), (saved.sampled, Some(e.next_event_time), 1.5e-3));
        let mut other = new_me_instance(&log);
        other.set_state(&back).unwrap();
        assert_eq!(counts(&other), sample);
        assert_eq!(other.new_discrete_states().unwrap(), e);
    }

    #[test]
    fn the_encoder_period_is_a_fixed_positive_parameter() {
        let log = Collect::default();
        let mut inst = new_me_instance(&log);
        for bad in [0.0, -1e-3, f64::INFINITY] {
            assert!(inst.set_real(&[vr("encoder_period")], &[bad]).is_err(), "{bad}");
        }
        inst.set_real(&[vr("encoder_period")], &[0.25]).unwrap();
        inst.setup_experiment(None, 0.1, None).unwrap();
        inst.enter_initialization_mode().unwrap();
        inst.exit_initialization_mode().unwrap();
        let e = inst.new_discrete_states().unwrap();
        assert_eq!((e.next_event_time_defined, e.next_event_time), (true, 0.25), "k*T after the start time");
        assert!(matches!(inst.set_real(&[vr("encoder_period")], &[1e-3]), Err(FmiError::NotSettable { .. })));
        assert_eq!(next_sample_after(1.0, 0.25), Some(1.25), "a sample at t is t's own");
        assert_eq!(next_sample_after(0.3 - 1e-17, 0.1), Some(0.4));
        assert_eq!(next_sample_after(-0.05, 0.1), Some(0.0));
        assert_eq!(next_sample_after(1e300, 1e-3), None);
    }

    #[test]
    fn time_only_moves_forward() {
        let log = Collect::default();
        let mut inst = me_running(&log);
        let back = |inst: &mut Instance, t| matches!(inst.set_time(t), Err(FmiError::TimeBackwards { .. }));
        assert!(back(&mut inst, -1.0), "before the start time");
        for t in [0.1, 0.2, 0.3] {
            inst.set_time(t).unwrap();
            inst.completed_integrator_step().unwrap();
        }
        assert!(back(&mut inst, 0.15), "before the second-last completed step 0.2");
        inst.set_time(0.25).unwrap();
        inst.set_time(0.2).unwrap();
        inst.set_time(0.4).unwrap();
        inst.enter_event_mode().unwrap();
        assert!(back(&mut inst, 0.35), "before the last event mode 0.4");
        inst.set_time(0.4).unwrap();
        assert_eq!(inst.core().time, 0.4, "a refused time changes nothing");
    }

    #[test]
    fn derivatives_are_the_models() {
        let log = Collect::default();
        let mut inst = me_running(&log);
        let x = [0.5, -1.0, 3.0, 2.0];
        inst.set_continuous_states(&x).unwrap();
        inst.set_real(&[vr("tau")], &[0.17]).unwrap();
        let mut dx = [0.0; N_STATES];
        inst.get_derivatives(&mut dx).unwrap();
        assert_eq!(dx, furuta_model::state_derivative(&furuta_model::table1(), &x, 0.17));
        let mut via_vr = [0.0; 2];
        inst.get_real(&[vr("der(omega0)"), vr("der(theta1)")], &mut via_vr).unwrap();
        assert_eq!(via_vr, [dx[OMEGA0], dx[THETA1]]);
        let mut back = [0.0; N_STATES];
        inst.get_continuous_states(&mut back).unwrap();
        assert_eq!(back, x);
        inst.get_nominals_of_continuous_states(&mut back).unwrap();
        assert_eq!(back, [1.0; N_STATES]);
        inst.get_event_indicators(&[]).unwrap();
        assert_eq!(inst.completed_integrator_step().unwrap(), (false, false));
    }

    #[test]
    fn calls_out_of_order_or_of_the_other_interface_are_refused() {
        let log = Collect::default();
        let mut inst = new_me_instance(&log);
        assert!(matches!(inst.set_continuous_states(&[0.0; 4]), Err(FmiError::WrongState { .. })));
        assert!(matches!(inst.set_time(1.0), Err(FmiError::WrongState { .. })));
        assert!(inst.enter_continuous_time_mode().is_err());
        inst.setup_experiment(None, 0.0, None).unwrap();
        inst.enter_initialization_mode().unwrap();
        assert!(inst.enter_event_mode().is_err());
        inst.exit_initialization_mode().unwrap();
        assert!(inst.set_continuous_states(&[0.0; 4]).is_err(), "event mode");
        assert!(inst.completed_integrator_step().is_err());
        assert!(matches!(inst.do_step(0.0, 1e-3), Err(FmiError::WrongInterface { .. })));
        assert!(matches!(inst.real_status(2), Err(FmiError::WrongInterface { .. })));
        inst.enter_continuous_time_mode().unwrap();
        assert!(inst.new_discrete_states().is_err());
        assert!(matches!(inst.set_continuous_states(&[0.0; 3]), Err(FmiError::WrongLength { .. })));
        assert!(matches!(inst.set_continuous_states(&[f64::NAN; 4]), Err(FmiError::NonFinite { .. })));
        assert!(matches!(inst.get_event_indicators(&[0.0]), Err(FmiError::WrongLength { .. })));
        assert!(matches!(inst.set_real(&[vr("b0")], &[1e-4]), Err(FmiError::NotSettable { .. })));
        assert!(matches!(inst.set_real(&[vr("theta0")], &[1.0]), Err(FmiError::NotSettable { .. })));
        inst.set_time(0.5).unwrap();
        inst.enter_event_mode().unwrap();
        inst.set_real(&[vr("b0")], &[1e-4]).unwrap();
        inst.terminate().unwrap();
        assert!(inst.set_time(1.0).is_err());
        let mut x = [0.0; N_STATES];
        inst.get_continuous_states(&mut x).unwrap();

        let cs = initialized(&log);
        assert!(matches!(cs.get_derivatives(&mut x), Err(FmiError::WrongInterface { .. })));
    }

    #[test]
    fn states_of_the_other_interface_are_refused() {
        let log = Collect::default();
        let me = me_running(&log);
        let mut cs = initialized(&log);
        assert!(cs.set_state(&me.get_state().unwrap()).is_err());
        let mut me2 = new_me_instance(&log);
        assert!(me2.set_state(&cs.get_state().unwrap()).is_err());
        me2.set_state(&me.get_state().unwrap()).unwrap();
        assert_eq!(me2.mode(), Mode::ContinuousTimeMode);
    }
}
