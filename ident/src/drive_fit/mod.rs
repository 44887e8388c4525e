//! What the identification does before the stages for logs of a current or voltage drive:
//! the checks of a drive log's units against its drive ([`check_drive_units`]), the channels'
//! sample delays, a linear start of the motor's km and Rm from a logged current, and the torque
//! logs that stages 1 and 2 regress on.
//!
//! A log of a voltage drive (Lm = 0) holds the voltage v [V], the angles and perhaps the motor
//! current i [A], with i = (clamp(v, ±v_max) − km·θ̇0)/Rm at every sample time. This current
//! equation is linear in 1/Rm and km/Rm: with θ̇0 from the smoothed arm angle (the derivative of
//! the zero-phase low-pass stage 1 uses), least squares on it gives Rm and km almost directly,
//! and its residual gives the current's noise level, the weight of the current as a measured
//! output of the output-error stage.
//!
//! Delays ([`Delays`]): the command logged at row k is applied d_u samples later, and row k
//! logs the current of row k − d_i. Shifting the input by d_u and the current by −d_i (the last
//! d_i rows, which have no current, are dropped) gives a log without delays.
//!
//! Layers: `current` (the current equation, the loop's recursion, the delays) below `units`
//! (the unit checks, which fit those equations); this file the torque logs and the drive check.

mod current;
mod units;

pub use current::{
    CurrentFit, Delays, LoopFit, MAX_DELAY, arm_rate, estimate_delays, estimate_loop_delays, fit_current, fit_loop,
    loop_residual, loop_residual_best, undelayed,
};
pub use units::{CURRENT_GAIN_FACTOR, MIN_EXPLAINED, RM_FACTOR, check_drive_units};

use furuta_model::{Drive, DriveKind, DriveParameterId, DriveParameters};

use crate::{IdentError, RigLog};

/// The drive parameters the output-error fit of drive logs of `kind` frees by default: km and Rm
/// of a voltage drive with a logged current (Rm alone without one, km as given), km of a current
/// drive and its loop's wc where the loop has a finite bandwidth (`has_loop`).
pub fn default_free(kind: DriveKind, with_current: bool, has_loop: bool) -> Vec<DriveParameterId> {
    match kind {
        DriveKind::Voltage if with_current => vec![DriveParameterId::Km, DriveParameterId::Rm],
        DriveKind::Voltage => vec![DriveParameterId::Rm],
        DriveKind::Current if has_loop => vec![DriveParameterId::Km, DriveParameterId::Wc],
        DriveKind::Current => vec![DriveParameterId::Km],
        DriveKind::Torque => Vec::new(),
    }
}

/// The torque log stages 1 and 2 regress on for a drive log: the torque [`Drive::torque`] of
/// the drive `drive` at the logged input and the arm rate of [`arm_rate`]; for a current loop
/// of finite bandwidth, km times the loop's current averaged over each sample interval (from
/// the loop at rest at the log's start). A torque log is returned unchanged.
///
/// # Errors
/// Those of [`arm_rate`].
pub fn torque_equivalent(log: &RigLog, drive: &DriveParameters) -> Result<RigLog, IdentError> {
    if log.drive == DriveKind::Torque {
        return Ok(log.clone());
    }
    let w = arm_rate(log)?;
    let d = Drive { kind: log.drive, parameters: *drive };
    let mut out = log.clone();
    if d.has_current_loop() && !log.arm_locked {
        // the mean of u_c + (i_k − u_c)·e^{−wc·t} over [0, T): u_c + (i_k − u_c)·(1 − a)/(wc·T)
        let (wc, a) = (drive.wc, d.loop_decay(log.dt));
        let mut i = furuta_model::LOOP_INITIAL_CURRENT;
        out.tau = log
            .tau
            .iter()
            .map(|&u| {
                let uc = u.clamp(-drive.i_max, drive.i_max);
                let mean = uc + (i - uc) * (1.0 - a) / (wc * log.dt);
                i = d.loop_current(i, u, log.dt);
                drive.km * mean
            })
            .collect();
    } else {
        out.tau = log.tau.iter().zip(&w).map(|(&u, &w)| d.torque(u, w)).collect();
    }
    out.drive = DriveKind::Torque;
    out.current = None;
    Ok(out)
}

/// Checks that every drive log of `logs` is of the drive `drive` (torque logs may join them)
/// and that its parameters are valid.
///
/// # Errors
/// [`IdentError::LogFile`] for logs of two different drives (one parameter file describes one
/// drive), naming a file of each and its drive; for a drive log of another drive than
/// `drive`, saying which parameter file it needs; [`IdentError::Model`] for drive parameters
/// out of range.
pub fn check_drive(logs: &[RigLog], drive: &Drive) -> Result<(), IdentError> {
    let kind = drive.kind;
    let mut driven = logs.iter().filter(|l| l.drive != DriveKind::Torque);
    if let Some(first) = driven.next() {
        if let Some(other) = driven.find(|l| l.drive != first.drive) {
            let what = |l: &RigLog| {
                format!("{} drive's log (its input is `{}` [{}])", l.drive, l.drive.input_name(), l.drive.input_unit())
            };
            return Err(IdentError::LogFile {
                file: other.source.clone(),
                message: format!(
                    "a {}, but {} is a {}: one fit takes the logs of one drive, whose parameters the one parameter file \
                     (--params) gives, with torque logs beside them sharing the mechanical parameters; identify the \
                     {} logs and the {} logs in separate runs (the same mechanics in both parameter files)",
                    what(other),
                    first.source,
                    what(first),
                    first.drive,
                    other.drive
                ),
            });
        }
    }
    for l in logs.iter().filter(|l| l.drive != DriveKind::Torque) {
        if l.drive != kind {
            let given = match kind {
                DriveKind::Torque => "no parameter file of a drive is given (--params)".to_string(),
                k => format!("the parameter file's drive is \"{k}\""),
            };
            return Err(IdentError::LogFile {
                file: l.source.clone(),
                message: format!(
                    "a {d} drive's log (its input is `{input}` [{unit}]), and {given}: a drive log is fitted with the \
                     drive's parameters as the rig has them, so give --params FILE with drive = \"{d}\" and {needs} \
                     (e.g. resources/rigs/{example}): the limit is the rig's, not the log's, and {start} where the \
                     fit starts",
                    d = l.drive,
                    input = l.drive.input_name(),
                    unit = l.drive.input_unit(),
                    needs = if l.drive == DriveKind::Voltage { "km, Rm and v_max" } else { "km and i_max" },
                    example = if l.drive == DriveKind::Voltage { "qube-servo-2.toml" } else { "table1-current.toml" },
                    start = if l.drive == DriveKind::Voltage { "km, Rm are" } else { "km is" },
                ),
            });
        }
    }
    drive.validate_with_loop()?;
    Ok(())
}
