//! Checks of a drive log's units against the parameter file of its drive, before any fit: a
//! voltage or current command logged in mV or mA, a current logged in mA, a current, voltage or
//! command of the reversed sign, or the voltage and current columns swapped give logs the model
//! can fit only with absurd parameters, and the fit would report those as the rig's.

use furuta_model::{Drive, DriveKind};

use super::current::{Delays, MAX_DELAY, fit_current};
use crate::filter::{FilterSettings, LowPass};
use crate::{IdentError, RigLog};

/// Factor by which the winding resistance Rm [Ω] that a log's current equation gives may differ
/// from the parameter file's before the log's units are taken for wrong (a current in mA gives
/// 1000, swapped voltage and current columns about 100 for the QUBE-Servo 2).
pub const RM_FACTOR: f64 = 20.0;

/// Factor by which a current drive's logged current may differ from the current its loop drives
/// from the logged commands (the loop of the parameter file's wc and i_max, at the best delay)
/// before the log's units are taken for wrong: a current loop tracks its command at a gain of 1,
/// and a current logged in mA gives 1000.
pub const CURRENT_GAIN_FACTOR: f64 = 3.0;

/// Least fraction of a current drive's logged current (its squares' sum about zero) that the
/// loop's current from the commands explains, scaled by least squares, before the column is
/// taken for another quantity than the motor current: a current follows its command to within
/// its noise: 99.996 % in `furuta synth --params resources/rigs/table1-current.toml --amplitude
/// 0.5 --current-column` (3 mA of noise), where its arm angle read as the current gives 2 % and
/// its pendulum angle 0.05 %.
pub const MIN_EXPLAINED: f64 = 0.5;

/// Whether `log` is long enough for the equations the checks fit: the zero-phase low-pass of
/// stage 1 that gives the arm rate leaves `2·edge + 3` samples, as the regression needs them.
/// A shorter log is refused by the regression itself, which says why.
fn long_enough(log: &RigLog) -> bool {
    LowPass::new(&FilterSettings::default(), log.dt).is_ok_and(|f| log.len() >= 2 * f.edge_samples() + 3)
}

/// Checks the voltage log `log` (other logs pass) against the voltage drive `drive` of the
/// parameter file:
/// - the voltage v [V] lies within ±v_max in at least half the samples (a log in mV does not);
/// - with a logged current i [A], the current equation i = (clamp(v, ±v_max) − km·θ̇0)/Rm holds
///   with 1/Rm > 0 (the current follows the voltage's sign) for some delays d_u + d_i ≤
///   2·[`MAX_DELAY`], km > 0 (the back-EMF opposes the arm's turning) and an Rm within
///   [`RM_FACTOR`] of the file's.
///
/// # Errors
/// [`IdentError::LogFile`] naming the log, the column, what it holds against what the parameter
/// file implies, and the option that reads it right (`--voltage-scale`, `--current-scale`,
/// `--reverse-theta0`, the column options).
pub fn check_drive_units(log: &RigLog, drive: &Drive) -> Result<(), IdentError> {
    if log.drive == DriveKind::Current && drive.kind == DriveKind::Current && !log.is_empty() {
        return check_current_drive_units(log, drive);
    }
    if log.drive != DriveKind::Voltage || drive.kind != DriveKind::Voltage || log.is_empty() {
        return Ok(());
    }
    let fail = |message: String| Err(IdentError::LogFile { file: log.source.clone(), message });
    let v_max = drive.parameters.v_max;
    let mut magnitudes: Vec<f64> = log.tau.iter().map(|v| v.abs()).collect();
    magnitudes.sort_by(f64::total_cmp);
    let median = magnitudes[magnitudes.len() / 2];
    if v_max.is_finite() && median > v_max {
        return fail(format!(
            "the voltage column lies beyond the parameter file's limit ±v_max = {v_max} V in more than half its \
             samples (median |v| = {median:.4e} V, largest {:.4e} V): a voltage logged in mV needs --voltage-scale \
             1e-3; otherwise v_max is not the rig's",
            magnitudes[magnitudes.len() - 1]
        ));
    }
    let Some(current) = &log.current else { return Ok(()) };
    if !long_enough(log) {
        return Ok(());
    }
    let one = std::slice::from_ref(log);
    let fits: Vec<_> = (0..=MAX_DELAY)
        .flat_map(|input| (0..=MAX_DELAY).map(move |current| Delays { input, current }))
        .filter_map(|d| fit_current(one, v_max, d))
        .collect();
    let Some(best) = fits.iter().min_by(|a, b| a.rms.total_cmp(&b.rms)) else {
        let power: f64 = log.tau.iter().zip(current).map(|(v, i)| v.clamp(-v_max, v_max) * i).sum();
        let hint = if power < 0.0 {
            "the current has the opposite sign to the voltage (a motor draws power: v·i is positive on average, here \
             negative): one of them is reversed, the current (--current-scale -1) or the voltage (--voltage-scale \
             -1; a positive voltage turns the arm the way θ0 counts)"
        } else {
            "check that --current-column names the motor current and --voltage-column the applied voltage"
        };
        return fail(format!(
            "the current column does not follow the voltage: the current equation i = (v − km·θ̇0)/Rm gives no \
             positive resistance Rm for any delays up to {MAX_DELAY} samples; {hint}"
        ));
    };
    let rm = drive.parameters.rm;
    let ratio = rm / best.rm;
    if !(1.0 / RM_FACTOR..=RM_FACTOR).contains(&ratio) {
        return fail(format!(
            "the current column is {ratio:.3e} times the current the voltage drives through the parameter file's \
             Rm = {rm} Ohm (the log's current equation i = (v − km·θ̇0)/Rm gives Rm = {:.4e} Ohm): a current logged \
             in mA needs --current-scale 1e-3; check also that the voltage and current columns are not swapped \
             (--voltage-column, --current-column)",
            best.rm
        ));
    }
    if best.km <= 0.0 {
        return fail(format!(
            "the current equation i = (v − km·θ̇0)/Rm of the log gives km = {:.4e} N·m/A ≤ 0: the back-EMF would \
             drive the arm on, so θ0 counts the other way to the voltage (--reverse-theta0, or --voltage-scale -1 \
             with --current-scale -1)",
            best.km
        ));
    }
    Ok(())
}

/// [`check_drive_units`] for the current-drive log `log` and the current drive `drive`:
/// - the current command u [A] lies within ±i_max in at least half the samples (a command logged
///   in mA does not);
/// - a logged current i [A] is, by least squares, between 1/[`CURRENT_GAIN_FACTOR`] and
///   [`CURRENT_GAIN_FACTOR`] times the current the loop drives from the commands (bandwidth wc,
///   the ideal loop i = clamp(u, ±i_max) for wc = 0, from rest), at the delay d_u + d_i ≤
///   2·[`MAX_DELAY`] that fits it best: positive (the current follows the command's sign) and of
///   the command's size, and following it: the scaled loop current explains at least
///   [`MIN_EXPLAINED`] of it.
fn check_current_drive_units(log: &RigLog, drive: &Drive) -> Result<(), IdentError> {
    let fail = |message: String| Err(IdentError::LogFile { file: log.source.clone(), message });
    let i_max = drive.parameters.i_max;
    let mut magnitudes: Vec<f64> = log.tau.iter().map(|u| u.abs()).collect();
    magnitudes.sort_by(f64::total_cmp);
    let median = magnitudes[magnitudes.len() / 2];
    if i_max.is_finite() && median > i_max {
        return fail(format!(
            "the current_command column lies beyond the parameter file's limit ±i_max = {i_max} A in more than half \
             its samples (median |u| = {median:.4e} A, largest {:.4e} A): a command logged in mA must be converted \
             to A in the log (no option scales the command); otherwise i_max is not the rig's",
            magnitudes[magnitudes.len() - 1]
        ));
    }
    let Some(current) = &log.current else { return Ok(()) };
    if !long_enough(log) {
        return Ok(());
    }
    // The loop's current from rest, the command applied `s` samples after its row: gain and
    // residual of the logged current against it, at the delay that leaves the least residual.
    let mut best: Option<(f64, f64, usize, f64)> = None;
    for s in 0..=2 * MAX_DELAY {
        let mut sim = furuta_model::LOOP_INITIAL_CURRENT;
        let (mut xx, mut xy, mut yy) = (0.0, 0.0, 0.0);
        for k in 0..log.len() {
            let u = if k >= s { log.tau[k - s] } else { 0.0 };
            let now = if drive.parameters.wc > 0.0 { sim } else { u.clamp(-i_max, i_max) };
            xx += now * now;
            xy += now * current[k];
            yy += current[k] * current[k];
            sim = drive.loop_current(sim, u, log.dt);
        }
        if !(xx > 0.0) {
            continue;
        }
        let gain = xy / xx;
        let ss = (yy - gain * xy).max(0.0);
        if best.is_none_or(|b| ss < b.1) {
            best = Some((gain, ss, s, if yy > 0.0 { xy * xy / (xx * yy) } else { 0.0 }));
        }
    }
    let Some((gain, _, s, explained)) = best else { return Ok(()) };
    let plural = if s == 1 { "" } else { "s" };
    if explained < MIN_EXPLAINED {
        return fail(format!(
            "the current column does not follow the current command: the current the loop drives from the commands \
             explains {:.1} % of its variation (by least squares, best at a delay of {s} sample{plural}; a motor \
             current follows its command to within its noise): check that --current-column (or the --mat selection) \
             names the motor current",
            100.0 * explained
        ));
    }
    if gain <= 0.0 {
        return fail(format!(
            "the current column does not follow the current command: by least squares it is {gain:.3e} times the \
             current the loop drives from the commands (best at a delay of {s} sample{plural}), of the opposite sign; one \
             of them is reversed: the current (--current-scale -1) or the command (negate the current_command \
             column: no option scales it; a positive command turns the arm the way θ0 counts)"
        ));
    }
    if !(1.0 / CURRENT_GAIN_FACTOR..=CURRENT_GAIN_FACTOR).contains(&gain) {
        return fail(format!(
            "the current column is {gain:.3e} times the current the loop drives from the commands (by least squares, \
             best at a delay of {s} sample{plural}), where a current loop tracks its command at a gain of 1: a current \
             logged in mA needs --current-scale 1e-3 (a command logged in mA must be converted to A in the log); \
             check also that --current-column names the motor current"
        ));
    }
    Ok(())
}
