//! What a rig's parameter file says of its logs that the logs do not, and the rig as a fit
//! reports it beside its parameters (shared by `furuta identify`, `furuta validate` and the
//! Python package).

use crate::RigLog;
use crate::pipeline::IdentifySettings;

/// The rig beside its parameters as the fit reports it: each encoder's lines from the rig's
/// file (`cpr0`, `cpr1`), else as the logs state them (angles in counts), else from the
/// quantisation of the logged angles; the drive as the file gives it.
pub fn rig_record(file: Option<&furuta_model::ParameterFile>, logs: &[RigLog]) -> crate::RigRecord {
    use crate::quantisation::{encoder_lines, infer_resolution};
    use crate::{EncoderLines, LinesSource};
    let lines_of = |q: f64| {
        let lines = encoder_lines(q);
        (lines.is_finite() && lines >= 1.0 && (lines - lines.round()).abs() < 1e-6 * lines)
            .then(|| lines.round().min(f64::from(u32::MAX)) as u32)
    };
    let encoder = |j: usize| {
        if let Some(lines) = file.and_then(|f| f.cpr[j]).and_then(|c| u32::try_from(c).ok()) {
            return Some(EncoderLines { lines, source: LinesSource::ParameterFile });
        }
        let logged = |l: &RigLog| if j == 0 { l.resolution0 } else { l.resolution1 };
        if let Some(lines) = logs.iter().find_map(logged).and_then(lines_of) {
            return Some(EncoderLines { lines, source: LinesSource::Log });
        }
        logs.iter()
            .filter(|l| j == 1 || !l.arm_locked)
            .find_map(|l| infer_resolution(if j == 0 { &l.theta0 } else { &l.theta1 }))
            .and_then(lines_of)
            .map(|lines| EncoderLines { lines, source: LinesSource::Quantisation })
    };
    crate::RigRecord { encoders: [encoder(0), encoder(1)], given_drive: file.map(|f| f.drive) }
}

/// What the rig's file says of its logs that the logs do not: the encoders' resolution
/// (`cpr0`, `cpr1`) of a log whose angles carry none, and the logger's delays (`input_delay`,
/// `current_delay`) where `--delay` gives none.
pub fn apply_rig_file(f: &furuta_model::ParameterFile, logs: &mut [RigLog], settings: &mut IdentifySettings) {
    with_file_encoders(f, logs);
    if settings.delays.is_none() && f.delays.is_given() {
        settings.delays = Some(crate::drive_fit::Delays::from(f.delays));
    }
}

/// Each log's encoder resolutions where its angles carry none: the rig's file's `cpr0`, `cpr1`
/// (shared by `furuta identify` and `furuta validate`).
pub fn with_file_encoders(f: &furuta_model::ParameterFile, logs: &mut [RigLog]) {
    let step = |cpr: Option<i32>| cpr.map(|c| crate::quantisation::encoder_resolution(f64::from(c)));
    for log in logs.iter_mut() {
        log.resolution0 = log.resolution0.or(step(f.cpr[0]));
        log.resolution1 = log.resolution1.or(step(f.cpr[1]));
    }
}
