//! The model's parameters: one table from which the struct, the name list,
//! array conversion, the parameter file's keys ([`ParameterFile`](crate::ParameterFile)) and
//! the FMU's parameter variables follow.
//!
//! Adding a parameter is one row in the [`parameters!`] call below (plus the
//! physics that uses it): its field, [`ParameterId`] variant, [`PARAMETERS`] entry,
//! Table I default, range, FMU variability, parameter-file key and array slot all
//! come from that row.

use crate::error::ModelError;
use crate::scalar::Real;

/// What is known of one parameter: its name, symbol, unit, meaning, default and range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParameterInfo {
    /// Which parameter this row describes.
    pub id: ParameterId,
    /// Name in parameter files, the FMU and the command line (`I0`, `L0`, …).
    pub name: &'static str,
    /// Symbol in reports and documents (`I₀`, `L₀`, …).
    pub symbol: &'static str,
    /// Unit, in the FMI spelling (`kg.m2`, `N.m.s/rad`, …).
    pub unit: &'static str,
    /// One-line meaning.
    pub description: &'static str,
    /// Table I value (or the default where Table I has none).
    pub default: f64,
    /// Lower bound of the physical range.
    pub min: f64,
    /// Whether the lower bound itself is allowed (friction may be 0, an inertia may not).
    pub min_inclusive: bool,
    /// Upper bound of the physical range (inclusive; `f64::INFINITY` where there is none).
    pub max: f64,
    /// Whether an importer may change the parameter during a run (FMU variability
    /// `tunable`; otherwise `fixed`): friction yes, geometry no.
    pub tunable: bool,
}

/// Lower bound 0, the bound itself excluded (inertias, masses, lengths, g, eps, Stribeck speeds):
/// (min, whether min itself is allowed).
const POSITIVE: (f64, bool) = (0.0, false);
/// Lower bound 0, the bound itself allowed (friction).
const NON_NEGATIVE: (f64, bool) = (0.0, true);
/// Either sign (the arm spring and the bias torque: a fit reports an absent term as a value
/// near 0 with its standard error, not as a value pinned at a bound).
const SIGNED: (f64, bool) = (f64::NEG_INFINITY, true);
/// FMU variability `tunable`.
const TUNABLE: bool = true;
/// FMU variability `fixed`.
const FIXED: bool = false;

/// Declares the parameter table. Each row:
/// `doc, field, Variant, "name", "symbol", "unit", "description", default, lower bound kind, variability;`
///
/// The rows after `eps` are the optional terms of real rigs (an arm spring, a bias torque,
/// Stribeck friction): 0 switches each off, so that a parameter set without them is the
/// paper's model with viscous and Coulomb friction. They come last so that the FMU can
/// append them to its variables ([`N_CORE_PARAMETERS`]).
macro_rules! parameters {
    ($( #[doc = $doc:literal] $field:ident, $variant:ident, $name:literal, $symbol:literal, $unit:literal,
        $description:literal, $default:expr, $bound:expr, $tunable:expr; )+) => {
        /// The physical parameters of the pendulum and its joint friction.
        ///
        /// Generic over the scalar so the identification can carry derivatives through
        /// the model; everything a user touches is `Parameters<f64>`, the default.
        /// Names in parameter files and in the FMU are the ones in [`PARAMETERS`].
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Parameters<T = f64> {
            $( #[doc = $doc] pub $field: T, )+
        }

        /// How many parameters the model has: the length of [`PARAMETERS`] and of [`Parameters::to_array`].
        pub const N_PARAMETERS: usize = [$($name),+].len();

        /// Names a parameter; the order is that of [`PARAMETERS`] and of [`Parameters::to_array`].
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum ParameterId {
            $( #[doc = $doc] $variant, )+
        }

        impl ParameterId {
            /// Every parameter, in table order.
            pub const ALL: [ParameterId; N_PARAMETERS] = [$(ParameterId::$variant),+];
        }

        /// Every parameter, in the order of the fields of [`Parameters`].
        pub const PARAMETERS: [ParameterInfo; N_PARAMETERS] = [$(
            ParameterInfo {
                id: ParameterId::$variant,
                name: $name,
                symbol: $symbol,
                unit: $unit,
                description: $description,
                default: $default,
                min: $bound.0,
                min_inclusive: $bound.1,
                max: f64::INFINITY,
                tunable: $tunable,
            }
        ),+];

        /// Table I of the paper, with the defaults of the friction parameters (0), of eps and of
        /// the optional terms (0: off).
        pub fn table1() -> Parameters {
            Parameters { $($field: $default),+ }
        }

        impl<T: Copy> Parameters<T> {
            /// The parameters as an array, in the order of [`PARAMETERS`].
            pub fn to_array(&self) -> [T; N_PARAMETERS] {
                [$(self.$field),+]
            }

            /// Parameters from an array in the order of [`PARAMETERS`].
            pub fn from_array(a: [T; N_PARAMETERS]) -> Self {
                let [$($field),+] = a;
                Self { $($field),+ }
            }
        }

        impl<T> core::ops::Index<ParameterId> for Parameters<T> {
            type Output = T;
            fn index(&self, id: ParameterId) -> &T {
                match id { $(ParameterId::$variant => &self.$field,)+ }
            }
        }

        impl<T> core::ops::IndexMut<ParameterId> for Parameters<T> {
            fn index_mut(&mut self, id: ParameterId) -> &mut T {
                match id { $(ParameterId::$variant => &mut self.$field,)+ }
            }
        }
    };
}

parameters! {
    /// Arm (plus motor rotor and hub) inertia about the motor axis, I0 [kg·m²]; a drive ([`Drive`](crate::Drive)) has no inertia of its own. Table I: 0.4592e-3.
    i0, I0, "I0", "I₀", "kg.m2", "Arm and rotor inertia about the motor axis", 0.4592e-3, POSITIVE, FIXED;
    /// Arm length, from the motor axis to the pendulum pivot, L0 [m]. Table I: 0.1414.
    l0, L0, "L0", "L₀", "m", "Arm length, motor axis to pendulum pivot", 0.1414, POSITIVE, FIXED;
    /// Pendulum mass, m1 [kg]. Table I: 0.038.
    m1, M1, "m1", "m₁", "kg", "Pendulum mass", 0.038, POSITIVE, FIXED;
    /// Distance from the pendulum pivot to its centre of mass, l1 [m]. Table I: 0.1475.
    l1, L1, "l1", "l₁", "m", "Pendulum centre-of-mass distance from its pivot", 0.1475, POSITIVE, FIXED;
    /// Pendulum inertia about its own centre of mass, J1 [kg·m²]. Table I: 0.2755e-3.
    j1, J1, "J1", "J₁", "kg.m2", "Pendulum inertia about its centre of mass", 0.2755e-3, POSITIVE, FIXED;
    /// Gravitational acceleration, g [m/s²]. Table I: 9.81.
    g, G, "g", "g", "m/s2", "Gravitational acceleration", 9.81, POSITIVE, FIXED;
    /// Arm viscous friction coefficient, b0 [N·m·s/rad]. Default 0.
    b0, B0, "b0", "b₀", "N.m.s/rad", "Arm viscous friction coefficient", 0.0, NON_NEGATIVE, TUNABLE;
    /// Arm Coulomb friction torque, fc0 [N·m]. Default 0.
    fc0, Fc0, "fc0", "fc₀", "N.m", "Arm Coulomb friction torque", 0.0, NON_NEGATIVE, TUNABLE;
    /// Pendulum viscous friction coefficient, b1 [N·m·s/rad]. Default 0.
    b1, B1, "b1", "b₁", "N.m.s/rad", "Pendulum viscous friction coefficient", 0.0, NON_NEGATIVE, TUNABLE;
    /// Pendulum Coulomb friction torque, fc1 [N·m]. Default 0.
    fc1, Fc1, "fc1", "fc₁", "N.m", "Pendulum Coulomb friction torque", 0.0, NON_NEGATIVE, TUNABLE;
    /// Velocity scale of the smooth Coulomb law fc·tanh(θ̇/eps), eps [rad/s]. Default 0.01.
    eps, Eps, "eps", "ε", "rad/s", "Velocity scale of the Coulomb law fc*tanh(w/eps)", 0.01, POSITIVE, FIXED;
    /// Arm spring stiffness about θ0 = 0, k0 [N·m/rad]: the torque −k0·θ0 on the arm (a pendulum encoder's cable pulls the arm back). Default 0 (no spring).
    k0, K0, "k0", "k₀", "N.m/rad", "Arm spring stiffness about theta0 = 0 (torque -k0*theta0)", 0.0, SIGNED, TUNABLE;
    /// Constant torque on the arm, tau_bias [N·m] (an amplifier's or a sensor's offset, a cable's pull). Default 0.
    tau_bias, TauBias, "tau_bias", "τ_b", "N.m", "Constant bias torque on the arm", 0.0, SIGNED, TUNABLE;
    /// Arm static friction torque of the Stribeck law, fs0 [N·m]: the arm's Coulomb torque is fc0 + (fs0 − fc0)·exp(−(θ̇0/vs0)²). 0 switches the Stribeck term off; otherwise fs0 ≥ fc0. Default 0.
    fs0, Fs0, "fs0", "fs₀", "N.m", "Arm static (Stribeck) friction torque; 0: no Stribeck term", 0.0, NON_NEGATIVE, TUNABLE;
    /// Pendulum static friction torque of the Stribeck law, fs1 [N·m] (as fs0, for the pendulum joint). Default 0.
    fs1, Fs1, "fs1", "fs₁", "N.m", "Pendulum static (Stribeck) friction torque; 0: no Stribeck term", 0.0, NON_NEGATIVE, TUNABLE;
    /// Arm Stribeck speed, vs0 [rad/s]: the rate over which the arm's friction falls from fs0 to fc0. Default 0.1 (used only where fs0 > 0).
    vs0, Vs0, "vs0", "v_s₀", "rad/s", "Arm Stribeck speed (friction falls from fs0 to fc0)", 0.1, POSITIVE, TUNABLE;
    /// Pendulum Stribeck speed, vs1 [rad/s]. Default 0.1 (used only where fs1 > 0).
    vs1, Vs1, "vs1", "v_s₁", "rad/s", "Pendulum Stribeck speed (friction falls from fs1 to fc1)", 0.1, POSITIVE, TUNABLE;
}

/// How many parameters the paper's model with viscous and Coulomb friction has (I0 … eps): the
/// ones before the optional terms in [`PARAMETERS`]. The FMU's variables list these first and
/// append the others, so that value references of earlier interface revisions keep their numbers.
pub const N_CORE_PARAMETERS: usize = ParameterId::Eps as usize + 1;

/// The optional terms' parameters, in table order (all but the first [`N_CORE_PARAMETERS`]).
pub const TERM_PARAMETERS: [ParameterId; N_PARAMETERS - N_CORE_PARAMETERS] = {
    let mut ids = [ParameterId::K0; N_PARAMETERS - N_CORE_PARAMETERS];
    let mut i = 0;
    while i < ids.len() {
        ids[i] = ParameterId::ALL[N_CORE_PARAMETERS + i];
        i += 1;
    }
    ids
};

/// The parameters' names, in table order (for messages that list them).
pub(crate) const NAMES: [&str; N_PARAMETERS] = {
    let mut names = [""; N_PARAMETERS];
    let mut i = 0;
    while i < N_PARAMETERS {
        names[i] = PARAMETERS[i].name;
        i += 1;
    }
    names
};

impl ParameterInfo {
    /// Whether the parameter must be > 0 (inertias, masses, lengths, g, eps, Stribeck speeds): a
    /// value at or through 0 is no bound to hold but a model that does not fit.
    pub fn strictly_positive(&self) -> bool {
        self.min == 0.0 && !self.min_inclusive
    }
}

impl ParameterId {
    /// Position of the parameter in [`PARAMETERS`] and [`Parameters::to_array`].
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The parameter's row of [`PARAMETERS`].
    pub fn info(self) -> &'static ParameterInfo {
        &PARAMETERS[self.index()]
    }

    /// The parameter's name in files, the FMU and the command line (`"I0"`, `"fc1"`, …).
    pub fn name(self) -> &'static str {
        self.info().name
    }

    /// The parameter called `name`, if there is one (names are case-sensitive).
    pub fn from_name(name: &str) -> Option<Self> {
        PARAMETERS.iter().find(|p| p.name == name).map(|p| p.id)
    }
}

impl core::str::FromStr for ParameterId {
    type Err = ModelError;
    fn from_str(name: &str) -> Result<Self, ModelError> {
        Self::from_name(name).ok_or_else(|| unknown(name))
    }
}

impl core::fmt::Display for ParameterId {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

impl Default for Parameters {
    fn default() -> Self {
        table1()
    }
}

impl<T: Copy> Parameters<T> {
    /// Applies `f` to every parameter (for example to lift them into dual numbers).
    pub fn map<U: Copy>(&self, f: impl FnMut(T) -> U) -> Parameters<U> {
        Parameters::from_array(self.to_array().map(f))
    }
}

impl<T: Real> Parameters<T> {
    /// The parameters' values without derivatives.
    pub fn re(&self) -> Parameters {
        self.map(Real::re)
    }
}

fn known_names() -> String {
    NAMES.join(", ")
}

impl Parameters {
    /// The value of the parameter called `name` (`"I0"`, `"fc1"`, …).
    ///
    /// # Errors
    /// [`ModelError::UnknownParameter`] if `name` is not a parameter.
    pub fn get(&self, name: &str) -> Result<f64, ModelError> {
        Ok(self[name.parse::<ParameterId>()?])
    }

    /// Sets the parameter called `name`, after checking the value against its range.
    ///
    /// # Errors
    /// [`ModelError::UnknownParameter`] for an unknown name,
    /// [`ModelError::InvalidParameter`] for a value outside the range; `self` is
    /// unchanged on error.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), ModelError> {
        self.set_id(name.parse()?, value)
    }

    /// Sets parameter `id`, after checking the value against its range.
    ///
    /// # Errors
    /// [`ModelError::InvalidParameter`] for a value outside the range; `self` is unchanged on error.
    pub fn set_id(&mut self, id: ParameterId, value: f64) -> Result<(), ModelError> {
        check(id.info(), value)?;
        self[id] = value;
        Ok(())
    }

    /// Checks every parameter against its range.
    ///
    /// # Errors
    /// [`ModelError::InvalidParameter`] naming the first parameter out of range.
    pub fn validate(&self) -> Result<(), ModelError> {
        for (info, v) in PARAMETERS.iter().zip(self.to_array()) {
            check(info, v)?;
        }
        for (fs, fc, name) in [(self.fs0, self.fc0, "fs0"), (self.fs1, self.fc1, "fs1")] {
            if fs != 0.0 && fs < fc {
                return Err(ModelError::InvalidParameter {
                    name,
                    value: fs,
                    reason: "must be 0 (no Stribeck term) or at least the joint's Coulomb torque (fc0, fc1)",
                });
            }
        }
        Ok(())
    }
}

fn unknown(name: &str) -> ModelError {
    ModelError::UnknownParameter { name: name.to_string(), known: known_names() }
}

fn check(info: &ParameterInfo, v: f64) -> Result<(), ModelError> {
    let err = |reason| Err(ModelError::InvalidParameter { name: info.name, value: v, reason });
    if !v.is_finite() {
        return err("not a finite number");
    }
    if info.min_inclusive && v < info.min {
        return err("must be >= 0");
    }
    if !info.min_inclusive && v <= info.min {
        return err("must be > 0");
    }
    debug_assert!(info.min == 0.0 || info.min == f64::NEG_INFINITY, "the messages above say 0");
    if v > info.max {
        return err("above the largest allowed value");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table1_is_valid_and_matches_the_info_table() {
        let p = table1();
        p.validate().unwrap();
        for (info, v) in PARAMETERS.iter().zip(p.to_array()) {
            assert_eq!(info.default, v, "{}", info.name);
        }
    }

    #[test]
    fn table1_inertias_follow_the_papers_derivation() {
        let i0 = (1.0 / 3.0) * 0.065 * 0.1414f64.powi(2) + 2.6e-5;
        let j1 = (1.0 / 12.0) * 0.038 * 0.295f64.powi(2);
        assert!((table1().i0 - i0).abs() < 1e-7);
        assert!((table1().j1 - j1).abs() < 1e-7);
    }

    #[test]
    fn set_rejects_out_of_range_and_keeps_the_old_value() {
        let mut p = table1();
        assert!(matches!(p.set("I0", 0.0), Err(ModelError::InvalidParameter { name: "I0", .. })));
        assert!(p.set("b0", -1e-3).is_err());
        assert!(p.set("J1", f64::NAN).is_err());
        assert!(matches!(p.set("I1", 1.0), Err(ModelError::UnknownParameter { .. })));
        assert_eq!(p, table1());
        p.set("b0", 0.0).unwrap();
        p.set("fc1", 2e-3).unwrap();
        assert_eq!(p.get("fc1").unwrap(), 2e-3);
    }

    #[test]
    fn the_optional_terms_are_off_by_default_and_checked() {
        let p = table1();
        assert_eq!((p.k0, p.tau_bias, p.fs0, p.fs1), (0.0, 0.0, 0.0, 0.0));
        assert_eq!(TERM_PARAMETERS.len() + N_CORE_PARAMETERS, N_PARAMETERS);
        assert_eq!(TERM_PARAMETERS[0], ParameterId::K0);
        assert_eq!(PARAMETERS[N_CORE_PARAMETERS - 1].id, ParameterId::Eps);
        let mut q = p;
        q.set("k0", -2e-3).unwrap();
        q.set("tau_bias", -1e-3).unwrap();
        assert!(q.set("vs0", 0.0).is_err(), "a Stribeck speed must be > 0");
        assert!(q.set("fs1", -1e-4).is_err());
        q.validate().unwrap();
        (q.fc1, q.fs1) = (2e-4, 1e-4);
        let err = q.validate().unwrap_err().to_string();
        assert!(err.contains("fs1") && err.contains("Coulomb"), "{err}");
        q.fs1 = 2e-4;
        q.validate().unwrap();
    }

    #[test]
    fn ids_names_indices_and_fields_agree() {
        let mut p = table1();
        for (i, id) in ParameterId::ALL.into_iter().enumerate() {
            assert_eq!(id.index(), i);
            assert_eq!(PARAMETERS[i].id, id);
            assert_eq!(ParameterId::from_name(id.name()), Some(id));
            assert_eq!(id.name().parse::<ParameterId>().unwrap(), id);
            assert_eq!(id.to_string(), id.name());
            assert_eq!(p[id], p.to_array()[i]);
            p[id] = 100.0 + i as f64;
            assert_eq!(p.to_array()[i], 100.0 + i as f64, "{id}");
        }
        assert_eq!(p, Parameters::from_array(p.to_array()));
        assert!(matches!("fc2".parse::<ParameterId>(), Err(ModelError::UnknownParameter { .. })));
        assert_eq!(ParameterId::from_name("i0"), None, "names are case-sensitive");
    }
}
