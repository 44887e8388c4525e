//! Value access: fmi2Get*/fmi2Set* by value reference, resolved through the
//! variable table ([`crate::variables()`]).

use super::lifecycle::Instance;
use crate::error::FmiError;
use crate::mode::Mode;
use crate::variables::{self, Causality, Initial, Slot, Structure, VarType, Variability, Variable};
use furuta_model::{energy, state};

impl Instance {
    /// fmi2GetReal.
    ///
    /// # Errors
    /// Wrong mode; an unknown value reference (`values` may be partly written then).
    pub fn get_real(&self, vrs: &[u32], values: &mut [f64]) -> Result<(), FmiError> {
        self.require_get("fmi2GetReal")?;
        let c = &self.core;
        let structure = c.structure();
        let current_state = structure.current_state;
        for (&vr, out) in vrs.iter().zip(values.iter_mut()) {
            let v = lookup(structure, VarType::Real, vr)?;
            *out = match v.slot {
                Slot::Time => c.time,
                Slot::Tau => c.tau,
                Slot::Parameter(id) => c.params[id],
                Slot::State(i) => c.x[i],
                // Finite states and parameters can still overflow it: an error, never inf or NaN.
                Slot::Energy => match energy(&c.params, &c.x) {
                    e if e.is_finite() => e,
                    e => return Err(FmiError::NonFinite { name: v.name, value: e }),
                },
                Slot::Derivative(i) => self.derivatives()?[i],
                Slot::DriveParameter(id) => c.drive.parameters[id],
                Slot::Current if current_state => c.current,
                Slot::Current => {
                    let i = c.drive.current(c.tau, c.x[state::OMEGA0]).unwrap_or(f64::NAN);
                    finite(v.name, i)?
                }
                Slot::Torque if current_state => finite(v.name, c.drive.parameters.km * c.current)?,
                Slot::Torque => finite(v.name, c.drive.torque(c.tau, c.x[state::OMEGA0]))?,
                Slot::EncoderPeriod => c.encoder_period,
                Slot::Cpr(_) | Slot::Counts(_) => {
                    return Err(FmiError::UnknownValueReference { vr, ty: VarType::Real });
                }
            };
        }
        Ok(())
    }

    /// fmi2GetInteger. The encoder counts are those of the angles now in Co-Simulation and in
    /// initialization mode, and in Model Exchange after initialization those of the last sample
    /// (the time events at k·T_enc): discrete variables change only at events there.
    ///
    /// # Errors
    /// Wrong mode; an unknown value reference; a count that does not fit an fmi2Integer.
    pub fn get_integer(&self, vrs: &[u32], values: &mut [i32]) -> Result<(), FmiError> {
        self.require_get("fmi2GetInteger")?;
        let c = &self.core;
        let sampled = self.reads_sampled_counts();
        for (&vr, out) in vrs.iter().zip(values.iter_mut()) {
            let v = lookup(c.structure(), VarType::Integer, vr)?;
            *out = match v.slot {
                Slot::Cpr(i) => c.cpr[i],
                Slot::Counts(i) => {
                    let theta = if sampled { c.sampled[i] } else { c.x[state::angle(i)] };
                    variables::quadrature_count(theta, c.cpr[i]).ok_or(FmiError::CountOverflow { name: v.name })?
                }
                _ => return Err(FmiError::UnknownValueReference { vr, ty: VarType::Integer }),
            };
        }
        Ok(())
    }

    fn require_get(&self, function: &'static str) -> Result<(), FmiError> {
        self.require(
            function,
            &[
                Mode::InitializationMode,
                Mode::StepComplete,
                Mode::StepFailed,
                Mode::EventMode,
                Mode::ContinuousTimeMode,
                Mode::Terminated,
            ],
        )
    }

    /// Whether `v` may be set now (FMI 2.0 §4.2.4 and §3.2.3; inputs are also
    /// accepted in Instantiated, as FMI 3.0 and FMPy do). In Model Exchange the
    /// states change in continuous-time mode only through fmi2SetContinuousStates.
    fn settable(&self, v: &Variable) -> Result<(), FmiError> {
        let ok = match self.core.mode {
            Mode::Instantiated | Mode::InitializationMode => {
                v.causality == Causality::Input || v.initial == Some(Initial::Exact)
            }
            Mode::StepComplete | Mode::EventMode => {
                v.causality == Causality::Input
                    || (v.causality == Causality::Parameter && v.variability == Variability::Tunable)
            }
            Mode::ContinuousTimeMode => v.causality == Causality::Input,
            _ => false,
        };
        if ok { Ok(()) } else { Err(FmiError::NotSettable { name: v.name, mode: self.core.mode }) }
    }

    fn require_set(&self, function: &'static str) -> Result<(), FmiError> {
        self.require(
            function,
            &[
                Mode::Instantiated,
                Mode::InitializationMode,
                Mode::StepComplete,
                Mode::EventMode,
                Mode::ContinuousTimeMode,
            ],
        )
    }

    /// fmi2SetReal. All or nothing: on error no value is changed.
    ///
    /// Each parameter is checked against its own range here. The model's checks across
    /// parameters ([`Parameters::validate`](furuta_model::Parameters::validate): a Stribeck
    /// torque fs is 0 or at least its joint's Coulomb torque fc) run on the whole set at
    /// fmi2ExitInitializationMode for the values set before it, one at a time in any order,
    /// and here, on the set after this call, for tunable changes during the run (an importer
    /// that moves fc above fs sets both in one call).
    ///
    /// # Errors
    /// Wrong mode; an unknown value reference; a variable not settable now; a
    /// NaN or infinite value; a parameter outside its range; during the run a parameter set
    /// the model refuses.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), FmiError> {
        self.require_set("fmi2SetReal")?;
        let mut next = self.core;
        let structure = next.structure();
        for (&vr, &value) in vrs.iter().zip(values) {
            let v = lookup(structure, VarType::Real, vr)?;
            self.settable(v)?;
            if !value.is_finite() {
                return Err(FmiError::NonFinite { name: v.name, value });
            }
            match v.slot {
                Slot::Tau => next.tau = value,
                Slot::Parameter(id) => next.params.set_id(id, value)?,
                Slot::EncoderPeriod if value > 0.0 => next.encoder_period = value,
                Slot::EncoderPeriod => {
                    return Err(FmiError::InvalidSetting { name: v.name, value, reason: "must be > 0" });
                }
                Slot::State(i) => next.x[i] = value,
                // The motor current as a state (initial="exact": settable before initialization).
                Slot::Current if structure.current_state => next.current = value,
                Slot::DriveParameter(id) => {
                    next.drive.parameters[id] = value;
                    if next.structure() != structure {
                        // wc or Lm at or below 0 would take the current out of the FMU's states:
                        // said before the range (>= 0) of the drive's parameters is checked.
                        return Err(FmiError::InvalidSetting {
                            name: v.name,
                            value,
                            reason: "must be > 0 in this FMU, whose motor current is a state",
                        });
                    }
                    next.drive.validate_with_current()?;
                }
                _ => return Err(FmiError::NotSettable { name: v.name, mode: self.core.mode }),
            }
        }
        if !matches!(self.core.mode, Mode::Instantiated | Mode::InitializationMode) && next.params != self.core.params {
            next.params.validate()?;
        }
        self.core = next;
        Ok(())
    }

    /// fmi2SetInteger. All or nothing.
    ///
    /// # Errors
    /// Wrong mode; an unknown value reference; a variable not settable now; a resolution ≤ 0.
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), FmiError> {
        self.require_set("fmi2SetInteger")?;
        let mut next = self.core;
        for (&vr, &value) in vrs.iter().zip(values) {
            let v = lookup(next.structure(), VarType::Integer, vr)?;
            self.settable(v)?;
            match v.slot {
                Slot::Cpr(i) if value > 0 => next.cpr[i] = value,
                Slot::Cpr(_) => return Err(FmiError::InvalidCpr { name: v.name, value }),
                _ => return Err(FmiError::NotSettable { name: v.name, mode: self.core.mode }),
            }
        }
        self.core = next;
        Ok(())
    }

    /// fmi2GetBoolean, fmi2GetString (`setter` false), fmi2SetBoolean, fmi2SetString
    /// (`setter` true): this FMU has no variables of type `ty`.
    ///
    /// # Errors
    /// Wrong mode for a getter or a setter; any value reference.
    pub fn access_none(&self, function: &'static str, ty: VarType, setter: bool, vrs: &[u32]) -> Result<(), FmiError> {
        if setter {
            self.require_set(function)?
        } else {
            self.require_get(function)?
        }
        match vrs.first() {
            Some(&vr) => Err(FmiError::UnknownValueReference { vr, ty }),
            None => Ok(()),
        }
    }
}

fn lookup(structure: Structure, ty: VarType, vr: u32) -> Result<&'static Variable, FmiError> {
    variables::lookup_for(structure, ty, vr).ok_or(FmiError::UnknownValueReference { vr, ty })
}

/// `value` if finite, else the error naming the output `name`: never inf or NaN with fmi2OK.
fn finite(name: &'static str, value: f64) -> Result<f64, FmiError> {
    if value.is_finite() { Ok(value) } else { Err(FmiError::NonFinite { name, value }) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::instance::lifecycle::tests::{Collect, initialized, new_instance, vr};

    #[test]
    fn set_is_all_or_nothing_and_checks_values() {
        let log = Collect::default();
        let mut inst = new_instance(&log);
        let before = *inst.core();
        let e = inst.set_real(&[vr("b0"), vr("I0")], &[1e-3, -1.0]).unwrap_err();
        assert!(matches!(e, FmiError::Parameter(_)), "{e:?}");
        assert_eq!(*inst.core(), before);
        assert!(matches!(inst.set_real(&[vr("tau")], &[f64::NAN]), Err(FmiError::NonFinite { .. })));
        assert!(matches!(inst.set_real(&[999], &[1.0]), Err(FmiError::UnknownValueReference { vr: 999, .. })));
        assert!(matches!(inst.set_real(&[vr("energy")], &[1.0]), Err(FmiError::NotSettable { .. })));
        assert!(matches!(inst.set_real(&[vr("cpr0")], &[1.0]), Err(FmiError::UnknownValueReference { .. })));
        assert!(matches!(inst.set_integer(&[vr("cpr1")], &[0]), Err(FmiError::InvalidCpr { .. })));
        inst.set_real(&[vr("theta1"), vr("J1")], &[3.0, 3e-4]).unwrap();
        inst.set_integer(&[vr("cpr0")], &[250]).unwrap();
        assert_eq!((inst.core().x[state::THETA1], inst.core().params.j1, inst.core().cpr[0]), (3.0, 3e-4, 250));
    }

    #[test]
    fn after_initialization_only_inputs_and_tunable_parameters_are_settable() {
        let log = Collect::default();
        let mut inst = initialized(&log);
        inst.set_real(&[vr("tau"), vr("b0"), vr("fc1")], &[0.1, 1e-4, 1e-3]).unwrap();
        for name in ["theta1", "I0", "g", "time"] {
            assert!(matches!(inst.set_real(&[vr(name)], &[1.0]), Err(FmiError::NotSettable { .. })), "{name}");
        }
        assert!(inst.set_integer(&[vr("cpr0")], &[100]).is_err());
    }

    #[test]
    fn outputs_follow_the_state() {
        let log = Collect::default();
        let mut inst = new_instance(&log);
        inst.set_real(&[vr("theta0"), vr("theta1")], &[core::f64::consts::TAU, core::f64::consts::PI]).unwrap();
        inst.setup_experiment(None, 0.0, None).unwrap();
        inst.enter_initialization_mode().unwrap();
        let mut n = [0; furuta_model::state::N_JOINTS];
        inst.get_integer(&[vr("counts0"), vr("counts1")], &mut n).unwrap();
        assert_eq!(n, [2000, 2048]);
        let mut e = [0.0];
        inst.get_real(&[vr("energy")], &mut e).unwrap();
        let p = furuta_model::table1();
        assert!((e[0] + 2.0 * p.m1 * p.g * p.l1).abs() < 1e-12, "hanging at rest: V = -2 m1 g l1");
    }

    #[test]
    fn regression_energy_overflow_is_an_error_not_nan() {
        // Found by the FMU test binary's fuzz module (tests/fmu/fuzz.rs): velocities legal one by one made K + V NaN
        // (+inf - inf), which fmi2GetReal returned with fmi2OK.
        let log = Collect::default();
        let mut inst = new_instance(&log);
        inst.set_real(&[vr("omega0"), vr("omega1")], &[1e200, -1e200]).unwrap();
        inst.setup_experiment(None, 0.0, None).unwrap();
        inst.enter_initialization_mode().unwrap();
        let mut e = [0.0];
        assert!(
            matches!(inst.get_real(&[vr("energy")], &mut e), Err(FmiError::NonFinite { name: "energy", .. })),
            "{e:?}"
        );
        inst.set_real(&[vr("omega0"), vr("omega1")], &[1.0, 1.0]).unwrap();
        inst.get_real(&[vr("energy")], &mut e).unwrap();
        assert!(e[0].is_finite());
    }
}
