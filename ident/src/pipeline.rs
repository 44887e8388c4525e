//! The whole identification: stages 1–3 in order, fit quality, the [`Fit`].

use crate::oe::{self, OutputErrorFit, OutputErrorSettings};
use crate::{Estimate, Fit, FitQuality, FitStatus, IdentError, Method, ParameterMask, RigLog};
use furuta_model::{DormandPrince, PARAMETERS, Parameters, Tolerances, advance};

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
    pub regression: crate::regressor::RegressionSettings,
}

impl Default for IdentifySettings {
    fn default() -> Self {
        Self {
            method: Method::OutputError,
            known: Parameters::default(),
            mask: ParameterMask::default(),
            output_error: OutputErrorSettings::default(),
            regression: crate::regressor::RegressionSettings::default(),
        }
    }
}

/// Parameters an arm-locked log can inform: J1 (given l1), b1 and fc1.
const LOCKED_FREE: [&str; 3] = ["J1", "b1", "fc1"];

/// Identifies the parameters from `logs`; `on_stage` is told the name of each
/// stage as it starts (for a progress display).
///
/// # Errors
/// [`IdentError::InvalidOption`] for no logs, logs with different sample
/// rates, or unusable settings; errors of the stages. Data that do not
/// determine the parameters give `Ok` with [`FitStatus::NotIdentifiable`].
pub fn identify(
    logs: &[RigLog],
    settings: &IdentifySettings,
    on_stage: &mut dyn FnMut(&str),
) -> Result<Fit, IdentError> {
    let first = logs.first().ok_or_else(|| IdentError::InvalidOption {
        name: "logs".into(),
        message: "no log given: pass at least one rig log".into(),
    })?;
    for l in logs {
        l.validate()?;
        if (l.dt - first.dt).abs() > 1e-9 * first.dt {
            return Err(IdentError::InvalidOption {
                name: "logs".into(),
                message: format!(
                    "{} is sampled every {} s but {} every {} s: fit logs of one sample rate together",
                    l.source, l.dt, first.source, first.dt
                ),
            });
        }
    }
    settings.known.validate()?;
    let mut notes = Vec::new();
    // Angles recorded in radians from encoder counts keep their resolution.
    let inferred: Vec<RigLog>;
    let logs = if logs.iter().any(|l| l.resolution0.is_none() || l.resolution1.is_none()) {
        inferred = logs
            .iter()
            .map(|l| {
                let mut l = l.clone();
                if l.resolution0.is_none() && !l.arm_locked {
                    l.resolution0 = crate::quantisation::infer_resolution(&l.theta0);
                }
                if l.resolution1.is_none() {
                    l.resolution1 = crate::quantisation::infer_resolution(&l.theta1);
                }
                for (name, r) in [("θ0", l.resolution0), ("θ1", l.resolution1)] {
                    if let Some(q) = r {
                        notes.push(format!(
                            "{}: {name} is quantised in steps of {:.6e} rad (×4 decoding of a {:.0}-line encoder)",
                            l.source,
                            q,
                            crate::quantisation::encoder_lines(q)
                        ));
                    }
                }
                l
            })
            .collect();
        &inferred[..]
    } else {
        logs
    };
    let all_locked = logs.iter().all(|l| l.arm_locked);
    if all_locked {
        return identify_arm_locked(logs, settings, on_stage, notes);
    }
    // Stages 1 and 2.
    on_stage("least squares");
    let (start, status, stage_notes, stage_stderr) = crate::consistent::initial_guess(logs, settings, on_stage)
        .map_err(|e| match e {
            IdentError::Model(m) => unphysical(m),
            other => other,
        })?;
    notes.extend(stage_notes);
    if let FitStatus::NotIdentifiable { .. } = status {
        return Ok(assemble(
            logs,
            settings,
            &settings.known,
            None,
            &stage_stderr,
            status,
            notes,
            settings.method,
            None,
            Vec::new(),
        ));
    }
    start.validate().map_err(unphysical)?;
    if matches!(settings.method, Method::LeastSquares | Method::Consistent) {
        notes.push(
            "the least-squares standard errors take the filtered derivatives as exact; encoder noise in them biases \
             the estimates (errors in variables) beyond those errors: the output-error stage (--method oe, the \
             default) gives the honest uncertainty"
                .into(),
        );
    }
    if settings.method != Method::OutputError {
        let x0s: Vec<[f64; 4]> = logs.iter().map(estimate_initial).collect();
        let quality = quality(logs, &start, &x0s, None)?;
        return Ok(assemble(
            logs,
            settings,
            &start,
            None,
            &stage_stderr,
            status,
            notes,
            settings.method,
            Some(quality),
            x0s,
        ));
    }
    on_stage("output error");
    let fit = fit_within_bounds(logs, &start, &settings.mask, &settings.output_error, &mut notes)?;
    let quality = quality(logs, &fit.parameters, &fit.initial_states, Some(&fit))?;
    warn_if_poor(&quality, &mut notes);
    let status = fit.status.clone();
    let params = fit.parameters;
    let x0s = fit.initial_states.clone();
    Ok(assemble(logs, settings, &params, Some(&fit), &[], status, notes, Method::OutputError, Some(quality), x0s))
}

/// Arm-locked logs only: the pendulum equation alone, fitted by output error.
fn identify_arm_locked(
    logs: &[RigLog],
    settings: &IdentifySettings,
    on_stage: &mut dyn FnMut(&str),
    mut notes: Vec<String>,
) -> Result<Fit, IdentError> {
    let mut mask = ParameterMask { free: [false; 11] };
    for name in LOCKED_FREE {
        mask.set(name, settings.mask.is_free(name));
    }
    let dropped: Vec<&str> = settings.mask.free_names().into_iter().filter(|n| !LOCKED_FREE.contains(n)).collect();
    if !dropped.is_empty() {
        notes.push(format!(
            "arm-locked logs carry no information on {}: kept at their given values. The pendulum \
             alone determines ω² = m1·g·l1/(J1 + m1·l1²) and its friction relative to J1 + m1·l1²; \
             J1 is fitted for l1 = {} m (give the measured l1 with --known l1=…)",
            dropped.join(", "),
            settings.known.l1
        ));
    }
    if mask.free_names().is_empty() {
        return Err(IdentError::InvalidOption {
            name: "free".into(),
            message: "an arm-locked log can fit only J1, b1 and fc1, and none of them is free".into(),
        });
    }
    on_stage("output error (arm locked)");
    let mut oe_settings = settings.output_error.clone();
    // A drop test is not chaotic: after short horizons, fit the whole log in one piece.
    let longest = logs.iter().map(|l| l.duration()).fold(0.0, f64::max);
    for h in [1.0, 4.0, longest] {
        if h <= longest && oe_settings.horizons.last().is_none_or(|&l| h > l) {
            oe_settings.horizons.push(h);
        }
    }
    let fit = fit_within_bounds(logs, &settings.known, &mask, &oe_settings, &mut notes)?;
    let quality = quality(logs, &fit.parameters, &fit.initial_states, Some(&fit))?;
    warn_if_poor(&quality, &mut notes);
    let settings = IdentifySettings { mask, ..settings.clone() };
    let mut out = assemble(
        logs,
        &settings,
        &fit.parameters,
        Some(&fit),
        &[],
        fit.status.clone(),
        notes,
        Method::OutputError,
        Some(quality),
        fit.initial_states.clone(),
    );
    // The combinations an arm-locked log determines whatever l1 is.
    let p = fit.parameters;
    let m22 = p.j1 + p.m1 * p.l1 * p.l1;
    if p.j1 <= 0.0 {
        // ω² = m1 g l1 / (J1 + m1 l1²) ≤ g / l1 for J1 ≥ 0: the given l1 is too long for the measured frequency.
        let w2 = p.m1 * p.g * p.l1 / m22;
        if let Some(e) = out.estimates.iter_mut().find(|e| e.name == "J1") {
            e.value = None;
            e.stderr = None;
        }
        out.notes.push(format!(
            "J1 would be {:.4e} kg·m² < 0 for l1 = {} m: a pendulum swinging at ω² = {:.4} rad²/s² has              l1 ≤ g/ω² = {:.4} m. Give the rig's measured l1 with --known l1=…",
            p.j1,
            p.l1,
            w2,
            p.g / w2
        ));
    }
    let se = |name: &str| fit.free.iter().position(|n| *n == name).map(|i| fit.stderr[i]);
    let w2 = p.m1 * p.g * p.l1 / m22;
    out.estimates.push(Estimate {
        name: "omega1_sq".into(),
        unit: "rad2/s2".into(),
        value: Some(w2),
        stderr: se("J1").map(|s| w2 * s / m22),
        fixed: false,
    });
    out.estimates.push(Estimate {
        name: "b1_rel".into(),
        unit: "1/s".into(),
        value: Some(p.b1 / m22),
        stderr: se("b1").map(|s| s / m22),
        fixed: false,
    });
    out.estimates.push(Estimate {
        name: "fc1_rel".into(),
        unit: "rad/s2".into(),
        value: Some(p.fc1 / m22),
        stderr: se("fc1").map(|s| s / m22),
        fixed: false,
    });
    Ok(out)
}

/// Output error with the friction kept non-negative: a friction coefficient
/// that the unconstrained fit drives below 0 is fixed at its bound 0 and the
/// others are fitted again (an active-set step; at most four rounds).
fn fit_within_bounds(
    logs: &[RigLog],
    start: &Parameters,
    mask: &ParameterMask,
    settings: &OutputErrorSettings,
    notes: &mut Vec<String>,
) -> Result<OutputErrorFit, IdentError> {
    let mut mask = *mask;
    let mut start = *start;
    let mut at_bound: Vec<&'static str> = Vec::new();
    loop {
        let fit = oe::fit(logs, &start, &mask, settings)?;
        // An inertia, length or mass driven through zero is not a bound to hold: the model cannot fit the logs.
        for name in fit.free.iter().filter(|n| !FRICTION.contains(n)) {
            if let Ok(v) = fit.parameters.get(name) {
                if !(v > 0.0) {
                    return Err(IdentError::Solver {
                        stage: "output error",
                        message: format!(
                            "the fit drove {name} to {v:e}, which is not physical: the model does not fit the logs as \
                             given (check --degrees, --cpr0/--cpr1, --tau-scale, the columns and the angle directions)"
                        ),
                    });
                }
            }
        }
        let below: Vec<&'static str> = fit
            .free
            .iter()
            .copied()
            .filter(|n| FRICTION.contains(n) && fit.parameters.get(n).is_ok_and(|v| v < 0.0))
            .collect();
        if below.is_empty() || at_bound.len() >= FRICTION.len() {
            if !at_bound.is_empty() {
                notes.push(format!(
                    "{} reached the bound 0 (the logs show no such friction): held at 0, the rest refitted",
                    at_bound.join(", ")
                ));
            }
            return Ok(fit);
        }
        start = fit.parameters;
        for n in below {
            mask.set(n, false);
            start.set(n, 0.0)?;
            at_bound.push(n);
        }
        if mask.free_names().is_empty() {
            notes.push(format!("{} reached the bound 0: held at 0", at_bound.join(", ")));
            let mut fit = fit;
            fit.parameters = start;
            return Ok(fit);
        }
    }
}

/// The error for a regression whose result is not physical.
fn unphysical(e: furuta_model::ModelError) -> IdentError {
    IdentError::Solver {
        stage: "least squares",
        message: format!(
            "{e}: the regression gives no physical starting point, which usually means the logs are not in the \
             units or layout given (check --degrees, --cpr0/--cpr1, --tau-scale, the columns and the angle directions)"
        ),
    }
}

/// Short-horizon prediction error above which the model is said not to fit the logs [1].
const POOR_PREDICTION: f64 = 0.02;

/// A note when even the short-horizon prediction misses the logs: the model cannot
/// follow them, which usually means a wrong unit, column, sign or torque scale.
fn warn_if_poor(q: &FitQuality, notes: &mut Vec<String>) {
    let worst = [q.nrmse_theta0_prediction, q.nrmse_theta1_prediction]
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max);
    if worst > POOR_PREDICTION {
        notes.push(format!(
            "poor fit: over {} s the model misses the angles by {:.1} % of their range; check the log's units \
             (--degrees, --cpr0/--cpr1, --tau-scale), its columns and the angle directions (--reverse-theta0/1), \
             and that θ1 is 0 upright (--theta1-zero-hanging otherwise)",
            q.prediction_horizon,
            100.0 * worst
        ));
    }
}

/// The friction coefficients, which must not be negative.
const FRICTION: [&str; 4] = ["b0", "fc0", "b1", "fc1"];

#[allow(clippy::too_many_arguments)]
fn assemble(
    logs: &[RigLog],
    settings: &IdentifySettings,
    params: &Parameters,
    fit: Option<&OutputErrorFit>,
    stage_stderr: &[(String, f64)],
    status: FitStatus,
    notes: Vec<String>,
    method: Method,
    quality: Option<FitQuality>,
    initial_states: Vec<[f64; 4]>,
) -> Fit {
    let undetermined: Vec<String> = match &status {
        FitStatus::NotIdentifiable { parameters, .. } => parameters.clone(),
        _ => Vec::new(),
    };
    let estimates = PARAMETERS
        .iter()
        .zip(params.to_array())
        .map(|(info, v)| {
            let free = settings.mask.is_free(info.name);
            let stderr = fit
                .and_then(|f| f.free.iter().position(|n| *n == info.name).map(|i| f.stderr[i]))
                .or_else(|| stage_stderr.iter().find(|(n, _)| n == info.name).map(|(_, s)| *s))
                .filter(|s| s.is_finite() && free);
            let known = undetermined.iter().all(|u| u != info.name);
            Estimate {
                name: info.name.into(),
                unit: info.unit.into(),
                value: known.then_some(v),
                stderr: if known { stderr } else { None },
                fixed: !free,
            }
        })
        .collect();
    let (correlation_names, correlation) = match fit {
        Some(f) if f.correlation.iter().all(|c| c.is_finite()) => (
            f.free.iter().map(|s| s.to_string()).collect(),
            (0..f.free.len()).map(|i| (0..f.free.len()).map(|j| f.correlation[(i, j)]).collect()).collect(),
        ),
        _ => (Vec::new(), Vec::new()),
    };
    Fit {
        parameters: *params,
        estimates,
        correlation_names,
        correlation,
        quality: quality.unwrap_or(FitQuality {
            nrmse_theta0: f64::NAN,
            nrmse_theta1: f64::NAN,
            nrmse_theta0_prediction: f64::NAN,
            nrmse_theta1_prediction: f64::NAN,
            prediction_horizon: f64::NAN,
        }),
        status,
        method,
        logs: logs.iter().map(|l| l.source.clone()).collect(),
        notes,
        initial_states,
    }
}

/// State at the first sample from the measured angles (for the stages without output error).
fn estimate_initial(log: &RigLog) -> [f64; 4] {
    let d = |y: &[f64]| if y.len() > 5 { (y[5] - y[0]) / (5.0 * log.dt) } else { 0.0 };
    if log.arm_locked {
        [log.theta0[0], 0.0, log.theta1[0], d(&log.theta1)]
    } else {
        [log.theta0[0], d(&log.theta0), log.theta1[0], d(&log.theta1)]
    }
}

/// Simulates a whole log from `x0` with the logged torque held over each sample
/// (the adaptive integrator the FMU uses, tolerance 1e-10); returns (θ0, θ1) at every sample.
///
/// # Errors
/// Integration failures of the model.
pub fn free_run(log: &RigLog, p: &Parameters, x0: [f64; 4]) -> Result<Vec<(f64, f64)>, IdentError> {
    let mut dp = DormandPrince::new(Tolerances::uniform(1e-10)?);
    let mut x = x0;
    let mut out = Vec::with_capacity(log.t.len());
    for k in 0..log.t.len() {
        out.push((x[0], x[2]));
        if k + 1 == log.t.len() {
            break;
        }
        advance(&mut dp, p, &mut x, log.t[k], log.t[k + 1], log.tau[k], log.arm_locked)?;
    }
    Ok(out)
}

/// NRMSE of θ0 and θ1 in free run and in short-horizon prediction.
fn quality(
    logs: &[RigLog],
    p: &Parameters,
    x0s: &[[f64; 4]],
    fit: Option<&OutputErrorFit>,
) -> Result<FitQuality, IdentError> {
    let mut free = Vec::new();
    for (l, x0) in logs.iter().zip(x0s) {
        free.push(free_run(l, p, *x0)?);
    }
    let (f0, f1) = nrmse(logs, &free);
    let (p0, p1) = match fit {
        Some(f) => nrmse(logs, &f.predictions),
        None => (f64::NAN, f64::NAN),
    };
    // NaN (not applicable, e.g. θ0 of an arm-locked log) is reported as "not computed".
    let clean = |v: f64| if v.is_finite() { v } else { f64::NAN };
    Ok(FitQuality {
        nrmse_theta0: clean(f0),
        nrmse_theta1: clean(f1),
        nrmse_theta0_prediction: clean(p0),
        nrmse_theta1_prediction: clean(p1),
        prediction_horizon: fit.map_or(0.0, |f| f.horizon),
    })
}

/// RMS error over range, for θ0 (logs not arm-locked) and θ1.
fn nrmse(logs: &[RigLog], sim: &[Vec<(f64, f64)>]) -> (f64, f64) {
    let mut acc = [(0.0, 0usize, f64::INFINITY, f64::NEG_INFINITY); 2];
    for (l, s) in logs.iter().zip(sim) {
        for (k, (a, b)) in s.iter().enumerate() {
            let pairs = [(l.theta0[k], *a), (l.theta1[k], *b)];
            for (i, (m, y)) in pairs.into_iter().enumerate() {
                if i == 0 && l.arm_locked {
                    continue;
                }
                acc[i].0 += (m - y).powi(2);
                acc[i].1 += 1;
                acc[i].2 = acc[i].2.min(m);
                acc[i].3 = acc[i].3.max(m);
            }
        }
    }
    let f = |(s, n, lo, hi): (f64, usize, f64, f64)| {
        if n == 0 || !(hi > lo) { f64::NAN } else { (s / n as f64).sqrt() / (hi - lo) }
    };
    (f(acc[0]), f(acc[1]))
}
