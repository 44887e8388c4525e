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

/// A note on a drive fit's bias torque: the drive's offset that gives it (v_offset = τ_b·Rm/km,
/// i_offset = τ_b/km), the same torque while the drive is within its limit.
fn bias_as_offset(fit: &mut Fit, settings: &IdentifySettings) {
    let (Some(d), true) = (&fit.drive, settings.mask.is_free(furuta_model::ParameterId::TauBias)) else {
        return;
    };
    let Some(tau) = fit.estimates.iter().find(|e| e.name == "tau_bias").and_then(|e| e.value) else {
        return;
    };
    let (km, rm) = (d.parameters.km, d.parameters.rm);
    let (name, value, unit) = match d.kind {
        DriveKind::Voltage => ("v_offset", tau * rm / km, "V"),
        DriveKind::Current => ("i_offset", tau / km, "A"),
        DriveKind::Torque => return,
    };
    fit.notes.push(format!(
        "the bias torque tau_bias = {tau:.4e} N·m is the torque of a drive offset {name} = {value:.4e} {unit} (the same \
         while the drive is within its limit; a parameter file may give either)"
    ));
}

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
        let mut fit = driven::identify_driven(logs, settings, on_stage)?;
        bias_as_offset(&mut fit, settings);
        return Ok(fit);
    }
    free::identify_torque(logs, settings, on_stage)
}
