//! Which optional model terms the logs support ([`select`]): every candidate set of terms
//! ([`Terms::candidates`]) fitted to the same logs, each judged by how well it predicts
//! held-out logs it was not fitted on ([`crate::validate`]), ties broken by BIC.

use furuta_model::{Drive, DriveKind};

use crate::oe::ProcessNoise;
use crate::pipeline::{IdentifySettings, identify};
use crate::stage::StageResult;
use crate::terms::Terms;
use crate::validate::{Validation, validate_driven};
use crate::{Fit, FitStatus, IdentError, Method, RigLog};

/// Candidates whose held-out NRMSE is within this fraction of the best one's count as tied;
/// among them the lowest BIC wins [1]. A term the logs need improves the held-out prediction many
/// times over (a spring of 5e-3 N·m/rad on an 8 s `furuta synth` log: 1.16 % → 0.0067 %); one
/// they do not need moves it by a few per cent either way (a bias added to that spring: 0.0067 %
/// → 0.0070 %, +4.5 %), which is noise of the held-out log, not evidence: BIC decides those.
pub const TIE: f64 = 0.05;

/// One candidate set of terms, fitted and validated.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// The terms added to the model.
    pub terms: Terms,
    /// The fit to the fitting logs.
    pub fit: Fit,
    /// The fit's parameters on the held-out logs (`None` where the fit identified nothing).
    pub validation: Option<Validation>,
    /// The held-out prediction NRMSE [1]: the mean of θ0's and θ1's (θ1's alone for arm-locked
    /// logs); NaN where not validated.
    pub nrmse: f64,
    /// Akaike's criterion 2·cost + 2·k [1] (k: the unknowns estimated); NaN without an objective.
    pub aic: f64,
    /// The Bayesian criterion 2·cost + k·ln n [1] (n: the residuals); NaN without an objective.
    pub bic: f64,
}

impl Candidate {
    /// Whether the candidate may be chosen: its fit converged and it was validated.
    pub fn eligible(&self) -> bool {
        self.fit.status == FitStatus::Converged && self.nrmse.is_finite()
    }
}

/// The candidates and the one chosen.
#[derive(Debug, Clone, PartialEq)]
pub struct Selection {
    /// Every candidate, in the order of [`Terms::candidates`].
    pub candidates: Vec<Candidate>,
    /// Index of the chosen candidate; `None` when none converged.
    pub chosen: Option<usize>,
    /// Notes for the reader.
    pub notes: Vec<String>,
}

/// Fits every candidate within `terms` to `logs` and validates it on `held_out`, choosing the
/// candidate with the best held-out prediction (ties within [`TIE`] by the lowest BIC).
/// `settings` are those of `identify` (its own `terms` ignored); `drive` is the rig's drive as
/// given (the held-out logs are validated through the drive each fit found). With the process
/// noise `auto`, the richest candidate's estimate is every candidate's, so that their costs
/// are likelihoods of the same model of the noise and AIC and BIC compare.
///
/// # Errors
/// Those of [`identify`] and of the validation; [`IdentError::InvalidOption`] without held-out logs.
pub fn select(
    logs: &[RigLog],
    held_out: &[RigLog],
    settings: &IdentifySettings,
    terms: Terms,
    drive: &Drive,
    on_stage: &mut dyn FnMut(&str),
) -> Result<Selection, IdentError> {
    if held_out.is_empty() {
        return Err(IdentError::InvalidOption {
            name: "validate".into(),
            message: "no held-out log: give the logs to predict with --validate".into(),
        });
    }
    let sets = terms.candidates();
    let mut notes = Vec::new();
    let mut fits: Vec<Option<Fit>> = vec![None; sets.len()];
    let mut settings = settings.clone();
    // The richest candidate first: its noise estimate weighs the others; where its fit does not
    // converge (a term the logs do not determine), the model without terms gives it.
    let n = sets.len();
    let mut source = None;
    for i in [n - 1, 0] {
        if source.is_some() || fits[i].is_some() {
            continue;
        }
        let fit = fit_candidate(logs, &settings, sets[i], on_stage);
        if fit.status == FitStatus::Converged {
            source = Some(i);
        }
        fits[i] = Some(fit);
    }
    if let Some(i) = source {
        let (noise, richest) = (fits[i].as_ref().and_then(|f| f.noise), sets[i]);
        if settings.output_error.process_noise == ProcessNoise::Auto && n > 1 {
            if let Some(q) = noise.map(|n| n.objective.torque_std) {
                settings.output_error.process_noise =
                    if q > 0.0 { ProcessNoise::TorqueStd(q) } else { ProcessNoise::None };
                notes.push(if q > 0.0 {
                    format!(
                        "every candidate weighs the segments' continuity defects with the disturbance torque the \
                         fit with {} found, {q:.3e} N·m per sample, so that their costs compare",
                        richest.name()
                    )
                } else {
                    format!(
                        "the fit with {} found no disturbance torque: every candidate joins its segments exactly, \
                         so that their costs compare",
                        richest.name()
                    )
                });
                // The others are fitted with it (the richest again where it was not the source).
                for (j, f) in fits.iter_mut().enumerate() {
                    if j != i {
                        *f = None;
                    }
                }
            }
        }
    } else if settings.output_error.process_noise == ProcessNoise::Auto && n > 1 {
        notes.push(
            "neither the richest candidate nor the model without terms converged: each candidate estimates its own \
             disturbance torque, and their costs, AIC and BIC do not compare"
                .into(),
        );
    }
    let mut candidates = Vec::with_capacity(sets.len());
    for (set, fit) in sets.into_iter().zip(fits) {
        let fit = fit.unwrap_or_else(|| fit_candidate(logs, &settings, set, on_stage));
        on_stage(&format!("validating {}", set.name()));
        candidates.push(judge(set, fit, held_out, drive, &settings)?);
    }
    let chosen = choose(&candidates);
    if chosen.is_none() {
        notes.push("no candidate converged: the logs support no choice (see each candidate's status)".into());
    }
    Ok(Selection { candidates, chosen, notes })
}

/// The fit of the candidate `terms` with `settings`. A candidate whose fit fails is one the logs
/// do not support: it is reported so ([`failed`]), and the others are compared.
fn fit_candidate(logs: &[RigLog], settings: &IdentifySettings, terms: Terms, on_stage: &mut dyn FnMut(&str)) -> Fit {
    on_stage(&format!("candidate {}", terms.name()));
    let with = IdentifySettings { terms, ..settings.clone() };
    identify(logs, &with, on_stage).unwrap_or_else(|e| failed(logs, &with, &e))
}

/// The fit of a candidate whose identification failed with `error`: a poor fit that says so,
/// with the given values and no estimate.
fn failed(logs: &[RigLog], settings: &IdentifySettings, error: &IdentError) -> Fit {
    let arm_locked = logs.iter().all(|l| l.arm_locked);
    let mask = settings.terms.free_in(&settings.mask, arm_locked);
    let status = FitStatus::PoorFit { reason: format!("the fit failed: {error}") };
    StageResult::unfitted(settings.known, mask.free_ids(), status).into_fit(
        logs.iter().map(|l| l.source.clone()).collect(),
        &mask,
        Method::OutputError,
    )
}

/// The candidate of `terms` whose fit is `fit`: validated on `held_out` where the fit
/// identified the parameters, and its criteria.
fn judge(
    terms: Terms,
    fit: Fit,
    held_out: &[RigLog],
    drive: &Drive,
    settings: &IdentifySettings,
) -> Result<Candidate, IdentError> {
    let (aic, bic) = fit.noise.map_or((f64::NAN, f64::NAN), |n| {
        let o = n.objective;
        let k = o.unknowns as f64;
        (2.0 * o.cost + 2.0 * k, 2.0 * o.cost + k * (o.residuals.max(1) as f64).ln())
    });
    // A fit that keeps given values for what it could not determine (J1 of a drop test with too
    // long an l1) would be validated with those: it is not validated.
    let kept = fit.estimates.iter().any(|e| !e.fixed && e.value.is_none());
    let identified = !kept && !matches!(fit.status, FitStatus::PoorFit { .. } | FitStatus::NotIdentifiable { .. });
    let validation = if identified {
        let (drive, delays) = match &fit.drive {
            Some(d) if d.kind != DriveKind::Torque => {
                (Drive { kind: d.kind, parameters: d.parameters }, Some(d.delays))
            }
            _ => (*drive, None),
        };
        Some(validate_driven(held_out, &fit.parameters, &drive, delays, &settings.output_error)?)
    } else {
        None
    };
    let nrmse = validation.as_ref().map_or(f64::NAN, |v| {
        let q = v.quality;
        let parts: Vec<f64> =
            [q.nrmse_theta0_prediction, q.nrmse_theta1_prediction].into_iter().filter(|x| x.is_finite()).collect();
        if parts.is_empty() { f64::NAN } else { parts.iter().sum::<f64>() / parts.len() as f64 }
    });
    Ok(Candidate { terms, fit, validation, nrmse, aic, bic })
}

/// The index of the best eligible candidate: the lowest held-out NRMSE, and among those within
/// [`TIE`] of it the lowest BIC (the first, the smallest set, on equal BIC).
pub fn choose(candidates: &[Candidate]) -> Option<usize> {
    let best = candidates.iter().filter(|c| c.eligible()).map(|c| c.nrmse).fold(f64::INFINITY, f64::min);
    if !best.is_finite() {
        return None;
    }
    let bic = |c: &Candidate| if c.bic.is_finite() { c.bic } else { f64::INFINITY };
    candidates
        .iter()
        .enumerate()
        .filter(|(_, c)| c.eligible() && c.nrmse <= best * (1.0 + TIE))
        .min_by(|(_, a), (_, b)| bic(a).total_cmp(&bic(b)))
        .map(|(i, _)| i)
}
