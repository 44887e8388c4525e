//! What every stage of the identification returns: one [`StageResult`].
//!
//! Stage 1 (`lsq`), stage 2 (`consistent`) and stage 3
//! (`oe`) each end in a `StageResult`; `pipeline` composes
//! them (the result of one stage starts the next) and turns the last one into
//! the [`Fit`] a user sees ([`StageResult::into_fit`]).

use furuta_model::{DriveParameterId, DriveParameters, ParameterId, Parameters, State};
use nalgebra::DMatrix;

use crate::{Estimate, Fit, FitQuality, FitStatus, Method, NoiseEstimate, ParameterMask};

/// The outcome of one stage: estimates, their uncertainty, fit quality, status and notes.
#[derive(Debug, Clone, PartialEq)]
pub struct StageResult {
    /// The stage that produced it.
    pub method: Method,
    /// The full parameter set: the stage's values where it fitted them, the given ones
    /// elsewhere. It is physically valid for stages 2 and 3; stage 1 keeps the given
    /// value of a parameter its regression puts out of range.
    pub parameters: Parameters,
    /// The fitted parameters, in the order of `stderr` and `correlation`.
    pub free: Vec<ParameterId>,
    /// One standard error of each fitted parameter [its unit]; NaN where the data do not determine it.
    pub stderr: Vec<f64>,
    /// Correlation matrix of the fitted parameters [1]; `None` when the stage gives none.
    pub correlation: Option<DMatrix<f64>>,
    /// Fit quality as far as the stage computes it: the output-error stage gives the
    /// short-horizon prediction; the rest is NaN (not computed).
    pub quality: FitQuality,
    /// How the stage ended.
    pub status: FitStatus,
    /// Notes for the reader.
    pub notes: Vec<String>,
    /// Estimated state at the first sample of each log (θ0 [rad], θ̇0 [rad/s], θ1 [rad], θ̇1 [rad/s]);
    /// empty when the stage does not estimate states.
    pub initial_states: Vec<State>,
    /// The noise the stage found (output error only).
    pub noise: Option<NoiseEstimate>,
    /// The drive's parameters where the stage fitted drive logs (output error only): their
    /// values, the fitted ones (after `free` in the order of `correlation`) and their
    /// standard errors [their units].
    pub drive: Option<StageDrive>,
    /// Each log's pendulum zero offset the stage used (estimated or given), in log order; empty
    /// where the stage gives none.
    pub theta1_offsets: Vec<crate::Theta1Offset>,
}

/// The drive's part of a [`StageResult`].
#[derive(Debug, Clone, PartialEq)]
pub struct StageDrive {
    /// The drive's parameters: fitted where in `free`, as given elsewhere.
    pub parameters: DriveParameters,
    /// The fitted drive parameters, after the model's in the order of the correlation.
    pub free: Vec<DriveParameterId>,
    /// One standard error of each of `free` [its unit]; NaN where undetermined.
    pub stderr: Vec<f64>,
    /// RMS of the logged current's residuals [A] (NaN without one).
    pub current_rms: f64,
}

impl StageResult {
    /// The result of a stage that fitted nothing and ended in `status`: the parameters `given`,
    /// the `free` ones without a standard error, no states, noise or offsets.
    pub fn unfitted(given: Parameters, free: Vec<ParameterId>, status: FitStatus) -> Self {
        Self {
            method: Method::OutputError,
            parameters: given,
            stderr: vec![f64::NAN; free.len()],
            free,
            correlation: None,
            quality: FitQuality::not_computed(),
            status,
            notes: Vec::new(),
            initial_states: Vec::new(),
            noise: None,
            drive: None,
            theta1_offsets: Vec::new(),
        }
    }

    /// The standard error of parameter `id` [its unit], if the stage fitted it (NaN if undetermined).
    pub fn stderr_of(&self, id: ParameterId) -> Option<f64> {
        self.free.iter().position(|&f| f == id).map(|i| self.stderr[i])
    }

    /// The result as the [`Fit`] of an identification by `method` of the logs named `logs`
    /// (their sources): an estimate for every model parameter (fixed where `mask` fixes it;
    /// no number where the status says the data do not determine it, and none for any free
    /// parameter of a [`FitStatus::PoorFit`]; a standard error only where finite), and the
    /// correlation of the fitted parameters where it is finite (none for a poor fit).
    pub fn into_fit(self, logs: Vec<String>, mask: &ParameterMask, method: Method) -> Fit {
        let poor = matches!(self.status, FitStatus::PoorFit { .. });
        let undetermined: Vec<String> = match &self.status {
            FitStatus::NotIdentifiable { parameters, .. } => parameters.clone(),
            // A poor fit identifies nothing: its numbers are not the rig's.
            FitStatus::PoorFit { .. } => mask.free_names().into_iter().map(String::from).collect(),
            _ => Vec::new(),
        };
        let estimates = ParameterId::ALL
            .into_iter()
            .map(|id| {
                let info = id.info();
                let free = mask.is_free(id);
                let stderr = self.stderr_of(id).filter(|s| s.is_finite() && free);
                let known = undetermined.iter().all(|u| u != info.name);
                Estimate {
                    name: info.name.into(),
                    unit: info.unit.into(),
                    value: known.then_some(self.parameters[id]),
                    stderr: if known { stderr } else { None },
                    fixed: !free,
                    kept: false,
                }
            })
            .collect();
        let names: Vec<String> = self
            .free
            .iter()
            .map(|id| id.name().to_string())
            .chain(self.drive.iter().flat_map(|d| d.free.iter().map(|id| id.name().to_string())))
            .collect();
        let (correlation_names, correlation) = match &self.correlation {
            Some(c) if !poor && c.nrows() == names.len() && c.iter().all(|v| v.is_finite()) => {
                let n = names.len();
                (names, (0..n).map(|i| (0..n).map(|j| c[(i, j)]).collect()).collect())
            }
            _ => (Vec::new(), Vec::new()),
        };
        Fit {
            parameters: self.parameters,
            estimates,
            correlation_names,
            correlation,
            quality: self.quality,
            status: self.status,
            method,
            logs,
            notes: self.notes,
            initial_states: self.initial_states,
            noise: self.noise,
            profiles: Vec::new(),
            drive: None,
            theta1_offsets: self.theta1_offsets,
            tau_delay: None,
            rig: Default::default(),
        }
    }
}
