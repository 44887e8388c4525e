//! The model's parameters, their units, defaults (Table I) and validation.

use crate::ModelError;
use crate::scalar::Real;
use serde::Deserialize;

/// The physical parameters of the pendulum and its joint friction.
///
/// Generic over the scalar so the identification can carry derivatives through
/// the model; everything a user touches is `Parameters<f64>`, the default.
/// Names in parameter files and in the FMU are the ones in [`PARAMETERS`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Parameters<T = f64> {
    /// Arm (plus rotor) inertia about the motor axis, I0 [kg·m²]. Table I: 0.4592e-3.
    pub i0: T,
    /// Arm length, from the motor axis to the pendulum pivot, L0 [m]. Table I: 0.1414.
    pub l0: T,
    /// Pendulum mass, m1 [kg]. Table I: 0.038.
    pub m1: T,
    /// Distance from the pendulum pivot to its centre of mass, l1 [m]. Table I: 0.1475.
    pub l1: T,
    /// Pendulum inertia about its own centre of mass, J1 [kg·m²]. Table I: 0.2755e-3.
    pub j1: T,
    /// Gravitational acceleration, g [m/s²]. Table I: 9.81.
    pub g: T,
    /// Arm viscous friction coefficient, b0 [N·m·s/rad]. Default 0.
    pub b0: T,
    /// Arm Coulomb friction torque, fc0 [N·m]. Default 0.
    pub fc0: T,
    /// Pendulum viscous friction coefficient, b1 [N·m·s/rad]. Default 0.
    pub b1: T,
    /// Pendulum Coulomb friction torque, fc1 [N·m]. Default 0.
    pub fc1: T,
    /// Velocity scale of the smooth Coulomb law fc·tanh(θ̇/eps), eps [rad/s]. Default 0.01.
    pub eps: T,
}

/// What is known of one parameter: its name, unit, meaning, default and range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParameterInfo {
    /// Name in parameter files, the FMU and the command line (`I0`, `L0`, …).
    pub name: &'static str,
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
    /// Whether an importer may change the parameter during a run (friction: yes; geometry: no).
    pub tunable: bool,
}

/// Table I of the paper, with the defaults of the friction parameters (0) and of eps.
pub fn table1() -> Parameters {
    Parameters {
        i0: 0.4592e-3,
        l0: 0.1414,
        m1: 0.038,
        l1: 0.1475,
        j1: 0.2755e-3,
        g: 9.81,
        b0: 0.0,
        fc0: 0.0,
        b1: 0.0,
        fc1: 0.0,
        eps: 0.01,
    }
}

impl Default for Parameters {
    fn default() -> Self {
        table1()
    }
}

const fn info(
    name: &'static str,
    unit: &'static str,
    description: &'static str,
    default: f64,
    min_inclusive: bool,
    tunable: bool,
) -> ParameterInfo {
    ParameterInfo { name, unit, description, default, min: 0.0, min_inclusive, tunable }
}

/// Every parameter, in the order of the fields of [`Parameters`].
pub const PARAMETERS: [ParameterInfo; 11] = [
    info("I0", "kg.m2", "Arm and rotor inertia about the motor axis", 0.4592e-3, false, false),
    info("L0", "m", "Arm length, motor axis to pendulum pivot", 0.1414, false, false),
    info("m1", "kg", "Pendulum mass", 0.038, false, false),
    info("l1", "m", "Pendulum centre-of-mass distance from its pivot", 0.1475, false, false),
    info("J1", "kg.m2", "Pendulum inertia about its centre of mass", 0.2755e-3, false, false),
    info("g", "m/s2", "Gravitational acceleration", 9.81, false, false),
    info("b0", "N.m.s/rad", "Arm viscous friction coefficient", 0.0, true, true),
    info("fc0", "N.m", "Arm Coulomb friction torque", 0.0, true, true),
    info("b1", "N.m.s/rad", "Pendulum viscous friction coefficient", 0.0, true, true),
    info("fc1", "N.m", "Pendulum Coulomb friction torque", 0.0, true, true),
    info("eps", "rad/s", "Velocity scale of the Coulomb law fc*tanh(w/eps)", 0.01, false, false),
];

impl<T: Copy> Parameters<T> {
    /// The parameters as an array, in the order of [`PARAMETERS`].
    pub fn to_array(&self) -> [T; 11] {
        [self.i0, self.l0, self.m1, self.l1, self.j1, self.g, self.b0, self.fc0, self.b1, self.fc1, self.eps]
    }

    /// Parameters from an array in the order of [`PARAMETERS`].
    pub fn from_array(a: [T; 11]) -> Self {
        let [i0, l0, m1, l1, j1, g, b0, fc0, b1, fc1, eps] = a;
        Self { i0, l0, m1, l1, j1, g, b0, fc0, b1, fc1, eps }
    }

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

/// Position of a parameter name in [`PARAMETERS`].
pub(crate) fn index_of(name: &str) -> Option<usize> {
    PARAMETERS.iter().position(|p| p.name == name)
}

fn known_names() -> String {
    PARAMETERS.iter().map(|p| p.name).collect::<Vec<_>>().join(", ")
}

impl Parameters {
    /// The value of the parameter called `name` (`"I0"`, `"fc1"`, …).
    ///
    /// # Errors
    /// [`ModelError::UnknownParameter`] if `name` is not a parameter.
    pub fn get(&self, name: &str) -> Result<f64, ModelError> {
        let i = index_of(name).ok_or_else(|| unknown(name))?;
        Ok(self.to_array()[i])
    }

    /// Sets the parameter called `name`, after checking the value against its range.
    ///
    /// # Errors
    /// [`ModelError::UnknownParameter`] for an unknown name,
    /// [`ModelError::InvalidParameter`] for a value outside the range; `self` is
    /// unchanged on error.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), ModelError> {
        let i = index_of(name).ok_or_else(|| unknown(name))?;
        check(&PARAMETERS[i], value)?;
        let mut a = self.to_array();
        a[i] = value;
        *self = Self::from_array(a);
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
        Ok(())
    }

    /// Reads a parameter file: TOML with top-level keys named as in
    /// [`PARAMETERS`]; keys not given keep their Table I default.
    ///
    /// ```
    /// let p = furuta_model::Parameters::from_toml_str("I0 = 5e-4\nb0 = 1e-4\n").unwrap();
    /// assert_eq!(p.i0, 5e-4);
    /// assert_eq!(p.l1, 0.1475);
    /// ```
    ///
    /// # Errors
    /// [`ModelError::ParameterFile`] with line and column for a syntax error, an
    /// unknown key, a value that is not a number or a value outside its range.
    pub fn from_toml_str(text: &str) -> Result<Self, ModelError> {
        let file: ParameterFile = toml::from_str(text).map_err(|e| {
            let (line, column) = e.span().map_or((1, 1), |s| line_column(text, s.start));
            ModelError::ParameterFile { line, column, message: e.message().trim().to_string() }
        })?;
        let mut p = table1();
        for (i, entry) in file.entries().into_iter().enumerate() {
            let Some(spanned) = entry else { continue };
            let value = *spanned.get_ref();
            if let Err(e) = p.set(PARAMETERS[i].name, value) {
                let (line, column) = line_column(text, spanned.span().start);
                return Err(ModelError::ParameterFile { line, column, message: e.to_string() });
            }
        }
        Ok(p)
    }

    /// Writes the parameters as a parameter file that [`Parameters::from_toml_str`] reads back.
    pub fn to_toml_string(&self) -> String {
        let mut s = String::from("# Furuta pendulum parameters (SI units).\n");
        for (info, v) in PARAMETERS.iter().zip(self.to_array()) {
            s.push_str(&format!("{} = {:e}  # [{}] {}\n", info.name, v, info.unit, info.description));
        }
        s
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
    Ok(())
}

/// 1-based line and column of byte offset `at` in `text`.
pub(crate) fn line_column(text: &str, at: usize) -> (usize, usize) {
    let before = &text[..at.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

type Entry = Option<toml::Spanned<f64>>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ParameterFile {
    #[serde(rename = "I0")]
    i0: Entry,
    #[serde(rename = "L0")]
    l0: Entry,
    m1: Entry,
    l1: Entry,
    #[serde(rename = "J1")]
    j1: Entry,
    g: Entry,
    b0: Entry,
    fc0: Entry,
    b1: Entry,
    fc1: Entry,
    eps: Entry,
}

impl ParameterFile {
    fn entries(self) -> [Entry; 11] {
        [self.i0, self.l0, self.m1, self.l1, self.j1, self.g, self.b0, self.fc0, self.b1, self.fc1, self.eps]
    }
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
    fn toml_round_trip() {
        let mut p = table1();
        p.b0 = 1.5e-4;
        p.fc1 = 3.25e-5;
        let back = Parameters::from_toml_str(&p.to_toml_string()).unwrap();
        assert_eq!(back, p);
    }

    #[test]
    fn toml_unknown_key_names_it_with_its_line() {
        let e = Parameters::from_toml_str("I0 = 1e-3\n\nJ2 = 4\n").unwrap_err();
        let ModelError::ParameterFile { line, message, .. } = e else { panic!("{e:?}") };
        assert_eq!(line, 3);
        assert!(message.contains("J2"), "{message}");
    }

    #[test]
    fn toml_bad_value_names_parameter_and_position() {
        let e = Parameters::from_toml_str("m1 = 0.04\nl1 = -0.1\n").unwrap_err();
        let ModelError::ParameterFile { line, column, message } = e else { panic!("{e:?}") };
        assert_eq!((line, column), (2, 6));
        assert!(message.contains("l1"), "{message}");
        let e = Parameters::from_toml_str("g = \"fast\"\n").unwrap_err();
        assert!(matches!(e, ModelError::ParameterFile { line: 1, .. }), "{e:?}");
    }

    #[test]
    fn resources_table1_toml_is_table1() {
        let text = include_str!("../../resources/table1.toml");
        assert_eq!(Parameters::from_toml_str(text).unwrap(), table1());
    }

    #[test]
    fn toml_accepts_integers() {
        assert_eq!(Parameters::from_toml_str("g = 10").unwrap().g, 10.0);
    }
}
