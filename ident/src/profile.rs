//! Profile-likelihood intervals of single parameters of an output-error fit.
//!
//! For a parameter p the profile is the least cost over every other unknown with p held at a
//! trial value v: each point of it is a whole output-error refit ([`crate::oe::fit`]) with p
//! removed from the free set. Its statistic is the scaled deviance
//!
//! LR(v) = 2·(cost(v) − cost(p̂)) / s²,  s² = max(1, 2·cost(p̂) / (residuals − unknowns)),
//!
//! the likelihood ratio with the variance factor s² estimated from the residuals rather than taken
//! from the assumed noise (encoder weights, disturbance torque), so that the interval does not
//! shrink when that noise is assumed too small (the usual scaled deviance of quasi-likelihood;
//! McCullagh & Nelder 1989, § 9.2). It is the factor the output-error stage scales its standard
//! errors by, floored at 1 as there: residuals smaller than assumed (the encoder weight Δ/√12 is
//! an upper bound of the dequantised angles' error) do not narrow the interval.
//! The 95 % interval is {v : LR(v) < χ²₁(0.95) = 3.84} (Venzon & Moolgavkar 1988;
//! Raue et al. 2009 for ODE models). Where the model is linear in p near p̂ the profile is the
//! parabola ((v − p̂)/σ)² with σ the classical standard error, and the interval is p̂ ± 1.96 σ;
//! where it is not (friction near its bound 0, a parameter the logs barely excite) the interval
//! is not symmetric, and an end is open (`None`) when the statistic stays below 3.84 out to the
//! parameter's physical bound (friction ≥ 0, inertias and lengths > 0) or far beyond the estimate.
//!
//! Logs of a voltage or current drive are profiled as the pipeline fits them
//! ([`crate::pipeline::identify`]): each refit is the output-error fit of the drive logs with
//! the drive's parameters that the fit estimated (km and Rm of a voltage drive with a logged
//! current, Rm of one without, km and wc of a current drive) free beside the model's, and a
//! drive parameter the fit estimated has a profile of its own (`km`, `Rm`, `wc`).

use crate::oe::{self, OutputErrorFit, OutputErrorSettings, ProcessNoise};
use crate::pipeline::IdentifySettings;
use crate::regressor::FRICTION;
use crate::{Estimate, Fit, FitStatus, IdentError, Method, ParameterMask, RigLog};

pub use crate::fit::{Profile, ProfilePoint, Profiled};
use furuta_model::{DriveParameters, ParameterId, Parameters};

/// χ²₁ quantile at 0.95 [1]: the likelihood-ratio threshold of a 95 % interval of one parameter.
pub const CHI2_1_95: f64 = 3.841_458_820_694_124;

/// How a profile is searched.
#[derive(Debug, Clone, PartialEq)]
pub struct ProfileSettings {
    /// Likelihood-ratio threshold [1]. Default [`CHI2_1_95`].
    pub threshold: f64,
    /// Tolerance of each crossing relative to the interval's width [1]. Default 1e-3.
    pub rtol: f64,
    /// Brackets step out from the estimate by 1, 2, 4, … standard errors, this many times
    /// before the end is called open. Default 6 (out to 32 σ).
    pub max_doublings: u32,
    /// Grid points sampled for the figure over the interval and a margin. Default 15.
    pub grid: usize,
    /// Margin of the grid beyond each end of the interval, relative to its width [1]. Default 0.15.
    pub margin: f64,
}

impl Default for ProfileSettings {
    fn default() -> Self {
        Self { threshold: CHI2_1_95, rtol: 1e-3, max_doublings: 6, grid: 15, margin: 0.15 }
    }
}

/// Checks, before a fit, that every parameter named in `names` can be profiled by an
/// identification with `settings` of `logs`, and returns them (each once, in the order given).
/// A drive parameter (`km`, `Rm`, `wc`) is one of the drive of `settings` that is not known;
/// whether the fit then estimates it (km is held where a voltage log has no current) is told by
/// [`unprofilable`] after the fit.
///
/// # Errors
/// [`IdentError::InvalidOption`] (option `profile`) naming the parameter and why: an unknown
/// name, a method other than output error (the least-squares stages have no likelihood),
/// a parameter that is fixed (known, or not among the free ones), one an arm-locked log
/// does not inform (only J1, b1 and fc1), a drive parameter of another drive than the
/// parameter file's or of logs that are no drive's; also for an empty list.
pub fn check(names: &[&str], settings: &IdentifySettings, logs: &[RigLog]) -> Result<Vec<Profiled>, IdentError> {
    let bad = |message: String| Err(IdentError::InvalidOption { name: "profile".into(), message });
    if names.is_empty() {
        return bad("no parameter named: give the parameters to profile, e.g. fc1,b1".into());
    }
    let mut ids: Vec<Profiled> = Vec::new();
    for &name in names {
        let Some(id) = Profiled::from_name(name) else {
            let known: Vec<&str> = ParameterId::ALL.iter().map(|id| id.name()).collect();
            return bad(format!(
                "unknown parameter `{name}` (known: {}, and a drive's km, Rm or wc)",
                known.join(", ")
            ));
        };
        if settings.method != Method::OutputError {
            return bad(format!(
                "cannot profile {name} with --method {}: the profile likelihood refits the output-error stage \
                 (--method oe, the default)",
                settings.method.name()
            ));
        }
        match id {
            Profiled::Model(id) => {
                if !settings.mask.is_free(id) {
                    return bad(format!(
                        "{name} is not fitted (it is known or fixed; the fitted ones are {}): only a fitted \
                         parameter has a profile",
                        settings.mask.free_names().join(", ")
                    ));
                }
                if !logs.is_empty() && logs.iter().all(|l| l.arm_locked) && !LOCKED_FREE.contains(&id) {
                    return bad(format!("{name} is not fitted: arm-locked logs inform only J1, b1 and fc1"));
                }
            }
            Profiled::Drive(d) => {
                let kind = settings.drive.kind;
                let fitted = crate::drive_fit::default_free(kind, true, true);
                if !fitted.contains(&d) {
                    let own: Vec<&str> = fitted.iter().map(|d| d.name()).collect();
                    return bad(if own.is_empty() {
                        format!(
                            "{name} is a drive's parameter, and the fit has the torque drive: give --params FILE with \
                             drive = \"voltage\" or \"current\" for the logs of a drive"
                        )
                    } else {
                        format!("{name} is not a parameter the {kind} drive's fit estimates ({})", own.join(", "))
                    });
                }
                if settings.drive_known.contains(&d) {
                    return bad(format!(
                        "{name} is not fitted (it is known or fixed): only a fitted parameter has a profile"
                    ));
                }
                if logs.iter().all(|l| l.drive != kind) {
                    return bad(format!("{name} is not fitted: none of the logs is the {kind} drive's"));
                }
            }
        }
        if !ids.contains(&id) {
            ids.push(id);
        }
    }
    Ok(ids)
}

/// Why the parameter `id` of `fit` has no profile (it was not fitted, or has no value of its
/// own: a voltage log without a current determines km/Rm, not Rm alone), or `None` if it has one.
pub fn unprofilable(fit: &Fit, id: Profiled) -> Option<String> {
    // A voltage fit without a logged current: km held, Rm and b0 not apart from it.
    let combined = fit.estimates.iter().any(|e| e.name == crate::pipeline::VOLTAGE_GAIN);
    let why = if combined && (matches!(id, Profiled::Drive(_)) || id == ParameterId::B0) {
        "; a voltage log without a logged current determines km/Rm and b0 + km²/Rm only, km held at its given \
         value: log the current for km and Rm"
    } else {
        ""
    };
    match fit.estimates.iter().find(|e| e.name == id.name()) {
        None | Some(Estimate { fixed: true, .. }) => Some(format!(
            "{id} was not fitted (the fit held it at its given value{why}): only a fitted parameter has a profile"
        )),
        Some(Estimate { value: None, .. }) => {
            Some(format!("{id} has no estimate of its own (the logs do not determine it{why}): it has no profile"))
        }
        _ => None,
    }
}

/// Parameters an arm-locked log can inform (as [`crate::pipeline::identify`] fits them).
const LOCKED_FREE: [ParameterId; 3] = [ParameterId::J1, ParameterId::B1, ParameterId::Fc1];

/// The profile likelihood of each parameter `ids` of `fit`, the output-error identification of
/// `logs` with `settings` (as [`crate::pipeline::identify`] returned it), and its 95 % interval.
///
/// Every refit starts from the fitted parameters (or the nearest profile point's), frees what the
/// fit freed (the drive's parameters it estimated among them), keeps friction non-negative as the
/// fit does (an active set), and uses the fit's output-error settings with one change: a
/// process-noise level the fit estimated is held fixed at that value ([`ProcessNoise::TorqueStd`],
/// or [`ProcessNoise::None`] when it found none), so that every point of the profile has the same
/// noise model. Drive logs are refitted with the fit's delays removed, the motor quasi-static
/// (Lm = 0, as the fit holds it) and the logged current weighted by the fit's current residual.
/// The estimate's cost is that of one refit with nothing held, so LR(p̂) = 0 exactly.
///
/// # Errors
/// [`IdentError::InvalidOption`] (option `profile`) when the fit is not an output-error fit, a
/// parameter was not fitted or has no value (the logs do not determine it: [`unprofilable`]);
/// the errors of [`oe::fit`] for the refit at the estimate. A refit that fails further out ends
/// that side's search with a note, not an error.
pub fn profile(
    logs: &[RigLog],
    settings: &IdentifySettings,
    fit: &Fit,
    ids: &[Profiled],
    profile_settings: &ProfileSettings,
) -> Result<Vec<Profile>, IdentError> {
    let bad = |message: String| Err(IdentError::InvalidOption { name: "profile".into(), message });
    let Some(noise) = fit.noise.filter(|_| fit.method == Method::OutputError) else {
        return bad("the profile likelihood needs an output-error fit (--method oe)".into());
    };
    // The free set of the fit: every model parameter it reports as fitted, and the drive's.
    let mut mask = ParameterMask::none();
    let mut drive_free = Vec::new();
    for e in fit.estimates.iter().filter(|e| !e.fixed) {
        match Profiled::from_name(&e.name) {
            Some(Profiled::Model(id)) => mask.set(id, true),
            Some(Profiled::Drive(id)) => drive_free.push(id),
            None => {}
        }
    }
    if let Some(reason) = ids.iter().find_map(|&id| unprofilable(fit, id)) {
        return bad(reason);
    }
    // The logs as the pipeline fitted them: the resolutions it inferred weight the refits too,
    // its torque delay (or a drive log's delays) and pendulum zero offsets applied (each refit
    // re-estimates the offsets from there, as nuisance parameters, where the fit estimated them).
    let logs = crate::pipeline::as_fitted(&crate::pipeline::with_resolutions(logs, &mut Vec::new()), fit);
    let mut oe_settings = settings.output_error.clone();
    oe_settings.estimate_theta1_offset = fit.theta1_offsets.iter().any(|o| o.estimated);
    oe_settings.process_noise = if noise.process_torque_std > 0.0 {
        ProcessNoise::TorqueStd(noise.process_torque_std)
    } else {
        ProcessNoise::None
    };
    if let Some(d) = &fit.drive {
        // The fit's motor is quasi-static: a given inductance is held at 0 (see the pipeline).
        oe_settings.drive = DriveParameters { lm: 0.0, ..d.parameters };
        oe_settings.drive_free = drive_free;
        oe_settings.current_sigma = logs.iter().map(|_| d.current_rms).collect();
    }
    let base = constrained_fit(&logs, (fit.parameters, oe_settings.drive), mask, &oe_settings)?;
    let dof = base.residuals.saturating_sub(base.unknowns).max(1) as f64;
    let s2 = (2.0 * base.cost / dof).max(1.0);
    if !s2.is_finite() {
        return Err(IdentError::Solver {
            stage: "profile likelihood",
            message: "the refit at the estimate has no residual variance to scale the likelihood ratio by".into(),
        });
    }
    // A friction the fit holds at its bound stays held in the refits (the logs push it below 0;
    // a change of another parameter within its interval does not turn that around), unless it is
    // the profiled one; one that a refit drives below 0 is held too (see `constrained_fit`).
    let mut refit_mask = mask;
    for id in FRICTION.into_iter().filter(|&id| mask.is_free(id) && base.parameters[id] == 0.0) {
        refit_mask.set(id, false);
    }
    let mut out = Vec::new();
    for &id in ids {
        let mut refit_mask = refit_mask;
        if let Profiled::Model(m) = id {
            refit_mask.set(m, true);
        }
        let mut notes = Vec::new();
        let start = (base.parameters, base.drive);
        let mut p = Profiler {
            logs: &logs,
            settings: &oe_settings,
            mask: refit_mask,
            id,
            cost0: base.cost,
            s2,
            points: vec![(value_of(start, id), 0.0, start)],
            refits: 1,
        };
        let reported = fit.estimates.iter().find(|e| e.name == id.name()).and_then(|e| e.stderr);
        let stderr = match reported.or_else(|| stderr_of(&base, id)).filter(|s| s.is_finite() && *s > 0.0) {
            Some(s) => s,
            None => {
                // Held at a bound by the active set: the standard error of a fit with it free.
                let free = oe::fit(&logs, &base.parameters, &refit_mask, &oe_settings)?;
                p.refits += 1;
                let se =
                    stderr_of(&free, id).filter(|s| s.is_finite() && *s > 0.0).ok_or_else(|| IdentError::Solver {
                        stage: "profile likelihood",
                        message: format!("{id} has no standard error to scale the profile's steps by"),
                    })?;
                let v = value_of((free.parameters, free.drive), id);
                notes.push(format!(
                    "without its bound the fit puts {id} at {v:.4e}, {:.1} standard errors of {se:.4e} from the bound",
                    (v - value_of(start, id)) / se
                ));
                se
            }
        };
        let mut profile = p.run(stderr, profile_settings);
        let reported = fit.estimates.iter().find(|e| e.name == id.name()).and_then(|e| e.value);
        if let Some(v) = reported {
            let [lo, hi] = profile.interval95;
            if lo.is_some_and(|lo| v < lo) || hi.is_some_and(|hi| v > hi) {
                notes.push(format!(
                    "the refit at the estimate moved {id} from the fit's {v:.6e} to {:.6e}, at a lower cost: the \
                     interval is about the refit's value",
                    profile.estimate
                ));
            }
        }
        notes.append(&mut profile.notes);
        profile.notes = notes;
        out.push(profile);
    }
    Ok(out)
}

/// The standard error of `id` in an output-error fit, if it was free.
fn stderr_of(fit: &OutputErrorFit, id: Profiled) -> Option<f64> {
    match id {
        Profiled::Model(id) => fit.free.iter().position(|&f| f == id).map(|i| fit.stderr[i]),
        Profiled::Drive(id) => {
            fit.drive_free.iter().position(|&f| f == id).and_then(|i| fit.stderr.get(fit.free.len() + i).copied())
        }
    }
}

/// The model's and the drive's parameters of a refit.
type Point = (Parameters, DriveParameters);

/// The value of `id` among the parameters `p`.
fn value_of(p: Point, id: Profiled) -> f64 {
    match id {
        Profiled::Model(id) => p.0[id],
        Profiled::Drive(id) => p.1[id],
    }
}

/// [`oe::fit`] of the free parameters of `mask` and `settings.drive_free` from `start` (the
/// model's and the drive's), with the friction held non-negative as the pipeline's
/// output-error stage holds it: a friction coefficient driven below 0 is fixed at 0 and the
/// rest refitted.
///
/// # Errors
/// The errors of [`oe::fit`]; [`IdentError::Solver`] when an inertia, a length or a drive's
/// parameter is driven through 0.
fn constrained_fit(
    logs: &[RigLog],
    start: Point,
    mut mask: ParameterMask,
    settings: &OutputErrorSettings,
) -> Result<OutputErrorFit, IdentError> {
    let (mut start, drive) = start;
    let settings = OutputErrorSettings { drive, ..settings.clone() };
    loop {
        let fit = oe::fit(logs, &start, &mask, &settings)?;
        if let Some(&id) = fit.free.iter().find(|&&id| id.info().strictly_positive() && !(fit.parameters[id] > 0.0)) {
            return Err(IdentError::Solver {
                stage: "profile likelihood",
                message: format!("the refit drove {id} to {:e}, which is not physical", fit.parameters[id]),
            });
        }
        if let Some(&id) = fit.drive_free.iter().find(|&&id| !(fit.drive[id] > 0.0)) {
            return Err(IdentError::Solver {
                stage: "profile likelihood",
                message: format!("the refit drove {} to {:e}, which is not physical", id.name(), fit.drive[id]),
            });
        }
        let below: Vec<ParameterId> =
            fit.free.iter().copied().filter(|&id| FRICTION.contains(&id) && fit.parameters[id] < 0.0).collect();
        if below.is_empty() {
            return Ok(fit);
        }
        start = fit.parameters;
        for id in below {
            mask.set(id, false);
            start[id] = 0.0;
        }
    }
}

/// The profile of one parameter under construction.
struct Profiler<'a> {
    /// The logs as fitted.
    logs: &'a [RigLog],
    /// The refits' settings.
    settings: &'a OutputErrorSettings,
    /// The fit's free set of the model (the profiled parameter included); the drive's is the
    /// settings' `drive_free`.
    mask: ParameterMask,
    /// The profiled parameter.
    id: Profiled,
    /// cost(p̂) [1].
    cost0: f64,
    /// The variance factor s² [1].
    s2: f64,
    /// Every evaluated (v, LR(v), the refit's parameters).
    points: Vec<(f64, f64, Point)>,
    /// Refits so far.
    refits: usize,
}

/// Which way from the estimate a search goes.
#[derive(Clone, Copy, PartialEq)]
enum Side {
    Lower,
    Upper,
}

impl Profiler<'_> {
    /// LR(v): a refit with the parameter held at `v`, started from the nearest point's parameters.
    fn lr(&mut self, v: f64) -> Result<f64, IdentError> {
        let near = self
            .points
            .iter()
            .min_by(|a, b| (a.0 - v).abs().total_cmp(&(b.0 - v).abs()))
            .map(|p| p.2)
            .unwrap_or_default();
        let mut start = near;
        let mut mask = self.mask;
        let mut settings = self.settings.clone();
        match self.id {
            Profiled::Model(id) => {
                start.0[id] = v;
                mask.set(id, false);
            }
            Profiled::Drive(id) => {
                start.1[id] = v;
                settings.drive_free.retain(|&d| d != id);
            }
        }
        self.refits += 1;
        let fit = constrained_fit(self.logs, start, mask, &settings)?;
        let lr = 2.0 * (fit.cost - self.cost0) / self.s2;
        if !lr.is_finite() {
            return Err(IdentError::Solver {
                stage: "profile likelihood",
                message: format!("the refit at {} = {v:e} has no finite cost", self.id),
            });
        }
        self.points.push((v, lr, (fit.parameters, fit.drive)));
        Ok(lr)
    }

    /// The lowest value a trial may take: the physical bound itself where it is allowed
    /// (friction 0), 1 % of the way from it to the estimate where it is not (inertias, lengths).
    fn floor(&self, estimate: f64) -> f64 {
        match self.id {
            Profiled::Model(id) => {
                let info = id.info();
                if info.min_inclusive { info.min } else { info.min + 0.01 * (estimate - info.min) }
            }
            // A drive's km, Rm and wc are positive (wc = 0 would be another model, the ideal loop).
            Profiled::Drive(_) => 0.01 * estimate,
        }
    }

    /// Searches both ends, samples the grid, and returns the profile.
    fn run(mut self, stderr: f64, s: &ProfileSettings) -> Profile {
        let estimate = self.points[0].0;
        let mut notes = Vec::new();
        let mut ends = [None, None];
        let mut reach = [estimate, estimate];
        for (k, side) in [Side::Lower, Side::Upper].into_iter().enumerate() {
            let (end, farthest) = self.search(side, estimate, stderr, s, &mut notes);
            ends[k] = end;
            reach[k] = end.unwrap_or(farthest);
        }
        // The grid: over the interval (or as far as the search went) and a margin, within the bounds.
        let width = if reach[1] > reach[0] { reach[1] - reach[0] } else { stderr };
        let lo = if ends[0].is_some() { (reach[0] - s.margin * width).max(self.floor(estimate)) } else { reach[0] };
        let hi = if ends[1].is_some() { reach[1] + s.margin * width } else { reach[1] };
        let n = s.grid.max(2);
        for i in 0..n {
            let v = lo + (hi - lo) * i as f64 / (n - 1) as f64;
            if self.points.iter().any(|p| (p.0 - v).abs() < 1e-3 * (hi - lo)) {
                continue;
            }
            if let Err(e) = self.lr(v) {
                notes.push(format!("the refit at {} = {v:.6e} failed ({e}): that point is left out", self.id));
            }
        }
        let mut points: Vec<ProfilePoint> = self
            .points
            .iter()
            .filter(|p| p.0 >= lo - 1e-12 * width && p.0 <= hi + 1e-12 * width)
            .map(|p| ProfilePoint { value: p.0, lr: p.1 })
            .collect();
        points.sort_by(|a, b| a.value.total_cmp(&b.value));
        if let [Some(a), Some(b)] = ends {
            let sigma = 0.5 * (b - a) / s.threshold.sqrt();
            if !(stderr < 1.5 * sigma && sigma < 1.5 * stderr) {
                notes.push(format!(
                    "the reported standard error {stderr:.4e} is {:.2} times the profile's {sigma:.4e} (half the \
                     interval over 1.96): the likelihood is far from quadratic in {} over the interval, which the \
                     standard error (its curvature at the estimate) does not see; the profile interval is the \
                     better statement",
                    stderr / sigma,
                    self.id
                ));
            }
        }
        let lowest = self.points.iter().map(|p| p.1).fold(0.0, f64::min);
        if lowest < -0.5 {
            notes.push(format!(
                "a refit found a cost lower than the estimate's (LR {lowest:.2}): the fit's optimum is not the global one"
            ));
        }
        Profile {
            parameter: self.id,
            estimate,
            stderr,
            interval95: ends,
            threshold: s.threshold,
            variance_factor: self.s2,
            points,
            refits: self.refits,
            notes,
        }
    }

    /// One end: steps out by 1, 2, 4, … σ until LR ≥ threshold, then narrows the crossing.
    /// Returns the crossing (`None` for an open end) and the farthest value evaluated.
    fn search(
        &mut self,
        side: Side,
        estimate: f64,
        stderr: f64,
        s: &ProfileSettings,
        notes: &mut Vec<String>,
    ) -> (Option<f64>, f64) {
        let name = self.id.name();
        let sign = if side == Side::Lower { -1.0 } else { 1.0 };
        let floor = self.floor(estimate);
        let mut inner = (estimate, 0.0);
        let mut k = 1.0;
        for _ in 0..s.max_doublings {
            let mut v = estimate + sign * k * stderr;
            let at_bound = side == Side::Lower && v <= floor;
            if at_bound {
                v = floor;
            }
            if side == Side::Lower && !(v < estimate) {
                // The estimate sits at its bound: nothing lies below.
                notes.push(format!("{name} is at its bound {}: the interval is open below", show(floor)));
                return (None, estimate);
            }
            match self.lr(v) {
                Err(e) => {
                    notes.push(format!(
                        "the refit at {name} = {v:.6e} failed ({e}): the interval is left open on that side"
                    ));
                    return (None, inner.0);
                }
                Ok(lr) if lr >= s.threshold => {
                    let tol = s.rtol * 2.0 * (v - estimate).abs();
                    return (Some(self.crossing(inner, (v, lr), tol, s.threshold, notes)), v);
                }
                Ok(lr) => {
                    if at_bound {
                        notes.push(format!(
                            "LR stays below {:.2} down to the bound {name} = {} (LR {lr:.2} there): the data do not \
                             bound {name} from below",
                            s.threshold,
                            show(floor)
                        ));
                        return (None, v);
                    }
                    inner = (v, lr);
                    k *= 2.0;
                }
            }
        }
        notes.push(format!(
            "LR stays below {:.2} out to {name} = {:.6e} ({} standard errors {}): the data do not bound {name} on \
             that side",
            s.threshold,
            inner.0,
            k / 2.0,
            if side == Side::Lower { "below" } else { "above" }
        ));
        (None, inner.0)
    }

    /// The value between `inner` (LR below the threshold) and `outer` (at or above) where LR
    /// crosses `threshold`, to within `tol`: the Illinois variant of regula falsi (Dowell & Jarratt
    /// 1971) on √LR − √threshold, which is nearly linear in the value where the profile is
    /// nearly quadratic.
    fn crossing(
        &mut self,
        inner: (f64, f64),
        outer: (f64, f64),
        tol: f64,
        threshold: f64,
        notes: &mut Vec<String>,
    ) -> f64 {
        let h = |lr: f64| lr.max(0.0).sqrt() - threshold.sqrt();
        let (mut a, mut fa) = (inner.0, h(inner.1));
        let (mut b, mut fb) = (outer.0, h(outer.1));
        let mut kept = 0i8;
        for _ in 0..40 {
            let c = if fb != fa { b - fb * (b - a) / (fb - fa) } else { 0.5 * (a + b) };
            let c = if (c - a) * (c - b) < 0.0 { c } else { 0.5 * (a + b) };
            let lr = match self.lr(c) {
                Ok(lr) => lr,
                Err(e) => {
                    notes.push(format!(
                        "the refit at {} = {c:.6e} failed ({e}): the crossing is interpolated between {a:.6e} and \
                         {b:.6e}",
                        self.id
                    ));
                    return c;
                }
            };
            let fc = h(lr);
            let slope = (fb - fa) / (b - a);
            if fc == 0.0 || (slope != 0.0 && (fc / slope).abs() < tol) {
                return c;
            }
            if (fc < 0.0) == (fa < 0.0) {
                a = c;
                fa = fc;
                if kept == 1 {
                    fb *= 0.5;
                }
                kept = 1;
            } else {
                b = c;
                fb = fc;
                if kept == -1 {
                    fa *= 0.5;
                }
                kept = -1;
            }
            if (b - a).abs() < tol {
                break;
            }
        }
        if fb != fa { b - fb * (b - a) / (fb - fa) } else { 0.5 * (a + b) }
    }
}

/// A bound for a note: `0`, or in exponent form.
fn show(v: f64) -> String {
    if v == 0.0 { "0".into() } else { format!("{v:.4e}") }
}

impl Profile {
    /// The profile's own standard error [its unit]: the interval's half-width over 1.96
    /// (the classical standard error where the profile is quadratic); `None` if an end is open.
    pub fn half_width_sigma(&self) -> Option<f64> {
        match self.interval95 {
            [Some(lo), Some(hi)] => Some(0.5 * (hi - lo) / self.threshold.sqrt()),
            _ => None,
        }
    }
}

/// Whether a fit's status lets its parameters be profiled (its logs determine them).
pub fn profilable(fit: &Fit) -> bool {
    !matches!(fit.status, FitStatus::NotIdentifiable { .. })
}
