//! The result of an identification: estimates, uncertainty, fit quality, status.

use crate::IdentError;
use furuta_model::{N_PARAMETERS, ParameterId, Parameters, State};

/// Which stages an identification runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Stage 1 only: base parameters by linear least squares.
    LeastSquares,
    /// Stages 1 and 2: physically consistent least squares (clarabel).
    Consistent,
    /// Stages 1, 2 and 3 (output error with multiple shooting). The default.
    OutputError,
}

impl Method {
    /// Every method, fewest stages first.
    pub const ALL: [Method; 3] = [Method::LeastSquares, Method::Consistent, Method::OutputError];

    /// The name used on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            Method::LeastSquares => "ls",
            Method::Consistent => "cls",
            Method::OutputError => "oe",
        }
    }

    /// The method called `name` (`ls`, `cls`, `oe`), if there is one.
    pub fn from_name(name: &str) -> Option<Method> {
        Method::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// How a fit ended.
#[derive(Debug, Clone, PartialEq)]
pub enum FitStatus {
    /// The optimiser met its convergence test.
    Converged,
    /// The optimiser stopped at its iteration limit; the numbers are its last iterate.
    IterationLimit,
    /// The data do not excite these parameters: no numbers are given for them.
    NotIdentifiable {
        /// Names of the parameters (or parameter combinations) left undetermined.
        parameters: Vec<String>,
        /// Why, in words.
        reason: String,
    },
    /// The fit ended, but its numbers mean nothing: the model explains too little of the logs
    /// (least squares: R² of the torque below `lsq::POOR_FIT_EXPLAINED`; output error: a
    /// short-horizon prediction error above 2 % of the angles' range), or the estimate fails a
    /// plausibility check (inconsistent or wrongly signed base parameters, an unphysical value:
    /// `lsq::LeastSquares::plausibility`). No fitted value is reported.
    PoorFit {
        /// How poor, in words.
        reason: String,
    },
}

impl FitStatus {
    /// A short machine-readable name: `converged`, `iteration_limit`, `not_identifiable`, `poor_fit`.
    pub fn name(&self) -> &'static str {
        match self {
            FitStatus::Converged => "converged",
            FitStatus::IterationLimit => "iteration_limit",
            FitStatus::NotIdentifiable { .. } => "not_identifiable",
            FitStatus::PoorFit { .. } => "poor_fit",
        }
    }
}

/// One reported quantity: a model parameter, or a combination a log can only
/// identify as a whole (for example ω² of an arm-locked log).
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    /// Name (`I0`, `J1`, …, or a combination such as `omega1_sq`).
    pub name: String,
    /// Unit in the FMI spelling (`kg.m2`, `N.m`, …).
    pub unit: String,
    /// The value; `None` when the data do not determine it.
    pub value: Option<f64>,
    /// One standard error, σ² (JᵀJ)⁻¹ on the diagonal; `None` for fixed or undetermined values.
    pub stderr: Option<f64>,
    /// The value was given (known or fixed), not fitted.
    pub fixed: bool,
    /// The settings asked to fit it, but the logs cannot inform it (an arm-locked log and I0, for
    /// example): `fixed` is set, and the value is the given one, kept. Reports mark it "not identified".
    pub kept: bool,
}

impl Estimate {
    /// Whether the value shown is one the fit identified: fitted and given a number.
    pub fn fitted(&self) -> bool {
        !self.fixed && self.value.is_some()
    }
}

/// How well the fitted model reproduces the logs. A field is NaN where it does not
/// apply or was not computed (θ0 of arm-locked logs, prediction without output error);
/// reports print it as "not computed" and JSON as null.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FitQuality {
    /// RMS of θ0 measured − simulated in free run over every whole log, over the range of θ0 [1].
    pub nrmse_theta0: f64,
    /// The same for θ1 [1].
    pub nrmse_theta1: f64,
    /// RMS of θ0 errors over short-horizon predictions (each segment from its estimated state), over the range [1].
    pub nrmse_theta0_prediction: f64,
    /// The same for θ1 [1].
    pub nrmse_theta1_prediction: f64,
    /// Horizon of the short-horizon predictions [s].
    pub prediction_horizon: f64,
}

/// The noise an output-error fit found in the logs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseEstimate {
    /// Standard deviation of the unlogged disturbance torque on the arm, per sample [N·m]
    /// (the process noise; 0 when the fit assumed none).
    pub process_torque_std: f64,
    /// RMS of the θ0 measurement residuals [rad] (NaN for arm-locked logs only).
    pub theta0: f64,
    /// RMS of the θ1 measurement residuals [rad].
    pub theta1: f64,
    /// The minimised objective and its size, for comparing fits of the same logs (AIC, BIC).
    pub objective: Objective,
}

/// The output-error fit's objective at its optimum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Objective {
    /// ½ Σ of the squared residuals, each divided by its standard deviation [1]: the negative
    /// log-likelihood up to a constant that depends only on the logs and the noise levels.
    pub cost: f64,
    /// Number of residuals in `cost`.
    pub residuals: usize,
    /// Number of unknowns estimated (free parameters, segment states and offsets).
    pub unknowns: usize,
    /// The disturbance torque's standard deviation per sample the objective weighed the
    /// continuity defects with [N·m] (0: the segments joined exactly).
    pub torque_std: f64,
}

/// A log's pendulum zero offset c1 [rad]: θ1 as logged = θ1 + c1 (+ quantisation), where θ1 is
/// the physical angle (0 upright, the rest at ±π).
///
/// An incremental encoder counts from wherever it was powered up or zeroed: its count edges sit
/// at an unknown phase to the hanging rest, and a pendulum zeroed by hand is off by a fraction of
/// a degree. The arm needs no such offset: θ0 enters neither the mass matrix nor a torque, so a
/// constant added to it is absorbed by the initial state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Theta1Offset {
    /// c1 [rad].
    pub value: f64,
    /// One standard error of c1 [rad]; `None` where it was given, not estimated.
    pub stderr: Option<f64>,
    /// Whether c1 was estimated from the log (otherwise given: `--theta1-offset`).
    pub estimated: bool,
}

impl Theta1Offset {
    /// An offset given, not estimated: `value` [rad].
    pub fn given(value: f64) -> Self {
        Self { value, stderr: None, estimated: false }
    }

    /// An offset still to be estimated, started at 0.
    pub fn unknown() -> Self {
        Self { value: 0.0, stderr: None, estimated: true }
    }
}

/// How the identification treats each log's pendulum zero offset ([`Theta1Offset`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Theta1OffsetMode {
    /// Estimated for every log, in every stage. The default.
    #[default]
    Estimated,
    /// Given for every log [rad] (0: the logs' θ1 zero is the physical one).
    Given(f64),
}

impl std::str::FromStr for Theta1OffsetMode {
    type Err = String;

    /// `auto` (estimated), `none` (0) or a value in rad.
    fn from_str(text: &str) -> Result<Self, String> {
        match text.trim() {
            "auto" => Ok(Theta1OffsetMode::Estimated),
            "none" => Ok(Theta1OffsetMode::Given(0.0)),
            v => match v.parse::<f64>() {
                Ok(x) if x.is_finite() => Ok(Theta1OffsetMode::Given(x)),
                _ => Err(format!("`{v}` is not `auto`, `none` or a pendulum zero offset in rad (e.g. 0.0087)")),
            },
        }
    }
}

/// Which of the model's parameters a fit may change, indexed by [`ParameterId`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ParameterMask {
    /// `free[id.index()]` for the parameter `id`.
    pub free: [bool; N_PARAMETERS],
}

impl Default for ParameterMask {
    /// I0, J1, l1, b0, fc0, b1, fc1 free; L0, m1, g and eps known (measured on the rig).
    fn default() -> Self {
        use ParameterId::*;
        Self::with_free(&[I0, L1, J1, B0, Fc0, B1, Fc1])
    }
}

impl ParameterMask {
    /// Every parameter fixed.
    pub fn none() -> Self {
        Self { free: [false; N_PARAMETERS] }
    }

    /// Exactly the parameters `ids` free.
    pub fn with_free(ids: &[ParameterId]) -> Self {
        let mut mask = Self::none();
        for &id in ids {
            mask.set(id, true);
        }
        mask
    }

    /// Whether parameter `id` is free.
    pub fn is_free(&self, id: ParameterId) -> bool {
        self.free[id.index()]
    }

    /// Whether the parameter called `name` is free.
    ///
    /// # Errors
    /// [`IdentError::Model`] (an unknown parameter, listing the known names) if there is no parameter `name`.
    pub fn is_free_name(&self, name: &str) -> Result<bool, IdentError> {
        Ok(self.is_free(name.parse()?))
    }

    /// Frees (`free` true) or fixes parameter `id`.
    pub fn set(&mut self, id: ParameterId, free: bool) {
        self.free[id.index()] = free;
    }

    /// The free parameters, in the order of `PARAMETERS`.
    pub fn free_ids(&self) -> Vec<ParameterId> {
        ParameterId::ALL.into_iter().filter(|&id| self.is_free(id)).collect()
    }

    /// Names of the free parameters, in the order of `PARAMETERS`.
    pub fn free_names(&self) -> Vec<&'static str> {
        self.free_ids().into_iter().map(ParameterId::name).collect()
    }
}

/// Everything an identification produces.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    /// The full parameter set to simulate with: fitted values where fitted, the given ones elsewhere.
    pub parameters: Parameters,
    /// Every fitted and fixed quantity with its uncertainty, in report order.
    pub estimates: Vec<Estimate>,
    /// Names of the rows/columns of `correlation` (the fitted quantities).
    pub correlation_names: Vec<String>,
    /// Correlation matrix of the fitted quantities, row-major.
    pub correlation: Vec<Vec<f64>>,
    /// Fit quality.
    pub quality: FitQuality,
    /// How the fit ended.
    pub status: FitStatus,
    /// The stages run.
    pub method: Method,
    /// The logs used (their `source`).
    pub logs: Vec<String>,
    /// Notes for the reader: rank and condition of the regression, directions not excited, warnings.
    pub notes: Vec<String>,
    /// Estimated state (θ0 [rad], θ̇0 [rad/s], θ1 [rad], θ̇1 [rad/s]) at the first sample of each
    /// log, from which the free-run fit quality is simulated; empty when not estimated.
    pub initial_states: Vec<State>,
    /// The noise found by the output-error stage; `None` for the least-squares stages.
    pub noise: Option<NoiseEstimate>,
    /// Profile likelihoods and their 95 % intervals of the parameters asked for
    /// (the profile likelihood's refits); empty unless asked for.
    pub profiles: Vec<Profile>,
    /// The drive of the logs of a current or voltage drive, as fitted; `None` for torque logs.
    pub drive: Option<DriveReport>,
    /// Each log's pendulum zero offset, in the order of `logs` (empty where the stages gave none).
    pub theta1_offsets: Vec<Theta1Offset>,
    /// The torque logs' delay (given or estimated); `None` for drive logs and drop tests.
    pub tau_delay: Option<TauDelay>,
    /// What the fit was told of the rig besides its parameters (encoders, the drive's limits
    /// and settings): carried into `--params-out` and the JSON so that the rig's file
    /// round-trips. Filled in by the caller that read the rig's file and logs
    /// ([`RigRecord::default`], nothing known, otherwise).
    pub rig: RigRecord,
}

/// Where an encoder's resolution came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinesSource {
    /// The rig's parameter file (`cpr0`, `cpr1`).
    ParameterFile,
    /// The logs themselves (an angle logged in counts of a stated encoder, or a counts column).
    Log,
    /// The quantisation step of the logged angles (the logs' values lie on a grid).
    Quantisation,
}

impl LinesSource {
    /// The name in the JSON and the parameter file's comments.
    pub fn name(self) -> &'static str {
        match self {
            LinesSource::ParameterFile => "parameter file",
            LinesSource::Log => "log",
            LinesSource::Quantisation => "quantisation of the logged angles",
        }
    }

    /// The source of that name.
    pub fn from_name(name: &str) -> Option<Self> {
        [LinesSource::ParameterFile, LinesSource::Log, LinesSource::Quantisation].into_iter().find(|s| s.name() == name)
    }
}

/// An encoder's resolution and where it came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EncoderLines {
    /// Lines per revolution (counts before ×4 decoding).
    pub lines: u32,
    /// Where the value came from.
    pub source: LinesSource,
}

/// The rig as far as it is not the model's parameters: its encoders and the drive as given.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RigRecord {
    /// Encoder of joint j (0 the arm, 1 the pendulum), where known.
    pub encoders: [Option<EncoderLines>; furuta_model::state::N_JOINTS],
    /// The drive as the rig's file gave it (limits i_max [A], v_max [V], inductance Lm [H],
    /// loop bandwidth wc [rad/s]): the values a fit does not estimate.
    pub given_drive: Option<furuta_model::Drive>,
}

/// What the identification of torque logs did with their torque's timing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TauDelay {
    /// The delay [samples]: the torque logged at row k acted from t_(k+d) on.
    pub samples: i32,
    /// Whether it was estimated (otherwise given, or no torque to align).
    pub estimated: bool,
}

/// One evaluated point of a profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfilePoint {
    /// The trial value v of the profiled parameter [its unit].
    pub value: f64,
    /// The scaled likelihood-ratio statistic LR(v) [1] (0 at the estimate).
    pub lr: f64,
}

/// A parameter whose profile likelihood is computed: one of the model's, or one of a drive's
/// that the fit of drive logs estimates (km, Rm, wc).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Profiled {
    /// A parameter of the model.
    Model(ParameterId),
    /// A parameter of the drive.
    Drive(furuta_model::DriveParameterId),
}

impl Profiled {
    /// The parameter of this name (`b1`, `km`, …), if there is one.
    pub fn from_name(name: &str) -> Option<Self> {
        ParameterId::from_name(name)
            .map(Self::Model)
            .or_else(|| furuta_model::DriveParameterId::from_name(name).map(Self::Drive))
    }

    /// Its name in parameter files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Model(id) => id.name(),
            Self::Drive(id) => id.name(),
        }
    }

    /// Its unit, in the FMI spelling (`N.m.s/rad`, `N.m/A`, …).
    pub fn unit(self) -> &'static str {
        match self {
            Self::Model(id) => id.info().unit,
            Self::Drive(id) => id.info().unit,
        }
    }
}

impl std::fmt::Display for Profiled {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl PartialEq<ParameterId> for Profiled {
    fn eq(&self, other: &ParameterId) -> bool {
        *self == Self::Model(*other)
    }
}

impl From<ParameterId> for Profiled {
    fn from(id: ParameterId) -> Self {
        Self::Model(id)
    }
}

/// The profile likelihood of one parameter and the 95 % interval it gives.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// The profiled parameter.
    pub parameter: Profiled,
    /// Its estimate p̂ [its unit], where LR = 0.
    pub estimate: f64,
    /// The standard error σ the bracketing steps by [its unit] (the fit's reported one, or where
    /// the fit gives none, e.g. a friction held at its bound, that of a fit with p free).
    pub stderr: f64,
    /// The 95 % interval [lower, upper] [its unit]: where LR crosses [`Profile::threshold`];
    /// an end is `None` when the data do not bound the parameter on that side.
    pub interval95: [Option<f64>; 2],
    /// The likelihood-ratio threshold of the interval, χ²₁(0.95) = 3.84 [1].
    pub threshold: f64,
    /// The variance factor s² = max(1, 2·cost(p̂)/(residuals − unknowns)) that scales the statistic [1].
    pub variance_factor: f64,
    /// Every evaluated point over the plotted range (a grid over the interval and a margin,
    /// the crossings, the estimate), by increasing value.
    pub points: Vec<ProfilePoint>,
    /// The output-error refits the profile took.
    pub refits: usize,
    /// Why an end is open, or what went wrong on the way.
    pub notes: Vec<String>,
}

/// What a fit of drive logs found of the drive.
#[derive(Debug, Clone, PartialEq)]
pub struct DriveReport {
    /// The drive of the logs.
    pub kind: furuta_model::DriveKind,
    /// Its parameters: fitted where the estimates say so, as given elsewhere.
    pub parameters: furuta_model::DriveParameters,
    /// The channels' sample delays the fit used.
    pub delays: crate::drive_fit::Delays,
    /// Whether the delays were estimated from the logs (otherwise given).
    pub delays_estimated: bool,
    /// Whether a log has a logged motor current the fit compared.
    pub current_logged: bool,
    /// RMS of the logged current's residuals [A] (NaN without a current).
    pub current_rms: f64,
}

impl FitQuality {
    /// Every field NaN: not computed.
    pub fn not_computed() -> Self {
        Self {
            nrmse_theta0: f64::NAN,
            nrmse_theta1: f64::NAN,
            nrmse_theta0_prediction: f64::NAN,
            nrmse_theta1_prediction: f64::NAN,
            prediction_horizon: f64::NAN,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mask_by_name_is_an_error_for_an_unknown_name_not_a_panic() {
        let mask = ParameterMask::default();
        assert!(mask.is_free_name("J1").unwrap());
        assert!(!mask.is_free_name("m1").unwrap());
        let e = mask.is_free_name("J2").unwrap_err();
        assert!(matches!(e, IdentError::Model(_)), "{e:?}");
        assert!(e.to_string().contains("J2") && e.to_string().contains("fc1"), "{e}");
        assert_eq!(mask.free_names(), ["I0", "l1", "J1", "b0", "fc0", "b1", "fc1"]);
    }

    #[test]
    fn method_names_read_back() {
        for m in Method::ALL {
            assert_eq!(Method::from_name(m.name()), Some(m));
        }
        assert_eq!(Method::from_name("lsq"), None);
    }
}
