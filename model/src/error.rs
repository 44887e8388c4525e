//! The error type of the model crate.

use thiserror::Error;

/// Everything that can go wrong in the model crate.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ModelError {
    /// A parameter value is outside its physical range or not finite.
    #[error("parameter `{name}` = {value} is invalid: {reason}")]
    InvalidParameter {
        /// The parameter's name, as in the parameter file and the FMU.
        name: &'static str,
        /// The offending value.
        value: f64,
        /// Why the value is rejected.
        reason: &'static str,
    },
    /// A name that is not one of the model's parameters.
    #[error("unknown parameter `{name}` (known: {known})")]
    UnknownParameter {
        /// The name as given.
        name: String,
        /// The known names, comma-separated.
        known: String,
    },
    /// A parameter file that could not be read as TOML of the expected form.
    #[error("parameter file, line {line}, column {column}: {message}")]
    ParameterFile {
        /// 1-based line of the problem.
        line: usize,
        /// 1-based column of the problem.
        column: usize,
        /// What is wrong there.
        message: String,
    },
    /// A parameter file chooses a drive that the code reading it does not take yet.
    #[error(
        "`drive = \"{drive}\"` is not supported here yet: only the torque drive is (no `drive` key, or \
         `drive = \"torque\"`)"
    )]
    UnsupportedDrive {
        /// The file's drive, as the `drive` key spells it.
        drive: &'static str,
    },
    /// The adaptive integrator could not keep the error below tolerance.
    #[error(
        "step size too small ({step:e} s) at t = {time} s: the solution may be singular or the tolerance too tight"
    )]
    StepSizeTooSmall {
        /// Time at which the step size collapsed [s].
        time: f64,
        /// The step size reached [s].
        step: f64,
    },
    /// The state or its derivative became NaN or infinite.
    #[error("the state is not finite at t = {time} s")]
    NonFiniteState {
        /// Time at which the state stopped being finite [s].
        time: f64,
    },
    /// An integration or simulation setting that cannot be used.
    #[error("invalid setting `{name}` = {value}: {reason}")]
    InvalidSetting {
        /// The setting's name.
        name: &'static str,
        /// The offending value.
        value: f64,
        /// Why it is rejected.
        reason: &'static str,
    },
}
