//! The whole identification: the stages composed in order, fit quality, the [`Fit`].
//!
//! Each stage ends in a [`StageResult`]; the result of one starts the next
//! (stage 1's regression and solution feed stage 2, stage 2's parameter set
//! starts stage 3), and the last one, with its fit quality completed by a
//! free-run simulation, becomes the [`Fit`] ([`StageResult::into_fit`]).

use crate::consistent::{self, ConsistentSettings};
use crate::lsq::{self, LsqSettings};
use crate::oe::{self, OutputErrorSettings};
use crate::quality::with_free_run;
use crate::regressor::Regression;
use crate::stage::StageResult;
use crate::{Estimate, Fit, FitQuality, FitStatus, IdentError, Method, ParameterMask, RigLog};
use furuta_model::state::{OMEGA0, OMEGA1, THETA0, THETA1};
use furuta_model::{N_STATES, ParameterId, Parameters, State};

pub use crate::quality::free_run;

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
const LOCKED_FREE: [ParameterId; 3] = [ParameterId::J1, ParameterId::B1, ParameterId::Fc1];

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
    let mut result = regression_stages(logs, settings, on_stage).map_err(|e| match e {
        IdentError::Model(m) => unphysical(m),
        other => other,
    })?;
    notes.append(&mut result.notes);
    if let FitStatus::NotIdentifiable { .. } = result.status {
        result.parameters = settings.known;
        result.quality = FitQuality::not_computed();
        return Ok(finish(result, notes, logs, &settings.mask, settings.method));
    }
    result.parameters.validate().map_err(unphysical)?;
    if matches!(settings.method, Method::LeastSquares | Method::Consistent) {
        notes.push(
            "the least-squares standard errors take the filtered derivatives as exact; encoder noise in them biases \
             the estimates (errors in variables) beyond those errors: the output-error stage (--method oe, the \
             default) gives the honest uncertainty"
                .into(),
        );
    }
    if settings.method != Method::OutputError {
        let x0s: Vec<State> = logs.iter().map(estimate_initial).collect();
        let not_predicted = FitQuality { prediction_horizon: 0.0, ..FitQuality::not_computed() };
        result.quality = with_free_run(logs, &result.parameters, &x0s, not_predicted)?;
        result.initial_states = x0s;
        return Ok(finish(result, notes, logs, &settings.mask, settings.method));
    }
    on_stage("output error");
    let mut result = oe::stage(logs, &result.parameters, &settings.mask, &settings.output_error)?;
    result.quality = with_free_run(logs, &result.parameters, &result.initial_states, result.quality)?;
    notes.append(&mut result.notes);
    warn_if_poor(&result.quality, &mut notes);
    Ok(finish(result, notes, logs, &settings.mask, Method::OutputError))
}

/// Stages 1 and 2: builds the regression from `logs` with `settings.regression`, runs
/// least squares and, unless `settings.method` is [`Method::LeastSquares`], consistent
/// least squares (announcing it to `on_stage`), whose result it returns. The notes
/// are those of both stages.
///
/// # Errors
/// Errors of [`Regression::from_logs`], [`lsq::solve_with`] and [`consistent::solve`].
fn regression_stages(
    logs: &[RigLog],
    settings: &IdentifySettings,
    on_stage: &mut dyn FnMut(&str),
) -> Result<StageResult, IdentError> {
    let known = &settings.known;
    let reg = Regression::from_logs(logs, known.eps, &settings.regression)?;
    let (fixed, mut notes) = lsq::fixed_base_parameters(&settings.mask, known);
    let ls = lsq::solve_with(&reg, &fixed, &LsqSettings::default())?;
    let mut result = if settings.method == Method::LeastSquares {
        ls.result(known, &settings.mask)
    } else {
        notes.extend(ls.notes(known));
        on_stage("consistent least squares");
        consistent::solve(&reg, &ls, known, &settings.mask, &ConsistentSettings::default())?.result()
    };
    notes.append(&mut result.notes);
    result.notes = notes;
    Ok(result)
}

/// The identification's [`Fit`] from the last stage's result, with the pipeline's `notes`
/// first. Only the output-error stage's correlation is reported: the least-squares ones
/// take the filtered derivatives as exact.
fn finish(
    mut result: StageResult,
    mut notes: Vec<String>,
    logs: &[RigLog],
    mask: &ParameterMask,
    method: Method,
) -> Fit {
    notes.append(&mut result.notes);
    result.notes = notes;
    if result.method != Method::OutputError {
        result.correlation = None;
    }
    result.into_fit(logs.iter().map(|l| l.source.clone()).collect(), mask, method)
}

/// Arm-locked logs only: the pendulum equation alone, fitted by output error.
fn identify_arm_locked(
    logs: &[RigLog],
    settings: &IdentifySettings,
    on_stage: &mut dyn FnMut(&str),
    mut notes: Vec<String>,
) -> Result<Fit, IdentError> {
    let mut mask = ParameterMask::none();
    for id in LOCKED_FREE {
        mask.set(id, settings.mask.is_free(id));
    }
    let dropped: Vec<&str> =
        settings.mask.free_ids().into_iter().filter(|id| !LOCKED_FREE.contains(id)).map(ParameterId::name).collect();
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
    // The continuity defects make the default segments (10 samples at 100 Hz) fit a drop
    // test as one simulation: no longer horizons are needed.
    let oe_settings = settings.output_error.clone();
    let mut result = oe::stage(logs, &settings.known, &mask, &oe_settings)?;
    result.quality = with_free_run(logs, &result.parameters, &result.initial_states, result.quality)?;
    notes.append(&mut result.notes);
    warn_if_poor(&result.quality, &mut notes);
    let se = |id: ParameterId| result.stderr_of(id);
    let (se_j1, se_b1, se_fc1) = (se(ParameterId::J1), se(ParameterId::B1), se(ParameterId::Fc1));
    let p = result.parameters;
    let mut out = finish(result, notes, logs, &mask, Method::OutputError);
    // The combinations an arm-locked log determines whatever l1 is.
    let m22 = p.j1 + p.m1 * p.l1 * p.l1;
    if p.j1 <= 0.0 {
        // ω² = m1 g l1 / (J1 + m1 l1²) ≤ g / l1 for J1 ≥ 0: the given l1 is too long for the measured frequency.
        let w2 = p.m1 * p.g * p.l1 / m22;
        if let Some(e) = out.estimates.iter_mut().find(|e| e.name == ParameterId::J1.name()) {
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
    let w2 = p.m1 * p.g * p.l1 / m22;
    out.estimates.push(Estimate {
        name: "omega1_sq".into(),
        unit: "rad2/s2".into(),
        value: Some(w2),
        stderr: se_j1.map(|s| w2 * s / m22),
        fixed: false,
    });
    out.estimates.push(Estimate {
        name: "b1_rel".into(),
        unit: "1/s".into(),
        value: Some(p.b1 / m22),
        stderr: se_b1.map(|s| s / m22),
        fixed: false,
    });
    out.estimates.push(Estimate {
        name: "fc1_rel".into(),
        unit: "rad/s2".into(),
        value: Some(p.fc1 / m22),
        stderr: se_fc1.map(|s| s / m22),
        fixed: false,
    });
    Ok(out)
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

/// State at the first sample from the measured angles (for the stages without output error):
/// the angles as logged, the rates by a difference over five samples (the arm at rest when locked).
fn estimate_initial(log: &RigLog) -> State {
    let d = |y: &[f64]| if y.len() > 5 { (y[5] - y[0]) / (5.0 * log.dt) } else { 0.0 };
    let mut x = [0.0; N_STATES];
    x[THETA0] = log.theta0[0];
    x[THETA1] = log.theta1[0];
    x[OMEGA1] = d(&log.theta1);
    if !log.arm_locked {
        x[OMEGA0] = d(&log.theta0);
    }
    x
}
