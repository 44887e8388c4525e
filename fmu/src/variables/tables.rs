//! The const tables of the FMU's variables: the rows of time, the input, the parameters, the
//! encoders, the states, the energy and the derivatives; the torque FMU's table and the drive
//! FMUs' tables built from it; the look-ups by value reference.

use super::structure::Structure;
use super::types::{Causality, Initial, Slot, VarType, Variability, Variable};
#[cfg(doc)]
use furuta_model::Drive;
use furuta_model::state::{N_JOINTS, STATES};
use furuta_model::{
    CURRENT, DRIVE_PARAMETERS, DriveKind, DriveParameterId, N_CORE_PARAMETERS, N_PARAMETERS, N_STATES, PARAMETERS,
    TERM_PARAMETERS,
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
        counts_description: "Arm encoder x4 quadrature count, floor(theta0*4*cpr0/(2*pi)); in Model Exchange sampled at the time events k*encoder_period",
    },
    Encoder {
        cpr: "cpr1",
        cpr_description: "Pendulum encoder resolution, counts per revolution before x4 decoding",
        counts: "counts1",
        counts_description: "Pendulum encoder x4 quadrature count, floor(theta1*4*cpr1/(2*pi)); in Model Exchange sampled at the time events k*encoder_period",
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
        // A signed parameter (the arm spring, the bias torque) has no lower bound.
        min: if p.min == f64::NEG_INFINITY { None } else { Some(p.min) },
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

/// The encoders' sampling period in Model Exchange: a fixed parameter (> 0).
const fn encoder_period(vr: u32) -> Variable {
    Variable {
        name: "encoder_period",
        value_reference: vr,
        ty: VarType::Real,
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: Some(Initial::Exact),
        unit: Some("s"),
        min: Some(0.0),
        min_exclusive: true,
        description: "Sampling period of counts0 and counts1 in Model Exchange (time events at k*encoder_period); Co-Simulation reads them at communication points",
        slot: Slot::EncoderPeriod,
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

/// Number of variables of interface revision 3: time, τ, the parameters of the paper's model
/// with viscous and Coulomb friction ([`N_CORE_PARAMETERS`]), the encoder resolutions, the
/// states, the energy, the encoder counts, the state derivatives and the encoders' sampling
/// period.
pub(super) const N_REVISION_3_VARIABLES: usize =
    2 + N_CORE_PARAMETERS + N_JOINTS + N_STATES + 1 + N_JOINTS + N_STATES + 1;

/// Number of the optional terms' parameters (arm spring, bias torque, Stribeck friction),
/// appended in interface revision 4.
const N_TERMS: usize = N_PARAMETERS - N_CORE_PARAMETERS;

/// Number of variables: those of interface revision 3 and the optional terms' parameters.
pub(super) const N_VARIABLES: usize = N_REVISION_3_VARIABLES + N_TERMS;

/// Every variable, in the order of the XML's ModelVariables: time, τ, the parameters of the
/// paper's model (the first [`N_CORE_PARAMETERS`] of [`PARAMETERS`]), the encoder
/// resolutions, the states (in the order of [`STATES`]), the energy, the encoder counts, the
/// state derivatives (appended after them, so that the value references of interface
/// revision 1 stay as they were), the encoders' sampling period (appended, for the same
/// reason), and last the optional terms' parameters ([`TERM_PARAMETERS`], appended in
/// revision 4, in table order). The value reference of each is its position.
const TORQUE_TABLE: [Variable; N_VARIABLES] = {
    let mut v = [TIME; N_VARIABLES];
    let mut k = 1;
    v[k] = tau(k as u32);
    k += 1;
    let mut i = 0;
    while i < N_CORE_PARAMETERS {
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
    v[k] = encoder_period(k as u32);
    k += 1;
    assert!(k == N_REVISION_3_VARIABLES);
    k = append_terms(&mut v, k);
    assert!(k == N_VARIABLES);
    v
};

/// Writes the optional terms' parameters ([`TERM_PARAMETERS`]) into `v` from position `k`
/// on, each with its position as value reference; returns the position after them.
const fn append_terms<const N: usize>(v: &mut [Variable; N], mut k: usize) -> usize {
    let mut i = 0;
    while i < N_TERMS {
        v[k] = param(k as u32, TERM_PARAMETERS[i] as usize);
        (k, i) = (k + 1, i + 1);
    }
    k
}

/// The torque FMU's variables (as a static: one address for every lookup).
pub(crate) static VARIABLES: [Variable; N_VARIABLES] = TORQUE_TABLE;

/// The drive parameters a drive FMU of `kind` has as variables of interface revision 3, in
/// table order: those the four-state model uses (km, Rm, v_max for the voltage drive; km,
/// i_max for the current drive). Lm and wc are 0 in these FMUs (no current state). The
/// drive's offset ([`drive_offset`]) is appended after the optional terms' parameters.
pub const fn drive_parameter_ids(kind: DriveKind) -> &'static [DriveParameterId] {
    match kind {
        DriveKind::Torque => &[],
        DriveKind::Current => &[DriveParameterId::Km, DriveParameterId::IMax],
        DriveKind::Voltage => &[DriveParameterId::Km, DriveParameterId::Rm, DriveParameterId::VMax],
    }
}

/// The drive parameters the FMU of `structure` has as variables of interface revision 3, in
/// table order: those of [`drive_parameter_ids`], and with the motor current as a state also
/// the one that makes it a state (wc for the current drive, Lm for the voltage drive; > 0
/// there). The drive's offset ([`drive_offset`]) comes last in the table.
pub const fn drive_parameter_ids_of(structure: Structure) -> &'static [DriveParameterId] {
    match (structure.drive, structure.current_state) {
        (DriveKind::Current, true) => &[DriveParameterId::Km, DriveParameterId::Wc, DriveParameterId::IMax],
        (DriveKind::Voltage, true) => {
            &[DriveParameterId::Km, DriveParameterId::Rm, DriveParameterId::Lm, DriveParameterId::VMax]
        }
        (kind, _) => drive_parameter_ids(kind),
    }
}

/// The offset of the drive `kind` (i_offset of the current drive, v_offset of the voltage
/// drive; none for the torque drive): the last variable of its FMUs, appended in interface
/// revision 4 after the optional terms' parameters.
pub const fn drive_offset(kind: DriveKind) -> Option<DriveParameterId> {
    match kind {
        DriveKind::Torque => None,
        DriveKind::Current => Some(DriveParameterId::IOffset),
        DriveKind::Voltage => Some(DriveParameterId::VOffset),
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
        // A signed parameter (the drive's offset) has no lower bound.
        min: if p.signed { None } else { Some(0.0) },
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

/// Number of variables of a drive FMU of `structure`: those of the torque FMU, its drive
/// parameters, the motor current and the torque (with the motor current as a state also
/// `der(current)`), and the drive's offset.
const fn n_drive_variables(structure: Structure) -> usize {
    N_VARIABLES
        + drive_parameter_ids_of(structure).len()
        + 2
        + if structure.current_state { 1 } else { 0 }
        + if drive_offset(structure.drive).is_some() { 1 } else { 0 }
}

/// The motor current as the fifth continuous state: an output with a start value.
const fn current_state(vr: u32) -> Variable {
    Variable {
        initial: Some(Initial::Exact),
        description: "Motor current i, the fifth continuous state",
        ..drive_output(vr, Slot::Current)
    }
}

/// The variables of a drive FMU: the torque FMU's of interface revision 1 and 2 with the
/// input (value reference 1) renamed to the drive's command, then the drive parameters,
/// `current` and `tau` (outputs), with the motor current as a state `der(current)`, then
/// `encoder_period` (appended in revision 3, so that the drive variables keep the value
/// references they had before it), the optional terms' parameters and the drive's offset
/// (appended in revision 4).
const fn drive_table<const N: usize>(structure: Structure) -> [Variable; N] {
    let kind = structure.drive;
    let mut v = [TIME; N];
    let mut k = 0;
    while k < N_REVISION_3_VARIABLES - 1 {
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
    v[k] = encoder_period(k as u32);
    k += 1;
    k = append_terms(&mut v, k);
    if let Some(id) = drive_offset(kind) {
        v[k] = drive_param(k as u32, id);
        k += 1;
    }
    assert!(k == N);
    v
}

const CURRENT_DRIVE: Structure = Structure { drive: DriveKind::Current, current_state: false };
const VOLTAGE_DRIVE: Structure = Structure { drive: DriveKind::Voltage, current_state: false };
pub(super) const CURRENT_LOOP: Structure = Structure { drive: DriveKind::Current, current_state: true };
pub(super) const VOLTAGE_INDUCTANCE: Structure = Structure { drive: DriveKind::Voltage, current_state: true };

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
pub(super) fn table_of(v: &Variable) -> &'static [Variable] {
    let tables = Structure::ALL.map(variables_for);
    let at = |t: &'static [Variable]| t.get(v.value_reference as usize);
    let same = tables.iter().copied().find(|&t| at(t).is_some_and(|w| core::ptr::eq(w, v)));
    same.or_else(|| tables.iter().copied().find(|&t| at(t) == Some(v))).unwrap_or(&VARIABLES)
}

impl Variable {
    /// For a state derivative `der(x)`, the state variable x it is the derivative of
    /// (the XML's `derivative` attribute names that variable's index).
    pub fn derivative_of(&self) -> Option<&'static Variable> {
        match self.slot {
            Slot::Derivative(CURRENT) => table_of(self).iter().find(|v| v.slot == Slot::Current),
            Slot::Derivative(i) => table_of(self).iter().find(|v| v.slot == Slot::State(i)),
            _ => None,
        }
    }
}
