//! One FMU instance: the FMI 2.0 Co-Simulation state machine over the model.
//!
//! Safe code only. The C boundary ([`crate::fmi2_c`]) turns pointers into
//! slices and calls the methods here; every method returns
//! `Result<_, FmiError>` and the boundary maps that to an `fmi2Status`.
//!
//! Error policy: a call rejected for its arguments or the mode (fmi2Error)
//! changes nothing, so the instance stays usable; a step whose integration
//! fails returns fmi2Discard, restores the state of the step's start and puts
//! the instance into `StepFailed` (fmi2SetFMUstate, fmi2Reset or
//! fmi2Terminate go on from there); a caught panic makes it `Fatal`.

use crate::error::{Category, FmiError, Mode, Status};
use crate::resources::{self, ParameterSource};
use crate::variables::{self, Causality, DEFAULT_CPR, DEFAULT_STATE, Initial, Slot, VarType, Variability, Variable};
use furuta_model::{DormandPrince, Parameters, Tolerances, energy, state_derivative};

/// Integrator tolerance when fmi2SetupExperiment does not define one (the DefaultExperiment's).
pub const DEFAULT_TOLERANCE: f64 = 1e-8;

/// Relative tolerance for comparing times: a communication point within
/// 1e-9·|t| s of the instance's time is that time. Relative only: an absolute
/// floor would swallow whole communication steps near t = 0 (a 1e-12 s step
/// past the stop time would pass as a step of length zero).
const TIME_EPS: f64 = 1e-9;

fn time_close(a: f64, b: f64) -> bool {
    (a - b).abs() <= TIME_EPS * a.abs().max(b.abs())
}

/// Where log messages go: the importer's logger callback, or a test's collector.
pub trait Logger {
    /// Delivers one message.
    fn log(&self, instance_name: &str, status: Status, category: Category, message: &str);
}

/// The dynamic state of an instance: everything fmi2GetFMUstate captures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Core {
    /// State-machine mode.
    pub mode: Mode,
    /// Model parameters.
    pub params: Parameters,
    /// Encoder resolutions [counts per revolution].
    pub cpr: [i32; 2],
    /// State x = (θ0 \[rad\], θ̇0 [rad/s], θ1 \[rad\], θ̇1 [rad/s]).
    pub x: [f64; 4],
    /// Motor torque τ [N·m].
    pub tau: f64,
    /// Current time \[s\].
    pub time: f64,
    /// Start time from fmi2SetupExperiment \[s\].
    pub start_time: f64,
    /// Stop time from fmi2SetupExperiment, if defined \[s\].
    pub stop_time: Option<f64>,
    /// Tolerance from fmi2SetupExperiment, if defined.
    pub tolerance: Option<f64>,
    /// The adaptive integrator, with its step-size estimate.
    pub integrator: DormandPrince,
    /// Time at which the current run of equal communication steps began \[s\].
    pub grid_origin: f64,
    /// Communication steps taken since `grid_origin`.
    pub grid_steps: u64,
    /// Communication step size of the current run \[s\] (0 before the first step).
    pub grid_step: f64,
    /// End of the last successfully completed communication step \[s\].
    pub last_successful_time: f64,
}

impl Core {
    /// A freshly instantiated core with parameters `params`.
    pub fn new(params: Parameters) -> Self {
        Self {
            mode: Mode::Instantiated,
            params,
            cpr: DEFAULT_CPR,
            x: DEFAULT_STATE,
            tau: 0.0,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            tolerance: None,
            integrator: DormandPrince::new(Tolerances::default()),
            grid_origin: 0.0,
            grid_steps: 0,
            grid_step: 0.0,
            last_successful_time: 0.0,
        }
    }

    /// Checks the invariants every core must satisfy (used on deserialized bytes).
    ///
    /// # Errors
    /// The first violated invariant.
    pub fn validate(&self) -> Result<(), FmiError> {
        self.params.validate()?;
        for (i, &c) in self.cpr.iter().enumerate() {
            if c <= 0 {
                return Err(FmiError::InvalidCpr { name: ["cpr0", "cpr1"][i], value: c });
            }
        }
        let reals = [self.tau, self.time, self.start_time, self.grid_origin, self.grid_step, self.last_successful_time];
        if !self.x.iter().chain(&reals).all(|v| v.is_finite()) {
            return Err(FmiError::InvalidSetting {
                name: "FMU state",
                value: f64::NAN,
                reason: "holds a non-finite value",
            });
        }
        if let Some(tol) = self.tolerance {
            Tolerances::uniform(tol)?;
        }
        if let Some(stop) = self.stop_time {
            if !stop.is_finite() {
                return Err(FmiError::InvalidSetting { name: "stopTime", value: f64::NAN, reason: "must be finite" });
            }
            if stop < self.start_time || (self.time > stop && !time_close(self.time, stop)) {
                return Err(FmiError::InvalidSetting {
                    name: "stopTime",
                    value: stop,
                    reason: "lies before the start or the current time",
                });
            }
        }
        let grid_end = self.grid_origin + self.grid_steps as f64 * self.grid_step;
        if self.grid_steps > 0 && !time_close(grid_end, self.time) {
            return Err(FmiError::InvalidSetting {
                name: "FMU state",
                value: grid_end,
                reason: "communication step grid does not end at the time",
            });
        }
        Ok(())
    }
}

/// One FMU instance.
pub struct Instance {
    name: String,
    logger: Box<dyn Logger>,
    logging_on: bool,
    /// Enabled categories when logging is on, bit i for `Category::ALL[i]`.
    categories: u8,
    /// The parameters fmi2Reset returns to (the baked ones).
    defaults: Parameters,
    core: Core,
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

impl Instance {
    /// Creates an instance, or logs why not and returns the reason.
    ///
    /// # Errors
    /// [`FmiError::Instantiate`] for an empty name, another fmuType or GUID, or
    /// a parameter file in the resources that cannot be used.
    pub fn instantiate(args: &InstantiateArgs<'_>, logger: Box<dyn Logger>) -> Result<Instance, FmiError> {
        let fail = |reason: String| {
            let e = FmiError::Instantiate { reason };
            logger.log(args.name, Status::Error, Category::Error, &format!("fmi2Instantiate: {e}"));
            Err(e)
        };
        if args.name.is_empty() {
            return fail("instanceName is empty".into());
        }
        if args.fmu_type != 1 {
            return fail(format!(
                "fmuType {} is not fmi2CoSimulation (1): this FMU is Co-Simulation only",
                args.fmu_type
            ));
        }
        let guid = crate::guid();
        if args.guid != guid {
            return fail(format!("fmuGUID {} does not match this FMU's {guid}", args.guid));
        }
        let (params, source) = match resources::load_parameters(args.resource_location) {
            Ok(v) => v,
            Err(reason) => return fail(format!("bad parameter file: {reason}")),
        };
        let inst = Instance {
            name: args.name.to_string(),
            logger,
            logging_on: args.logging_on,
            categories: u8::MAX,
            defaults: params,
            core: Core::new(params),
        };
        match source {
            ParameterSource::File(path) => inst.note(&format!("parameters read from {}", path.display())),
            ParameterSource::Defaults(why) => inst.note(&format!("{why}: using the Table I defaults")),
        }
        Ok(inst)
    }

    /// The current mode.
    pub fn mode(&self) -> Mode {
        self.core.mode
    }

    /// The dynamic state.
    #[cfg(test)]
    pub fn core(&self) -> &Core {
        &self.core
    }

    /// Logs `message` with `status` (errors always; notes only with logging on).
    pub fn log(&self, status: Status, message: &str) {
        let category = Category::of(status);
        let enabled = self.logging_on && self.categories & (1 << category_bit(category)) != 0;
        if status > Status::Warning || enabled {
            self.logger.log(&self.name, status, category, message);
        }
    }

    fn note(&self, message: &str) {
        self.log(Status::Ok, message);
    }

    /// Marks the instance unusable after a caught panic.
    pub fn make_fatal(&mut self) {
        self.core.mode = Mode::Fatal;
    }

    fn require(&self, function: &'static str, allowed: &[Mode]) -> Result<(), FmiError> {
        if allowed.contains(&self.core.mode) {
            Ok(())
        } else {
            Err(FmiError::WrongState { function, mode: self.core.mode })
        }
    }

    /// fmi2SetDebugLogging: switches logging, for the named categories or (none named) all.
    ///
    /// # Errors
    /// [`FmiError::UnknownCategory`]; nothing changes then.
    pub fn set_debug_logging<'a>(
        &mut self,
        on: bool,
        categories: impl ExactSizeIterator<Item = &'a str>,
    ) -> Result<(), FmiError> {
        let mut mask = 0u8;
        let all = categories.len() == 0;
        for name in categories {
            let c = Category::ALL
                .iter()
                .find(|c| c.name() == name)
                .ok_or_else(|| FmiError::UnknownCategory { name: name.to_string() })?;
            mask |= 1 << category_bit(*c);
        }
        if all {
            self.logging_on = on;
            self.categories = u8::MAX;
        } else if on {
            self.logging_on = true;
            self.categories |= mask;
        } else {
            self.categories &= !mask;
        }
        Ok(())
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

    /// fmi2ExitInitializationMode.
    ///
    /// # Errors
    /// Wrong mode.
    pub fn exit_initialization_mode(&mut self) -> Result<(), FmiError> {
        self.require("fmi2ExitInitializationMode", &[Mode::InitializationMode])?;
        let c = &mut self.core;
        c.grid_origin = c.time;
        c.grid_steps = 0;
        c.grid_step = 0.0;
        c.last_successful_time = c.time;
        c.mode = Mode::StepComplete;
        self.note(&format!("initialized at t = {} s, x = {:?}", self.core.time, self.core.x));
        Ok(())
    }

    /// fmi2Terminate.
    ///
    /// # Errors
    /// Wrong mode.
    pub fn terminate(&mut self) -> Result<(), FmiError> {
        self.require("fmi2Terminate", &[Mode::StepComplete, Mode::StepFailed])?;
        self.core.mode = Mode::Terminated;
        Ok(())
    }

    /// fmi2Reset: back to the state right after fmi2Instantiate.
    ///
    /// # Errors
    /// Never (a fatal instance is refused at the boundary).
    pub fn reset(&mut self) -> Result<(), FmiError> {
        self.core = Core::new(self.defaults);
        Ok(())
    }

    /// fmi2GetReal.
    ///
    /// # Errors
    /// Wrong mode; an unknown value reference (`values` may be partly written then).
    pub fn get_real(&self, vrs: &[u32], values: &mut [f64]) -> Result<(), FmiError> {
        self.require_get("fmi2GetReal")?;
        let c = &self.core;
        for (&vr, out) in vrs.iter().zip(values.iter_mut()) {
            let v = lookup(VarType::Real, vr)?;
            *out = match v.slot {
                Slot::Time => c.time,
                Slot::Tau => c.tau,
                Slot::Parameter(i) => c.params.to_array()[i],
                Slot::State(i) => c.x[i],
                // Finite states and parameters can still overflow it: an error, never inf or NaN.
                Slot::Energy => match energy(&c.params, &c.x) {
                    e if e.is_finite() => e,
                    e => return Err(FmiError::NonFinite { name: v.name, value: e }),
                },
                Slot::Cpr(_) | Slot::Counts(_) => {
                    return Err(FmiError::UnknownValueReference { vr, ty: VarType::Real });
                }
            };
        }
        Ok(())
    }

    /// fmi2GetInteger.
    ///
    /// # Errors
    /// Wrong mode; an unknown value reference; a count that does not fit an fmi2Integer.
    pub fn get_integer(&self, vrs: &[u32], values: &mut [i32]) -> Result<(), FmiError> {
        self.require_get("fmi2GetInteger")?;
        let c = &self.core;
        for (&vr, out) in vrs.iter().zip(values.iter_mut()) {
            let v = lookup(VarType::Integer, vr)?;
            *out = match v.slot {
                Slot::Cpr(i) => c.cpr[i],
                Slot::Counts(i) => {
                    variables::quadrature_count(c.x[2 * i], c.cpr[i]).ok_or(FmiError::CountOverflow { name: v.name })?
                }
                _ => return Err(FmiError::UnknownValueReference { vr, ty: VarType::Integer }),
            };
        }
        Ok(())
    }

    /// fmi2GetBoolean / fmi2GetString: this FMU has no such variables.
    ///
    /// # Errors
    /// Wrong mode; any value reference.
    pub fn get_none(&self, function: &'static str, ty: VarType, vrs: &[u32]) -> Result<(), FmiError> {
        self.require_get(function)?;
        match vrs.first() {
            Some(&vr) => Err(FmiError::UnknownValueReference { vr, ty }),
            None => Ok(()),
        }
    }

    fn require_get(&self, function: &'static str) -> Result<(), FmiError> {
        self.require(function, &[Mode::InitializationMode, Mode::StepComplete, Mode::StepFailed, Mode::Terminated])
    }

    /// Whether `v` may be set now (FMI 2.0 §4.2.4; inputs are also accepted in
    /// Instantiated, as FMI 3.0 and FMPy do).
    fn settable(&self, v: &Variable) -> Result<(), FmiError> {
        let ok = match self.core.mode {
            Mode::Instantiated | Mode::InitializationMode => {
                v.causality == Causality::Input || v.initial == Some(Initial::Exact)
            }
            Mode::StepComplete => {
                v.causality == Causality::Input
                    || (v.causality == Causality::Parameter && v.variability == Variability::Tunable)
            }
            _ => false,
        };
        if ok { Ok(()) } else { Err(FmiError::NotSettable { name: v.name, mode: self.core.mode }) }
    }

    fn require_set(&self, function: &'static str) -> Result<(), FmiError> {
        self.require(function, &[Mode::Instantiated, Mode::InitializationMode, Mode::StepComplete])
    }

    /// fmi2SetReal. All or nothing: on error no value is changed.
    ///
    /// # Errors
    /// Wrong mode; an unknown value reference; a variable not settable now; a
    /// NaN or infinite value; a parameter outside its range.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), FmiError> {
        self.require_set("fmi2SetReal")?;
        let mut next = self.core;
        for (&vr, &value) in vrs.iter().zip(values) {
            let v = lookup(VarType::Real, vr)?;
            self.settable(v)?;
            if !value.is_finite() {
                return Err(FmiError::NonFinite { name: v.name, value });
            }
            match v.slot {
                Slot::Tau => next.tau = value,
                Slot::Parameter(_) => next.params.set(v.name, value)?,
                Slot::State(i) => next.x[i] = value,
                _ => return Err(FmiError::NotSettable { name: v.name, mode: self.core.mode }),
            }
        }
        self.core = next;
        Ok(())
    }

    /// fmi2SetInteger. All or nothing.
    ///
    /// # Errors
    /// Wrong mode; an unknown value reference; a variable not settable now; a resolution ≤ 0.
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), FmiError> {
        self.require_set("fmi2SetInteger")?;
        let mut next = self.core;
        for (&vr, &value) in vrs.iter().zip(values) {
            let v = lookup(VarType::Integer, vr)?;
            self.settable(v)?;
            match v.slot {
                Slot::Cpr(i) if value > 0 => next.cpr[i] = value,
                Slot::Cpr(_) => return Err(FmiError::InvalidCpr { name: v.name, value }),
                _ => return Err(FmiError::NotSettable { name: v.name, mode: self.core.mode }),
            }
        }
        self.core = next;
        Ok(())
    }

    /// fmi2SetBoolean / fmi2SetString: this FMU has no such variables.
    ///
    /// # Errors
    /// Wrong mode; any value reference.
    pub fn set_none(&self, function: &'static str, ty: VarType, vrs: &[u32]) -> Result<(), FmiError> {
        self.require_set(function)?;
        match vrs.first() {
            Some(&vr) => Err(FmiError::UnknownValueReference { vr, ty }),
            None => Ok(()),
        }
    }

    /// fmi2DoStep: integrates from the current time over one communication step
    /// of `h` \[s\] with τ held constant. Allocates nothing on success.
    ///
    /// The end time is computed as origin + n·h over a run of equal steps, so
    /// that a long run of 1 ms steps lands on k·1 ms without accumulating
    /// rounding; a step whose end lies past the stop time is refused.
    ///
    /// # Errors
    /// Wrong mode; a non-positive or non-finite `h`; `current` not the
    /// instance's time; a step past the stop time (all fmi2Error, nothing
    /// changes); the integrator failing (fmi2Discard, see the module doc).
    pub fn do_step(&mut self, current: f64, h: f64) -> Result<(), FmiError> {
        self.require("fmi2DoStep", &[Mode::StepComplete])?;
        let c = &mut self.core;
        if !(h.is_finite() && h > 0.0) {
            return Err(FmiError::InvalidSetting {
                name: "communicationStepSize",
                value: h,
                reason: "must be > 0 and finite",
            });
        }
        if !(current.is_finite() && time_close(current, c.time)) {
            return Err(FmiError::CommunicationPoint { expected: c.time, got: current });
        }
        let same_step = c.grid_steps > 0 && (h - c.grid_step).abs() <= TIME_EPS * c.grid_step;
        let next = c.grid_steps.checked_add(1).filter(|_| same_step);
        let (origin, steps, step) = match next {
            Some(n) => (c.grid_origin, n, c.grid_step),
            None => (c.time, 1, h),
        };
        let mut end = origin + steps as f64 * step;
        if let Some(stop) = c.stop_time {
            if end > stop && !time_close(end, stop) {
                return Err(FmiError::PastStopTime { end, stop });
            }
            end = end.min(stop);
        }
        let (p, tau) = (c.params, c.tau);
        let mut x = c.x;
        match c.integrator.integrate(|x| state_derivative(&p, x, tau), &mut x, c.time, end) {
            Ok(()) => {
                c.x = x;
                c.time = end;
                (c.grid_origin, c.grid_steps, c.grid_step) = (origin, steps, step);
                c.last_successful_time = end;
                Ok(())
            }
            Err(source) => {
                c.mode = Mode::StepFailed;
                c.last_successful_time = c.time;
                c.integrator.reset();
                Err(FmiError::Integration { time: c.time, source })
            }
        }
    }

    /// fmi2CancelStep: there is never an asynchronous step to cancel.
    ///
    /// # Errors
    /// Always: no step is in progress.
    pub fn cancel_step(&self) -> Result<(), FmiError> {
        Err(FmiError::WrongState { function: "fmi2CancelStep", mode: self.core.mode })
    }

    fn require_status(&self, function: &'static str) -> Result<(), FmiError> {
        self.require(function, &[Mode::StepComplete, Mode::StepFailed, Mode::Terminated])
    }

    /// fmi2GetStatus: fmi2DoStepStatus is only defined after fmi2Pending, which this FMU never returns.
    ///
    /// # Errors
    /// Wrong mode; otherwise always [`FmiError::StatusUnavailable`] (fmi2Discard).
    pub fn status(&self, kind: i32) -> Result<Status, FmiError> {
        self.require_status("fmi2GetStatus")?;
        Err(FmiError::StatusUnavailable {
            function: "fmi2GetStatus",
            kind,
            reason: "fmi2DoStep never returns fmi2Pending",
        })
    }

    /// fmi2GetRealStatus: fmi2LastSuccessfulTime \[s\].
    ///
    /// # Errors
    /// Wrong mode; another kind (fmi2Discard).
    pub fn real_status(&self, kind: i32) -> Result<f64, FmiError> {
        self.require_status("fmi2GetRealStatus")?;
        if kind == 2 {
            Ok(self.core.last_successful_time)
        } else {
            Err(FmiError::StatusUnavailable {
                function: "fmi2GetRealStatus",
                kind,
                reason: "only fmi2LastSuccessfulTime (2)",
            })
        }
    }

    /// fmi2GetIntegerStatus: no integer status exists in FMI 2.0.
    ///
    /// # Errors
    /// Wrong mode; otherwise always (fmi2Discard).
    pub fn integer_status(&self, kind: i32) -> Result<i32, FmiError> {
        self.require_status("fmi2GetIntegerStatus")?;
        Err(FmiError::StatusUnavailable { function: "fmi2GetIntegerStatus", kind, reason: "FMI 2.0 defines none" })
    }

    /// fmi2GetBooleanStatus: fmi2Terminated, true once a step has failed.
    ///
    /// # Errors
    /// Wrong mode; another kind (fmi2Discard).
    pub fn boolean_status(&self, kind: i32) -> Result<bool, FmiError> {
        self.require_status("fmi2GetBooleanStatus")?;
        if kind == 3 {
            Ok(self.core.mode == Mode::StepFailed)
        } else {
            Err(FmiError::StatusUnavailable {
                function: "fmi2GetBooleanStatus",
                kind,
                reason: "only fmi2Terminated (3)",
            })
        }
    }

    /// fmi2GetStringStatus: fmi2PendingStatus is only defined after fmi2Pending.
    ///
    /// # Errors
    /// Wrong mode; otherwise always (fmi2Discard).
    pub fn string_status(&self, kind: i32) -> Result<(), FmiError> {
        self.require_status("fmi2GetStringStatus")?;
        Err(FmiError::StatusUnavailable {
            function: "fmi2GetStringStatus",
            kind,
            reason: "fmi2DoStep never returns fmi2Pending",
        })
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
        self.core = *core;
        Ok(())
    }
}

fn category_bit(c: Category) -> usize {
    Category::ALL.iter().position(|&x| x == c).unwrap_or(0)
}

fn lookup(ty: VarType, vr: u32) -> Result<&'static Variable, FmiError> {
    variables::lookup(ty, vr).ok_or(FmiError::UnknownValueReference { vr, ty })
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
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
        let guid = crate::guid();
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

    #[test]
    fn instantiate_checks_guid_type_and_name() {
        let log = Collect::default();
        let guid = crate::guid();
        let ok = InstantiateArgs { name: "a", fmu_type: 1, guid: &guid, resource_location: None, logging_on: false };
        assert!(Instance::instantiate(&ok, Box::new(log.clone())).is_ok());
        for bad in [
            InstantiateArgs { name: "", ..ok },
            InstantiateArgs { fmu_type: 0, ..ok },
            InstantiateArgs { guid: "{00000000-0000-0000-0000-000000000000}", ..ok },
        ] {
            assert!(matches!(Instance::instantiate(&bad, Box::new(log.clone())), Err(FmiError::Instantiate { .. })));
        }
        let msgs = log.0.borrow();
        assert_eq!(msgs.len(), 3, "one error per refusal, no note with logging off: {msgs:?}");
        assert!(msgs.iter().all(|(s, c, _)| *s == Status::Error && c == "logStatusError"));
        assert!(msgs[1].2.contains("fmuType 0"));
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

    #[test]
    fn set_is_all_or_nothing_and_checks_values() {
        let log = Collect::default();
        let mut inst = new_instance(&log);
        let before = *inst.core();
        let e = inst.set_real(&[vr("b0"), vr("I0")], &[1e-3, -1.0]).unwrap_err();
        assert!(matches!(e, FmiError::Parameter(_)), "{e:?}");
        assert_eq!(*inst.core(), before);
        assert!(matches!(inst.set_real(&[vr("tau")], &[f64::NAN]), Err(FmiError::NonFinite { .. })));
        assert!(matches!(inst.set_real(&[999], &[1.0]), Err(FmiError::UnknownValueReference { vr: 999, .. })));
        assert!(matches!(inst.set_real(&[vr("energy")], &[1.0]), Err(FmiError::NotSettable { .. })));
        assert!(matches!(inst.set_real(&[vr("cpr0")], &[1.0]), Err(FmiError::UnknownValueReference { .. })));
        assert!(matches!(inst.set_integer(&[vr("cpr1")], &[0]), Err(FmiError::InvalidCpr { .. })));
        inst.set_real(&[vr("theta1"), vr("J1")], &[3.0, 3e-4]).unwrap();
        inst.set_integer(&[vr("cpr0")], &[250]).unwrap();
        assert_eq!((inst.core().x[2], inst.core().params.j1, inst.core().cpr[0]), (3.0, 3e-4, 250));
    }

    #[test]
    fn after_initialization_only_inputs_and_tunable_parameters_are_settable() {
        let log = Collect::default();
        let mut inst = initialized(&log);
        inst.set_real(&[vr("tau"), vr("b0"), vr("fc1")], &[0.1, 1e-4, 1e-3]).unwrap();
        for name in ["theta1", "I0", "g", "time"] {
            assert!(matches!(inst.set_real(&[vr(name)], &[1.0]), Err(FmiError::NotSettable { .. })), "{name}");
        }
        assert!(inst.set_integer(&[vr("cpr0")], &[100]).is_err());
    }

    #[test]
    fn outputs_follow_the_state() {
        let log = Collect::default();
        let mut inst = new_instance(&log);
        inst.set_real(&[vr("theta0"), vr("theta1")], &[core::f64::consts::TAU, core::f64::consts::PI]).unwrap();
        inst.setup_experiment(None, 0.0, None).unwrap();
        inst.enter_initialization_mode().unwrap();
        let mut n = [0; 2];
        inst.get_integer(&[vr("counts0"), vr("counts1")], &mut n).unwrap();
        assert_eq!(n, [2000, 2048]);
        let mut e = [0.0];
        inst.get_real(&[vr("energy")], &mut e).unwrap();
        let p = furuta_model::table1();
        assert!((e[0] + 2.0 * p.m1 * p.g * p.l1).abs() < 1e-12, "hanging at rest: V = -2 m1 g l1");
    }

    #[test]
    fn steps_land_on_the_grid_and_check_the_communication_point() {
        let log = Collect::default();
        let mut inst = initialized(&log);
        let h = 1e-3;
        for k in 0..1000 {
            inst.do_step(k as f64 * h, h).unwrap();
        }
        assert_eq!(inst.core().time, 1000.0 * h);
        let e = inst.do_step(0.5, h).unwrap_err();
        assert!(matches!(e, FmiError::CommunicationPoint { .. }));
        assert!(inst.do_step(1.0, 0.0).is_err());
        assert!(inst.do_step(1.0, -1e-3).is_err());
        assert!(inst.do_step(1.0, f64::INFINITY).is_err());
        assert_eq!(inst.mode(), Mode::StepComplete, "rejected arguments leave the instance usable");
        inst.do_step(1.0 + 1e-13, 0.25).unwrap();
        assert_eq!(inst.core().time, 1.25);
    }

    #[test]
    fn stop_time_is_never_passed() {
        let log = Collect::default();
        let mut inst = new_instance(&log);
        inst.setup_experiment(None, 0.0, Some(0.0105)).unwrap();
        inst.enter_initialization_mode().unwrap();
        inst.exit_initialization_mode().unwrap();
        for k in 0..10 {
            inst.do_step(k as f64 * 1e-3, 1e-3).unwrap();
        }
        assert!(matches!(inst.do_step(0.01, 1e-3), Err(FmiError::PastStopTime { .. })));
        inst.do_step(0.01, 5e-4).unwrap();
        assert_eq!(inst.core().time, 0.0105);
    }

    #[test]
    fn regression_energy_overflow_is_an_error_not_nan() {
        // Found by tests/fmu_fuzz.rs: velocities legal one by one made K + V NaN
        // (+inf - inf), which fmi2GetReal returned with fmi2OK.
        let log = Collect::default();
        let mut inst = new_instance(&log);
        inst.set_real(&[vr("omega0"), vr("omega1")], &[1e200, -1e200]).unwrap();
        inst.setup_experiment(None, 0.0, None).unwrap();
        inst.enter_initialization_mode().unwrap();
        let mut e = [0.0];
        assert!(
            matches!(inst.get_real(&[vr("energy")], &mut e), Err(FmiError::NonFinite { name: "energy", .. })),
            "{e:?}"
        );
        inst.set_real(&[vr("omega0"), vr("omega1")], &[1.0, 1.0]).unwrap();
        inst.get_real(&[vr("energy")], &mut e).unwrap();
        assert!(e[0].is_finite());
    }

    #[test]
    fn regression_tiny_step_past_stop_time_is_refused() {
        // With an absolute 1e-9 s floor on the time tolerance, a 1e-12 s step past a stop
        // time of 5e-12 s returned fmi2OK and left the time where it was.
        let log = Collect::default();
        let mut inst = new_instance(&log);
        inst.setup_experiment(None, 0.0, Some(5e-12)).unwrap();
        inst.enter_initialization_mode().unwrap();
        inst.exit_initialization_mode().unwrap();
        for k in 0..5 {
            inst.do_step(k as f64 * 1e-12, 1e-12).unwrap();
        }
        assert_eq!(inst.core().time, 5e-12);
        assert!(matches!(inst.do_step(5e-12, 1e-12), Err(FmiError::PastStopTime { .. })));
        assert!(matches!(inst.do_step(4.5e-12, 1e-13), Err(FmiError::CommunicationPoint { .. })));
    }

    #[test]
    fn regression_grid_counter_overflow_starts_a_new_run() {
        // A step counter at its maximum (from a crafted FMU state) overflowed on the next
        // equal step: a panic with overflow checks, a wrapped counter and a backwards step without.
        let log = Collect::default();
        let mut inst = initialized(&log);
        inst.do_step(0.0, 1e-3).unwrap();
        inst.core.grid_steps = u64::MAX;
        inst.core.grid_origin = 1e-3 - u64::MAX as f64 * 1e-3;
        inst.do_step(1e-3, 1e-3).unwrap();
        assert_eq!((inst.core().time, inst.core().grid_steps, inst.core().grid_origin), (2e-3, 1, 1e-3));
        assert!(inst.core().validate().is_ok());
    }

    #[test]
    fn regression_states_past_their_stop_time_are_invalid() {
        let log = Collect::default();
        let mut inst = new_instance(&log);
        inst.setup_experiment(None, 0.0, Some(1.0)).unwrap();
        inst.enter_initialization_mode().unwrap();
        inst.exit_initialization_mode().unwrap();
        inst.do_step(0.0, 0.5).unwrap();
        let good = *inst.core();
        assert!(good.validate().is_ok());
        for edit in [
            (|c: &mut Core| c.stop_time = Some(0.25)) as fn(&mut Core),
            |c| c.start_time = 2.0,
            |c| c.grid_steps = 7,
            |c| c.time = 0.75,
        ] {
            let mut bad = good;
            edit(&mut bad);
            assert!(bad.validate().is_err(), "{bad:?}");
            assert!(inst.set_state(&bad).is_err());
        }
        assert_eq!(*inst.core(), good, "a refused state changes nothing");
    }

    #[test]
    fn a_failing_integration_is_a_discard_with_the_step_start_kept() {
        let log = Collect::default();
        let mut inst = new_instance(&log);
        // An absurd torque makes the arm spin so fast that the step budget runs out.
        inst.set_real(&[vr("tau")], &[1e300]).unwrap();
        inst.setup_experiment(None, 0.0, None).unwrap();
        inst.enter_initialization_mode().unwrap();
        inst.exit_initialization_mode().unwrap();
        let before = inst.core().x;
        let e = inst.do_step(0.0, 1.0).unwrap_err();
        assert_eq!(e.status(), Status::Discard, "{e}");
        assert_eq!(inst.mode(), Mode::StepFailed);
        assert_eq!(inst.core().x, before);
        assert_eq!(inst.real_status(2).unwrap(), 0.0);
        assert!(inst.boolean_status(3).unwrap());
        assert!(inst.do_step(0.0, 1.0).is_err());
        inst.terminate().unwrap();
    }

    #[test]
    fn statuses_follow_the_standard() {
        let log = Collect::default();
        let mut inst = initialized(&log);
        inst.do_step(0.0, 0.1).unwrap();
        assert_eq!(inst.real_status(2).unwrap(), 0.1);
        assert!(!inst.boolean_status(3).unwrap());
        assert_eq!(inst.status(0).unwrap_err().status(), Status::Discard);
        assert_eq!(inst.real_status(0).unwrap_err().status(), Status::Discard);
        assert_eq!(inst.integer_status(0).unwrap_err().status(), Status::Discard);
        assert_eq!(inst.string_status(1).unwrap_err().status(), Status::Discard);
        assert_eq!(inst.cancel_step().unwrap_err().status(), Status::Error);
    }

    #[test]
    fn tolerance_reaches_the_integrator() {
        let log = Collect::default();
        let mut inst = new_instance(&log);
        assert!(inst.setup_experiment(Some(0.0), 0.0, None).is_err());
        inst.setup_experiment(Some(1e-5), 0.0, None).unwrap();
        inst.enter_initialization_mode().unwrap();
        assert_eq!(inst.core().integrator.tolerances(), Tolerances::uniform(1e-5).unwrap());
        inst.reset().unwrap();
        inst.setup_experiment(None, 0.0, None).unwrap();
        inst.enter_initialization_mode().unwrap();
        assert_eq!(inst.core().integrator.tolerances(), Tolerances::uniform(DEFAULT_TOLERANCE).unwrap());
    }

    #[test]
    fn debug_logging_filters_notes_but_never_errors() {
        let log = Collect::default();
        let mut inst = new_instance(&log);
        log.0.borrow_mut().clear();
        inst.set_debug_logging(false, [].into_iter()).unwrap();
        inst.note("hidden");
        inst.log(Status::Error, "shown");
        assert!(inst.set_debug_logging(true, ["logNothing"].into_iter()).is_err());
        inst.set_debug_logging(true, ["logEvents"].into_iter()).unwrap();
        inst.note("visible");
        let msgs: Vec<_> = log.0.borrow().iter().map(|m| m.2.clone()).collect();
        assert_eq!(msgs, ["shown", "visible"]);
    }
}
