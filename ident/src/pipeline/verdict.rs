//! The last stage, quality and verdict: the rules that judge a fit (the short-horizon
//! prediction, the disturbance torque it needs against the input and the drive's limit), the
//! error of a regression without a physical start, and the [`Fit`] from the last stage's
//! result with the pipeline's notes ([`finish`]).

use furuta_model::{Drive, DriveKind};

use super::sampling::Sampling;
use super::settings::IdentifySettings;
use crate::oe;
use crate::regressor::{Equation, Regression, base_parameters};
use crate::stage::StageResult;
use crate::{Fit, FitQuality, FitStatus, IdentError, Method, ParameterMask, RigLog};
use furuta_model::Parameters;
use nalgebra::DVector;

/// The identification's [`Fit`] from the last stage's result, with the pipeline's `notes`
/// first. Only the output-error stage's correlation is reported: the least-squares ones
/// take the filtered derivatives as exact.
pub(super) fn finish(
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

/// The error for a regression whose result is not physical.
pub(super) fn unphysical(e: furuta_model::ModelError) -> IdentError {
    IdentError::Solver {
        stage: "least squares",
        message: format!(
            "{e}: the regression gives no physical starting point, which usually means the logs are not in the \
             units or layout given (check --degrees, the encoder resolution --lines0/--lines1, --tau-scale, the columns and the angle directions)"
        ),
    }
}

/// Short-horizon prediction error above which the model is said not to fit the logs [1].
const POOR_PREDICTION: f64 = 0.02;

/// The poor-fit reason when even the short-horizon prediction misses the logs: the model cannot
/// follow them, which usually means a wrong unit, column, sign or torque scale, or (`rate`, when
/// the logs are sampled too coarsely) the sample rate; `None` for a fit that follows them.
pub(super) fn poor_prediction(q: &FitQuality, rate: Option<&Sampling>) -> Option<String> {
    let worst = [q.nrmse_theta0_prediction, q.nrmse_theta1_prediction]
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max);
    (worst > POOR_PREDICTION).then(|| {
        let cause = match rate.filter(|r| r.too_coarse()) {
            Some(r) => format!("the likely cause: {}", r.cause()),
            None => "check the log's units (--degrees, the encoder resolution --lines0/--lines1, --tau-scale), its \
                     columns, the angle directions (--reverse-theta0/1) and the torque's sign (--tau-scale -1), and \
                     that θ1 is 0 upright (--theta1-zero-hanging otherwise)"
                .to_string(),
        };
        format!(
            "over {} s the model misses the angles by {:.1} % of their range (above {} %): its numbers are not the \
             rig's; {cause}",
            q.prediction_horizon,
            100.0 * worst,
            100.0 * POOR_PREDICTION
        )
    })
}

/// RMS of the input torque [N·m] over the samples of the logs that are not arm-locked (NaN without any).
pub(super) fn input_rms(logs: &[RigLog]) -> f64 {
    let (mut ss, mut n) = (0.0, 0usize);
    for l in logs.iter().filter(|l| !l.arm_locked) {
        ss += l.tau.iter().map(|t| t * t).sum::<f64>();
        n += l.tau.len();
    }
    if n == 0 { f64::NAN } else { (ss / n as f64).sqrt() }
}

/// The largest torque [N·m] the drive `d` can put on the arm at rest: km·i_max (current) or
/// km·v_max/Rm (voltage); `None` for the torque drive or an unbounded drive.
pub(super) fn torque_limit(d: &Drive) -> Option<f64> {
    let p = &d.parameters;
    let limit = match d.kind {
        DriveKind::Current => p.km * p.i_max,
        DriveKind::Voltage => p.km * p.v_max / p.rm,
        DriveKind::Torque => return None,
    };
    (limit.is_finite() && limit > 0.0).then_some(limit)
}

/// Fraction of the logged input's RMS torque above which the disturbance torque a fit needs
/// makes it a poor fit [1]: the model then explains the motion no better than a random torque
/// of the input's size.
pub const DISTURBANCE_POOR: f64 = 0.5;

/// Fraction of the logged input's RMS torque above which the disturbance torque gets a note [1].
pub const DISTURBANCE_NOTE: f64 = 0.1;

/// Whether the unlogged disturbance torque the output-error fit `result` needed is physical
/// against the logs' input torque RMS `input` [N·m] (the `what` it is, for the message) and
/// the drive's torque limit [N·m]: the reason of a poor fit when it is above
/// [`DISTURBANCE_POOR`] of the input, above the drive's limit, or at the search's end; a note
/// in `notes` above [`DISTURBANCE_NOTE`]; and a note when the fit stopped at its iteration limit.
pub(super) fn judge_disturbance(
    result: &StageResult,
    estimated_noise: bool,
    input: f64,
    limit: Option<f64>,
    what: &str,
    notes: &mut Vec<String>,
) -> Option<String> {
    if result.status == FitStatus::IterationLimit {
        notes.push(
            "the output-error fit stopped at its iteration limit before converging: its numbers are the last \
             iterate, not a result (no parameter file is written); check the pendulum's zero (--theta1-offset auto), \
             the torque's timing (--delay tau=N), the log's units, or fit a longer first horizon (--horizons 0.03,0.3)"
                .into(),
        );
    }
    let sigma = result.noise.map(|n| n.process_torque_std)?;
    // A level the user gave (--process-noise) is not the fit's finding.
    if !(sigma > 0.0) || !estimated_noise {
        return None;
    }
    let checks = "check the pendulum's zero (--theta1-offset, estimated by default), an input delay (--delay tau=N), \
                  the friction law, and the torque's scale (--tau-scale)";
    if sigma >= oe::TORQUE_STD_MAX * 0.99 {
        return Some(format!(
            "the fit needs an unlogged disturbance torque of {sigma:.3e} N·m per sample, the end of its search \
             range ({} N·m): the model does not explain the logs; {checks}",
            oe::TORQUE_STD_MAX
        ));
    }
    if let Some(l) = limit.filter(|&l| sigma > l) {
        return Some(format!(
            "the fit needs an unlogged disturbance torque of {sigma:.3e} N·m per sample, more than the drive can put \
             on the arm ({l:.3e} N·m): the model does not explain the logs; {checks}"
        ));
    }
    if !(input > 0.0 && input.is_finite()) {
        return None;
    }
    let ratio = sigma / input;
    if ratio > DISTURBANCE_POOR {
        return Some(format!(
            "the fit needs an unlogged disturbance torque of {sigma:.3e} N·m per sample, {:.0} % of the logged \
             {what}'s RMS {input:.3e} N·m (above {:.0} %): the model does not explain the logs; {checks}",
            100.0 * ratio,
            100.0 * DISTURBANCE_POOR
        ));
    }
    if ratio > DISTURBANCE_NOTE {
        notes.push(format!(
            "the fit leaves an unlogged disturbance torque of {sigma:.3e} N·m per sample, {:.0} % of the logged \
             {what}'s RMS {input:.3e} N·m: that much of the motion the model does not explain (a real rig's cable or \
             friction law can need a few mN·m; otherwise {checks})",
            100.0 * ratio
        ));
    }
    None
}

/// Whether the output-error stage estimates the disturbance torque's level ([`oe::ProcessNoise::Auto`]).
pub(super) fn auto_noise(settings: &IdentifySettings) -> bool {
    settings.output_error.process_noise == oe::ProcessNoise::Auto
}

/// Share of the drive's limit (v_max, i_max) below which the logged command's RMS excites the
/// rig too little for a poor fit to point at the log's units [1].
pub const WEAK_EXCITATION: f64 = 0.02;

/// Why a poor fit of drive logs is the excitation's fault rather than a slip in the units: the
/// RMS of the logged command (voltage, current command) below [`WEAK_EXCITATION`] of the drive's
/// limit, with how far the arm and the pendulum moved; `None` for torque logs, a drive without a
/// limit, or a command of a larger share.
pub(super) fn weak_excitation(logs: &[RigLog], d: &Drive) -> Option<String> {
    let (limit, name, unit, noun) = match d.kind {
        DriveKind::Voltage => (d.parameters.v_max, "v_max", "V", "voltage"),
        DriveKind::Current => (d.parameters.i_max, "i_max", "A", "current command"),
        DriveKind::Torque => return None,
    };
    let driven: Vec<&RigLog> = logs.iter().filter(|l| !l.arm_locked && l.drive == d.kind).collect();
    let n: usize = driven.iter().map(|l| l.tau.len()).sum();
    if !(limit.is_finite() && limit > 0.0) || n == 0 {
        return None;
    }
    let rms = (driven.iter().flat_map(|l| l.tau.iter()).map(|u| u * u).sum::<f64>() / n as f64).sqrt();
    if rms >= WEAK_EXCITATION * limit {
        return None;
    }
    let range = |x: &[f64]| {
        x.iter().copied().fold(f64::NEG_INFINITY, f64::max) - x.iter().copied().fold(f64::INFINITY, f64::min)
    };
    let moved = |x: fn(&RigLog) -> &[f64]| driven.iter().map(|l| range(x(l))).fold(0.0, f64::max);
    Some(format!(
        "the input excites the rig too little: the {noun}'s RMS is {rms:.3} {unit}, {:.1} % of {name} = {limit} {unit} \
         (the arm moves over {:.3} rad, the pendulum over {:.3} rad): at that size the encoders' steps and the \
         torque the log does not record outweigh what the input does; record a log with a larger command (e.g. `furuta synth` without \
         --amplitude plays 20 % of {name}, `furuta design` the one that identifies best)",
        100.0 * rms / limit,
        moved(|l| &l.theta0),
        moved(|l| &l.theta1),
    ))
}

/// Ratio of the torque log's RMS input to the torque the encoders' quantisation puts into the
/// arm equation below which the input excites the rig too little for a poor fit to point at the
/// log's units [1]. Measured on `furuta synth --amplitude A` logs of Table I (1 kHz, 500 and 1024
/// lines, 1024 × 4 counts): the least squares of 0.2, 0.5 and 1 mN·m explain less than 20 % of
/// the torque (ratios 0.14, 0.35 and 0.69), those of 2, 5 and 50 mN·m converge (1.37, 3.2, 25).
pub const WEAK_TORQUE: f64 = 1.0;

/// Why a poor fit of torque logs is the excitation's fault rather than a slip in the units: the
/// RMS of the logged torque (filtered as the regression's rows) below [`WEAK_TORQUE`] times the
/// torque that the encoders' rounding alone puts into the arm equation at the rig's nominal
/// parameters `known` (the regression's [`Regression::noise`]: the angles' white rounding error
/// of q²/12 through the filter and the differences); `None` without arm rows or a known
/// resolution, or for a larger torque. A unit slip in the angles leaves the torque as large
/// against the encoders' steps as the log recorded it, so it keeps the units hint.
pub(super) fn weak_torque(reg: &Regression, known: &Parameters) -> Option<String> {
    let arm: Vec<usize> = (0..reg.rows()).filter(|&i| reg.equation[i] == Equation::Arm).collect();
    if arm.is_empty() || !(reg.weights[0] > 0.0) {
        return None;
    }
    let m = arm.len() as f64;
    let p = DVector::from_column_slice(&base_parameters(known));
    let quantised = ((p.transpose() * &reg.noise[0] * &p)[(0, 0)] / m).sqrt();
    let rms = (arm.iter().map(|&i| reg.y[i] * reg.y[i]).sum::<f64>() / m).sqrt() / reg.weights[0];
    if !(quantised > 0.0 && quantised.is_finite()) || rms >= WEAK_TORQUE * quantised {
        return None;
    }
    Some(format!(
        "the input excites the rig too little: the torque's RMS is {rms:.3e} N·m, {:.1} times the {quantised:.3e} \
         N·m that the encoders' steps alone put into the arm equation (below {WEAK_TORQUE}): at that size the \
         encoders' steps outweigh what the input does; record a log with a larger torque (e.g. `furuta synth` \
         without --amplitude plays 0.05 N·m, `furuta design` the one that identifies best), or check that \
         --tau-scale does not shrink the logged torque",
        rms / quantised
    ))
}
