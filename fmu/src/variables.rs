//! The one table of the FMU's variables.
//!
//! Everything an importer sees of a variable — name, value reference, type,
//! causality, variability, initial, unit, range, start value — is written here
//! once. The parameters' rows follow from the model's [`PARAMETERS`] and the
//! state outputs' from its [`STATES`]; a value reference is a position in the
//! table. `fmi2Get*`/`fmi2Set*` resolve value references through this table and
//! the modelDescription.xml writer walks it, so the two cannot disagree.

use furuta_model::state::{self, N_JOINTS, STATES};
use furuta_model::{
    CURRENT, DRIVE_PARAMETERS, Drive, DriveKind, DriveParameterId, LOOP_INITIAL_CURRENT, N_PARAMETERS, N_STATES,
    N_WITH_CURRENT, PARAMETERS, ParameterFile, ParameterId, Parameters, State,
};

/// The structure of an FMU: its drive (what its input is), and whether the motor current i
/// is a fifth continuous state (a current loop of bandwidth wc > 0, a motor with inductance
/// Lm > 0). Each structure has its own variable table, GUID and state format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Structure {
    /// The drive between the input and the arm.
    pub drive: DriveKind,
    /// Whether the motor current i \[A\] is a continuous state (`current`, `der(current)`).
    pub current_state: bool,
}

impl Structure {
    /// Every structure: the torque FMU, the current and voltage FMUs without and with the
    /// motor current as a state.
    pub const ALL: [Structure; 5] = [
        Structure { drive: DriveKind::Torque, current_state: false },
        Structure { drive: DriveKind::Current, current_state: false },
        Structure { drive: DriveKind::Voltage, current_state: false },
        Structure { drive: DriveKind::Current, current_state: true },
        Structure { drive: DriveKind::Voltage, current_state: true },
    ];

    /// Number of continuous states: 4 (θ0, θ̇0, θ1, θ̇1), 5 with the motor current i.
    pub const fn n_states(self) -> usize {
        if self.current_state { N_WITH_CURRENT } else { N_STATES }
    }
}

impl From<DriveKind> for Structure {
    /// The FMU of drive `kind` without a current state (wc = 0, Lm = 0).
    fn from(drive: DriveKind) -> Self {
        Structure { drive, current_state: false }
    }
}

impl From<&Drive> for Structure {
    /// The FMU of `drive`: with the motor current as a state where the drive has one.
    fn from(drive: &Drive) -> Self {
        Structure { drive: drive.kind, current_state: drive.has_current_state() }
    }
}

impl From<Drive> for Structure {
    fn from(drive: Drive) -> Self {
        Structure::from(&drive)
    }
}

impl core::fmt::Display for Structure {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match (self.drive, self.current_state) {
            (DriveKind::Current, true) => f.write_str("current drive with a current loop (wc > 0)"),
            (DriveKind::Voltage, true) => f.write_str("voltage drive with a motor inductance (Lm > 0)"),
            (DriveKind::Torque, _) => f.write_str("torque drive"),
            (d, false) => write!(f, "{d} drive"),
        }
    }
}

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
    /// Changes only at communication points (the Integer outputs).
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

/// Default encoder resolutions [counts per revolution], one encoder per joint: 500 on the arm, 1024 on the pendulum.
pub const DEFAULT_CPR: [i32; N_JOINTS] = [500, 1024];

/// What an FMU is packed with and an instance starts from: the start values of the
/// parameters and of the encoder resolutions (`cpr0`, `cpr1`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Defaults {
    /// The model's parameters.
    pub parameters: Parameters,
    /// Encoder resolution of joint j (0 the arm, 1 the pendulum) [lines per revolution, before ×4 decoding].
    pub cpr: [i32; N_JOINTS],
    /// The drive between the FMU's input and the arm ([`Drive::TORQUE`]: the input is the torque).
    pub drive: Drive,
}

impl Defaults {
    /// Table I with the default encoders ([`DEFAULT_CPR`]).
    pub fn table1() -> Self {
        Self::from(furuta_model::table1())
    }

    /// The defaults a parameter file gives: its parameters, and its `cpr0`/`cpr1` where it
    /// names them ([`DEFAULT_CPR`] otherwise).
    pub fn from_file(file: &ParameterFile) -> Self {
        let cpr = core::array::from_fn(|j| file.cpr[j].unwrap_or(DEFAULT_CPR[j]));
        Self { parameters: file.parameters, cpr, drive: file.drive }
    }

    /// As a parameter file that names every parameter and both encoder resolutions.
    pub fn to_file(&self) -> ParameterFile {
        ParameterFile { parameters: self.parameters, cpr: self.cpr.map(Some), drive: self.drive }
    }
}

impl From<Parameters> for Defaults {
    /// `parameters` with the default encoders ([`DEFAULT_CPR`]).
    fn from(parameters: Parameters) -> Self {
        Self { parameters, cpr: DEFAULT_CPR, drive: Drive::TORQUE }
    }
}

impl From<&Parameters> for Defaults {
    /// `parameters` with the default encoders ([`DEFAULT_CPR`]).
    fn from(parameters: &Parameters) -> Self {
        Self::from(*parameters)
    }
}

/// Default initial state x = (θ0, θ̇0, θ1, θ̇1): at rest, hanging (θ1 = π).
pub const DEFAULT_STATE: State = {
    let mut x = [0.0; N_STATES];
    x[state::THETA1] = core::f64::consts::PI;
    x
};

/// The variables of one joint's encoder: its resolution (a parameter) and its count (an output).
pub(crate) struct Encoder {
    /// Name of the resolution variable.
    pub cpr: &'static str,
    /// Meaning of the resolution variable.
    cpr_description: &'static str,
    /// Name of the count variable.
    counts: &'static str,
    /// Meaning of the count variable.
    counts_description: &'static str,
}

/// The encoders, one per joint (0 the arm, 1 the pendulum).
pub(crate) const ENCODERS: [Encoder; N_JOINTS] = [
    Encoder {
        cpr: "cpr0",
        cpr_description: "Arm encoder resolution, counts per revolution before x4 decoding",
        counts: "counts0",
        counts_description: "Arm encoder x4 quadrature count, floor(theta0*4*cpr0/(2*pi))",
    },
    Encoder {
        cpr: "cpr1",
        cpr_description: "Pendulum encoder resolution, counts per revolution before x4 decoding",
        counts: "counts1",
        counts_description: "Pendulum encoder x4 quadrature count, floor(theta1*4*cpr1/(2*pi))",
    },
];

const TIME: Variable = Variable {
    name: "time",
    value_reference: 0,
    ty: VarType::Real,
    causality: Causality::Independent,
    variability: Variability::Continuous,
    initial: None,
    unit: Some("s"),
    min: None,
    min_exclusive: false,
    description: "Simulation time",
    slot: Slot::Time,
};

const fn tau(vr: u32) -> Variable {
    Variable {
        name: "tau",
        value_reference: vr,
        ty: VarType::Real,
        causality: Causality::Input,
        variability: Variability::Continuous,
        initial: None,
        unit: Some("N.m"),
        min: None,
        min_exclusive: false,
        description: "Motor torque on the arm, held constant over each communication step",
        slot: Slot::Tau,
    }
}

const fn param(vr: u32, i: usize) -> Variable {
    let p = &PARAMETERS[i];
    Variable {
        name: p.name,
        value_reference: vr,
        ty: VarType::Real,
        causality: Causality::Parameter,
        variability: if p.tunable { Variability::Tunable } else { Variability::Fixed },
        initial: Some(Initial::Exact),
        unit: Some(p.unit),
        min: Some(p.min),
        min_exclusive: !p.min_inclusive,
        description: p.description,
        slot: Slot::Parameter(p.id),
    }
}

const fn cpr(vr: u32, joint: usize) -> Variable {
    Variable {
        name: ENCODERS[joint].cpr,
        value_reference: vr,
        ty: VarType::Integer,
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: Some(Initial::Exact),
        unit: None,
        min: Some(1.0),
        min_exclusive: false,
        description: ENCODERS[joint].cpr_description,
        slot: Slot::Cpr(joint),
    }
}

const fn state_output(vr: u32, i: usize) -> Variable {
    let s = &STATES[i];
    Variable {
        name: s.name,
        value_reference: vr,
        ty: VarType::Real,
        causality: Causality::Output,
        variability: Variability::Continuous,
        initial: Some(Initial::Exact),
        unit: Some(s.unit),
        min: None,
        min_exclusive: false,
        description: s.description,
        slot: Slot::State(i),
    }
}

const fn energy(vr: u32) -> Variable {
    Variable {
        name: "energy",
        value_reference: vr,
        ty: VarType::Real,
        causality: Causality::Output,
        variability: Variability::Continuous,
        initial: Some(Initial::Calculated),
        unit: Some("J"),
        min: None,
        min_exclusive: false,
        description: "Total mechanical energy K + V, zero upright at rest",
        slot: Slot::Energy,
    }
}

const fn counts(vr: u32, joint: usize) -> Variable {
    Variable {
        name: ENCODERS[joint].counts,
        value_reference: vr,
        ty: VarType::Integer,
        causality: Causality::Output,
        variability: Variability::Discrete,
        initial: Some(Initial::Calculated),
        unit: None,
        min: None,
        min_exclusive: false,
        description: ENCODERS[joint].counts_description,
        slot: Slot::Counts(joint),
    }
}

/// The state derivatives' names, units and meanings, in the order of [`STATES`]
/// (a test checks each against its state's name and unit).
const DERIVATIVES: [(&str, &str, &str); N_STATES] = [
    ("der(theta0)", "rad/s", "Time derivative of theta0 (Model Exchange state derivative)"),
    ("der(omega0)", "rad/s2", "Time derivative of omega0, the arm's angular acceleration"),
    ("der(theta1)", "rad/s", "Time derivative of theta1 (Model Exchange state derivative)"),
    ("der(omega1)", "rad/s2", "Time derivative of omega1, the pendulum's angular acceleration"),
];

/// The name of the derivative of state component `i` (`der(theta0)`, …).
pub(crate) fn derivative_name(i: usize) -> &'static str {
    if i == CURRENT {
        return CURRENT_DERIVATIVE.0;
    }
    DERIVATIVES.get(i).map_or("der(?)", |d| d.0)
}

/// The motor current's derivative: name, unit, meaning.
const CURRENT_DERIVATIVE: (&str, &str, &str) =
    ("der(current)", "A/s", "Time derivative of the motor current (Model Exchange state derivative)");

const fn derivative(vr: u32, i: usize) -> Variable {
    let (name, unit, description) = if i == CURRENT { CURRENT_DERIVATIVE } else { DERIVATIVES[i] };
    Variable {
        name,
        value_reference: vr,
        ty: VarType::Real,
        causality: Causality::Local,
        variability: Variability::Continuous,
        initial: Some(Initial::Calculated),
        unit: Some(unit),
        min: None,
        min_exclusive: false,
        description,
        slot: Slot::Derivative(i),
    }
}

/// Number of variables: time, τ, the parameters, the encoder resolutions, the
/// states, the energy, the encoder counts and the state derivatives.
const N_VARIABLES: usize = 2 + N_PARAMETERS + N_JOINTS + N_STATES + 1 + N_JOINTS + N_STATES;

/// Every variable, in the order of the XML's ModelVariables: time, τ, the
/// parameters (in the order of [`PARAMETERS`]), the encoder resolutions, the
/// states (in the order of [`STATES`]), the energy, the encoder counts, the
/// state derivatives (appended last, so that the value references of interface
/// revision 1 stay as they were). The value reference of each is its position.
const TORQUE_TABLE: [Variable; N_VARIABLES] = {
    let mut v = [TIME; N_VARIABLES];
    let mut k = 1;
    v[k] = tau(k as u32);
    k += 1;
    let mut i = 0;
    while i < N_PARAMETERS {
        v[k] = param(k as u32, i);
        (k, i) = (k + 1, i + 1);
    }
    let mut joint = 0;
    while joint < N_JOINTS {
        v[k] = cpr(k as u32, joint);
        (k, joint) = (k + 1, joint + 1);
    }
    let mut i = 0;
    while i < N_STATES {
        v[k] = state_output(k as u32, i);
        (k, i) = (k + 1, i + 1);
    }
    v[k] = energy(k as u32);
    k += 1;
    let mut joint = 0;
    while joint < N_JOINTS {
        v[k] = counts(k as u32, joint);
        (k, joint) = (k + 1, joint + 1);
    }
    let mut i = 0;
    while i < N_STATES {
        v[k] = derivative(k as u32, i);
        (k, i) = (k + 1, i + 1);
    }
    assert!(k == N_VARIABLES);
    v
};

/// The torque FMU's variables (as a static: one address for every lookup).
pub(crate) static VARIABLES: [Variable; N_VARIABLES] = TORQUE_TABLE;

/// The drive parameters a drive FMU of `kind` has as variables, in table order: those the
/// four-state model uses (km, Rm, v_max for the voltage drive; km, i_max for the current
/// drive). Lm and wc are 0 in these FMUs (no current state).
pub const fn drive_parameter_ids(kind: DriveKind) -> &'static [DriveParameterId] {
    match kind {
        DriveKind::Torque => &[],
        DriveKind::Current => &[DriveParameterId::Km, DriveParameterId::IMax],
        DriveKind::Voltage => &[DriveParameterId::Km, DriveParameterId::Rm, DriveParameterId::VMax],
    }
}

/// The drive parameters the FMU of `structure` has as variables, in table order: those of
/// [`drive_parameter_ids`], and with the motor current as a state also the one that makes it
/// a state (wc for the current drive, Lm for the voltage drive; > 0 there).
pub const fn drive_parameter_ids_of(structure: Structure) -> &'static [DriveParameterId] {
    match (structure.drive, structure.current_state) {
        (DriveKind::Current, true) => &[DriveParameterId::Km, DriveParameterId::Wc, DriveParameterId::IMax],
        (DriveKind::Voltage, true) => {
            &[DriveParameterId::Km, DriveParameterId::Rm, DriveParameterId::Lm, DriveParameterId::VMax]
        }
        (kind, _) => drive_parameter_ids(kind),
    }
}

const fn drive_input(vr: u32, kind: DriveKind) -> Variable {
    let (name, unit, description) = match kind {
        DriveKind::Voltage => (
            "voltage",
            "V",
            "Voltage applied to the motor (clamped at +-v_max), held constant over each communication step",
        ),
        _ => (
            "current_command",
            "A",
            "Current command of the servo drive (clamped at +-i_max), held constant over each communication step",
        ),
    };
    Variable { name, unit: Some(unit), description, ..tau(vr) }
}

/// The variable of drive parameter `id`. Those that may be 0 (wc, Lm) are > 0 in an FMU
/// where they make the current a state, the only FMU that has them as variables: their
/// descriptions say so instead of the parameter file's meaning of 0.
const fn drive_param(vr: u32, id: DriveParameterId) -> Variable {
    let p = &DRIVE_PARAMETERS[id as usize];
    let makes_state = matches!(id, DriveParameterId::Wc | DriveParameterId::Lm);
    let description = match id {
        DriveParameterId::Wc => "Current-loop bandwidth (> 0: the motor current is a state of this FMU)",
        DriveParameterId::Lm => "Motor winding inductance (> 0: the motor current is a state of this FMU)",
        _ => p.description,
    };
    Variable {
        name: p.name,
        value_reference: vr,
        ty: VarType::Real,
        causality: Causality::Parameter,
        variability: Variability::Tunable,
        initial: Some(Initial::Exact),
        unit: Some(p.unit),
        min: Some(0.0),
        min_exclusive: !p.min_inclusive || makes_state,
        description,
        slot: Slot::DriveParameter(id),
    }
}

const fn drive_output(vr: u32, slot: Slot) -> Variable {
    let (name, unit, description) = match slot {
        Slot::Current => ("current", "A", "Motor current i"),
        _ => ("tau", "N.m", "Motor torque on the arm, km*i"),
    };
    Variable {
        name,
        value_reference: vr,
        ty: VarType::Real,
        causality: Causality::Output,
        variability: Variability::Continuous,
        initial: Some(Initial::Calculated),
        unit: Some(unit),
        min: None,
        min_exclusive: false,
        description,
        slot,
    }
}

/// Number of variables of a drive FMU of `kind`: those of the torque FMU, its drive
/// parameters, the motor current and the torque.
const fn n_drive_variables(structure: Structure) -> usize {
    N_VARIABLES + drive_parameter_ids_of(structure).len() + 2 + if structure.current_state { 1 } else { 0 }
}

/// The motor current as the fifth continuous state: an output with a start value.
const fn current_state(vr: u32) -> Variable {
    Variable {
        initial: Some(Initial::Exact),
        description: "Motor current i, the fifth continuous state",
        ..drive_output(vr, Slot::Current)
    }
}

/// The variables of a drive FMU: the torque FMU's with the input (value reference 1)
/// renamed to the drive's command, then the drive parameters, `current` and `tau` (outputs),
/// and with the motor current as a state `der(current)` last.
const fn drive_table<const N: usize>(structure: Structure) -> [Variable; N] {
    let kind = structure.drive;
    let mut v = [TIME; N];
    let mut k = 0;
    while k < N_VARIABLES {
        v[k] = TORQUE_TABLE[k];
        k += 1;
    }
    v[1] = drive_input(1, kind);
    let ids = drive_parameter_ids_of(structure);
    let mut i = 0;
    while i < ids.len() {
        v[k] = drive_param(k as u32, ids[i]);
        (k, i) = (k + 1, i + 1);
    }
    v[k] = if structure.current_state { current_state(k as u32) } else { drive_output(k as u32, Slot::Current) };
    v[k + 1] = drive_output(k as u32 + 1, Slot::Torque);
    k += 2;
    if structure.current_state {
        v[k] = derivative(k as u32, CURRENT);
        k += 1;
    }
    assert!(k == N);
    v
}

const CURRENT_DRIVE: Structure = Structure { drive: DriveKind::Current, current_state: false };
const VOLTAGE_DRIVE: Structure = Structure { drive: DriveKind::Voltage, current_state: false };
const CURRENT_LOOP: Structure = Structure { drive: DriveKind::Current, current_state: true };
const VOLTAGE_INDUCTANCE: Structure = Structure { drive: DriveKind::Voltage, current_state: true };

/// The variables of the current-drive FMU.
pub(crate) static CURRENT_VARIABLES: [Variable; n_drive_variables(CURRENT_DRIVE)] = drive_table(CURRENT_DRIVE);

/// The variables of the voltage-drive FMU.
pub(crate) static VOLTAGE_VARIABLES: [Variable; n_drive_variables(VOLTAGE_DRIVE)] = drive_table(VOLTAGE_DRIVE);

/// The variables of the current-drive FMU whose loop has a finite bandwidth (current as a state).
pub(crate) static CURRENT_LOOP_VARIABLES: [Variable; n_drive_variables(CURRENT_LOOP)] = drive_table(CURRENT_LOOP);

/// The variables of the voltage-drive FMU whose motor has an inductance (current as a state).
pub(crate) static VOLTAGE_INDUCTANCE_VARIABLES: [Variable; n_drive_variables(VOLTAGE_INDUCTANCE)] =
    drive_table(VOLTAGE_INDUCTANCE);

/// Every variable of the torque FMU, in the order of modelDescription.xml.
pub fn variables() -> &'static [Variable] {
    &VARIABLES
}

/// Every variable of the FMU of `structure` (a [`DriveKind`] for the FMUs without a current
/// state, a [`Drive`] for the FMU of that drive): input u the torque, the current command or
/// the voltage.
#[inline]
pub fn variables_for(structure: impl Into<Structure>) -> &'static [Variable] {
    let s = structure.into();
    match (s.drive, s.current_state) {
        (DriveKind::Torque, _) => &VARIABLES,
        (DriveKind::Current, false) => &CURRENT_VARIABLES,
        (DriveKind::Voltage, false) => &VOLTAGE_VARIABLES,
        (DriveKind::Current, true) => &CURRENT_LOOP_VARIABLES,
        (DriveKind::Voltage, true) => &VOLTAGE_INDUCTANCE_VARIABLES,
    }
}

/// The variable of type `ty` with value reference `vr` of the torque FMU, if there is one.
#[cfg(test)]
pub fn lookup(ty: VarType, vr: u32) -> Option<&'static Variable> {
    lookup_for(DriveKind::Torque, ty, vr)
}

/// The variable of type `ty` with value reference `vr` of the FMU of `structure`, if there is one.
#[inline]
pub fn lookup_for(structure: impl Into<Structure>, ty: VarType, vr: u32) -> Option<&'static Variable> {
    variables_for(structure).get(vr as usize).filter(|v| v.ty == ty && v.value_reference == vr)
}

/// The table `v` belongs to (the torque FMU's for a variable of none of them). The tables
/// are statics, so that a variable of one is at one address wherever it was looked up.
fn table_of(v: &Variable) -> &'static [Variable] {
    let tables = Structure::ALL.map(variables_for);
    let at = |t: &'static [Variable]| t.get(v.value_reference as usize);
    let same = tables.iter().copied().find(|&t| at(t).is_some_and(|w| core::ptr::eq(w, v)));
    same.or_else(|| tables.iter().copied().find(|&t| at(t) == Some(v))).unwrap_or(&VARIABLES)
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
    /// The start value of this variable for an FMU packed with `defaults`, or
    /// `None` where FMI forbids one (time, calculated outputs).
    pub fn start(&self, defaults: &Defaults) -> Option<StartValue> {
        match self.slot {
            Slot::Time | Slot::Energy | Slot::Counts(_) | Slot::Derivative(_) => None,
            Slot::Tau => Some(StartValue::Real(0.0)),
            // The motor current as a state starts where the model's drive starts it (at rest).
            Slot::Current if self.initial == Some(Initial::Exact) => Some(StartValue::Real(LOOP_INITIAL_CURRENT)),
            Slot::Current | Slot::Torque => None,
            Slot::DriveParameter(id) => Some(StartValue::Real(defaults.drive.parameters[id])),
            Slot::Parameter(id) => Some(StartValue::Real(defaults.parameters[id])),
            Slot::State(i) => Some(StartValue::Real(DEFAULT_STATE[i])),
            Slot::Cpr(i) => Some(StartValue::Integer(defaults.cpr[i])),
        }
    }

    /// 1-based index of this variable in ModelVariables (as ModelStructure refers to it).
    pub fn index(&self) -> usize {
        self.value_reference as usize + 1
    }

    /// For a state derivative `der(x)`, the state variable x it is the derivative of
    /// (the XML's `derivative` attribute names that variable's index).
    pub fn derivative_of(&self) -> Option<&'static Variable> {
        match self.slot {
            Slot::Derivative(CURRENT) => table_of(self).iter().find(|v| v.slot == Slot::Current),
            Slot::Derivative(i) => table_of(self).iter().find(|v| v.slot == Slot::State(i)),
            _ => None,
        }
    }

    /// The knowns this variable depends on, as ModelStructure lists them (FMI 2.0
    /// §2.2.8), sorted by index; `None` for a variable that is no unknown (not
    /// an output, a state derivative or an initial unknown).
    ///
    /// In `phase` [`Phase::Continuous`] (Outputs, Derivatives) the knowns are the
    /// input τ and the continuous states; in [`Phase::Initialization`]
    /// (InitialUnknowns) they are τ and the variables with `initial="exact"`: the
    /// states and the parameters. The lists follow eqs. (10)–(11) of the paper:
    /// no output or derivative depends on θ0 (the model is invariant under a
    /// rotation of the arm), only the accelerations depend on τ, the energy's
    /// kinetic and potential parts on θ1, θ̇0, θ̇1. An output that is itself a
    /// state depends on none of the knowns (as in the Modelica Association's
    /// reference FMUs: its value is the known itself).
    pub fn dependencies(&self, phase: Phase) -> Option<Vec<&'static Variable>> {
        use furuta_model::ParameterId as P;
        use state::{OMEGA0, OMEGA1, THETA1};
        let joint_of_angle = |i: usize| (0..N_JOINTS).find(|&j| state::angle(j) == i);
        let init = phase == Phase::Initialization;
        let states = |ids: &[usize]| ids.iter().map(|&i| Slot::State(i)).collect::<Vec<_>>();
        let params = |ids: &[P]| ids.iter().map(|&id| Slot::Parameter(id)).collect::<Vec<_>>();
        let table = table_of(self);
        let drive_params = || table.iter().filter(|v| matches!(v.slot, Slot::DriveParameter(_))).map(|v| v.slot);
        let back_emf = table.iter().any(|v| v.slot == Slot::DriveParameter(DriveParameterId::Rm));
        let current_state = table.iter().any(|v| v.slot == Slot::Derivative(CURRENT));
        let km = Slot::DriveParameter(DriveParameterId::Km);
        let mut slots: Vec<Slot> = match self.slot {
            Slot::State(_) if self.causality == Causality::Output => Vec::new(),
            // With the motor current as a state, the output `current` is that state.
            Slot::Current if current_state => Vec::new(),
            // tau = km*i with i the state.
            Slot::Torque if current_state => {
                let mut d = vec![Slot::Current];
                if init {
                    d.push(km);
                }
                d
            }
            // di/dt = wc*(clamp(u) - i)  or  (clamp(v) - Rm*i - km*omega0)/Lm.
            Slot::Derivative(CURRENT) => {
                let mut d = vec![Slot::Tau, Slot::Current];
                if back_emf {
                    d.push(Slot::State(OMEGA0));
                }
                if init {
                    d.extend(drive_params());
                }
                d
            }
            // The accelerations with the torque km*i: the current instead of the input.
            Slot::Derivative(i) if current_state && joint_of_angle(i).is_none() => {
                let mut d = states(&[OMEGA0, THETA1, OMEGA1]);
                d.push(Slot::Current);
                if init {
                    d.extend(PARAMETERS.iter().map(|p| Slot::Parameter(p.id)));
                    d.push(km);
                }
                d
            }
            // i = clamp(u)  or  i = (clamp(u) - km*omega0)/Rm, and tau = km*i.
            Slot::Current | Slot::Torque => {
                let mut d = vec![Slot::Tau];
                if back_emf {
                    d.push(Slot::State(OMEGA0));
                }
                if init {
                    d.extend(drive_params());
                }
                d
            }
            Slot::Energy => {
                let mut d = states(&[OMEGA0, THETA1, OMEGA1]);
                if init {
                    d.extend(params(&[P::I0, P::L0, P::M1, P::L1, P::J1, P::G]));
                }
                d
            }
            Slot::Counts(joint) => {
                let mut d = vec![Slot::State(state::angle(joint))];
                if init {
                    d.push(Slot::Cpr(joint));
                }
                d
            }
            // der(θj) = θ̇j for the angle of each joint j.
            Slot::Derivative(i) if joint_of_angle(i).is_some() => {
                joint_of_angle(i).map(|j| Slot::State(state::rate(j))).into_iter().collect()
            }
            // The accelerations of eq. (10)-(11): every parameter but the encoders'.
            Slot::Derivative(_) => {
                let mut d = states(&[OMEGA0, THETA1, OMEGA1]);
                d.push(Slot::Tau);
                if init {
                    d.extend(PARAMETERS.iter().map(|p| Slot::Parameter(p.id)));
                    d.extend(drive_params());
                }
                d
            }
            _ => return None,
        };
        slots.sort_by_key(|s| table.iter().position(|v| v.slot == *s));
        Some(slots.iter().filter_map(|s| table.iter().find(|v| v.slot == *s)).collect())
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

/// The ×4 quadrature count of an encoder with `cpr` counts per revolution at angle `theta` \[rad\]:
/// ⌊θ·4·cpr/(2π)⌋, or `None` if it does not fit an `fmi2Integer`.
#[inline]
pub(crate) fn quadrature_count(theta: f64, cpr: i32) -> Option<i32> {
    let c = (theta / core::f64::consts::TAU * (4.0 * f64::from(cpr))).floor();
    (c.is_finite() && c >= f64::from(i32::MIN) && c <= f64::from(i32::MAX)).then_some(c as i32)
}

#[cfg(test)]
mod tests {
    use super::*;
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
            assert!(d.value_reference as usize >= N_VARIABLES - N_STATES);
        }
        assert_eq!(VARIABLES[N_VARIABLES - N_STATES - 1].name, "counts1", "revision 1's last variable");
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
