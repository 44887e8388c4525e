//! The one table of the FMU's variables.
//!
//! Everything an importer sees of a variable — name, value reference, type,
//! causality, variability, initial, unit, range, start value — is written here
//! once. The parameters' rows follow from the model's [`PARAMETERS`] and the
//! state outputs' from its [`STATES`]; a value reference is a position in the
//! table. `fmi2Get*`/`fmi2Set*` resolve value references through this table and
//! the modelDescription.xml writer walks it, so the two cannot disagree.
//!
//! The parts, each using only those before it: [`types`] (the FMI attribute types and the
//! row [`Variable`]), [`structure`] (the FMU's [`Structure`] and its state format's version),
//! [`defaults`] (the start values), [`tables`] (the const tables and the look-ups) and
//! [`dependencies`] (ModelStructure's dependencies).

#[cfg(doc)]
use furuta_model::{PARAMETERS, state::STATES};

mod defaults;
mod dependencies;
mod structure;
mod tables;
mod types;

pub use defaults::{DEFAULT_CPR, DEFAULT_ENCODER_PERIOD, DEFAULT_STATE, Defaults};
pub use structure::{CURRENT_STATE_FORMAT_VERSION, DRIVE_FORMAT_VERSION, FORMAT_VERSION, Structure};
pub(crate) use tables::{ENCODERS, derivative_name};
#[cfg(test)]
pub(crate) use tables::{VARIABLES, lookup};
pub use tables::{drive_offset, drive_parameter_ids, drive_parameter_ids_of, lookup_for, variables, variables_for};
pub use types::{Causality, Initial, Phase, Slot, StartValue, VarType, Variability, Variable};

/// The ×4 quadrature count of an encoder with `cpr` counts per revolution at angle `theta` \[rad\]:
/// ⌊θ·4·cpr/(2π)⌋, or `None` if it does not fit an `fmi2Integer`.
#[inline]
pub(crate) fn quadrature_count(theta: f64, cpr: i32) -> Option<i32> {
    let c = (theta / core::f64::consts::TAU * (4.0 * f64::from(cpr))).floor();
    (c.is_finite() && c >= f64::from(i32::MIN) && c <= f64::from(i32::MAX)).then_some(c as i32)
}

#[cfg(test)]
mod tests {
    use super::tables::{CURRENT_LOOP, N_REVISION_3_VARIABLES, N_VARIABLES, VOLTAGE_INDUCTANCE};
    use super::*;
    use furuta_model::state::STATES;
    use furuta_model::{N_STATES, PARAMETERS, TERM_PARAMETERS};
    use std::collections::HashSet;

    #[test]
    fn value_references_are_positions_and_names_unique() {
        let mut names = HashSet::new();
        for (i, v) in VARIABLES.iter().enumerate() {
            assert_eq!(v.value_reference as usize, i, "{}", v.name);
            assert!(names.insert(v.name), "duplicate {}", v.name);
            assert_eq!(lookup(v.ty, v.value_reference), Some(v));
        }
        assert_eq!(lookup(VarType::Integer, 1), None, "tau is Real");
        assert_eq!(lookup(VarType::Real, N_VARIABLES as u32), None);
    }

    #[test]
    fn every_model_parameter_is_a_variable_with_its_unit_and_tunability() {
        for p in &PARAMETERS {
            let v = VARIABLES.iter().find(|v| v.slot == Slot::Parameter(p.id)).unwrap();
            assert_eq!(v.name, p.name);
            assert_eq!(v.unit, Some(p.unit));
            assert_eq!(v.variability == Variability::Tunable, p.tunable);
        }
    }

    #[test]
    fn every_state_is_an_output_with_its_name_and_unit() {
        for (i, x) in STATES.iter().enumerate() {
            let v = VARIABLES.iter().find(|v| v.slot == Slot::State(i)).unwrap();
            assert_eq!((v.name, v.unit, v.description), (x.name, Some(x.unit), x.description));
            assert_eq!(v.causality, Causality::Output);
        }
    }

    #[test]
    fn every_state_has_its_derivative_after_the_revision_1_variables() {
        for (i, x) in STATES.iter().enumerate() {
            let d = VARIABLES.iter().find(|v| v.slot == Slot::Derivative(i)).unwrap();
            assert_eq!(d.name, format!("der({})", x.name));
            assert_eq!(d.unit.unwrap(), format!("{}/s", x.unit).replace("/s/s", "/s2"));
            assert_eq!(d.derivative_of().map(|v| v.slot), Some(Slot::State(i)));
            assert!(d.value_reference as usize >= N_REVISION_3_VARIABLES - N_STATES - 1);
        }
        assert_eq!(VARIABLES[N_REVISION_3_VARIABLES - N_STATES - 2].name, "counts1", "revision 1's last variable");
        assert_eq!(VARIABLES[N_REVISION_3_VARIABLES - 1].slot, Slot::EncoderPeriod, "revision 3's last variable");
    }

    #[test]
    fn the_optional_terms_and_the_drive_offset_come_after_the_encoder_period() {
        for s in Structure::ALL {
            let table = variables_for(s);
            let period = table.iter().position(|v| v.slot == Slot::EncoderPeriod).unwrap();
            let after: Vec<Slot> = table[period + 1..].iter().map(|v| v.slot).collect();
            let mut expected: Vec<Slot> = TERM_PARAMETERS.iter().map(|&id| Slot::Parameter(id)).collect();
            expected.extend(drive_offset(s.drive).map(Slot::DriveParameter));
            assert_eq!(after, expected, "{s}");
            for v in &table[period + 1..] {
                assert_eq!((v.causality, v.variability), (Causality::Parameter, Variability::Tunable), "{}", v.name);
            }
        }
    }

    #[test]
    fn signed_parameters_have_no_lower_bound() {
        for s in Structure::ALL {
            for v in variables_for(s) {
                let signed = match v.slot {
                    Slot::Parameter(id) => id.info().min == f64::NEG_INFINITY,
                    Slot::DriveParameter(id) => id.info().signed,
                    _ => continue,
                };
                assert_eq!(v.min.is_none(), signed, "{}", v.name);
            }
        }
        let min = |name| VARIABLES.iter().find(|v| v.name == name).map(|v| (v.min, v.min_exclusive)).unwrap();
        assert_eq!(min("fs1"), (Some(0.0), false));
        assert_eq!(min("vs1"), (Some(0.0), true));
        assert_eq!(min("k0").0, None);
    }

    #[test]
    fn start_values_follow_the_given_parameters() {
        let mut p = furuta_model::table1();
        p.b0 = 1.25e-4;
        let mut d = Defaults::from(p);
        d.cpr[1] = 2048;
        let b0 = VARIABLES.iter().find(|v| v.name == "b0").unwrap();
        assert_eq!(b0.start(&d), Some(StartValue::Real(1.25e-4)));
        let th1 = VARIABLES.iter().find(|v| v.name == "theta1").unwrap();
        assert_eq!(th1.start(&d), Some(StartValue::Real(core::f64::consts::PI)));
        assert_eq!(VARIABLES[0].start(&d), None);
        let cpr = |name| VARIABLES.iter().find(|v| v.name == name).unwrap().start(&d);
        assert_eq!((cpr("cpr0"), cpr("cpr1")), (Some(StartValue::Integer(500)), Some(StartValue::Integer(2048))));
    }

    #[test]
    fn the_parameters_that_make_the_current_a_state_say_they_are_positive() {
        for (s, name) in [(CURRENT_LOOP, "wc"), (VOLTAGE_INDUCTANCE, "Lm")] {
            let v = variables_for(s).iter().find(|v| v.name == name).unwrap();
            assert!(v.min_exclusive && v.min == Some(0.0), "{name}");
            assert!(v.description.contains("> 0") && !v.description.contains("(0:"), "{name}: {}", v.description);
        }
    }

    #[test]
    fn quadrature_counts_floor_and_refuse_overflow() {
        assert_eq!(quadrature_count(0.0, 500), Some(0));
        assert_eq!(quadrature_count(core::f64::consts::TAU, 500), Some(2000));
        assert_eq!(quadrature_count(core::f64::consts::PI, 1024), Some(2048));
        assert_eq!(quadrature_count(-1e-9, 500), Some(-1));
        assert_eq!(quadrature_count(1e12, 1024), None);
        assert_eq!(quadrature_count(f64::NAN, 1024), None);
    }
}
