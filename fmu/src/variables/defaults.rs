//! What an FMU is packed with and an instance starts from ([`Defaults`]: the parameters,
//! the encoder resolutions, the drive), the default state, and the start value each variable
//! takes from them ([`Variable::start`]).

use super::types::{Initial, Slot, StartValue, Variable};
use furuta_model::state::{self, N_JOINTS};
use furuta_model::{Drive, LOOP_INITIAL_CURRENT, N_STATES, ParameterFile, Parameters, State};

/// Default encoder resolutions [counts per revolution], one encoder per joint: 500 on the arm, 1024 on the pendulum.
pub const DEFAULT_CPR: [i32; N_JOINTS] = [500, 1024];

/// Default sampling period of the encoders in Model Exchange T_enc \[s\]: 1 ms, the data
/// acquisition's rate on the rig.
pub const DEFAULT_ENCODER_PERIOD: f64 = 1e-3;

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
        // An FMU has no logger: its file gives no delays.
        ParameterFile {
            parameters: self.parameters,
            cpr: self.cpr.map(Some),
            drive: self.drive,
            delays: Default::default(),
        }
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
            Slot::EncoderPeriod => Some(StartValue::Real(DEFAULT_ENCODER_PERIOD)),
        }
    }
}
