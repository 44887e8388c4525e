//! What `pipeline::identify` is told: the stages to run, the known and free
//! parameters, the settings of each stage, the drive of drive logs and the channels' delays.

use furuta_model::{Drive, DriveParameterId, Parameters};

use crate::drive_fit::Delays;
use crate::oe::OutputErrorSettings;
use crate::regressor::RegressionSettings;
use crate::terms::Terms;
use crate::{Method, ParameterMask, Theta1OffsetMode};

/// The torque delays [samples] the identification of torque logs tries: −1 (the row's torque
/// acted before it, as FMPy's result files record an input) to 3.
pub const TAU_DELAYS: std::ops::RangeInclusive<i32> = -1..=3;

/// What to identify and how.
#[derive(Debug, Clone, PartialEq)]
pub struct IdentifySettings {
    /// The stages to run. Default [`Method::OutputError`] (all three).
    pub method: Method,
    /// Known values (m1, L0, g, eps measured on the rig) and the values of fixed
    /// parameters; also the fallback starting point. Default Table I.
    pub known: Parameters,
    /// Which parameters are fitted. Default I0, J1, l1, b0, fc0, b1, fc1.
    pub mask: ParameterMask,
    /// Settings of stage 3.
    pub output_error: OutputErrorSettings,
    /// Settings of the regression of stages 1 and 2.
    pub regression: RegressionSettings,
    /// The drive of the logs of a current or voltage drive (from the parameter file): its
    /// kind must be theirs; its parameters are the starting point of the fitted ones and the
    /// values of the others (the limits i_max, v_max). Default [`Drive::TORQUE`].
    pub drive: Drive,
    /// Drive parameters given as known: they are not fitted. Default none.
    pub drive_known: Vec<DriveParameterId>,
    /// The channels' sample delays of drive logs; `None` (the default) estimates them.
    pub delays: Option<Delays>,
    /// Each log's pendulum zero offset c1 [rad] (θ1 as logged = θ1 + c1): estimated in every
    /// stage (the default), or given. See [`crate::Theta1Offset`].
    pub theta1_offset: Theta1OffsetMode,
    /// The torque logs' delay [samples]: the torque logged at row k acts from t_(k+d) on (−1:
    /// the row's torque acted on [t_(k−1), t_k), as FMPy's result files record an input); `None`
    /// (the default) estimates it over [`TAU_DELAYS`].
    pub tau_delay: Option<i32>,
    /// The optional model terms to fit besides `mask`'s parameters (their parameters are
    /// freed, from the given values in `known`; see [`Terms`]): on arm-locked logs only the
    /// pendulum's Stribeck pair. Default none.
    pub terms: Terms,
}

impl Default for IdentifySettings {
    fn default() -> Self {
        Self {
            method: Method::OutputError,
            known: Parameters::default(),
            mask: ParameterMask::default(),
            output_error: OutputErrorSettings::default(),
            regression: RegressionSettings::default(),
            drive: Drive::TORQUE,
            drive_known: Vec::new(),
            delays: None,
            theta1_offset: Theta1OffsetMode::Estimated,
            tau_delay: None,
            terms: Terms::NONE,
        }
    }
}
