//! Experiment design: the input signal that identifies a rig's chosen parameters best
//! within the rig's limits.
//!
//! # Criterion
//! At a design point (the rig's parameters, its encoders and its torque noise) the
//! Cramér–Rao bound of the free parameters ([`crate::crb`]) for a candidate signal is the
//! covariance C an efficient estimator reaches on a log driven by it. The other free
//! parameters and the log's initial state are nuisance: the criterion is computed from the
//! targets' block C_TT of the whole inverse information, so it is the information on the
//! targets that is left once the nuisance parameters are estimated too:
//!
//! - D-optimal ([`Criterion::D`]): log det of C_TT in relative units, C_ij/(θ_i θ_j) (a
//!   parameter at 0 in its own unit), the log volume of the targets' confidence ellipsoid;
//! - A-optimal ([`Criterion::A`]): Σ C_ii/θ_i², the sum of the targets' relative variances.
//!
//! # Signal
//! A multisine Σ a_k sin(2π f_k t + φ_k) over `count` frequencies evenly spaced in a band
//! (those of [`Excitation::Multisine`]), its amplitudes a_k and phases φ_k free, or
//! ([`SignalKind::Steps`]) the same sum sampled at the start of each hold period and held
//! there: a piecewise-constant signal at that period. The signal's overall scale is not a
//! free parameter: each candidate shape is scaled to the largest amplitude within the
//! limits.
//!
//! # Limits
//! The limits hold on the simulated response (the noise-free simulation of the design
//! point, from rest hanging): peak input ≤ `max_input`, |θ̇0| ≤ `max_arm_speed`, θ0 in
//! `arm_range`, and with `keep_hanging` the pendulum short of the upright (|θ1 − π| < π).
//! The response limits are met with the margin [`LIMIT_MARGIN`], so that the unlogged torque
//! noise of a real or synthetic log does not carry the response over them. A candidate is
//! simulated at the peak input allowed, then scaled down (and back up, bisecting) until the
//! response keeps the limits.
//!
//! # Optimiser
//! A seeded (1+1) evolution strategy on the log-amplitudes and phases (Rechenberg's 1/5
//! success rule for its step), from the best of the Schroeder-phased flat multisine of the
//! band and one probe per frequency (most of the power on it), so the design is never worse
//! than the flat multisine at the limits. Each evaluation is one to a few simulations and
//! one Cramér–Rao bound, so it is derivative-free on a modest number (2·count) of signal
//! parameters.
//!
//! # Drive rigs
//! For a rig with a current or voltage drive ([`DesignPoint::drive`]) the signal is the drive's
//! command (current command [A] or voltage [V]) and `max_input` limits it; the torque on the
//! arm is the drive's at the command and the arm rate, plus the unlogged torque noise. The bound
//! is that of the drive log (`crate::crb::bound_with_drive`), with the drive parameters
//! `furuta identify` fits on a log without a current column ([`crate::drive_fit::default_free`])
//! as nuisance.
//!
//! # Comparisons
//! The design is reported beside three signals of the same log length at the same design point:
//! the band's flat multisine at the designed signal's RMS (shapes compared at equal power; where
//! the limits bind, its response may break them, and the report says which), the same flat
//! multisine at the largest RMS whose response keeps the limits (what the rig can play without a
//! design), and the paper's pulse.

mod report;

pub use report::{json, table};

use crate::IdentError;
use crate::crb::{CramerRao, DriveBound, bound_with_drive};
use crate::synth::{Gaussian, SynthSettings, Truth};
use core::f64::consts::PI;
use furuta_model::state::{OMEGA0, THETA0, THETA1};
use furuta_model::{
    Drive, DriveKind, Excitation, ParameterId, Parameters, Pulse, State, Tolerances, simulate_with_drive,
};

/// Fraction of the response limits (arm speed, arm range, pendulum swing) a design uses [1].
pub const LIMIT_MARGIN: f64 = 0.9;

/// The arm counts as held by its Coulomb friction below this multiple of the friction law's
/// velocity scale ε, |θ̇0| < `HELD_SPEED`·ε [1]: there fc0·tanh(θ̇0/ε) is far from its
/// saturation and the arm sticks and slips. Its encoder then shows the same count over many
/// samples (at 2ε = 0.02 rad/s a 500-line encoder's step of 3.1 mrad takes 157 ms), so the
/// quantisation error is one error held over them, where the bound counts a new error of
/// variance Δ²/12 at every sample and so overstates what those samples tell (the estimator
/// weighs such a run as at most [`crate::oe::RUN_SAMPLES`] samples).
pub const HELD_SPEED: f64 = 2.0;

/// Weight of the held-arm limit's penalty in the criterion [1 per unit of relative excess]:
/// a candidate held at 10 % more samples than `max_held` scores as if its targets' covariance
/// volume were e^1 larger, so the optimiser leaves a start that breaks the limit.
const HELD_PENALTY: f64 = 10.0;

/// Integrator tolerance of the responses a design simulates (relative and absolute).
pub const RESPONSE_TOLERANCE: f64 = 1e-9;

/// Length of the raised-cosine fade-in of a designed signal [s] (a quarter of a shorter
/// log): the arm then starts without the drift an abrupt start gives it.
const FADE_IN: f64 = 1.0;

/// A scale within this factor of the largest that keeps the limits is taken [1].
const SCALE_ROOM: f64 = 1.05;

/// Most simulations spent on scaling one candidate to the limits [1].
const SCALE_STEPS: usize = 6;

/// Log-amplitude of the one frequency a probe of the optimiser's start stresses (the others
/// at 0): ln 10, most of the power on it when the band has up to 20 sines [1].
const PROBE_LOG_AMPLITUDE: f64 = core::f64::consts::LN_10;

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

/// The unit of the input of a rig with a drive of `kind`, for reports: N·m (where
/// [`DriveKind::input_unit`] spells FMI's N.m), A or V.
pub fn input_unit(kind: DriveKind) -> &'static str {
    if kind == DriveKind::Torque { "N·m" } else { kind.input_unit() }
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

/// The command-line option that limits the input of a rig with a drive of `kind`:
/// `max-torque` (the torque drive) or `max-command` (a drive's current command or voltage).
pub fn input_limit_option(kind: DriveKind) -> &'static str {
    if kind == DriveKind::Torque { "max-torque" } else { "max-command" }
}

/// The rig's limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Largest input magnitude |u|: the torque [N·m], or a drive's current command [A] or
    /// voltage [V].
    pub max_input: f64,
    /// Largest arm speed |θ̇0| [rad/s].
    pub max_arm_speed: f64,
    /// The arm's range [θ0 min, θ0 max] [rad], around its start at 0.
    pub arm_range: [f64; 2],
    /// Keep the pendulum from swinging over the top (|θ1 − π| < π).
    pub keep_hanging: bool,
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
    /// (|θ̇0| < [`HELD_SPEED`]·ε) [1], or none. A candidate above it is penalised in the
    /// optimiser's score (by `HELD_PENALTY` per unit of relative excess), so the design keeps
    /// the arm moving where the estimator can use it.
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

/// The extremes of a simulated response.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reached {
    /// Largest input magnitude [N·m, or the drive's A or V].
    pub peak_input: f64,
    /// Root-mean-square input over the log's samples [N·m, or the drive's A or V].
    pub rms_input: f64,
    /// Largest arm speed |θ̇0| [rad/s].
    pub peak_arm_speed: f64,
    /// Smallest and largest arm angle θ0 [rad].
    pub arm: [f64; 2],
    /// Largest swing of the pendulum from hanging, |θ1 − π| [rad].
    pub peak_swing: f64,
    /// Whether the pendulum went over the top (|θ1 − π| ≥ π at a sample).
    pub over_the_top: bool,
    /// Fraction of the samples at which the arm is held by its friction, |θ̇0| below the
    /// speed given to [`Reached::of`] [1].
    pub held: f64,
}

impl Reached {
    /// The extremes of the states `x` and the inputs `u` [N·m, A or V] (one per sample, or one fewer),
    /// the arm counted as held below `held_speed` [rad/s].
    pub fn of(x: &[State], u: &[f64], held_speed: f64) -> Self {
        let peak_input = u.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let rms_input = if u.is_empty() { 0.0 } else { (u.iter().map(|v| v * v).sum::<f64>() / u.len() as f64).sqrt() };
        let mut r = Reached {
            peak_input,
            rms_input,
            peak_arm_speed: 0.0,
            arm: [f64::INFINITY, f64::NEG_INFINITY],
            peak_swing: 0.0,
            over_the_top: false,
            held: 0.0,
        };
        let mut held = 0usize;
        for s in x {
            held += usize::from(s[OMEGA0].abs() < held_speed);
            r.peak_arm_speed = r.peak_arm_speed.max(s[OMEGA0].abs());
            r.arm = [r.arm[0].min(s[THETA0]), r.arm[1].max(s[THETA0])];
            r.peak_swing = r.peak_swing.max((s[THETA1] - PI).abs());
        }
        r.over_the_top = r.peak_swing >= PI;
        r.held = if x.is_empty() { 0.0 } else { held as f64 / x.len() as f64 };
        r
    }

    /// The limits `limits` of a rig with a drive of `kind` this response breaks, in words
    /// (none: it keeps them all).
    pub fn violations(&self, limits: &Limits, kind: DriveKind) -> Vec<String> {
        let mut v = Vec::new();
        if self.peak_input > limits.max_input * (1.0 + 1e-12) {
            v.push(format!(
                "peak input {:.4} {} above --{} {}",
                self.peak_input,
                input_unit(kind),
                input_limit_option(kind),
                limits.max_input
            ));
        }
        if self.peak_arm_speed > limits.max_arm_speed {
            v.push(format!(
                "arm speed {:.3} rad/s above --max-arm-speed {}",
                self.peak_arm_speed, limits.max_arm_speed
            ));
        }
        if self.arm[0] < limits.arm_range[0] || self.arm[1] > limits.arm_range[1] {
            v.push(format!(
                "arm angle [{:.3}, {:.3}] rad outside --arm-range {},{}",
                self.arm[0], self.arm[1], limits.arm_range[0], limits.arm_range[1]
            ));
        }
        if limits.keep_hanging && self.over_the_top {
            v.push("the pendulum went over the top (--keep-hanging)".into());
        }
        v
    }

    /// The held-arm limit `max_held` [1] this response breaks, in words (none: it keeps it).
    pub fn held_violation(&self, max_held: Option<f64>) -> Option<String> {
        max_held.filter(|&m| self.held > m).map(|m| {
            format!(
                "arm held (|θ̇0| < {HELD_SPEED} ε) at {:.1} % of the samples, above --max-held {m}",
                100.0 * self.held
            )
        })
    }

    /// min over the response limits of limit·margin / reached: ≥ 1 when the response keeps
    /// `margin` [1] of every limit.
    fn room(&self, limits: &Limits, margin: f64) -> f64 {
        let ratio = |limit: f64, reached: f64| if reached > 0.0 { margin * limit / reached } else { f64::INFINITY };
        let mut r = ratio(limits.max_arm_speed, self.peak_arm_speed);
        r = r.min(ratio(limits.arm_range[1], self.arm[1].max(0.0)));
        r = r.min(ratio(-limits.arm_range[0], (-self.arm[0]).max(0.0)));
        if limits.keep_hanging {
            r = r.min(ratio(PI, self.peak_swing));
        }
        r
    }
}

/// One signal's predicted accuracy at the design point.
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    /// What the signal is, in words.
    pub name: String,
    /// The signal.
    pub excitation: Excitation,
    /// The extremes of its noise-free response.
    pub reached: Reached,
    /// The Cramér–Rao bound of the free parameters ([`DesignSettings::free`] order) [their
    /// units], or why the log does not determine them.
    pub std: Result<Vec<f64>, String>,
    /// The criterion's value (lower is better), when the bound exists.
    pub criterion: Option<f64>,
}

/// A designed signal and its comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    /// The settings it was designed with.
    pub settings: DesignSettings,
    /// The signal's sample times t_k = k/rate [s].
    pub t: Vec<f64>,
    /// The signal u_k [N·m, or the drive's A or V] held over [t_k, t_k+1).
    pub u: Vec<f64>,
    /// The designed signal.
    pub designed: Prediction,
    /// The Schroeder-phased flat multisine of the band at the designed signal's RMS.
    pub default_multisine: Prediction,
    /// The same flat multisine at the largest RMS whose response keeps the limits (with the
    /// margin [`LIMIT_MARGIN`]): what the rig can play without a design, where the limits bind
    /// the flat multisine of the designed signal's RMS may break them. None when no amplitude
    /// of it keeps them.
    pub limited_multisine: Option<Prediction>,
    /// The paper's pulse (0.17 N·m for 0.2 s, [`DesignSettings::paper_pulse`]) over a log of
    /// the same length.
    pub paper_pulse: Prediction,
    /// The designed multisine (for steps: the one sampled at each hold), one (f_k [Hz],
    /// amplitude a_k [N·m, A or V], phase φ_k [rad]) per sine: Σ a_k sin(2π f_k t + φ_k), faded in over
    /// the first second (a quarter of a shorter log) by a raised cosine.
    pub sines: Vec<[f64; 3]>,
    /// Evaluations of the criterion spent [1].
    pub evaluations: usize,
    /// Remarks on the design (limits that bound it, fallbacks).
    pub notes: Vec<String>,
}

impl Design {
    /// The signal as CSV, `t,tau` (`t,current_command`, `t,voltage` for a drive): each row's
    /// input held until the next row (the logs' zero-order-hold convention).
    pub fn to_csv_string(&self) -> String {
        let name = self.settings.point.drive.kind.input_name();
        crate::csv_out::time_series(&["t", name], self.t.iter().zip(&self.u).map(|(&t, &u)| [t, u]))
    }
}

/// Checks the settings, naming the command-line option of a bad one.
fn check(s: &DesignSettings) -> Result<(), IdentError> {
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

/// The candidate signals: unit-RMS shapes from log-amplitudes and phases.
struct Shapes {
    /// The frequencies f_k [Hz].
    f: Vec<f64>,
    /// The sample times [s].
    t: Vec<f64>,
    /// Hold period in samples (1 for a multisine).
    hold: usize,
    /// Length of the fade-in [s]: [`FADE_IN`], or a quarter of a shorter log.
    fade: f64,
}

impl Shapes {
    /// The sines (f_k [Hz], a_k [N·m], φ_k in [0, 2π) [rad]) of the parameters `z` at `scale`
    /// [N·m RMS]: the signal `scale`·[`Shapes::shape`] is their sum, faded in and held.
    fn sines(&self, z: &[f64], scale: f64) -> Vec<[f64; 3]> {
        let k = self.f.len();
        let (_, rms) = self.raw(z);
        let gain = if rms > 0.0 { scale / rms } else { 0.0 };
        (0..k).map(|j| [self.f[j], gain * z[j].exp(), z[k + j].rem_euclid(2.0 * PI)]).collect()
    }

    /// The sum of sines of the parameters `z` (2·count: log-amplitudes, then phases), faded in
    /// and held, at the samples, and its RMS over the samples the log applies (all but the last).
    fn raw(&self, z: &[f64]) -> (Vec<f64>, f64) {
        let k = self.f.len();
        let n = self.t.len();
        let mut u = vec![0.0; n];
        for i in (0..n).step_by(self.hold) {
            let t = self.t[i];
            let fade = if t < self.fade { 0.5 * (1.0 - (PI * t / self.fade).cos()) } else { 1.0 };
            let v: f64 = fade * (0..k).map(|j| z[j].exp() * (2.0 * PI * self.f[j] * t + z[k + j]).sin()).sum::<f64>();
            for slot in u.iter_mut().skip(i).take(self.hold) {
                *slot = v;
            }
        }
        let applied = &u[..n - 1];
        let rms = (applied.iter().map(|v| v * v).sum::<f64>() / applied.len() as f64).sqrt();
        (u, rms)
    }

    /// The shape of the parameters `z` at the samples, scaled to unit RMS over the samples
    /// the log applies.
    fn shape(&self, z: &[f64]) -> Vec<f64> {
        let (mut u, rms) = self.raw(z);
        if rms > 0.0 {
            u.iter_mut().for_each(|v| *v /= rms);
        }
        u
    }
}

/// A candidate evaluated: its samples, response, bound and criterion.
struct Candidate {
    u: Vec<f64>,
    reached: Reached,
    bound: Result<CramerRao, IdentError>,
    criterion: f64,
    /// The criterion with the held-arm limit's penalty: what the optimiser minimises.
    score: f64,
}

/// The design's machinery bound to its settings.
struct Evaluator<'a> {
    s: &'a DesignSettings,
    /// The drive of the bound ([`DesignSettings::drive_bound`]).
    drive: DriveBound,
    simulations: core::cell::Cell<usize>,
    times: Vec<f64>,
    targets: Vec<usize>,
}

impl Evaluator<'_> {
    fn table(&self, u: &[f64]) -> Result<Excitation, IdentError> {
        Excitation::from_table(self.times.clone(), u.to_vec())
            .map_err(|e| IdentError::InvalidOption { name: "signal".into(), message: e.to_string() })
    }

    /// The noise-free response of the design point to `excitation`, from rest hanging, on the
    /// log's sample grid (integrated at tolerance [`RESPONSE_TOLERANCE`]).
    fn respond(&self, excitation: &Excitation) -> Result<(Reached, Truth), IdentError> {
        self.simulations.set(self.simulations.get() + 1);
        let n = self.times.len();
        let h = 1.0 / self.s.sample_rate;
        let tol = Tolerances::uniform(RESPONSE_TOLERANCE)?;
        let p = &self.s.point.parameters;
        let tr =
            simulate_with_drive(p, &self.s.point.drive, [0.0, 0.0, PI, 0.0], excitation, (n - 1) as f64 * h, h, tol)?;
        if tr.x.len() != n {
            return Err(IdentError::Solver {
                stage: "design",
                message: format!("the response has {} samples, the log {n}", tr.x.len()),
            });
        }
        let tau = tr.tau[..n - 1].to_vec();
        let held_speed = HELD_SPEED * self.s.point.parameters.eps;
        Ok((Reached::of(&tr.x, &tau, held_speed), Truth { x: tr.x, tau }))
    }

    /// The bound and criterion of a response to `excitation`.
    fn predict(&self, excitation: &Excitation, truth: &Truth) -> (Result<CramerRao, IdentError>, f64) {
        let settings = self.s.synth(excitation.clone(), 1);
        let bound = bound_with_drive(&[(&settings, truth)], &self.s.free, &self.drive);
        let c = bound.as_ref().map_or(f64::INFINITY, |b| self.criterion(b));
        (bound, c)
    }

    /// The criterion of a bound (lower is better; +∞ where it cannot be evaluated).
    fn criterion(&self, b: &CramerRao) -> f64 {
        let p = &self.s.point.parameters;
        let scale = |i: usize| {
            let v = p[self.s.free[i]].abs();
            if v > 0.0 { v } else { 1.0 }
        };
        let t = &self.targets;
        let value = match self.s.criterion {
            Criterion::A => t.iter().map(|&i| b.covariance[(i, i)] / scale(i).powi(2)).sum(),
            Criterion::D => {
                let block = nalgebra::DMatrix::from_fn(t.len(), t.len(), |a, c| {
                    b.covariance[(t[a], t[c])] / (scale(t[a]) * scale(t[c]))
                });
                match block.cholesky() {
                    Some(ch) => 2.0 * ch.l().diagonal().iter().map(|d| d.ln()).sum::<f64>(),
                    None => f64::INFINITY,
                }
            }
        };
        if value.is_finite() { value } else { f64::INFINITY }
    }

    /// The unit shape `shape` scaled to the largest amplitude within the limits (first tried
    /// at `guess` [N·m RMS], at most the peak input allowed), and its bound.
    fn fit_to_limits(&self, shape: &[f64], guess: f64) -> Result<Option<(f64, Candidate)>, IdentError> {
        let Some((s, reached, truth)) = self.scale_to_limits(shape, guess)? else { return Ok(None) };
        let u: Vec<f64> = shape.iter().map(|v| v * s).collect();
        let (bound, criterion) = self.predict(&self.table(&u)?, &truth);
        let score = criterion + self.held_penalty(&reached);
        Ok(Some((s, Candidate { u, reached, bound, criterion, score })))
    }

    /// The largest scale of the unit shape `shape` found to keep the limits (first tried at
    /// `guess` [N·m RMS], at most the peak input allowed), with its response; none when no
    /// scale tried keeps them.
    fn scale_to_limits(&self, shape: &[f64], guess: f64) -> Result<Option<(f64, Reached, Truth)>, IdentError> {
        let peak = shape[..shape.len() - 1].iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        if peak == 0.0 {
            return Ok(None);
        }
        let s_max = self.s.limits.max_input / peak;
        let mut s = guess.min(s_max);
        let mut good: Option<(f64, Reached, Truth)> = None;
        let mut bad: Option<f64> = None;
        // The response grows about in proportion to the scale: proportional steps, then
        // bisection between the largest scale that keeps the limits and the smallest that
        // does not, to within SCALE_ROOM.
        for _ in 0..SCALE_STEPS {
            let u: Vec<f64> = shape.iter().map(|v| v * s).collect();
            let (reached, truth) = self.respond(&self.table(&u)?)?;
            let room = reached.room(&self.s.limits, LIMIT_MARGIN);
            if room >= 1.0 {
                let at_peak = s >= s_max * (1.0 - 1e-9);
                good = Some((s, reached, truth));
                if at_peak || room < SCALE_ROOM || bad.is_some_and(|b| b < s * SCALE_ROOM) {
                    break;
                }
            } else {
                bad = Some(s);
                if good.as_ref().is_some_and(|g| s < g.0 * SCALE_ROOM) {
                    break;
                }
            }
            let proportional = s * room / SCALE_ROOM.sqrt();
            s = match (good.as_ref().map(|g| g.0), bad) {
                (Some(lo), Some(hi)) => (lo * hi).sqrt(),
                _ => proportional.min(s_max),
            };
        }
        Ok(good)
    }

    /// The prediction of `excitation`, whose response is `reached` and `truth`.
    fn prediction(&self, name: String, excitation: Excitation, reached: Reached, truth: &Truth) -> Prediction {
        let (bound, c) = self.predict(&excitation, truth);
        Prediction { name, excitation, reached, std: std_of(&bound), criterion: bound.is_ok().then_some(c) }
    }

    /// The held-arm limit's penalty of a response [criterion units]: 0 within the limit.
    fn held_penalty(&self, r: &Reached) -> f64 {
        match self.s.max_held {
            Some(m) if r.held > m => HELD_PENALTY * (r.held - m) / m.max(1e-3),
            _ => 0.0,
        }
    }
}

/// The bound's standard errors [their units], or why it does not exist.
fn std_of(b: &Result<CramerRao, IdentError>) -> Result<Vec<f64>, String> {
    b.as_ref().map(|b| b.std.clone()).map_err(|e| e.to_string())
}

/// The sample times k/rate [s] of a log of `duration` [s] at `rate` [Hz], as many as the
/// synthetic rig records (t_k ≤ duration).
fn sample_times(s: &DesignSettings) -> Result<Vec<f64>, IdentError> {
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

/// Designs the signal `settings` asks for and compares it with the band's flat multisine of
/// the same RMS and the paper's pulse.
///
/// # Errors
/// [`IdentError::InvalidOption`] naming the setting (as its command-line option) for bad
/// settings, or when no scale of the starting signal keeps the limits; those of the
/// simulation and [`crate::crb::bound_from_truth`] for the starting signal.
pub fn design(settings: &DesignSettings) -> Result<Design, IdentError> {
    let s = settings;
    let t = sample_times(s)?;
    check(s)?;
    let hold = match s.signal {
        SignalKind::Multisine => 1,
        SignalKind::Steps { hold } => ((hold * s.sample_rate).round() as usize).max(1),
    };
    let k = s.count;
    let f: Vec<f64> = (0..k)
        .map(|j| if k == 1 { s.f_min } else { s.f_min + (s.f_max - s.f_min) * j as f64 / (k - 1) as f64 })
        .collect();
    let shapes = Shapes { f, t: t.clone(), hold, fade: FADE_IN.min(0.25 * s.duration) };
    let targets = s.targets.iter().map(|id| s.free.iter().position(|f| f == id).unwrap_or(0)).collect();
    let ev = Evaluator { s, drive: s.drive_bound(), simulations: core::cell::Cell::new(0), times: t.clone(), targets };
    let unit = input_unit(s.point.drive.kind);
    // The start: the flat multisine with Schroeder phases, as `Excitation::Multisine`.
    let mut z: Vec<f64> =
        (0..2 * k).map(|j| if j < k { 0.0 } else { -PI * ((j - k) * (j - k + 1)) as f64 / k as f64 }).collect();
    let mut notes = Vec::new();
    if s.duration < 1.0 / s.f_min {
        notes.push(format!(
            "the log ({} s) is shorter than the period of the band's lowest sine (1/f-min = {} s): the sines are \
             not resolved; a longer --duration or a higher --f-min gives a sounder design",
            s.duration,
            1.0 / s.f_min
        ));
    }
    let mut guess = f64::INFINITY;
    let (mut scale, mut best) =
        ev.fit_to_limits(&shapes.shape(&z), guess)?.ok_or_else(|| IdentError::InvalidOption {
            name: input_limit_option(s.point.drive.kind).into(),
            message: "no amplitude of the starting multisine keeps the response within the limits".into(),
        })?;
    if let Err(e) = &best.bound {
        return Err(IdentError::InvalidOption {
            name: {
                let r = &best.reached;
                let arm = (r.arm[1] / s.limits.arm_range[1]).max(r.arm[0] / s.limits.arm_range[0]);
                if r.peak_input >= s.limits.max_input * 0.999 {
                    input_limit_option(s.point.drive.kind)
                } else if arm >= r.peak_arm_speed / s.limits.max_arm_speed {
                    "arm-range"
                } else {
                    "max-arm-speed"
                }
            }
            .into(),
            message: format!(
                "within the limits the starting multisine reaches only {:.3e} {unit} peak, arm θ0 in [{:.3e}, \
                 {:.3e}] rad, |θ̇0| ≤ {:.3e} rad/s: too little motion to determine the parameters ({e}); loosen \
                 --{}, --arm-range or --max-arm-speed",
                best.reached.peak_input,
                best.reached.arm[0],
                best.reached.arm[1],
                best.reached.peak_arm_speed,
                input_limit_option(s.point.drive.kind)
            ),
        });
    }
    guess = scale;
    let mut evaluations = 1;
    // Probes: most of the power on one frequency of the band each; the best start wins.
    for j in 0..k {
        if evaluations >= s.evaluations || k == 1 {
            break;
        }
        let mut trial = z.clone();
        trial[j] = PROBE_LOG_AMPLITUDE;
        evaluations += 1;
        if let Some((sc, c)) = ev.fit_to_limits(&shapes.shape(&trial), guess)? {
            if c.score < best.score {
                (z, best, scale, guess) = (trial, c, sc, sc);
            }
        }
    }
    let mut rng = Gaussian::new(s.seed);
    let mut step = 0.3;
    while evaluations < s.evaluations {
        let trial: Vec<f64> =
            z.iter().enumerate().map(|(j, v)| v + step * if j < k { 1.0 } else { PI / 2.0 } * rng.next()).collect();
        evaluations += 1;
        let candidate = ev.fit_to_limits(&shapes.shape(&trial), guess)?;
        match candidate {
            Some((sc, c)) if c.score < best.score => {
                z = trial;
                best = c;
                scale = sc;
                guess = sc;
                step = (step * 1.5_f64).min(1.0);
            }
            _ => step = (step * 0.5_f64.powf(0.25)).max(0.01),
        }
    }
    let sines = shapes.sines(&z, scale);
    notes.push(format!("{} simulations of the response for {evaluations} evaluations", ev.simulations.get()));
    let designed_excitation = ev.table(&best.u)?;
    let room = best.reached.room(&s.limits, 1.0);
    if best.reached.peak_input >= s.limits.max_input * 0.999 {
        notes.push(format!(
            "the peak input bounds the design (--{} {})",
            input_limit_option(s.point.drive.kind),
            s.limits.max_input
        ));
    }
    if room < 1.0 / LIMIT_MARGIN * 1.03 {
        notes.push(format!(
            "the response bounds the design: it uses {:.0} % of its tightest limit (a design uses at most {:.0} %)",
            100.0 / room,
            100.0 * LIMIT_MARGIN
        ));
    }
    if let Some(v) = best.reached.held_violation(s.max_held) {
        notes.push(format!("the design could not keep the held-arm limit: {v}"));
    }
    let designed = Prediction {
        name: match s.signal {
            SignalKind::Multisine => format!("designed multisine, {k} sines in {}–{} Hz", s.f_min, s.f_max),
            SignalKind::Steps { hold } => format!("designed steps, held {hold} s"),
        },
        excitation: designed_excitation,
        reached: best.reached,
        std: std_of(&best.bound),
        criterion: best.bound.is_ok().then_some(best.criterion),
    };
    let compare = |name: String, excitation: Excitation| -> Result<Prediction, IdentError> {
        let (reached, truth) = ev.respond(&excitation)?;
        Ok(ev.prediction(name, excitation, reached, &truth))
    };
    let rms = best.reached.rms_input;
    let default_multisine = compare(
        format!("flat multisine, {k} sines in {}–{} Hz, same RMS", s.f_min, s.f_max),
        Excitation::Multisine { rms, f_min: s.f_min, f_max: s.f_max, count: k },
    )?;
    let pulse = s.paper_pulse();
    let pulse_name = match s.point.drive.kind {
        DriveKind::Torque => "paper's pulse, 0.17 N·m × 0.2 s".to_string(),
        _ => format!("paper's pulse, {:.4} {unit} × 0.2 s (0.17 N·m at rest)", pulse.amplitude),
    };
    let paper_pulse = compare(pulse_name, Excitation::Pulse(pulse))?;
    let limited_multisine = limited_multisine(&ev, &t)?;
    if let (Some(l), Ok(ds)) = (&limited_multisine, &designed.std) {
        // The criterion weighs the targets together, so a design may gain on one target and
        // lose on another against the flat multisine the rig can play: say so, per target.
        for (&id, &i) in s.targets.iter().zip(&ev.targets) {
            if let Some(ls) = l.std.as_ref().ok().and_then(|v| v.get(i)) {
                if *ls < ds[i] {
                    notes.push(format!(
                        "the flat multisine at the limits predicts {id} better than the design ({ls:.3e} against \
                         {:.3e}): the {}-optimal criterion traded it for the other targets; --target {id} designs \
                         for it alone",
                        ds[i],
                        s.criterion.name().to_uppercase()
                    ));
                }
            }
        }
    }
    Ok(Design {
        settings: s.clone(),
        t,
        u: best.u,
        designed,
        default_multisine,
        limited_multisine,
        paper_pulse,
        sines,
        evaluations,
        notes,
    })
}

/// The band's flat multisine ([`Excitation::Multisine`], as `furuta synth --excitation
/// multisine` plays it: sampled at the log's times and held) at the largest RMS whose response
/// keeps the limits, and its prediction; none when no RMS keeps them.
fn limited_multisine(ev: &Evaluator, t: &[f64]) -> Result<Option<Prediction>, IdentError> {
    let s = ev.s;
    let unit = |rms: f64| Excitation::Multisine { rms, f_min: s.f_min, f_max: s.f_max, count: s.count };
    let shape: Vec<f64> = t.iter().map(|&ti| unit(1.0).torque(ti)).collect();
    let Some((mut lo, mut reached, mut truth)) = ev.scale_to_limits(&shape, f64::INFINITY)? else { return Ok(None) };
    // The optimiser's scaling stops within SCALE_ROOM or after SCALE_STEPS simulations, and where
    // the arm sticks and slips the response is far from proportional to the scale: the comparison
    // is scaled further, by bisecting ln scale between the scale found and the peak input allowed,
    // to within 1 %, so that it is not a weaker signal than the rig can play.
    let peak = shape[..shape.len() - 1].iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let mut hi = s.limits.max_input / peak;
    let mut trial = hi;
    while hi > lo * 1.01 {
        let u: Vec<f64> = shape.iter().map(|v| v * trial).collect();
        let (r, tr) = ev.respond(&ev.table(&u)?)?;
        if r.room(&s.limits, LIMIT_MARGIN) >= 1.0 {
            (lo, reached, truth) = (trial, r, tr);
        } else {
            hi = trial;
        }
        trial = (lo * hi).sqrt();
    }
    let name = format!("flat multisine, {} sines in {}–{} Hz, at the limits", s.count, s.f_min, s.f_max);
    Ok(Some(ev.prediction(name, unit(lo), reached, &truth)))
}

/// A design point from the JSON `furuta identify --json` writes: Table I where the fit has no
/// value, the fitted (and fixed) parameter values, the torque noise from the fit's
/// `noise.process_torque_std`, and encoder lines whose quantisation Δ/√12 is the fit's
/// measurement residual (`noise.theta0`, `noise.theta1`). A fit without noise estimates
/// keeps `fallback`'s noise levels (and says so in the second element).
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
                if !(value.is_finite() && value > 0.0 || id.info().min_inclusive && value == 0.0) {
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
    for id in drive_parameter_ids(drive.kind) {
        if value_of(id.name()).is_some() || derived.contains(&id) {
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
    match (field("process_torque_std"), field("theta0"), field("theta1")) {
        (Some(tau), Some(s0), Some(s1)) => {
            if !(tau.is_finite() && tau >= 0.0 && s0.is_finite() && s0 > 0.0 && s1.is_finite() && s1 > 0.0) {
                return Err(bad(format!("noise estimates {tau} N·m, {s0} rad, {s1} rad are not standard deviations")));
            }
            let lines =
                |sigma: f64| (2.0 * PI / (4.0 * sigma * 12f64.sqrt())).round().clamp(1.0, f64::from(u32::MAX)) as u32;
            point.torque_noise = tau;
            point.lines0 = lines(s0);
            point.lines1 = lines(s1);
            notes.push(format!(
                "design point from the fit: torque noise {tau:.3e} N·m; measurement residuals θ0 {s0:.3e} rad, θ1 \
                 {s1:.3e} rad, as the quantisation of {} and {} lines",
                point.lines0, point.lines1
            ));
        }
        _ => notes.push(format!(
            "the fit has no noise estimates: torque noise {} N·m, encoders of {} and {} lines",
            point.torque_noise, point.lines0, point.lines1
        )),
    }
    Ok((point, notes))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::{example_rig, synthesize_with_truth};
    use ParameterId::*;

    fn settings(duration: f64, limits: Limits) -> DesignSettings {
        let point = DesignPoint::torque_rig(example_rig());
        DesignSettings { evaluations: 12, ..DesignSettings::new(point, duration, 1000.0, limits) }
    }

    const LIMITS: Limits = Limits { max_input: 0.1, max_arm_speed: 20.0, arm_range: [-3.0, 3.0], keep_hanging: true };

    #[test]
    fn the_design_keeps_the_limits_in_the_synthetic_rigs_own_simulation_and_beats_its_start() {
        let s = settings(4.0, Limits { arm_range: [-0.5, 1.0], ..LIMITS });
        let d = design(&s).unwrap();
        // The synthetic rig's own integrator (tolerance 1e-11), without noise: the limits hold.
        let exact =
            SynthSettings { cpr0: None, cpr1: None, torque_noise: 0.0, ..s.synth(d.designed.excitation.clone(), 1) };
        let (log, truth) = synthesize_with_truth(&exact).unwrap();
        assert_eq!(log.tau, d.u);
        let r = Reached::of(&truth.x, &log.tau[..log.tau.len() - 1], HELD_SPEED * s.point.parameters.eps);
        assert!(
            r.violations(&s.limits, DriveKind::Torque).is_empty(),
            "{:?}",
            r.violations(&s.limits, DriveKind::Torque)
        );
        assert!(r.arm[0] >= -0.5 * LIMIT_MARGIN - 1e-3 && r.arm[1] <= LIMIT_MARGIN + 1e-3, "{:?}", r.arm);
        assert!(r.peak_input <= 0.1);
        // The criterion, recomputed from the reported bound: log det of the targets' relative covariance.
        let std = d.designed.std.clone().unwrap();
        let b1 = s.free.iter().position(|&id| id == B1).unwrap();
        let fc1 = s.free.iter().position(|&id| id == Fc1).unwrap();
        let bound =
            crate::crb::bound_from_truth(&[(&s.synth(d.designed.excitation.clone(), 1), &truth)], &s.free).unwrap();
        let c = &bound.covariance;
        let (p1, p2) = (s.point.parameters.b1, s.point.parameters.fc1);
        let det = c[(b1, b1)] * c[(fc1, fc1)] / (p1 * p1 * p2 * p2) - (c[(b1, fc1)] / (p1 * p2)).powi(2);
        assert!((det.ln() - d.designed.criterion.unwrap()).abs() < 1e-3, "{} vs {:?}", det.ln(), d.designed.criterion);
        assert!((bound.std[b1] / std[b1] - 1.0).abs() < 1e-3);
        // No worse than the flat multisine it starts from, scaled to the limits (the first evaluation).
        let mut flat = s.clone();
        flat.evaluations = 1;
        let start = design(&flat).unwrap();
        assert!(d.designed.criterion.unwrap() <= start.designed.criterion.unwrap());
        assert_eq!(d.sines.len(), s.count);
    }

    #[test]
    fn the_flat_multisine_at_the_limits_keeps_them_as_the_synthetic_rig_plays_it_and_uses_them() {
        let limits = Limits { arm_range: [-0.5, 1.0], keep_hanging: false, ..LIMITS };
        let s = DesignSettings { evaluations: 2, ..settings(4.0, limits) };
        let d = design(&s).unwrap();
        let l = d.limited_multisine.clone().unwrap();
        let Excitation::Multisine { rms, f_min, f_max, count } = l.excitation else { panic!("{:?}", l.excitation) };
        assert_eq!((f_min, f_max, count), (s.f_min, s.f_max, s.count));
        // `furuta synth --excitation multisine --amplitude RMS` without noise: the same response,
        // within the limits.
        let exact = SynthSettings { cpr0: None, cpr1: None, torque_noise: 0.0, ..s.synth(l.excitation.clone(), 1) };
        let (log, truth) = synthesize_with_truth(&exact).unwrap();
        let r = Reached::of(&truth.x, &log.tau[..log.tau.len() - 1], HELD_SPEED * s.point.parameters.eps);
        assert!(r.violations(&limits, DriveKind::Torque).is_empty(), "{:?}", r.violations(&limits, DriveKind::Torque));
        assert!((r.rms_input - l.reached.rms_input).abs() < 1e-12 && (r.arm[1] - l.reached.arm[1]).abs() < 1e-6);
        // At the limits: its tightest response limit used to within 2 % of the margin, or the
        // peak torque at its limit.
        let used = 1.0 / l.reached.room(&limits, LIMIT_MARGIN);
        assert!(
            used > 0.98 || l.reached.peak_input > 0.99 * limits.max_input,
            "uses {used} of the margin, {rms} N·m RMS"
        );
        assert!(l.std.is_ok() && l.criterion.is_some());
        // The report shows it beside the others, and the JSON under its key.
        assert!(table(&d).contains("flat at limits"));
        let v: serde_json::Value = serde_json::from_str(&json(&d)).unwrap();
        assert_eq!(v["signals"]["limited_multisine"]["reached"]["rms_input"].as_f64(), Some(l.reached.rms_input));
    }

    #[test]
    fn reached_and_violations_follow_the_states() {
        let x = [[0.0, 1.0, PI, 0.0], [-0.4, -21.0, PI + 3.2, 0.0], [2.0, 0.0, PI, 0.0]];
        let r = Reached::of(&x, &[0.05, -0.2], 0.5);
        assert!((r.held - 1.0 / 3.0).abs() < 1e-12, "{}", r.held);
        assert_eq!((r.peak_input, r.peak_arm_speed, r.arm), (0.2, 21.0, [-0.4, 2.0]));
        assert!(r.over_the_top && (r.peak_swing - 3.2).abs() < 1e-12);
        let v = r.violations(&Limits { arm_range: [-0.3, 3.0], ..LIMITS }, DriveKind::Torque);
        assert_eq!(v.len(), 4, "{v:?}");
        assert!(Reached::of(&x[..1], &[0.0], 0.5).violations(&LIMITS, DriveKind::Torque).is_empty());
    }

    #[test]
    fn bad_settings_are_named_as_their_options() {
        let name = |s: DesignSettings| match design(&s) {
            Err(IdentError::InvalidOption { name, .. }) => name,
            other => panic!("{other:?}"),
        };
        let s = settings(2.0, LIMITS);
        assert_eq!(name(DesignSettings { limits: Limits { max_input: 0.0, ..LIMITS }, ..s.clone() }), "max-torque");
        assert_eq!(
            name(DesignSettings { limits: Limits { arm_range: [0.0, 1.0], ..LIMITS }, ..s.clone() }),
            "arm-range"
        );
        assert_eq!(name(DesignSettings { duration: -1.0, ..s.clone() }), "duration");
        assert_eq!(name(DesignSettings { f_max: 0.1, ..s.clone() }), "f-max");
        assert_eq!(name(DesignSettings { signal: SignalKind::Steps { hold: 1e-4 }, ..s.clone() }), "hold");
        assert_eq!(name(DesignSettings { targets: vec![B1, B1], ..s.clone() }), "target");
        assert_eq!(name(DesignSettings { max_held: Some(1.5), ..s.clone() }), "max-held");
        let mut zero = s.clone();
        zero.point.parameters.b1 = 0.0;
        zero.criterion = Criterion::A;
        assert_eq!(name(zero), "target");
    }

    #[test]
    fn a_fits_json_gives_the_design_point() {
        let fallback = DesignPoint {
            parameters: Parameters::default(),
            lines0: 500,
            lines1: 1024,
            torque_noise: 1e-3,
            drive: furuta_model::Drive::TORQUE,
        };
        let q = |lines: f64| 2.0 * PI / (4.0 * lines) / 12f64.sqrt();
        let text = format!(
            r#"{{"parameters": {{"b1": {{"value": 3e-5}}, "I0": {{"value": null}}}}, "noise": {{"process_torque_std": 2e-4, "theta0": {}, "theta1": {}}}}}"#,
            q(1000.0),
            q(2048.0)
        );
        let (p, notes) = point_from_fit(&text, &fallback).unwrap();
        assert_eq!((p.parameters.b1, p.parameters.i0), (3e-5, furuta_model::table1().i0));
        assert_eq!((p.lines0, p.lines1, p.torque_noise), (1000, 2048, 2e-4));
        assert!(notes[0].contains("design point from the fit"));
        let (p, notes) = point_from_fit(r#"{"parameters": {}, "noise": null}"#, &fallback).unwrap();
        assert_eq!(p, fallback);
        assert!(notes[0].contains("no noise estimates"));
        assert!(point_from_fit("[1]", &fallback).is_err());
        assert!(point_from_fit(r#"{"parameters": {"zz": {"value": 1}}}"#, &fallback).is_err());
    }
}
