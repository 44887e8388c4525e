//! The calls FMI 3.0 shapes otherwise than FMI 2.0, over the same state machines: initialization
//! with its experiment settings in one call, the step's out-arguments, the adjoint derivative,
//! the sizes an importer asks for, and getters and setters of the types this FMU has no
//! variables of.

use super::lifecycle::Instance;
use crate::error::FmiError;
use crate::mode::{Interface, Mode};

/// What fmi3DoStep reports besides its status.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepOutcome {
    /// eventHandlingNeeded: never (Co-Simulation has no events: it reads the encoders at the
    /// communication points).
    pub event_handling_needed: bool,
    /// terminateSimulation: true after a failed step (the state of the step's start is kept,
    /// and only fmi3SetFMUState, fmi3Reset or fmi3Terminate go on from there).
    pub terminate_simulation: bool,
    /// earlyReturn: never (no early return is offered).
    pub early_return: bool,
    /// lastSuccessfulTime \[s\]: the step's end, or its start after a failed step.
    pub last_successful_time: f64,
}

impl Instance {
    /// fmi3EnterInitializationMode: fmi2SetupExperiment's settings (tolerance, start time \[s\],
    /// stop time \[s\]) and the switch to initialization mode in one call; all or nothing.
    ///
    /// # Errors
    /// As [`Instance::setup_experiment`] and [`Instance::enter_initialization_mode`].
    pub fn enter_initialization_mode_with(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), FmiError> {
        let before = self.core;
        self.setup_experiment(tolerance, start, stop)?;
        if let Err(e) = self.enter_initialization_mode() {
            self.core = before;
            return Err(e);
        }
        Ok(())
    }

    /// fmi3DoStep: [`Instance::do_step`] and what it reports. The outcome is also given when
    /// the integration fails (with the status fmi3Discard); `None` for a call refused before
    /// stepping.
    pub fn do_step_reporting(&mut self, current: f64, h: f64) -> (Result<(), FmiError>, Option<StepOutcome>) {
        let result = self.do_step(current, h);
        let outcome = match &result {
            Ok(()) | Err(FmiError::Integration { .. }) => Some(StepOutcome {
                event_handling_needed: false,
                terminate_simulation: result.is_err(),
                early_return: false,
                last_successful_time: self.core.last_successful_time,
            }),
            Err(_) => None,
        };
        (result, outcome)
    }

    /// fmi3GetAdjointDerivative: `sensitivity[j]` = Σ_i `seed[i]` · ∂unknown_i/∂known_j, the
    /// transposed Jacobian of [`Instance::get_directional_derivative`] applied to `seed`
    /// (one entry per unknown; `sensitivity` one per known). Each column of the Jacobian comes
    /// from one evaluation of the model in dual numbers.
    ///
    /// # Errors
    /// As [`Instance::get_directional_derivative`]; a seed that is not finite.
    pub fn get_adjoint_derivative(
        &self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Result<(), FmiError> {
        if let Some(&s) = seed.iter().find(|s| !s.is_finite()) {
            return Err(FmiError::NonFinite { name: "seed", value: s });
        }
        let mut column = vec![0.0; unknowns.len()];
        for (&known, out) in knowns.iter().zip(sensitivity.iter_mut()) {
            self.get_directional_derivative(unknowns, &[known], &[1.0], &mut column)?;
            *out = column.iter().zip(seed).map(|(c, s)| c * s).sum();
        }
        Ok(())
    }

    /// fmi3GetNumberOfContinuousStates: nx = 4 (θ0, θ̇0, θ1, θ̇1), 5 with the motor current i.
    ///
    /// # Errors
    /// A Co-Simulation instance.
    pub fn number_of_continuous_states(&self) -> Result<usize, FmiError> {
        self.require_interface("fmi3GetNumberOfContinuousStates", Interface::ModelExchange)?;
        Ok(self.n_states())
    }

    /// fmi3GetNumberOfEventIndicators: nz = 0 (the model is smooth).
    ///
    /// # Errors
    /// A Co-Simulation instance.
    pub fn number_of_event_indicators(&self) -> Result<usize, FmiError> {
        self.require_interface("fmi3GetNumberOfEventIndicators", Interface::ModelExchange)?;
        Ok(0)
    }

    /// The getters (`setter` false) and setters (`setter` true) of the FMI 3.0 types this FMU
    /// has no variables of (`type_name`: Float32, Int8, …, Boolean, String, Binary, Clock).
    ///
    /// # Errors
    /// Wrong mode for a getter or a setter; any value reference.
    pub fn access_absent(
        &self,
        function: &'static str,
        type_name: &'static str,
        setter: bool,
        vrs: &[u32],
    ) -> Result<(), FmiError> {
        let modes: &[Mode] = if setter {
            &[
                Mode::Instantiated,
                Mode::InitializationMode,
                Mode::StepComplete,
                Mode::EventMode,
                Mode::ContinuousTimeMode,
            ]
        } else {
            &[
                Mode::InitializationMode,
                Mode::StepComplete,
                Mode::StepFailed,
                Mode::EventMode,
                Mode::ContinuousTimeMode,
                Mode::Terminated,
            ]
        };
        self.require(function, modes)?;
        match vrs.first() {
            Some(&vr) => Err(FmiError::NoVariableOfType { vr, type_name }),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::instance::lifecycle::tests::{Collect, initialized, new_instance, vr};

    #[test]
    fn adjoint_is_the_transpose_of_the_directional_derivative() {
        let log = Collect::default();
        let mut inst = new_instance(&log);
        inst.set_real(&[vr("omega0"), vr("theta1"), vr("omega1"), vr("tau"), vr("b1")], &[1.2, 0.4, -2.0, 0.03, 1e-4])
            .unwrap();
        inst.enter_initialization_mode_with(None, 0.0, None).unwrap();
        let knowns = [vr("theta1"), vr("omega0"), vr("tau")];
        let unknowns = [vr("der(omega0)"), vr("der(omega1)"), vr("energy")];
        let seed = [0.5, -1.5, 2.0];
        let mut adjoint = [0.0; 3];
        inst.get_adjoint_derivative(&unknowns, &knowns, &seed, &mut adjoint).unwrap();
        for (j, &k) in knowns.iter().enumerate() {
            let mut col = [0.0; 3];
            inst.get_directional_derivative(&unknowns, &[k], &[1.0], &mut col).unwrap();
            let expected: f64 = col.iter().zip(seed).map(|(c, s)| c * s).sum();
            assert_eq!(adjoint[j], expected);
        }
        assert!(inst.get_adjoint_derivative(&unknowns, &knowns, &[f64::NAN, 0.0, 0.0], &mut adjoint).is_err());
    }

    #[test]
    fn initialization_with_bad_settings_changes_nothing() {
        let log = Collect::default();
        let mut inst = new_instance(&log);
        assert!(inst.enter_initialization_mode_with(None, 1.0, Some(0.5)).is_err());
        assert_eq!(inst.mode(), Mode::Instantiated);
        inst.enter_initialization_mode_with(Some(1e-6), 1.0, Some(2.0)).unwrap();
        assert_eq!((inst.mode(), inst.core().time), (Mode::InitializationMode, 1.0));
        let mut cs = initialized(&log);
        let (r, outcome) = cs.do_step_reporting(0.0, 1e-3);
        assert!(r.is_ok());
        assert_eq!(outcome.map(|o| (o.terminate_simulation, o.last_successful_time)), Some((false, 1e-3)));
        let (r, outcome) = cs.do_step_reporting(0.5, 1e-3);
        assert!(r.is_err() && outcome.is_none());
        assert!(matches!(cs.number_of_continuous_states(), Err(FmiError::WrongInterface { .. })));
        assert!(matches!(
            cs.access_absent("fmi3GetBoolean", "Boolean", false, &[3]),
            Err(FmiError::NoVariableOfType { .. })
        ));
        assert!(cs.access_absent("fmi3GetBoolean", "Boolean", false, &[]).is_ok());
    }
}
