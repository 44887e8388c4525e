//! The vocabulary of the FMI state machines: the interface an instance was created for and
//! the mode it is in. A leaf: it uses nothing of the crate, and the errors, the instance and
//! both front ends speak of it.

/// The interface an instance was created for (fmi2Instantiate's fmuType).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interface {
    /// fmi2ModelExchange (0): the importer integrates fmi2GetDerivatives.
    ModelExchange,
    /// fmi2CoSimulation (1): fmi2DoStep integrates.
    CoSimulation,
}

impl Interface {
    /// The interface of fmi2Instantiate's `fmuType`, if it names one.
    pub fn from_fmu_type(fmu_type: i32) -> Option<Interface> {
        match fmu_type {
            0 => Some(Interface::ModelExchange),
            1 => Some(Interface::CoSimulation),
            _ => None,
        }
    }
}

/// The mode of an instance in the FMI 2.0 state machines (Co-Simulation §4.2.4,
/// Model Exchange §3.2.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// After fmi2Instantiate or fmi2Reset.
    Instantiated,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    InitializationMode,
    /// Initialized, ready for fmi2DoStep ("stepComplete").
    StepComplete,
    /// The last fmi2DoStep returned fmi2Discard ("stepFailed").
    StepFailed,
    /// Model Exchange: after fmi2ExitInitializationMode or fmi2EnterEventMode.
    EventMode,
    /// Model Exchange: after fmi2EnterContinuousTimeMode, while the importer integrates.
    ContinuousTimeMode,
    /// After fmi2Terminate.
    Terminated,
    /// A panic was caught: only fmi2FreeInstance is allowed.
    Fatal,
}

impl Mode {
    /// The interface whose state machine alone has this mode, or `None` for the
    /// modes both share (instantiated, initialization, terminated, fatal).
    pub fn interface(self) -> Option<Interface> {
        match self {
            Mode::StepComplete | Mode::StepFailed => Some(Interface::CoSimulation),
            Mode::EventMode | Mode::ContinuousTimeMode => Some(Interface::ModelExchange),
            Mode::Instantiated | Mode::InitializationMode | Mode::Terminated | Mode::Fatal => None,
        }
    }
}
