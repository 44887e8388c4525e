//! Validation: how well given parameters predict logs they were not fitted on.
//!
//! Only the segment states of each log are estimated (an output-error fit with no free
//! parameter, [`ParameterMask::none`]); the parameters stay as given. The fit quality is the
//! one `identify` reports: the short-horizon prediction NRMSE of the fitted segments (as the
//! output-error stage computes it) and the free-run NRMSE over each whole log from its
//! estimated initial state. A parameter set fitted on one log and validated on another is a
//! cross-validation of the fit.

use serde_json::{Value, json};

use crate::drive_fit::{self, Delays};
use crate::oe::{self, OutputErrorSettings};
use crate::quality::{clean, nrmse, with_free_run_driven};
use crate::{FitQuality, IdentError, ParameterMask, RigLog};
use furuta_model::{Drive, DriveKind, Parameters, State};

/// The fit quality of given parameters on one log.
#[derive(Debug, Clone, PartialEq)]
pub struct LogValidation {
    /// The log (its `source`, the path it was read from).
    pub source: String,
    /// The prediction and free-run NRMSE on this log [1] and the prediction horizon [s].
    pub quality: FitQuality,
    /// Estimated state (θ0 [rad], θ̇0 [rad/s], θ1 [rad], θ̇1 [rad/s]) at the log's first sample,
    /// from which the free run is simulated.
    pub initial_state: State,
    /// RMS of the logged motor current's residuals i − (clamp(v, ±v_max) − km·θ̇0)/Rm [A] under
    /// the given drive (NaN for a log without a current).
    pub current_rms: f64,
}

/// The fit quality of given parameters on every log and over all of them.
#[derive(Debug, Clone, PartialEq)]
pub struct Validation {
    /// Over all logs together: each NRMSE is the RMS error over every sample of every log
    /// divided by the range of the angle over all logs [1], as `identify` reports several logs.
    pub quality: FitQuality,
    /// One entry per log, in the order given.
    pub logs: Vec<LogValidation>,
    /// Notes for the reader (the angle resolutions inferred, as `identify` gives them).
    pub notes: Vec<String>,
}

/// The fit quality of the parameters `params` on `logs` with only the segment states
/// estimated, by the output-error fit with the settings `settings`, as `identify` fits them.
/// Each log is fitted on its own: the
/// segment states of one log do not depend on another's.
///
/// # Errors
/// [`IdentError::InvalidOption`] for no logs or unusable settings, [`IdentError::Model`] for
/// parameters out of range, [`IdentError::LogFile`] for an invalid log, and the errors of
/// [`oe::fit`] and of the free-run simulation.
pub fn validate(
    logs: &[RigLog],
    params: &Parameters,
    settings: &OutputErrorSettings,
) -> Result<Validation, IdentError> {
    validate_driven(logs, params, &Drive::TORQUE, None, settings)
}

/// [`validate`] of logs of which some may be of a current or voltage drive: the input of each
/// drive log goes through `drive` (its kind must be theirs, [`drive_fit::check_drive`]), after
/// the channels' `delays` are removed ([`drive_fit::undelayed`]; `None`: no delay, with a note
/// where a log is a drive's). A logged current is compared as a measured output, weighted by
/// the residual of the current equation ([`drive_fit::fit_current`]).
///
/// # Errors
/// Those of [`validate`], of [`drive_fit::check_drive`] and of
/// [`check_drive_units`](crate::drive_fit::check_drive_units).
pub fn validate_driven(
    logs: &[RigLog],
    params: &Parameters,
    drive: &Drive,
    delays: Option<Delays>,
    settings: &OutputErrorSettings,
) -> Result<Validation, IdentError> {
    if logs.is_empty() {
        return Err(IdentError::InvalidOption {
            name: "logs".into(),
            message: "no log given: pass at least one rig log".into(),
        });
    }
    params.validate()?;
    for l in logs {
        l.validate()?;
    }
    let mut notes = Vec::new();
    // The prediction's motor is quasi-static: a given inductance (Lm > 0) is held at 0.
    let mut quasi_static = *drive;
    if drive.kind == DriveKind::Voltage && drive.parameters.lm > 0.0 {
        quasi_static.parameters.lm = 0.0;
        let h = logs.iter().map(|l| l.dt).fold(f64::INFINITY, f64::min);
        let tau = drive.parameters.lm / drive.parameters.rm;
        notes.push(format!(
            "Lm is held at 0 (the quasi-static motor), not at the given {:e} H: its time constant Lm/Rm = {tau:.3e} s \
             is {:.1} % of the sample period {h:e} s; a current sampled at t_k is then that of the voltage held before \
             t_k, one sample of current delay (--delay current=1 more than the logger's own)",
            drive.parameters.lm,
            100.0 * tau / h
        ));
    }
    let drive = &quasi_static;
    drive_fit::check_drive(logs, drive)?;
    for log in logs {
        drive_fit::check_drive_units(log, drive)?;
    }
    let driven = logs.iter().any(|l| l.drive != DriveKind::Torque);
    if drive.kind != DriveKind::Torque && !driven {
        notes.push(format!(
            "the {} drive of the parameters given is not used: every log is a log of the torque on the arm",
            drive.kind
        ));
    }
    if driven && delays.is_none() {
        notes.push(
            "no delay removed from the drive logs (give --delay voltage=N,current=M, or the parameter file's \
                     `input_delay` and `current_delay`, if they have any)"
                .into(),
        );
    }
    let undelayed: Vec<RigLog> = logs.iter().map(|l| drive_fit::undelayed(l, delays.unwrap_or_default())).collect();
    let logs = crate::pipeline::with_resolutions(&undelayed, &mut notes).into_owned();
    let mut settings = settings.clone();
    settings.drive = drive.parameters;
    settings.drive_free = Vec::new();
    let sigma = drive_fit::fit_current(&logs, drive.parameters.v_max, Delays::default()).map_or(f64::NAN, |c| c.rms);
    settings.current_sigma = vec![sigma; logs.len()];
    let settings = &settings;
    let mut predictions = Vec::with_capacity(logs.len());
    let mut initial = Vec::with_capacity(logs.len());
    let mut horizon: f64 = 0.0;
    let mut per_log = Vec::with_capacity(logs.len());
    let mut shifted = Vec::with_capacity(logs.len());
    for log in logs.iter() {
        let one = std::slice::from_ref(log);
        let fit = oe::fit(one, params, &ParameterMask::none(), settings)?;
        let (p0, p1) = nrmse(one, &fit.predictions);
        let partial = FitQuality {
            nrmse_theta0_prediction: clean(p0),
            nrmse_theta1_prediction: clean(p1),
            prediction_horizon: fit.horizon,
            ..FitQuality::not_computed()
        };
        // The free run is in the physical angle: the log's θ1 less the offset the fit found.
        let physical = crate::pipeline::shift_theta1(one, &fit.theta1_offsets);
        let quality = with_free_run_driven(&physical, params, &drive.parameters, &fit.initial_states, partial)?;
        shifted.extend(physical);
        horizon = horizon.max(fit.horizon);
        let initial_state = fit.initial_states.first().copied().unwrap_or_default();
        let current_rms = if log.current.is_some() { fit.rms_current } else { f64::NAN };
        per_log.push(LogValidation { source: log.source.clone(), quality, initial_state, current_rms });
        initial.push(initial_state);
        predictions.extend(fit.predictions);
    }
    let (p0, p1) = nrmse(&logs, &predictions);
    let partial = FitQuality {
        nrmse_theta0_prediction: clean(p0),
        nrmse_theta1_prediction: clean(p1),
        prediction_horizon: horizon,
        ..FitQuality::not_computed()
    };
    let quality = with_free_run_driven(&shifted, params, &drive.parameters, &initial, partial)?;
    Ok(Validation { quality, logs: per_log, notes })
}

/// A number for JSON: `null` unless finite.
fn num(v: f64) -> Value {
    if v.is_finite() { json!(v) } else { Value::Null }
}

/// A fit quality as the `fit` object of `identify`'s JSON: the same keys, `null` for what is
/// not computed.
pub fn quality_json(q: &FitQuality) -> Value {
    json!({
        "nrmse_theta0": num(q.nrmse_theta0),
        "nrmse_theta1": num(q.nrmse_theta1),
        "nrmse_theta0_prediction": num(q.nrmse_theta0_prediction),
        "nrmse_theta1_prediction": num(q.nrmse_theta1_prediction),
        "prediction_horizon": num(q.prediction_horizon),
    })
}

/// The validation as JSON: `{"fit": {…}, "logs": [{"path": …, "fit": {…}}, …]}`, each `fit`
/// with the keys of `identify`'s (see [`quality_json`]), a log with a current also with
/// `"current_rms"` [A] and `"current_rms_unit": "A"`; pretty-printed, with a final line end.
pub fn json(v: &Validation) -> String {
    let logs: Vec<Value> = v
        .logs
        .iter()
        .map(|l| {
            let mut entry = json!({"path": l.source, "fit": quality_json(&l.quality)});
            if l.current_rms.is_finite() {
                entry["current_rms"] = json!(l.current_rms);
                entry["current_rms_unit"] = json!("A");
            }
            entry
        })
        .collect();
    let mut s = serde_json::to_string_pretty(&json!({"fit": quality_json(&v.quality), "logs": logs}))
        .unwrap_or_else(|_| "{}".into());
    s.push('\n');
    s
}

/// One fit line as `identify`'s table prints it: `fit: NRMSE free run θ0 …, θ1 …; prediction θ0 …, θ1 …`.
pub fn fit_line(q: &FitQuality) -> String {
    let pct = |v: f64| if v.is_finite() { format!("{:.4} %", 100.0 * v) } else { "not computed".into() };
    let horizon =
        if q.prediction_horizon.is_finite() { format!(" ({} s)", q.prediction_horizon) } else { String::new() };
    format!(
        "fit: NRMSE free run θ0 {}, θ1 {}; prediction{horizon} θ0 {}, θ1 {}",
        pct(q.nrmse_theta0),
        pct(q.nrmse_theta1),
        pct(q.nrmse_theta0_prediction),
        pct(q.nrmse_theta1_prediction)
    )
}

/// The validation as a table: one line per log (its path, then its fit line), one for all
/// logs together, then the notes.
pub fn table(v: &Validation) -> String {
    let mut s = String::new();
    for l in &v.logs {
        let current = if l.current_rms.is_finite() {
            format!("; current residual {:.3e} A", l.current_rms)
        } else {
            String::new()
        };
        s.push_str(&format!("{}: {}{current}\n", l.source, fit_line(&l.quality)));
    }
    s.push_str(&format!("all logs: {}\n", fit_line(&v.quality)));
    for n in &v.notes {
        s.push_str(&format!("note: {n}\n"));
    }
    s
}
