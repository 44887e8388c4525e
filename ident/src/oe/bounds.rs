//! Stage 3 as the pipeline runs it: the output-error fit with the friction held
//! non-negative (an active-set step), as a [`StageResult`].

use super::fit::fit;
use super::settings::OutputErrorSettings;
use super::summary::OutputErrorFit;
use crate::regressor::FRICTION;
use crate::stage::StageResult;
use crate::terms::STRIBECK;
use crate::{FitQuality, IdentError, Method, ParameterMask, RigLog};
use furuta_model::{ParameterId, Parameters};

/// The factors on the given Stribeck speed a fit starts again from where the first start
/// switched the term off.
const VS_RETRIES: [f64; 2] = [3.0, 30.0];

/// Integrated autocorrelation time [samples] of the residuals above which a note says they are
/// not white ([`OutputErrorFit::correlation_time`]).
const NOT_WHITE: f64 = 2.0;

/// Stage 3 as the pipeline runs it: [`fit`](super::fit::fit) with the friction kept non-negative and
/// each freed Stribeck static torque at least its joint's Coulomb torque (else the term is
/// switched off and the rest refitted), started by [`crate::terms::stribeck_start`] (a
/// friction coefficient that the unconstrained fit drives below 0 is fixed at its bound
/// 0 and the others are fitted again: an active-set step, at most one round per friction
/// coefficient), and the short-horizon prediction error of the result on `logs`.
///
/// # Errors
/// The errors of [`fit`](super::fit::fit); [`IdentError::Solver`] when the fit drives an inertia,
/// length or mass through zero (the model does not fit the logs as given).
pub fn stage(
    logs: &[RigLog],
    start: &Parameters,
    mask: &ParameterMask,
    settings: &OutputErrorSettings,
) -> Result<StageResult, IdentError> {
    let mut notes = Vec::new();
    // A Stribeck pair freed with its term off starts with a fall (see `stribeck_start`), its
    // floor a thousandth of the pendulum's gravity torque.
    let unsplit = coulomb_first(logs, start, mask, settings)?;
    let mut start = unsplit;
    let floor = 1e-3 * start.m1 * start.g * start.l1;
    crate::terms::stribeck_start(&mut start, mask, [floor; 2]);
    let mut fit = fit_within_bounds(logs, &start, &unsplit, mask, settings, &mut notes)?;
    // The Stribeck speed is not convex to fit: where the term came out switched off, the fit
    // starts again from faster speeds (the real drop test of resources/real/ falls over 4.3 rad/s,
    // which a start at 0.1 rad/s misses and 0.3 rad/s finds), and keeps the term where it fits
    // better.
    let off = |f: &OutputErrorFit| STRIBECK.iter().any(|&(fs, _, _)| mask.is_free(fs) && f.parameters[fs] == 0.0);
    for factor in VS_RETRIES {
        if !off(&fit) {
            break;
        }
        let mut again = start;
        for (fs, vs, _) in STRIBECK.into_iter().filter(|&(fs, _, _)| mask.is_free(fs)) {
            again[vs] = factor * start[vs];
            if again[fs] == 0.0 {
                again[fs] = start[fs];
            }
        }
        let mut retry_notes = Vec::new();
        if let Ok(f) = fit_within_bounds(logs, &again, &unsplit, mask, settings, &mut retry_notes) {
            if !off(&f) && f.cost < fit.cost {
                notes.retain(|n| !n.contains("Stribeck"));
                notes.append(&mut retry_notes);
                notes.push(format!(
                    "the Stribeck speed fitted from a start {factor} times the given one (the fit from the given \
                     one switched the term off at a higher cost)"
                ));
                fit = f;
            }
        }
    }
    if fit.correlation_time > NOT_WHITE {
        notes.push(format!(
            "the angle residuals are not white: their integrated autocorrelation time is {:.1} samples (1 for white \
             residuals; an encoder's steps while it moves slowly, or a model error), so the standard errors are \
             widened by its square root, {:.2}",
            fit.correlation_time,
            fit.correlation_time.sqrt()
        ));
    }
    let (p0, p1) = crate::quality::nrmse(logs, &fit.predictions);
    let quality = FitQuality {
        nrmse_theta0_prediction: crate::quality::clean(p0),
        nrmse_theta1_prediction: crate::quality::clean(p1),
        prediction_horizon: fit.horizon,
        ..FitQuality::not_computed()
    };
    Ok(StageResult {
        method: Method::OutputError,
        parameters: fit.parameters,
        free: fit.free.clone(),
        stderr: fit.stderr[..fit.free.len()].to_vec(),
        correlation: Some(fit.correlation),
        quality,
        status: fit.status,
        notes,
        initial_states: fit.initial_states,
        noise: Some(fit.noise),
        theta1_offsets: fit.theta1_offsets.clone(),
        drive: (!fit.drive_free.is_empty() || logs.iter().any(|l| l.drive != furuta_model::DriveKind::Torque)).then(
            || {
                let np = fit.free.len();
                crate::stage::StageDrive {
                    parameters: fit.drive,
                    free: fit.drive_free.clone(),
                    stderr: fit.stderr[np..].to_vec(),
                    current_rms: fit.rms_current,
                }
            },
        ),
    })
}

/// The start of a fit that frees a Stribeck pair with nothing known of its joint's Coulomb
/// torque (fs = fc = 0: a drop test has no least-squares stage to give one): the fit without the
/// term first, whose Coulomb torque the term's split starts from; `start` itself otherwise.
///
/// # Errors
/// Those of the fit without the term.
fn coulomb_first(
    logs: &[RigLog],
    start: &Parameters,
    mask: &ParameterMask,
    settings: &OutputErrorSettings,
) -> Result<Parameters, IdentError> {
    let blind: Vec<_> =
        STRIBECK.into_iter().filter(|&(fs, _, fc)| mask.is_free(fs) && start[fs] == 0.0 && start[fc] <= 0.0).collect();
    if blind.is_empty() {
        return Ok(*start);
    }
    let mut without = *mask;
    for (fs, vs, _) in STRIBECK {
        without.set(fs, false);
        without.set(vs, false);
    }
    let mut scratch = Vec::new();
    let first = fit_within_bounds(logs, start, start, &without, settings, &mut scratch)?;
    let mut out = first.parameters;
    for (fs, vs, _) in STRIBECK {
        out[fs] = start[fs];
        out[vs] = start[vs];
    }
    Ok(out)
}

/// Switches a Stribeck term off in a refit: its static torque `fs` held at 0 (the law without the
/// term) and neither it nor its speed `vs` fitted.
fn switch_off(mask: &mut ParameterMask, start: &mut Parameters, fs: ParameterId, vs: ParameterId) {
    mask.set(fs, false);
    mask.set(vs, false);
    start[fs] = 0.0;
}

/// [`fit`](super::fit::fit) with the friction held at its bound 0 where the fit drives it below, and
/// a Stribeck term switched off where its static torque falls below the Coulomb torque: the rest
/// refitted from `unsplit`'s Coulomb torque and speed, the start before the term's split (see [`stage`]).
fn fit_within_bounds(
    logs: &[RigLog],
    start: &Parameters,
    unsplit: &Parameters,
    mask: &ParameterMask,
    settings: &OutputErrorSettings,
    notes: &mut Vec<String>,
) -> Result<OutputErrorFit, IdentError> {
    let mut mask = *mask;
    let mut start = *start;
    let mut at_bound: Vec<ParameterId> = Vec::new();
    let mut switched_off: Vec<ParameterId> = Vec::new();
    let mut rounds = 0;
    loop {
        let mut fit = match fit(logs, &start, &mask, settings) {
            Ok(f) => f,
            // A fit that fails with a Stribeck term free (its Gauss–Newton matrix singular at the
            // end: a fall the logs do not determine) is refitted without it.
            Err(IdentError::Solver { message, .. })
                if STRIBECK.iter().any(|&(fs, _, _)| mask.is_free(fs)) && rounds < STRIBECK.len() =>
            {
                let pairs: Vec<ParameterId> =
                    STRIBECK.iter().filter(|&&(fs, _, _)| mask.is_free(fs)).map(|&(fs, _, _)| fs).collect();
                notes.push(format!(
                    "the fit with the Stribeck term of {} failed ({}): the term switched off, the rest refitted",
                    pairs.iter().map(|id| id.name()).collect::<Vec<_>>().join(", "),
                    message.split(':').next().unwrap_or(&message)
                ));
                start = *unsplit;
                for (fs, vs, _) in STRIBECK.into_iter().filter(|(fs, _, _)| pairs.contains(fs)) {
                    switch_off(&mut mask, &mut start, fs, vs);
                }
                rounds += 1;
                continue;
            }
            Err(e) => return Err(e),
        };
        // The Stribeck law holds the speed squared: a negative speed is its positive twin.
        for id in [ParameterId::Vs0, ParameterId::Vs1] {
            if fit.free.contains(&id) && fit.parameters[id] < 0.0 {
                fit.parameters[id] = -fit.parameters[id];
            }
        }
        // An inertia, length or mass (or a Stribeck speed) driven through zero is not a bound to
        // hold: the model cannot fit the logs.
        for &id in fit.free.iter().filter(|id| id.info().strictly_positive()) {
            let v = fit.parameters[id];
            if !(v > 0.0) {
                return Err(IdentError::Solver {
                    stage: "output error",
                    message: format!(
                        "the fit drove {id} to {v:e}, which is not physical: the model does not fit the logs as \
                         given (check --degrees, --lines0/--lines1, --tau-scale, the columns and the angle directions: --reverse-theta0/1)"
                    ),
                });
            }
        }
        for &id in &fit.drive_free {
            let v = fit.drive[id];
            if !(v > 0.0) {
                return Err(IdentError::Solver {
                    stage: "output error",
                    message: format!(
                        "the fit drove the drive's {} to {v:e}, which is not physical: the model does not fit the logs \
                         as given (check --voltage-scale, the input's sign, the columns and the angle directions: \
                         --reverse-theta0/1)",
                        id.name()
                    ),
                });
            }
        }
        // A static friction that falls below its joint's Coulomb torque: no Stribeck fall in the logs.
        // So is one the logs do not determine (a fall over speeds the joint never reaches, where
        // fs, vs and fc trade against each other).
        let undetermined = |id: ParameterId| match &fit.status {
            crate::FitStatus::NotIdentifiable { parameters, .. } => parameters.iter().any(|p| p == id.name()),
            _ => false,
        };
        let flat: Vec<(ParameterId, ParameterId, ParameterId)> = STRIBECK
            .into_iter()
            .filter(|&(fs, vs, fc)| {
                fit.free.contains(&fs)
                    && (fit.parameters[fs] < fit.parameters[fc].max(0.0) || undetermined(fs) || undetermined(vs))
            })
            .collect();
        // A friction bound found with a Stribeck term switched off now is not one without it.
        let below: Vec<ParameterId> = if flat.is_empty() {
            fit.free.iter().copied().filter(|&id| FRICTION.contains(&id) && fit.parameters[id] < 0.0).collect()
        } else {
            Vec::new()
        };
        let names = |ids: &[ParameterId]| ids.iter().map(|id| id.name()).collect::<Vec<_>>().join(", ");
        if (below.is_empty() || at_bound.len() >= FRICTION.len()) && (flat.is_empty() || rounds >= STRIBECK.len()) {
            if !at_bound.is_empty() {
                notes.push(format!(
                    "{} reached the bound 0 (the logs show no such friction): held at 0, the rest refitted",
                    names(&at_bound)
                ));
            }
            if !switched_off.is_empty() {
                notes.push(format!(
                    "{} reached its bound, the joint's Coulomb torque, or the logs do not determine it (they show no \
                     Stribeck fall of the friction): the Stribeck term switched off ({} = 0), the rest refitted",
                    names(&switched_off),
                    names(&switched_off)
                ));
            }
            return Ok(fit);
        }
        // Without a Stribeck term the model is another one: refitted from the start before the
        // term's split (the fit with the term may have led the others astray).
        start = if flat.is_empty() { fit.parameters } else { *unsplit };
        for id in below {
            mask.set(id, false);
            start.set_id(id, 0.0)?;
            at_bound.push(id);
        }
        for (fs, vs, _) in flat {
            switch_off(&mut mask, &mut start, fs, vs);
            switched_off.push(fs);
        }
        rounds += 1;
        if mask.free_ids().is_empty() {
            notes.push(format!("{} reached the bound 0: held at 0", names(&at_bound)));
            let mut fit = fit;
            fit.parameters = start;
            return Ok(fit);
        }
    }
}
