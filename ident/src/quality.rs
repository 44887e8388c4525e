//! Fit quality: how well a parameter set reproduces the logs, in free run over each whole log
//! and (for the output-error stage) in short-horizon prediction.

use furuta_model::state::{THETA0, THETA1};
use furuta_model::{DormandPrince, Drive, DriveParameters, Parameters, State, Tolerances, advance_with_drive};

use crate::{FitQuality, IdentError, RigLog};

/// Simulates a whole log from `x0` with the logged torque held over each sample
/// (the adaptive integrator the FMU uses, tolerance 1e-10); returns (θ0, θ1) at every sample.
///
/// # Errors
/// Integration failures of the model.
pub fn free_run(log: &RigLog, p: &Parameters, x0: State) -> Result<Vec<(f64, f64)>, IdentError> {
    free_run_driven(log, p, &DriveParameters::DEFAULT, x0)
}

/// [`free_run`] of a log of any drive: its input goes through its drive ([`RigLog::drive`])
/// with the parameters `drive` (unused for a torque log).
///
/// # Errors
/// Integration failures of the model.
pub fn free_run_driven(
    log: &RigLog,
    p: &Parameters,
    drive: &DriveParameters,
    x0: State,
) -> Result<Vec<(f64, f64)>, IdentError> {
    let drive = Drive { kind: log.drive, parameters: *drive };
    let mut dp = DormandPrince::new(Tolerances::uniform(1e-10)?);
    let (mut x, mut i) = (x0, furuta_model::LOOP_INITIAL_CURRENT);
    let mut out = Vec::with_capacity(log.t.len());
    for k in 0..log.t.len() {
        out.push((x[THETA0], x[THETA1]));
        if k + 1 == log.t.len() {
            break;
        }
        if log.arm_locked {
            let hold = furuta_model::Hold { t0: log.t[k], t1: log.t[k + 1], u: log.tau[k] };
            advance_with_drive(&mut dp, p, &drive, &mut x, hold, true)?;
        } else {
            // carries a current loop's current (wc > 0) from the log's start
            let hold = furuta_model::Hold { t0: log.t[k], t1: log.t[k + 1], u: log.tau[k] };
            furuta_model::advance_with_current(&mut dp, p, &drive, &mut x, &mut i, hold)?;
        }
    }
    Ok(out)
}

/// `partial` (a stage's quality, with its prediction errors) completed with the free-run
/// NRMSE of θ0 and θ1 of `p` simulated over every log from the states `x0s`.
///
/// # Errors
/// Integration failures of the model.
pub fn with_free_run(
    logs: &[RigLog],
    p: &Parameters,
    x0s: &[State],
    partial: FitQuality,
) -> Result<FitQuality, IdentError> {
    with_free_run_driven(logs, p, &DriveParameters::DEFAULT, x0s, partial)
}

/// [`with_free_run`] of logs of any drive, the drive's parameters `drive` acting on the input
/// of each drive log.
///
/// # Errors
/// Integration failures of the model.
pub fn with_free_run_driven(
    logs: &[RigLog],
    p: &Parameters,
    drive: &DriveParameters,
    x0s: &[State],
    partial: FitQuality,
) -> Result<FitQuality, IdentError> {
    let mut free = Vec::new();
    for (l, x0) in logs.iter().zip(x0s) {
        free.push(free_run_driven(l, p, drive, *x0)?);
    }
    let (f0, f1) = nrmse(logs, &free);
    Ok(FitQuality { nrmse_theta0: clean(f0), nrmse_theta1: clean(f1), ..partial })
}

/// NaN (not applicable, e.g. θ0 of an arm-locked log) and ∞ alike are reported as "not computed" (NaN).
pub(crate) fn clean(v: f64) -> f64 {
    if v.is_finite() { v } else { f64::NAN }
}

/// RMS error over range, for θ0 (logs not arm-locked) and θ1, of the simulated (θ0, θ1) `sim` of each log.
pub(crate) fn nrmse(logs: &[RigLog], sim: &[Vec<(f64, f64)>]) -> (f64, f64) {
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
