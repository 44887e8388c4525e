//! The whole identification: the stages composed in order, fit quality, the [`Fit`].
//!
//! Each stage takes the previous stage's result and returns its own, so a log goes down the
//! stages once: reading → delays and units → least squares → consistent least squares →
//! output error → quality and verdict. Each stage ends in a [`StageResult`]
//! (stage 1's regression and solution feed stage 2, stage 2's parameter set starts stage 3),
//! and the last one, with its fit quality completed by a free-run simulation, becomes the
//! [`Fit`] ([`StageResult::into_fit`]).
//!
//! The files, from the ground up: `settings` (what to identify and how), `sampling` (the
//! checks of the logs, their sampling, offsets and delays), `verdict` (the rules that judge a
//! fit), then the pipelines `arm_locked` (drop tests), `free` (torque logs, the arm free) and
//! `driven` (logs of a current or voltage drive, which runs `free` for stages 1 and 2); this
//! file dispatches a set of logs to its pipeline.
//!
//! [`StageResult`]: crate::stage::StageResult
//! [`StageResult::into_fit`]: crate::stage::StageResult::into_fit

mod arm_locked;
mod driven;
mod free;
mod rig_file;
mod sampling;
mod settings;
mod verdict;

use furuta_model::DriveKind;

use crate::{Fit, IdentError, RigLog};

pub use crate::fit::TauDelay;
pub use crate::quality::free_run;
pub use driven::{ARM_DAMPING, VOLTAGE_GAIN};
pub use rig_file::{apply_rig_file, rig_record, with_file_encoders};
pub(crate) use sampling::with_resolutions;
pub use sampling::{MAX_START_OFFSET, as_fitted, delayed_torque, shift_theta1};
pub use settings::{IdentifySettings, TAU_DELAYS};
pub use verdict::{DISTURBANCE_NOTE, DISTURBANCE_POOR};

/// Identifies the parameters from `logs`; `on_stage` is told the name of each
/// stage as it starts (for a progress display).
///
/// # Errors
/// [`IdentError::InvalidOption`] for no logs or unusable settings,
/// [`IdentError::LogFile`] for logs with different sample rates; errors of the stages. Data that do not
/// determine the parameters give `Ok` with [`FitStatus::NotIdentifiable`]; a fit whose numbers
/// are not the rig's (stage 1's plausibility check fails, the model does not follow the logs, or
/// the fit of a too coarsely sampled log fails) `Ok` with [`FitStatus::PoorFit`], naming the likely
/// causes, and no fitted value.
///
/// [`FitStatus::NotIdentifiable`]: crate::FitStatus::NotIdentifiable
/// [`FitStatus::PoorFit`]: crate::FitStatus::PoorFit
pub fn identify(
    logs: &[RigLog],
    settings: &IdentifySettings,
    on_stage: &mut dyn FnMut(&str),
) -> Result<Fit, IdentError> {
    sampling::check_logs(logs, settings)?;
    let with_terms;
    let settings = if settings.terms.is_empty() {
        settings
    } else {
        let arm_locked = logs.iter().all(|l| l.arm_locked);
        with_terms = IdentifySettings {
            mask: settings.terms.free_in(&settings.mask, arm_locked),
            terms: crate::terms::Terms::NONE,
            ..settings.clone()
        };
        &with_terms
    };
    if logs.iter().any(|l| l.drive != DriveKind::Torque) {
        return driven::identify_driven(logs, settings, on_stage);
    }
    free::identify_torque(logs, settings, on_stage)
}
