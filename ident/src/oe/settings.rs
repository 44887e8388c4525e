//! The settings of the output-error stage ([`OutputErrorSettings`], [`ProcessNoise`]) and the
//! defaults of its horizons, noise levels and prediction.

use furuta_model::{DriveParameterId, DriveParameters};

/// Settings of the output-error stage.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputErrorSettings {
    /// Shooting horizons (segment lengths) [s], shortest first; each is rounded to a whole
    /// multiple of the previous one, and each solve starts from the previous one's states.
    /// Default empty: one horizon of [`DEFAULT_HORIZON`], or [`MIN_SEGMENT_SAMPLES`] samples of
    /// the most coarsely sampled log if that is longer. The continuity defects tie the segments together, so
    /// the length matters only for the disturbance torque inside a segment, which the fit
    /// does not model (its drift grows as σ_τ T²√(n/3)/I: 2e-4 rad over 0.05 s for 1 mN·m on
    /// the example rig). Measured with the accuracy example (20 seeds): at 0.3 s σ_τ comes out
    /// 2–3.5 × too large and fc1 up to 11 % off; at 0.05 s the RMS error of fc1 is 1.55 × the
    /// Cramér–Rao bound and its standard error 0.62 × its RMS error on the multisine logs; at
    /// 0.03 s 1.47 × and 0.65 ×; at 0.02 s 1.42 × and 0.69 ×, for 25 % more time than 0.03 s
    /// (the 12 s bench: 194, 217 and 269 ms).
    pub horizons: Vec<f64>,
    /// Largest RK4 step [s]; a log sampled more coarsely is integrated in substeps. Default 1e-3.
    pub max_step: f64,
    /// Iteration limit of each horizon's trust-region solve. Default 100.
    pub max_iterations: u64,
    /// Convergence tolerance on the Gauss–Newton decrement relative to the cost. Default 1e-7.
    pub rtol: f64,
    /// Worker threads for the segment simulations; 0 = one per core. Default 0.
    pub threads: usize,
    /// Residual scale of an angle whose encoder resolution is unknown [rad]. Default 1e-3.
    pub default_sigma: f64,
    /// The unlogged disturbance torque on the arm that the continuity between segments allows.
    /// Default [`ProcessNoise::Auto`].
    pub process_noise: ProcessNoise,
    /// The drive's parameters (the values of the fixed ones and the start of the free ones)
    /// and which of them are fitted, for logs of a current or voltage drive
    /// ([`RigLog::drive`]). Default: [`DriveParameters::DEFAULT`], none fitted.
    pub drive: DriveParameters,
    /// The drive parameters fitted, in unknown order after the model's. Default none.
    pub drive_free: Vec<DriveParameterId>,
    /// Residual scale of each log's logged motor current [A], in log order (NaN or absent:
    /// [`DEFAULT_CURRENT_SIGMA`]). Default empty.
    pub current_sigma: Vec<f64>,
    /// Estimate each log's pendulum zero offset c1 [rad] (θ1 as logged = θ1 + c1), a measurement
    /// offset started at 0 ([`crate::Theta1Offset`]); otherwise the logs' θ1 zero is taken as the
    /// physical one. Default true.
    pub estimate_theta1_offset: bool,
}

/// Residual scale of a logged motor current whose noise is not given [A].
pub const DEFAULT_CURRENT_SIGMA: f64 = 1e-2;

/// How the output-error stage treats the torque a log does not record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ProcessNoise {
    /// No process noise: each segment ends exactly where the next begins (one simulation per log).
    None,
    /// Estimated from the logs (maximum likelihood of the continuity defects).
    Auto,
    /// A disturbance torque of this standard deviation per sample [N·m].
    TorqueStd(f64),
}

impl std::str::FromStr for ProcessNoise {
    type Err = String;

    /// `none`, `auto`, or the disturbance torque's standard deviation per sample [N·m] (0 is
    /// `none`); the error says what was given and what is taken.
    fn from_str(text: &str) -> Result<Self, String> {
        match text.trim() {
            "none" => Ok(ProcessNoise::None),
            "auto" => Ok(ProcessNoise::Auto),
            v => match v.parse::<f64>() {
                Ok(x) if x.is_finite() && x > 0.0 => Ok(ProcessNoise::TorqueStd(x)),
                Ok(0.0) => Ok(ProcessNoise::None),
                _ => Err(format!("`{v}` is not `none`, `auto` or a positive standard deviation in N·m (e.g. 5e-4)")),
            },
        }
    }
}

impl Default for OutputErrorSettings {
    fn default() -> Self {
        Self {
            horizons: Vec::new(),
            max_step: 1e-3,
            max_iterations: 100,
            rtol: 1e-7,
            threads: 0,
            default_sigma: 1e-3,
            process_noise: ProcessNoise::Auto,
            drive: DriveParameters::DEFAULT,
            drive_free: Vec::new(),
            current_sigma: Vec::new(),
            estimate_theta1_offset: true,
        }
    }
}

/// Horizon of the reported prediction [s]: each stretch of this length is simulated from the
/// fitted state at its start, with no disturbance (the segments' own horizon when longer).
pub const PREDICTION_HORIZON: f64 = 0.3;

/// Fewest samples in a segment [1]. The continuity defects tie each segment's state to its
/// neighbours', so a segment need not determine its state alone; shorter segments leave less
/// of the disturbance torque unmodelled. Measured on 20 s multisine logs at 50 Hz (1 mN·m):
/// with 10 samples (0.2 s) b1 came out +18 % (5 σ) and fc1 −34 % (4 σ); with 3 samples
/// +6 % (2 σ) and −8 % (2 σ). The real 100 Hz drop test fits the same.
pub const MIN_SEGMENT_SAMPLES: f64 = 3.0;

/// Default segment length [s] (see [`OutputErrorSettings::horizons`]).
pub const DEFAULT_HORIZON: f64 = 0.03;

/// The upper end of the disturbance torque's search range [N·m]: a fit whose estimate ends
/// there has not found a disturbance the logs show, and the pipeline says so.
pub const TORQUE_STD_MAX: f64 = 1.0;
