//! The instance itself and its lifecycle: instantiation (the checks both FMI versions share),
//! the experiment's setup, initialization, termination, reset, and the FMU state taken and
//! restored.

use super::core_state::Core;
use super::logger::{Category, Logger};
use crate::error::FmiError;
use crate::mode::{Interface, Mode};
use crate::resources::{self, ParameterSource};
use crate::status::Status;
use crate::variables::{Defaults, Structure};
use furuta_model::{DormandPrince, Tolerances};

/// Integrator tolerance when fmi2SetupExperiment does not define one (the DefaultExperiment's).
pub const DEFAULT_TOLERANCE: f64 = 1e-8;

/// One FMU instance.
pub struct Instance {
    pub(super) name: String,
    pub(super) logger: Box<dyn Logger>,
    pub(super) logging_on: bool,
    /// Enabled categories when logging is on, bit i for `Category::ALL[i]`.
    pub(super) categories: u8,
    /// The parameters and encoder resolutions fmi2Reset returns to (the baked ones).
    pub(super) defaults: Defaults,
    /// The interface fmi2Instantiate was asked for.
    pub(super) interface: Interface,
    pub(super) core: Core,
}

/// What fmi2Instantiate passes, already converted from C.
pub struct InstantiateArgs<'a> {
    /// instanceName.
    pub name: &'a str,
    /// fmuType (0 Model Exchange, 1 Co-Simulation).
    pub fmu_type: i32,
    /// fmuGUID.
    pub guid: &'a str,
    /// fmuResourceLocation, if not NULL.
    pub resource_location: Option<&'a str>,
    /// loggingOn.
    pub logging_on: bool,
}

/// What both FMI versions' instantiation functions ask of [`Instance::create`], already
/// converted from C.
#[derive(Clone, Copy)]
struct Request<'a> {
    /// The FMI function called (fmi2Instantiate, fmi3InstantiateCoSimulation, …).
    function: &'static str,
    /// instanceName.
    name: &'a str,
    /// The interface asked for.
    interface: Interface,
    /// fmuGUID or instantiationToken.
    guid: &'a str,
    /// The argument's name in the FMI version called (`fmuGUID`, `instantiationToken`).
    guid_argument: &'a str,
    /// loggingOn.
    logging_on: bool,
}

impl Instance {
    /// Creates an instance, or logs why not and returns the reason.
    ///
    /// # Errors
    /// [`FmiError::Instantiate`] for an empty name, another fmuType or GUID, or
    /// a parameter file in the resources that cannot be used.
    pub fn instantiate(args: &InstantiateArgs<'_>, logger: Box<dyn Logger>) -> Result<Instance, FmiError> {
        let Some(interface) = Interface::from_fmu_type(args.fmu_type) else {
            let e = FmiError::Instantiate {
                reason: format!("fmuType {} is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)", args.fmu_type),
            };
            if !args.name.is_empty() {
                logger.log(args.name, Status::Error, Category::Error, &format!("fmi2Instantiate: {e}"));
                return Err(e);
            }
            let e = FmiError::Instantiate { reason: "instanceName is empty".into() };
            logger.log(args.name, Status::Error, Category::Error, &format!("fmi2Instantiate: {e}"));
            return Err(e);
        };
        let loaded = resources::load_parameters(args.resource_location);
        let request = Request {
            function: "fmi2Instantiate",
            name: args.name,
            interface,
            guid: args.guid,
            guid_argument: "fmuGUID",
            logging_on: args.logging_on,
        };
        Self::create(&request, loaded, logger)
    }

    /// Creates an instance for FMI 3.0's fmi3InstantiateModelExchange / fmi3InstantiateCoSimulation
    /// (`function`), or logs why not and returns the reason. `token` is the instantiationToken,
    /// `resource_path` the native path of the FMU's resources folder (FMI 3.0 §2.3.1), if given.
    ///
    /// # Errors
    /// [`FmiError::Instantiate`] for an empty name, another instantiationToken, or a parameter file
    /// in the resources that cannot be used.
    pub fn instantiate_fmi3(
        function: &'static str,
        name: &str,
        interface: Interface,
        token: &str,
        resource_path: Option<&str>,
        logging_on: bool,
        logger: Box<dyn Logger>,
    ) -> Result<Instance, FmiError> {
        let loaded = resources::load_parameters_from_dir(resource_path);
        let request =
            Request { function, name, interface, guid: token, guid_argument: "instantiationToken", logging_on };
        Self::create(&request, loaded, logger)
    }

    /// The checks and the construction both FMI versions' instantiation functions share: the
    /// `request`, with the parameters `loaded` from the resources and the `logger`.
    fn create(
        request: &Request<'_>,
        loaded: Result<(Defaults, ParameterSource), String>,
        logger: Box<dyn Logger>,
    ) -> Result<Instance, FmiError> {
        let Request { function, name, interface, guid, guid_argument, logging_on } = *request;
        let fail = |reason: String| {
            let e = FmiError::Instantiate { reason };
            logger.log(name, Status::Error, Category::Error, &format!("{function}: {e}"));
            Err(e)
        };
        if name.is_empty() {
            return fail("instanceName is empty".into());
        }
        let Some(guid_drive) = crate::guid::drive_of_guid(guid) else {
            let own = crate::guid::guid();
            return fail(format!(
                "{guid_argument} {guid} is not a GUID of this FMU's interface (they begin {}, as {own} does)",
                &own[..19]
            ));
        };
        let (defaults, source) = match loaded {
            Ok(v) => v,
            Err(reason) => return fail(format!("bad parameter file: {reason}")),
        };
        let kind = Structure::from(&defaults.drive);
        if guid_drive != kind {
            let own = crate::guid::guid_of(kind);
            return fail(format!(
                "{guid_argument} {guid} is the GUID of an FMU of the {guid_drive}, but the parameters ({}) give the {kind}, \
                 whose GUIDs begin {}",
                match &source {
                    ParameterSource::File(path) => path.display().to_string(),
                    ParameterSource::Defaults(why) => why.clone(),
                },
                &own[..19]
            ));
        }
        let inst = Instance {
            name: name.to_string(),
            logger,
            logging_on,
            categories: u8::MAX,
            defaults,
            interface,
            core: Core::with_defaults(&defaults),
        };
        match source {
            ParameterSource::File(path) => inst.note(&format!("parameters read from {}", path.display())),
            ParameterSource::Defaults(why) => inst.note(&format!("{why}: using the Table I defaults")),
        }
        Ok(inst)
    }

    /// The drive of this instance's FMU (its input: torque, current command or voltage).
    pub fn drive_kind(&self) -> furuta_model::DriveKind {
        self.core.drive.kind
    }

    /// The structure of this instance's FMU (its drive, and whether the motor current is a state).
    pub fn structure(&self) -> Structure {
        self.core.structure()
    }

    /// The current mode.
    pub fn mode(&self) -> Mode {
        self.core.mode
    }

    /// The interface the instance was instantiated for.
    #[cfg(test)]
    pub fn interface(&self) -> Interface {
        self.interface
    }

    /// `Ok` if the instance was instantiated for `interface`.
    pub(super) fn require_interface(&self, function: &'static str, interface: Interface) -> Result<(), FmiError> {
        if self.interface == interface {
            Ok(())
        } else {
            Err(FmiError::WrongInterface { function, interface: self.interface })
        }
    }

    /// Whether fmi2GetInteger reads the encoders' last sample (Model Exchange after
    /// initialization) rather than the angles now (Co-Simulation, initialization mode).
    pub(super) fn reads_sampled_counts(&self) -> bool {
        self.interface == Interface::ModelExchange
            && !matches!(self.core.mode, Mode::Instantiated | Mode::InitializationMode)
    }

    /// The dynamic state.
    #[cfg(test)]
    pub fn core(&self) -> &Core {
        &self.core
    }

    /// Marks the instance unusable after a caught panic.
    pub fn make_fatal(&mut self) {
        self.core.mode = Mode::Fatal;
    }

    pub(super) fn require(&self, function: &'static str, allowed: &[Mode]) -> Result<(), FmiError> {
        if allowed.contains(&self.core.mode) {
            Ok(())
        } else {
            Err(FmiError::WrongState { function, mode: self.core.mode })
        }
    }

    /// fmi2SetupExperiment.
    ///
    /// # Errors
    /// Wrong mode; a tolerance outside (0, 1); a non-finite start time; a stop time before the start.
    pub fn setup_experiment(&mut self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> Result<(), FmiError> {
        self.require("fmi2SetupExperiment", &[Mode::Instantiated])?;
        if let Some(tol) = tolerance {
            Tolerances::uniform(tol)?;
        }
        if !start.is_finite() {
            return Err(FmiError::InvalidSetting { name: "startTime", value: start, reason: "must be finite" });
        }
        if let Some(stop) = stop
            && !(stop.is_finite() && stop >= start)
        {
            return Err(FmiError::InvalidSetting {
                name: "stopTime",
                value: stop,
                reason: "must be finite and >= startTime",
            });
        }
        self.core.tolerance = tolerance;
        self.core.start_time = start;
        self.core.stop_time = stop;
        self.core.time = start;
        Ok(())
    }

    /// fmi2EnterInitializationMode.
    ///
    /// # Errors
    /// Wrong mode.
    pub fn enter_initialization_mode(&mut self) -> Result<(), FmiError> {
        self.require("fmi2EnterInitializationMode", &[Mode::Instantiated])?;
        let tol = Tolerances::uniform(self.core.tolerance.unwrap_or(DEFAULT_TOLERANCE))?;
        self.core.integrator = DormandPrince::new(tol);
        self.core.time = self.core.start_time;
        self.core.mode = Mode::InitializationMode;
        Ok(())
    }

    /// fmi2ExitInitializationMode: checks the parameters the importer set one at a time as
    /// a whole (the model's [`Parameters::validate`](furuta_model::Parameters::validate): a
    /// Stribeck torque fs must be 0 or at least its joint's Coulomb torque fc) and starts
    /// the run.
    ///
    /// # Errors
    /// Wrong mode; a parameter set the model refuses (the instance stays in initialization
    /// mode, where the importer may correct it).
    pub fn exit_initialization_mode(&mut self) -> Result<(), FmiError> {
        self.require("fmi2ExitInitializationMode", &[Mode::InitializationMode])?;
        self.core.params.validate()?;
        let c = &mut self.core;
        c.grid_origin = c.time;
        c.grid_steps = 0;
        c.grid_step = 0.0;
        c.last_successful_time = c.time;
        c.mode = match self.interface {
            Interface::CoSimulation => Mode::StepComplete,
            Interface::ModelExchange => Mode::EventMode,
        };
        if self.interface == Interface::ModelExchange {
            // Initialization is the first event: the encoders' first sample, and the earliest
            // time fmi2SetTime may go back to.
            c.event_time = c.time;
            c.step_times = [c.time; 2];
            c.sample_encoders();
        }
        if self.core.structure().current_state {
            let x = self.core.state_with_current();
            let t = self.core.time;
            self.note(&format!("initialized at t = {t} s, x = {x:?} (theta0, omega0, theta1, omega1, current)"));
        } else {
            self.note(&format!("initialized at t = {} s, x = {:?}", self.core.time, self.core.x));
        }
        Ok(())
    }

    /// fmi2Terminate.
    ///
    /// # Errors
    /// Wrong mode.
    pub fn terminate(&mut self) -> Result<(), FmiError> {
        match self.interface {
            Interface::CoSimulation => self.require("fmi2Terminate", &[Mode::StepComplete, Mode::StepFailed])?,
            Interface::ModelExchange => self.require("fmi2Terminate", &[Mode::EventMode, Mode::ContinuousTimeMode])?,
        }
        self.core.mode = Mode::Terminated;
        Ok(())
    }

    /// fmi2Reset: back to the state right after fmi2Instantiate.
    ///
    /// # Errors
    /// Never (a fatal instance is refused at the boundary).
    pub fn reset(&mut self) -> Result<(), FmiError> {
        self.core = Core::with_defaults(&self.defaults);
        Ok(())
    }

    /// fmi2GetFMUstate: a copy of the dynamic state.
    ///
    /// # Errors
    /// Never for a usable instance.
    pub fn get_state(&self) -> Result<Core, FmiError> {
        Ok(self.core)
    }

    /// fmi2SetFMUstate: restores a state taken from an instance of this FMU.
    ///
    /// # Errors
    /// A state that violates the invariants (nothing changes then).
    pub fn set_state(&mut self, core: &Core) -> Result<(), FmiError> {
        core.validate()?;
        if core.mode == Mode::Fatal {
            return Err(FmiError::InvalidSetting {
                name: "FMU state",
                value: f64::NAN,
                reason: "was taken from an unusable instance",
            });
        }
        if core.drive.kind != self.core.drive.kind {
            return Err(FmiError::InvalidSetting {
                name: "FMU state",
                value: f64::NAN,
                reason: "was taken from an FMU of another drive (torque, current or voltage input)",
            });
        }
        if core.structure() != self.core.structure() {
            return Err(FmiError::InvalidSetting {
                name: "FMU state",
                value: f64::NAN,
                reason: "was taken from an FMU of another structure (the motor current a state or not)",
            });
        }
        if core.mode.interface().is_some_and(|i| i != self.interface) {
            return Err(FmiError::InvalidSetting {
                name: "FMU state",
                value: f64::NAN,
                reason: "was taken from an instance of the other interface (Model Exchange / Co-Simulation)",
            });
        }
        self.core = *core;
        Ok(())
    }
}

/// The instance layer's shared test helpers (a logger that collects the messages, instances
/// freshly instantiated or initialized) and the lifecycle's tests.
#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::variables::{self, DEFAULT_STATE};
    use std::cell::RefCell;
    use std::rc::Rc;

    /// Collects messages for assertions.
    #[derive(Clone, Default)]
    pub(crate) struct Collect(pub Rc<RefCell<Vec<(Status, String, String)>>>);

    impl Logger for Collect {
        fn log(&self, _name: &str, status: Status, category: Category, message: &str) {
            self.0.borrow_mut().push((status, category.name().to_string(), message.to_string()));
        }
    }

    pub(crate) fn vr(name: &str) -> u32 {
        variables::VARIABLES.iter().find(|v| v.name == name).unwrap().value_reference
    }

    pub(crate) fn new_instance(log: &Collect) -> Instance {
        let guid = crate::guid::guid();
        let args =
            InstantiateArgs { name: "test", fmu_type: 1, guid: &guid, resource_location: None, logging_on: true };
        Instance::instantiate(&args, Box::new(log.clone())).unwrap()
    }

    pub(crate) fn initialized(log: &Collect) -> Instance {
        let mut inst = new_instance(log);
        inst.setup_experiment(None, 0.0, None).unwrap();
        inst.enter_initialization_mode().unwrap();
        inst.exit_initialization_mode().unwrap();
        inst
    }

    pub(crate) fn new_me_instance(log: &Collect) -> Instance {
        let guid = crate::guid::guid();
        let args = InstantiateArgs { name: "me", fmu_type: 0, guid: &guid, resource_location: None, logging_on: true };
        Instance::instantiate(&args, Box::new(log.clone())).unwrap()
    }

    #[test]
    fn instantiate_checks_guid_type_and_name() {
        let log = Collect::default();
        let guid = crate::guid::guid();
        let ok = InstantiateArgs { name: "a", fmu_type: 1, guid: &guid, resource_location: None, logging_on: false };
        assert!(Instance::instantiate(&ok, Box::new(log.clone())).is_ok());
        for bad in [
            InstantiateArgs { name: "", ..ok },
            InstantiateArgs { fmu_type: 2, ..ok },
            InstantiateArgs { guid: "{00000000-0000-0000-0000-000000000000}", ..ok },
        ] {
            assert!(matches!(Instance::instantiate(&bad, Box::new(log.clone())), Err(FmiError::Instantiate { .. })));
        }
        let msgs = log.0.borrow();
        assert_eq!(msgs.len(), 3, "one error per refusal, no note with logging off: {msgs:?}");
        assert!(msgs.iter().all(|(s, c, _)| *s == Status::Error && c == "logStatusError"));
        assert!(msgs[1].2.contains("fmuType 2"));
        let me = InstantiateArgs { fmu_type: 0, ..ok };
        assert_eq!(
            Instance::instantiate(&me, Box::new(log.clone())).map(|i| i.interface()),
            Ok(Interface::ModelExchange)
        );
    }

    #[test]
    fn state_machine_refuses_calls_out_of_order_and_stays_usable() {
        let log = Collect::default();
        let mut inst = new_instance(&log);
        let e = inst.do_step(0.0, 1e-3).unwrap_err();
        assert!(matches!(e, FmiError::WrongState { function: "fmi2DoStep", mode: Mode::Instantiated }));
        assert!(inst.exit_initialization_mode().is_err());
        assert!(inst.get_real(&[0], &mut [0.0]).is_err());
        inst.setup_experiment(Some(1e-6), 0.0, Some(1.0)).unwrap();
        inst.enter_initialization_mode().unwrap();
        assert!(inst.setup_experiment(None, 0.0, None).is_err());
        inst.exit_initialization_mode().unwrap();
        inst.do_step(0.0, 1e-3).unwrap();
        inst.terminate().unwrap();
        assert!(inst.do_step(1e-3, 1e-3).is_err());
        let mut t = [0.0];
        inst.get_real(&[vr("time")], &mut t).unwrap();
        assert_eq!(t[0], 1e-3);
        inst.reset().unwrap();
        assert_eq!(inst.mode(), Mode::Instantiated);
        assert_eq!(inst.core().x, DEFAULT_STATE);
    }
}
