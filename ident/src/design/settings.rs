//! What a design depends on: the rig's design point, the criterion, the signal's form and band,
//! the optimiser's budget ([`DesignSettings`]), the checks of those settings and the design
//! point read from a fit ([`point_from_fit`]).

use super::limits::{Limits, input_limit_option, input_unit};
use crate::IdentError;
use crate::crb::DriveBound;
use crate::synth::SynthSettings;
use core::f64::consts::PI;
use furuta_model::{Drive, DriveKind, Excitation, ParameterId, Parameters, Pulse};

/// The parameters `furuta identify` fits by default, the free parameters of a design.
pub const DEFAULT_FREE: [ParameterId; 7] = {
    use ParameterId::*;
    [I0, J1, L1, B0, Fc0, B1, Fc1]
};

/// The rig a design is for: its parameters and noise levels.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignPoint {
    /// The rig's parameters (an estimate).
    pub parameters: Parameters,
    /// Arm encoder lines per revolution (×4 decoded) [1].
    pub lines0: u32,
    /// Pendulum encoder lines per revolution (×4 decoded) [1].
    pub lines1: u32,
    /// Standard deviation σ_τ of the unlogged torque noise per sample [N·m].
    pub torque_noise: f64,
    /// The rig's drive: [`Drive::TORQUE`], or a current or voltage drive whose command the
    /// design is (a motor's inductance Lm must be 0: the estimator's quasi-static motor).
    pub drive: Drive,
}

impl DesignPoint {
    /// A torque-drive rig of `parameters` with ×4 encoders of 500 and 1024 lines (`furuta
    /// synth`'s) and 1 mN·m of torque noise: `furuta design`'s design point where nothing else is
    /// given.
    pub fn torque_rig(parameters: Parameters) -> Self {
        DesignPoint { parameters, lines0: 500, lines1: 1024, torque_noise: 1e-3, drive: Drive::TORQUE }
    }
}

/// The drive parameters a rig with a drive of `kind` uses (none for the torque drive) but the
/// inductance (a design holds the motor quasi-static), in table order.
pub fn drive_parameter_ids(kind: DriveKind) -> Vec<furuta_model::DriveParameterId> {
    furuta_model::DRIVE_PARAMETERS
        .iter()
        .filter(|i| i.drives.contains(&kind) && i.id != furuta_model::DriveParameterId::Lm)
        .map(|i| i.id)
        .collect()
}

/// What a design minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Criterion {
    /// log det of the targets' relative covariance.
    D,
    /// Sum of the targets' relative variances.
    A,
}

impl Criterion {
    /// Its name on the command line and in the JSON: `d` or `a`.
    pub fn name(self) -> &'static str {
        match self {
            Criterion::D => "d",
            Criterion::A => "a",
        }
    }
}

/// The form of the designed signal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SignalKind {
    /// A multisine, sampled at the log's rate.
    Multisine,
    /// The multisine sampled at the start of each hold period and held over it.
    Steps {
        /// Hold period [s].
        hold: f64,
    },
}

/// Everything a design depends on.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignSettings {
    /// The rig.
    pub point: DesignPoint,
    /// Length of the log [s].
    pub duration: f64,
    /// Sample rate of the log [Hz].
    pub sample_rate: f64,
    /// The rig's limits.
    pub limits: Limits,
    /// The parameters to learn best; the other [`DesignSettings::free`] ones are nuisance.
    pub targets: Vec<ParameterId>,
    /// The parameters the log will be fitted for (the targets among them).
    pub free: Vec<ParameterId>,
    /// What is minimised.
    pub criterion: Criterion,
    /// Form of the signal.
    pub signal: SignalKind,
    /// Lowest frequency f_min of the signal's band [Hz].
    pub f_min: f64,
    /// Highest frequency f_max of the band [Hz].
    pub f_max: f64,
    /// Number of sines in the band [1].
    pub count: usize,
    /// Seed of the optimiser.
    pub seed: u64,
    /// Evaluations of the criterion the optimiser may spend [1].
    pub evaluations: usize,
    /// Largest fraction of the samples at which the simulated arm may be held by its friction
    /// (|θ̇0| < [`HELD_SPEED`](super::limits::HELD_SPEED)·ε) [1], or none. A candidate above it
    /// is penalised in the optimiser's score (by `HELD_PENALTY` per unit of relative excess), so
    /// the design keeps the arm moving where the estimator can use it.
    pub max_held: Option<f64>,
}

impl DesignSettings {
    /// The design of `duration` [s] at `sample_rate` [Hz] at `point` within `limits`: targets
    /// b1 and fc1, D-optimal, a multisine of 20 sines in 0.2–4 Hz (the band and count of
    /// `furuta synth`'s default multisine), seed 1, 150 evaluations, no held-arm limit.
    pub fn new(point: DesignPoint, duration: f64, sample_rate: f64, limits: Limits) -> Self {
        Self {
            duration,
            sample_rate,
            limits,
            targets: vec![ParameterId::B1, ParameterId::Fc1],
            free: DEFAULT_FREE.to_vec(),
            criterion: Criterion::D,
            signal: SignalKind::Multisine,
            f_min: 0.2,
            f_max: 4.0,
            count: 20,
            seed: 1,
            evaluations: 150,
            max_held: None,
            point,
        }
    }

    /// The synthetic log of the design point driven by `excitation` (seed `seed`, the
    /// design point's encoders and torque noise).
    pub fn synth(&self, excitation: Excitation, seed: u64) -> SynthSettings {
        SynthSettings {
            parameters: self.point.parameters,
            excitation,
            duration: self.duration,
            sample_rate: self.sample_rate,
            cpr0: Some(self.point.lines0),
            cpr1: Some(self.point.lines1),
            torque_noise: self.point.torque_noise,
            seed,
            initial_state: [0.0, 0.0, PI, 0.0],
            arm_locked: false,
            ..SynthSettings::default()
        }
    }

    /// The drive of the design point's bound: its drive and the drive parameters a fit of its
    /// log frees (a log without a current column).
    pub fn drive_bound(&self) -> DriveBound {
        let d = self.point.drive;
        DriveBound { drive: d, free: crate::drive_fit::default_free(d.kind, false, d.has_current_loop()) }
    }

    /// The paper's pulse on this rig: 0.17 N·m for 0.2 s, for a drive the command that gives
    /// that torque at rest (0.17/km A, or 0.17·Rm/km V).
    pub fn paper_pulse(&self) -> Pulse {
        let d = &self.point.drive.parameters;
        let amplitude = match self.point.drive.kind {
            DriveKind::Torque => Pulse::PAPER.amplitude,
            DriveKind::Current => Pulse::PAPER.amplitude / d.km,
            DriveKind::Voltage => Pulse::PAPER.amplitude * d.rm / d.km,
        };
        Pulse { amplitude, ..Pulse::PAPER }
    }
}

/// Checks the settings, naming the command-line option of a bad one.
pub(super) fn check(s: &DesignSettings) -> Result<(), IdentError> {
    let bad = |name: &str, message: String| Err(IdentError::InvalidOption { name: name.into(), message });
    s.point.parameters.validate()?;
    let drive = &s.point.drive;
    drive.validate_with_loop()?;
    let kind = drive.kind;
    let l = &s.limits;
    if !(l.max_input.is_finite() && l.max_input > 0.0) {
        return bad(
            input_limit_option(kind),
            format!("{} {} is not a positive {}", l.max_input, input_unit(kind), kind.input_name().replace('_', " ")),
        );
    }
    if !(l.max_arm_speed.is_finite() && l.max_arm_speed > 0.0) {
        return bad("max-arm-speed", format!("{} rad/s is not a positive speed", l.max_arm_speed));
    }
    if !(l.arm_range[0].is_finite() && l.arm_range[1].is_finite() && l.arm_range[0] < 0.0 && l.arm_range[1] > 0.0) {
        return bad(
            "arm-range",
            format!(
                "{},{} rad must be MIN,MAX with MIN < 0 < MAX (the arm starts at 0)",
                l.arm_range[0], l.arm_range[1]
            ),
        );
    }
    if !(s.point.torque_noise.is_finite() && s.point.torque_noise >= 0.0) {
        return bad("torque-noise", format!("{} N·m is not a standard deviation", s.point.torque_noise));
    }
    if s.point.lines0 == 0 || s.point.lines1 == 0 {
        return bad(
            "params",
            format!(
                "encoders of {} and {} lines: a design needs the encoders' quantisation, at least 1 line per \
                 revolution (cpr0, cpr1)",
                s.point.lines0, s.point.lines1
            ),
        );
    }
    if !(s.f_min.is_finite() && s.f_min > 0.0) {
        return bad("f-min", format!("{} Hz is not a positive frequency", s.f_min));
    }
    if !(s.f_max.is_finite() && s.f_max > s.f_min) {
        return bad("f-max", format!("{} Hz must be above f-min ({} Hz)", s.f_max, s.f_min));
    }
    if s.f_max > 0.5 * s.sample_rate {
        return bad("f-max", format!("{} Hz is above half the sample rate ({} Hz)", s.f_max, s.sample_rate));
    }
    if s.count == 0 || s.count > 200 {
        return bad("count", format!("{} sines: a design takes 1 to 200", s.count));
    }
    if let SignalKind::Steps { hold } = s.signal {
        if !(hold.is_finite() && hold * s.sample_rate >= 1.0 - 1e-9 && hold < s.duration) {
            return bad(
                "hold",
                format!("{hold} s is not a hold period from one sample (1/{} s) to the log's length", s.sample_rate),
            );
        }
    }
    if let Some(m) = s.max_held {
        if !(m.is_finite() && (0.0..=1.0).contains(&m)) {
            return bad("max-held", format!("{m} is not a fraction of the samples (0 to 1)"));
        }
    }
    if s.evaluations == 0 {
        return bad("evaluations", "a design needs at least one evaluation".into());
    }
    if s.targets.is_empty() {
        return bad("target", "a design needs at least one target parameter".into());
    }
    for (i, id) in s.targets.iter().enumerate() {
        if s.targets[..i].contains(id) {
            return bad("target", format!("{id} is named twice"));
        }
        if !s.free.contains(id) {
            return bad("target", format!("{id} is not among the free parameters"));
        }
        if s.criterion == Criterion::A && s.point.parameters[*id] == 0.0 {
            return bad(
                "target",
                format!(
                    "{id} = 0 at the design point: the A-optimal criterion sums relative variances (use \
                     --criterion d, or a design point with {id} > 0)"
                ),
            );
        }
    }
    Ok(())
}

/// The sample times k/rate [s] of a log of `duration` [s] at `rate` [Hz], as many as the
/// synthetic rig records (t_k ≤ duration).
pub(super) fn sample_times(s: &DesignSettings) -> Result<Vec<f64>, IdentError> {
    let bad = |name: &str, message: String| Err(IdentError::InvalidOption { name: name.into(), message });
    if !(s.duration.is_finite() && s.duration > 0.0) {
        return bad("duration", format!("{} s is not a positive duration", s.duration));
    }
    if !(s.sample_rate.is_finite() && s.sample_rate > 0.0) {
        return bad("rate", format!("{} Hz is not a positive sample rate", s.sample_rate));
    }
    let samples = s.duration * s.sample_rate;
    if samples > crate::log::MAX_SAMPLES as f64 {
        return bad("duration", format!("{} s at {} Hz: more samples than a log holds", s.duration, s.sample_rate));
    }
    let n = (samples * (1.0 + 1e-12)).floor() as usize + 1;
    if n < 3 {
        return bad("duration", format!("{} s at {} Hz gives fewer than three samples", s.duration, s.sample_rate));
    }
    let h = 1.0 / s.sample_rate;
    Ok((0..n).map(|k| k as f64 * h).collect())
}

/// A design point from the JSON `furuta identify --json` writes: Table I where the fit has no
/// value, the fitted (and fixed) parameter values, the drive's given values (its limits i_max
/// [A], v_max [V], wc [rad/s]) from `drive.parameters`, the torque noise from the fit's
/// `noise.process_torque_std`, and the rig's encoders as the fit recorded them (`encoders`:
/// from the rig's file, the logs' counts or their quantisation). Encoder lines are never
/// guessed from the fit's residuals, which hold more than quantisation: a fit without
/// recorded encoders, or without noise estimates, keeps `fallback`'s (and says so in the
/// second element).
///
/// # Errors
/// [`IdentError::InvalidOption`] (name `from-fit`) for text that is not JSON, has no
/// `parameters` object, names an unknown parameter or holds a value out of its range.
pub fn point_from_fit(text: &str, fallback: &DesignPoint) -> Result<(DesignPoint, Vec<String>), IdentError> {
    let bad = |message: String| IdentError::InvalidOption { name: "from-fit".into(), message };
    let v: serde_json::Value = serde_json::from_str(text).map_err(|e| bad(format!("not JSON: {e}")))?;
    let params = v
        .get("parameters")
        .and_then(|p| p.as_object())
        .ok_or_else(|| bad("no `parameters` object: not a fit written by `furuta identify --json`".into()))?;
    // A drive fit (`drive.kind` current or voltage) holds the drive's km, Rm or wc beside the
    // model's parameters; its command limit is not in the fit.
    let kind_name = v.get("drive").and_then(|d| d.get("kind")).and_then(serde_json::Value::as_str);
    let mut drive = match kind_name.map(|k| (k, DriveKind::from_name(k))) {
        None | Some((_, Some(DriveKind::Torque))) => Drive::TORQUE,
        Some((_, Some(kind))) => Drive { kind, parameters: furuta_model::DriveParameters::DEFAULT },
        Some((k, None)) => return Err(bad(format!("drive.kind `{k}` is not a drive (torque, current or voltage)"))),
    };
    let mut p = furuta_model::table1();
    for (name, entry) in params {
        let Some(value) = entry.get("value").and_then(serde_json::Value::as_f64) else { continue };
        if [crate::pipeline::VOLTAGE_GAIN, crate::pipeline::ARM_DAMPING].contains(&name.as_str()) {
            continue;
        }
        match furuta_model::DriveParameterId::from_name(name) {
            Some(id) if drive.kind != DriveKind::Torque => {
                let info = id.info();
                if !(value.is_finite() && (value > 0.0 || info.min_inclusive && value == 0.0 || info.signed)) {
                    return Err(bad(format!("parameters.{name}: {value} {} is out of its range", id.info().unit)));
                }
                drive.parameters[id] = value;
            }
            _ => p.set(name, value).map_err(|e| bad(format!("parameters.{name}: {e}")))?,
        }
    }
    let value_of = |name: &str| params.get(name).and_then(|e| e.get("value")).and_then(serde_json::Value::as_f64);
    // A voltage log without a current determines km/Rm and b0 + km²/Rm, not Rm and b0 apart: its
    // fit gives those two, with km the given one.
    let mut derived = Vec::new();
    if drive.kind == DriveKind::Voltage && value_of("Rm").is_none() {
        if let (Some(km), Some(gain)) = (value_of("km"), value_of(crate::pipeline::VOLTAGE_GAIN)) {
            if km > 0.0 && gain > 0.0 {
                drive.parameters.rm = km / gain;
                derived.push(furuta_model::DriveParameterId::Rm);
                if let (None, Some(damping)) = (value_of("b0"), value_of(crate::pipeline::ARM_DAMPING)) {
                    p.b0 = (damping - km * gain).max(0.0);
                }
            }
        }
    }
    // The drive's values the fit did not estimate (its limits, the loop's bandwidth) as the
    // rig's file gave them to the fit.
    let given = |name: &str| {
        v.get("drive")
            .and_then(|d| d.get("parameters"))
            .and_then(|p| p.get(name))
            .and_then(|e| e.get("value"))
            .and_then(serde_json::Value::as_f64)
    };
    for id in drive_parameter_ids(drive.kind) {
        if value_of(id.name()).is_some() || derived.contains(&id) {
            continue;
        }
        if let Some(value) = given(id.name()) {
            if !(value > 0.0 || id.info().min_inclusive && value == 0.0 || id.info().signed && value.is_finite()) {
                return Err(bad(format!(
                    "drive.parameters.{}: {value} {} is out of its range",
                    id.name(),
                    id.info().unit
                )));
            }
            drive.parameters[id] = value;
            continue;
        }
        match id.info().default {
            Some(d) => drive.parameters[id] = d,
            None => {
                return Err(bad(format!(
                    "a {} drive's fit without a value of {}: not a fit written by `furuta identify --json`",
                    drive.kind,
                    id.name()
                )));
            }
        }
    }
    let mut notes = Vec::new();
    let mut point = DesignPoint { parameters: p, drive, ..fallback.clone() };
    let noise = v.get("noise").filter(|n| n.is_object());
    let field = |key: &str| noise.and_then(|n| n.get(key)).and_then(serde_json::Value::as_f64);
    match field("process_torque_std") {
        Some(tau) if tau.is_finite() && tau >= 0.0 => {
            point.torque_noise = tau;
            notes.push(format!("design point from the fit: torque noise {tau:.3e} N·m"));
        }
        Some(tau) => return Err(bad(format!("noise.process_torque_std {tau} N·m is not a standard deviation"))),
        None => notes.push(format!("the fit has no noise estimates: torque noise {} N·m", point.torque_noise)),
    }
    let encoders = v.get("encoders").filter(|e| e.is_object());
    let mut told = Vec::new();
    for j in 0..2 {
        let lines = encoders.and_then(|e| e.get(format!("lines{j}"))).and_then(serde_json::Value::as_u64);
        let source = encoders.and_then(|e| e.get(format!("source{j}"))).and_then(serde_json::Value::as_str);
        let slot = if j == 0 { &mut point.lines0 } else { &mut point.lines1 };
        match lines {
            Some(n) if (1..=u64::from(u32::MAX)).contains(&n) => {
                *slot = n as u32;
                told.push(format!("{} {n} lines (from the {})", ["arm", "pendulum"][j], source.unwrap_or("fit")));
            }
            Some(n) => return Err(bad(format!("encoders.lines{j}: {n} is not an encoder's line count"))),
            None => told.push(format!(
                "{} {} lines (assumed: the fit records no encoder; give --params with cpr{j})",
                ["arm", "pendulum"][j],
                *slot
            )),
        }
    }
    notes.push(format!("encoders: {}", told.join(", ")));
    Ok((point, notes))
}
