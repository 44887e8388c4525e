//! The FMI types of a variable: its attributes (base type, causality, variability, initial,
//! with the names modelDescription.xml spells them), where its value lives in an instance
//! ([`Slot`]), the row of the table itself ([`Variable`]) and its start value.

#[cfg(doc)]
use furuta_model::{CURRENT, state::STATES};
use furuta_model::{DriveParameterId, ParameterId};

/// FMI 2.0 base type of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum VarType {
    /// `fmi2Real` (`double`).
    Real,
    /// `fmi2Integer` (`int`).
    Integer,
    /// `fmi2Boolean` (no variable of this FMU has it).
    Boolean,
    /// `fmi2String` (no variable of this FMU has it).
    String,
}

/// FMI 2.0 causality.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Causality {
    /// The independent variable, time.
    Independent,
    /// A value the importer provides during the run.
    Input,
    /// A value the importer may set before (or, if tunable, during) the run.
    Parameter,
    /// A value the FMU computes.
    Output,
    /// A value the FMU computes that is no output (the state derivatives of Model Exchange).
    Local,
}

/// FMI 2.0 variability.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Variability {
    /// Fixed after initialization.
    Fixed,
    /// May be changed by the importer at communication points.
    Tunable,
    /// Changes only at communication points (Co-Simulation) or events (Model Exchange): the
    /// Integer outputs.
    Discrete,
    /// Changes continuously in time.
    Continuous,
}

/// FMI 2.0 `initial` attribute.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Initial {
    /// The start value is the initial value, and the importer may set it.
    Exact,
    /// The FMU computes the initial value; there is no start value.
    Calculated,
}

/// The names FMI 2.0 gives the values of an attribute (modelDescription.xml
/// spells them so; the documentation, the GUID's text and `furuta fmu
/// --variables` take them from here).
macro_rules! fmi_names {
    ($ty:ident { $($variant:ident => $name:literal),* $(,)? }) => {
        impl $ty {
            /// The name as modelDescription.xml spells it.
            pub const fn as_str(self) -> &'static str {
                match self {
                    $($ty::$variant => $name),*
                }
            }
        }

        impl core::fmt::Display for $ty {
            fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
                f.write_str(self.as_str())
            }
        }
    };
}

fmi_names!(VarType { Real => "Real", Integer => "Integer", Boolean => "Boolean", String => "String" });
fmi_names!(Causality { Independent => "independent", Input => "input", Parameter => "parameter", Output => "output", Local => "local" });
fmi_names!(Variability { Fixed => "fixed", Tunable => "tunable", Discrete => "discrete", Continuous => "continuous" });
fmi_names!(Initial { Exact => "exact", Calculated => "calculated" });

/// Where a variable's value lives in an instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Slot {
    /// Simulation time t \[s\].
    Time,
    /// The input u: the motor torque τ [N·m] of the torque FMU, the current command \[A\] of a
    /// current-drive FMU, the voltage \[V\] of a voltage-drive FMU.
    Tau,
    /// Drive parameter (km, Rm, i_max, v_max) of a drive FMU.
    DriveParameter(DriveParameterId),
    /// Motor current i \[A\] of a drive FMU (an output; in an FMU whose structure has a
    /// current state, the fifth continuous state).
    Current,
    /// Torque τ [N·m] the drive puts on the arm (an output of a drive FMU).
    Torque,
    /// Model parameter.
    Parameter(ParameterId),
    /// State component, index into x = (θ0, θ̇0, θ1, θ̇1) ([`STATES`]).
    State(usize),
    /// Total mechanical energy \[J\].
    Energy,
    /// Encoder resolution, counts per revolution (0: arm, 1: pendulum).
    Cpr(usize),
    /// ×4 quadrature count of an encoder (0: arm, 1: pendulum).
    Counts(usize),
    /// Sampling period of the encoders in Model Exchange T_enc \[s\].
    EncoderPeriod,
    /// Time derivative of state component i, ẋ\[i\] = f(x, τ)\[i\] (Model Exchange's `der(...)`);
    /// i = [`CURRENT`] (4) is `der(current)` [A/s] of an FMU with the motor current as a state.
    Derivative(usize),
}

/// One variable of the FMU.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variable {
    /// Name, exactly as in modelDescription.xml.
    pub name: &'static str,
    /// FMI value reference.
    pub value_reference: u32,
    /// Base type.
    pub ty: VarType,
    /// Causality.
    pub causality: Causality,
    /// Variability.
    pub variability: Variability,
    /// `initial`, where the XML states it (`None` for time and the input).
    pub initial: Option<Initial>,
    /// Unit (FMI spelling, defined in the XML's UnitDefinitions), if any.
    pub unit: Option<&'static str>,
    /// Lower bound, if any (in `unit`).
    pub min: Option<f64>,
    /// Whether the lower bound itself is excluded (inertias, masses: > 0).
    pub min_exclusive: bool,
    /// One-line meaning.
    pub description: &'static str,
    /// Where the value lives.
    pub slot: Slot,
}

/// A start value as written into the XML.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StartValue {
    /// Of a Real variable.
    Real(f64),
    /// Of an Integer variable.
    Integer(i32),
}

impl Variable {
    /// 1-based index of this variable in ModelVariables (as ModelStructure refers to it).
    pub fn index(&self) -> usize {
        self.value_reference as usize + 1
    }
}

/// Which ModelStructure list a dependency is for (FMI 2.0 §2.2.8).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// Outputs and Derivatives: the knowns are the inputs and the continuous states.
    Continuous,
    /// InitialUnknowns: the knowns are the inputs and the variables with `initial="exact"`.
    Initialization,
}
