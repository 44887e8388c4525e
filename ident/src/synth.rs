//! Synthetic rig logs: what a rig would record for chosen parameters, as
//! `furuta synth` writes them.
//!
//! The model is integrated with Dormand–Prince 5(4) at tolerance 1e-11 from one
//! sample to the next, with the torque held over each interval [t_k, t_k+1)
//! (zero-order hold, as a DAC outputs it). The torque actually applied is the
//! logged command τ(t_k) plus Gaussian noise that the log does not contain;
//! the logged angles are quantised like a ×4-decoded incremental encoder,
//! θ = floor(θ_true/q)·q with q = 2π/(4·CPR).

use std::f64::consts::PI;

use furuta_model::state::{self, N_JOINTS, OMEGA0, THETA0, THETA1};
use furuta_model::{
    DormandPrince, Drive, DriveKind, Excitation, Hold, LOOP_INITIAL_CURRENT, Parameters, State, Tolerances, advance,
    advance_state_with_current_disturbed, advance_with_current_disturbed,
};

use crate::quantisation::encoder_resolution;
use crate::{IdentError, RigLog};

/// Everything that defines a synthetic log. [`SynthSettings::default`] is a
/// 10 s, 1 kHz log of Table I with no input, ×4 encoders of 500 (arm) and 1024 (pendulum) lines and
/// 1 mN·m torque noise.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthSettings {
    /// The true parameters of the simulated rig. Default Table I.
    pub parameters: Parameters,
    /// The commanded torque τ(t) [N·m], sampled at each t_k. Default [`Excitation::Zero`].
    pub excitation: Excitation,
    /// Length of the log [s]; samples at t_k = k/rate for t_k ≤ duration. Default 10.
    pub duration: f64,
    /// Sample rate 1/h [Hz]. Default 1000.
    pub sample_rate: f64,
    /// Arm encoder lines per revolution (×4 decoded); `None` for exact angles. Default `Some(500)`.
    pub cpr0: Option<u32>,
    /// Pendulum encoder lines per revolution (×4 decoded); `None` for exact angles. Default `Some(1024)`.
    pub cpr1: Option<u32>,
    /// Standard deviation σ of the torque noise added to the command [N·m],
    /// drawn once per sample and held over the interval. Default 1e-3.
    pub torque_noise: f64,
    /// Seed of the noise generator. Default 1.
    pub seed: u64,
    /// Initial state (θ0 [rad], θ̇0 [rad/s], θ1 [rad], θ̇1 [rad/s]). Default hanging at rest, (0, 0, π, 0).
    pub initial_state: State,
    /// Simulate a drop test: the arm held still, τ = 0 (no excitation, no torque noise). Default false.
    pub arm_locked: bool,
    /// Phase φ of each encoder's count edges, (arm, pendulum), in fractions of a count [1]: the
    /// edges sit at zero + (k + φ)·Δ, where an incremental encoder's zero is wherever it was
    /// powered up or zeroed, not the rest. Default (0, 0): edges on θ0 = 0 and on the hanging rest.
    pub encoder_phase: [f64; N_JOINTS],
    /// How far the pendulum's zero was set off hanging [rad]: the logger takes θ1 = π + this
    /// for hanging, so the log holds θ1 − this (plus the quantisation). Default 0.
    pub theta1_zero_error: f64,
}

impl Default for SynthSettings {
    fn default() -> Self {
        Self {
            parameters: Parameters::default(),
            excitation: Excitation::Zero,
            duration: 10.0,
            sample_rate: 1000.0,
            cpr0: Some(500),
            cpr1: Some(1024),
            torque_noise: 1e-3,
            seed: 1,
            initial_state: [0.0, 0.0, PI, 0.0],
            arm_locked: false,
            encoder_phase: [0.0; N_JOINTS],
            theta1_zero_error: 0.0,
        }
    }
}

impl SynthSettings {
    /// These settings with each encoder's edge phase ([`SynthSettings::encoder_phase`]) drawn
    /// uniformly in [0, 1) from `seed`, as a real incremental encoder counts from wherever it
    /// was powered up; the seed of the noise is left as it is.
    pub fn with_drawn_encoder_phases(&self, seed: u64) -> SynthSettings {
        let mut s = self.clone();
        let mut rng = Gaussian::new(seed ^ 0x0E4C_0DE5_F1A5_E000);
        s.encoder_phase = [rng.below_one(), rng.below_one()];
        s
    }

    /// These settings with each encoder's zero placed within one count of the truth by
    /// `phase` (θ0(0) moved by [0, Δ0), θ1(0) by [−Δ1/2, Δ1/2)), as repeating an experiment
    /// would; the seed of the noise is left as it is.
    ///
    /// The default start, hanging at rest at (0, 0, π, 0), sits exactly on an edge of both
    /// encoders' counts, the same in every log: there the first motion either way changes the
    /// count, so the rest of the start is read as precisely as a zero crossing, where a rig at
    /// rest within a count reads nothing of it. Measured with `cargo run --release -p
    /// furuta-ident --example design_accuracy -- --seeds 20` (the design for [`example_rig`],
    /// 20 s with 1 mN·m): the designed logs' b1 came out with an RMS error of 0.39 % started on
    /// the edges and 0.52 % with the zeros placed so, against a Cramér–Rao bound of 0.59 %.
    pub fn with_encoder_zeros(&self, phase: u64) -> SynthSettings {
        let mut s = self.clone();
        let mut rng = Gaussian::new(phase ^ 0x5EED_0FF5_E7C0_DE00);
        if let Some(c) = s.cpr0 {
            s.initial_state[THETA0] += rng.below_one() * encoder_resolution(f64::from(c));
        }
        if let Some(c) = s.cpr1 {
            s.initial_state[THETA1] += (rng.below_one() - 0.5) * encoder_resolution(f64::from(c));
        }
        s
    }
}

/// The angles as a ×4-decoded incremental encoder of step `q` [rad] (none: exact) records them,
/// its edges at `zero` + (k + `phase`)·q and its counts read as `zero` + count·q.
#[derive(Debug, Clone, Copy)]
struct Encoder {
    q: Option<f64>,
    zero: f64,
    phase: f64,
    /// Subtracted from the reading: the logger's zero error [rad].
    error: f64,
}

impl Encoder {
    /// The reading of the angle `v` [rad].
    fn read(&self, v: f64) -> f64 {
        match self.q {
            None => v - self.error,
            // Edges on the grid of 0 (as every earlier log was written, to the bit).
            Some(q) if self.phase == 0.0 && self.error == 0.0 => (v / q).floor() * q,
            Some(q) => {
                let origin = self.zero + self.error;
                origin + ((v - origin) / q - self.phase).floor() * q - self.error
            }
        }
    }
}

/// The arm's and the pendulum's encoders of `s`.
fn encoders(s: &SynthSettings) -> [Encoder; N_JOINTS] {
    let q = |c: Option<u32>| c.map(|c| encoder_resolution(f64::from(c)));
    [
        Encoder { q: q(s.cpr0), zero: 0.0, phase: s.encoder_phase[0], error: 0.0 },
        Encoder { q: q(s.cpr1), zero: PI, phase: s.encoder_phase[1], error: s.theta1_zero_error },
    ]
}

/// The synthetic rig of the demo, the examples, the benchmarks and the tests:
/// Table I with a heavier arm and a shorter, lighter-inertia pendulum
/// (I0 = 6e-4 kg·m², J1 = 2.2e-4 kg·m², l1 = 0.13 m) and friction on both joints
/// (b0 = 4e-4 N·m·s/rad, fc0 = 3e-3 N·m, b1 = 2e-5 N·m·s/rad, fc1 = 1e-4 N·m), so
/// that no identified value can be mistaken for Table I's default.
pub fn example_rig() -> Parameters {
    Parameters { i0: 6e-4, j1: 2.2e-4, l1: 0.13, b0: 4e-4, fc0: 3e-3, b1: 2e-5, fc1: 1e-4, ..Parameters::default() }
}

/// Integrator tolerance of the synthetic rig (relative and absolute).
const TOLERANCE: f64 = 1e-11;

/// Simulates a rig log as described by `settings`.
///
/// # Errors
/// [`IdentError::InvalidOption`] for a non-positive duration or sample rate, a
/// negative or non-finite noise level, a zero CPR, fewer than two samples or a
/// non-finite initial state; [`IdentError::Model`] for invalid parameters or an
/// integration failure.
pub fn synthesize(settings: &SynthSettings) -> Result<RigLog, IdentError> {
    simulate_rig(settings, None)
}

/// What the synthetic rig actually did, which its log does not hold: the true
/// states and the torque actually applied (command plus noise).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Truth {
    /// True state (θ0 [rad], θ̇0 [rad/s], θ1 [rad], θ̇1 [rad/s]) at every sample t_k, before quantisation.
    pub x: Vec<State>,
    /// Torque applied over each interval [t_k, t_k+1) [N·m]: the logged command plus the unlogged noise
    /// (0 for a drop test); one fewer than there are samples.
    pub tau: Vec<f64>,
}

/// Simulates a rig log as [`synthesize`] does (the log is the same, bit for bit) and
/// returns with it the true states and applied torques of the simulation.
///
/// # Errors
/// Those of [`synthesize`].
pub fn synthesize_with_truth(settings: &SynthSettings) -> Result<(RigLog, Truth), IdentError> {
    let mut truth = Truth::default();
    let log = simulate_rig(settings, Some(&mut truth))?;
    Ok((log, truth))
}

/// The simulation behind [`synthesize`], recording the states and applied torques
/// into `truth` when one is given.
fn simulate_rig(settings: &SynthSettings, mut truth: Option<&mut Truth>) -> Result<RigLog, IdentError> {
    let s = settings;
    let n = checked_samples(s)?;
    let h = 1.0 / s.sample_rate;
    let p = s.parameters;
    let mut rng = Gaussian::new(s.seed);
    let mut dp = DormandPrince::new(Tolerances::uniform(TOLERANCE)?);
    let mut x = s.initial_state;
    if s.arm_locked {
        x[OMEGA0] = 0.0;
    }
    let [enc0, enc1] = encoders(s);
    let (q0, q1) = (enc0.q, enc1.q);
    let mut log = RigLog {
        source: "synthetic".into(),
        dt: h,
        t: Vec::with_capacity(n),
        tau: Vec::with_capacity(n),
        drive: DriveKind::Torque,
        current: None,
        theta0: Vec::with_capacity(n),
        theta1: Vec::with_capacity(n),
        arm_locked: s.arm_locked,
        resolution0: if s.arm_locked { None } else { q0 },
        resolution1: q1,
    };
    let theta0_locked = enc0.read(x[THETA0]);
    if let Some(tr) = truth.as_deref_mut() {
        tr.x = Vec::with_capacity(n);
        tr.tau = Vec::with_capacity(n - 1);
    }
    for k in 0..n {
        let t0 = k as f64 * h;
        if let Some(tr) = truth.as_deref_mut() {
            tr.x.push(x);
        }
        log.t.push(t0);
        log.theta1.push(enc1.read(x[THETA1]));
        if s.arm_locked {
            log.tau.push(0.0);
            log.theta0.push(theta0_locked);
        } else {
            log.tau.push(s.excitation.torque(t0));
            log.theta0.push(enc0.read(x[THETA0]));
        }
        if k + 1 == n {
            break;
        }
        let t1 = (k + 1) as f64 * h;
        // The torque acting is the logged command plus the noise the log does not hold.
        let tau = if s.arm_locked { 0.0 } else { log.tau[k] + s.torque_noise * rng.next() };
        if let Some(tr) = truth.as_deref_mut() {
            tr.tau.push(tau);
        }
        advance(&mut dp, &p, &mut x, Hold { t0, t1, u: tau }, s.arm_locked)?;
    }
    Ok(log)
}

/// What a drive log adds to [`SynthSettings`]: the drive, the logged motor current and the
/// channels' sample delays.
#[derive(Debug, Clone, PartialEq)]
pub struct DriveSynthSettings {
    /// The rig's drive (a current drive, its loop of bandwidth wc ≥ 0, or a voltage drive, its
    /// motor's inductance Lm ≥ 0); the excitation of [`SynthSettings`] is its command u
    /// (current command [A] or voltage [V]).
    pub drive: Drive,
    /// Whether the log has a `current` column: the motor current i [A] plus noise.
    pub log_current: bool,
    /// Standard deviation σ_i of the white noise on the logged current [A].
    pub current_noise: f64,
    /// Input delay d_u [samples]: the command logged at row k is applied over
    /// [t_{k+d_u}, t_{k+d_u+1}); before t_{d_u} the applied command is 0.
    pub input_delay: usize,
    /// Current delay d_i [samples]: row k logs the motor current of row k − d_i (sampled d_i
    /// samples earlier); the first d_i rows log that of row 0.
    pub current_delay: usize,
}

/// A synthetic log of a rig with a current or voltage drive.
#[derive(Debug, Clone, PartialEq)]
pub struct DriveLog {
    /// Which drive; the input column is named by [`DriveKind::input_name`].
    pub kind: DriveKind,
    /// Sample times t_k [s].
    pub t: Vec<f64>,
    /// The logged command u_k (current command [A] or voltage [V], before the clamp).
    pub u: Vec<f64>,
    /// Arm angle θ0 [rad], quantised.
    pub theta0: Vec<f64>,
    /// Pendulum angle θ1 [rad], quantised.
    pub theta1: Vec<f64>,
    /// Logged motor current i [A] with its noise, when asked for.
    pub current: Option<Vec<f64>>,
}

impl DriveLog {
    /// The log as CSV: `t,<input>,theta0,theta1[,current]`.
    pub fn to_csv_string(&self) -> String {
        let input = self.kind.input_name();
        match &self.current {
            Some(i) => crate::csv_out::time_series(
                &["t", input, "theta0", "theta1", "current"],
                (0..self.t.len()).map(|k| [self.t[k], self.u[k], self.theta0[k], self.theta1[k], i[k]]),
            ),
            None => crate::csv_out::time_series(
                &["t", input, "theta0", "theta1"],
                (0..self.t.len()).map(|k| [self.t[k], self.u[k], self.theta0[k], self.theta1[k]]),
            ),
        }
    }
}

/// Longest channel delay [samples] [`synthesize_drive`] takes.
pub const MAX_DELAY: usize = 3;

/// Simulates the log of a rig with a current or voltage drive: the excitation of `settings`
/// is the drive's command u, held over each sample interval; the torque on the arm is
/// [`Drive::torque`] (the clamp at ±i_max or ±v_max included) plus the unlogged torque noise
/// [N·m] of `settings`; the motor current at row k is [`Drive::current`] of the command
/// applied over [t_k, t_k+1) at θ̇0(t_k). A current loop of finite bandwidth (wc > 0) starts
/// at rest ([`LOOP_INITIAL_CURRENT`]); its current, carried across samples in closed form
/// ([`Drive::loop_current`]), drives the arm through km·i(t), and row k logs i(t_k). A motor
/// with inductance (Lm > 0) carries its current as a fifth state from rest
/// ([`furuta_model::derivative_with_current`]: Lm di/dt = clamp(v, ±v_max) − Rm·i − km·θ̇0, torque km·i), and
/// row k logs i(t_k).
///
/// # Errors
/// Those of [`synthesize`]; [`IdentError::InvalidOption`] for the torque drive, an
/// arm-locked log, a negative current noise or a delay above [`MAX_DELAY`];
/// [`IdentError::Model`] for invalid drive parameters.
pub fn synthesize_drive(settings: &SynthSettings, d: &DriveSynthSettings) -> Result<DriveLog, IdentError> {
    let bad = |name: &str, message: String| Err(IdentError::InvalidOption { name: name.into(), message });
    let s = settings;
    if d.drive.kind == DriveKind::Torque {
        return bad("drive", "a drive log needs a current or voltage drive".into());
    }
    d.drive.validate_with_current()?;
    if s.arm_locked {
        return bad("arm-locked", "a drop test has no drive input: use a torque-drive parameter file".into());
    }
    if !(d.current_noise.is_finite() && d.current_noise >= 0.0) {
        return bad("current-noise", format!("{} A is not a standard deviation", d.current_noise));
    }
    if d.input_delay > MAX_DELAY || d.current_delay > MAX_DELAY {
        return bad("delay", format!("a delay is 0 to {MAX_DELAY} samples"));
    }
    // The checks and the sample count of the torque log.
    let n = checked_samples(s)?;
    let p = s.parameters;
    let h = 1.0 / s.sample_rate;
    let mut rng = Gaussian::new(s.seed);
    let mut current_rng = Gaussian::new(s.seed ^ 0xC0FF_EE00_D15E_A5E5);
    let mut dp = DormandPrince::new(Tolerances::uniform(TOLERANCE)?);
    let mut x = s.initial_state;
    let [enc0, enc1] = encoders(s);
    let mut log = DriveLog {
        kind: d.drive.kind,
        t: Vec::with_capacity(n),
        u: Vec::with_capacity(n),
        theta0: Vec::with_capacity(n),
        theta1: Vec::with_capacity(n),
        current: None,
    };
    let mut current = Vec::with_capacity(n);
    let mut i = LOOP_INITIAL_CURRENT;
    for k in 0..n {
        let t0 = k as f64 * h;
        log.t.push(t0);
        log.u.push(s.excitation.torque(t0));
        log.theta0.push(enc0.read(x[THETA0]));
        log.theta1.push(enc1.read(x[THETA1]));
        // The command applied over [t_k, t_k+1): the one logged d_u rows earlier.
        let u = if k >= d.input_delay { log.u[k - d.input_delay] } else { 0.0 };
        let drive = d.drive;
        current.push(if drive.has_current_state() { i } else { drive.current(u, x[OMEGA0]).unwrap_or(0.0) });
        if k + 1 == n {
            break;
        }
        let w = s.torque_noise * rng.next();
        let t1 = (k + 1) as f64 * h;
        let hold = Hold { t0, t1, u };
        if drive.has_current_state() && !drive.has_current_loop() {
            // The motor current as a fifth state; the noise w is a torque on the arm beside km·i.
            let mut y = state::join(&x, i);
            advance_state_with_current_disturbed(&mut dp, &p, &drive, &mut y, hold, w)?;
            (x, i) = state::split(&y);
        } else {
            // A current loop's closed-form torque km·i(t) + w, or the drive's torque + w.
            advance_with_current_disturbed(&mut dp, &p, &drive, &mut x, &mut i, hold, w)?;
        }
    }
    if d.log_current {
        log.current = Some(
            (0..n).map(|k| current[k.saturating_sub(d.current_delay)] + d.current_noise * current_rng.next()).collect(),
        );
    }
    Ok(log)
}

/// Checks the settings every synthetic log shares and returns its number of samples.
fn checked_samples(s: &SynthSettings) -> Result<usize, IdentError> {
    let bad = |name: &str, message: String| Err(IdentError::InvalidOption { name: name.into(), message });
    s.parameters.validate()?;
    if !(s.duration.is_finite() && s.duration > 0.0) {
        return bad("duration", format!("{} s is not a positive duration", s.duration));
    }
    if !(s.sample_rate.is_finite() && s.sample_rate > 0.0) {
        return bad("rate", format!("{} Hz is not a positive sample rate", s.sample_rate));
    }
    if !(s.torque_noise.is_finite() && s.torque_noise >= 0.0) {
        return bad("torque-noise", format!("{} N·m is not a standard deviation", s.torque_noise));
    }
    if s.cpr0 == Some(0) || s.cpr1 == Some(0) {
        return bad("cpr", "an encoder needs at least 1 line per revolution".into());
    }
    if !s.initial_state.iter().all(|v| v.is_finite()) {
        return bad("initial-state", "the initial state must be finite".into());
    }
    for (j, &phase) in s.encoder_phase.iter().enumerate() {
        if !(phase.is_finite() && (0.0..1.0).contains(&phase)) {
            return bad(&format!("encoder-phase{j}"), format!("{phase} is not a fraction of a count in [0, 1)"));
        }
    }
    if !s.theta1_zero_error.is_finite() {
        return bad("theta1-zero", format!("{} rad is not a finite angle", s.theta1_zero_error));
    }
    let samples = s.duration * s.sample_rate;
    if samples > crate::log::MAX_SAMPLES as f64 {
        return bad(
            "duration",
            format!(
                "{} s at {} Hz would be {samples:.0} samples; a log holds at most {} (the limit the log reader keeps)",
                s.duration,
                s.sample_rate,
                crate::log::MAX_SAMPLES
            ),
        );
    }
    let n = (samples * (1.0 + 1e-12)).floor() as usize + 1;
    if n < 2 {
        return bad("duration", format!("{} s at {} Hz gives fewer than two samples", s.duration, s.sample_rate));
    }
    Ok(n)
}

/// Standard normal numbers from SplitMix64 (Steele, Lea & Flood, "Fast
/// splittable pseudorandom number generators", OOPSLA 2014) and the Box–Muller
/// transform, and uniform ones from the same stream: small, seeded and the same on every
/// platform.
#[derive(Debug, Clone)]
pub(crate) struct Gaussian {
    state: u64,
    spare: Option<f64>,
}

impl Gaussian {
    /// A generator with the given seed.
    pub(crate) fn new(seed: u64) -> Self {
        Self { state: seed, spare: None }
    }

    fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in (0, 1].
    fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 1.0) / (1u64 << 53) as f64
    }

    /// Uniform in [0, 1).
    fn below_one(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// The next standard normal number.
    pub(crate) fn next(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let r = (-2.0 * self.uniform().ln()).sqrt();
        let phi = 2.0 * PI * self.uniform();
        self.spare = Some(r * phi.sin());
        r * phi.cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use furuta_model::Pulse;

    fn short(seed: u64) -> SynthSettings {
        SynthSettings {
            excitation: Excitation::PulseTrain { amplitude: 0.05, period: 1.0, width: 0.1 },
            duration: 1.0,
            seed,
            ..SynthSettings::default()
        }
    }

    #[test]
    fn reproducible_for_a_seed_and_different_for_another() {
        let a = synthesize(&short(7)).unwrap();
        let b = synthesize(&short(7)).unwrap();
        let c = synthesize(&short(8)).unwrap();
        assert_eq!(a, b);
        assert_ne!(a.theta0, c.theta0);
        assert_eq!(a.len(), 1001);
        a.validate().unwrap();
    }

    #[test]
    fn angles_lie_on_the_encoder_grid() {
        let log = synthesize(&short(1)).unwrap();
        let q0 = 2.0 * PI / 2000.0;
        let q1 = 2.0 * PI / 4096.0;
        assert_eq!(log.resolution0, Some(q0));
        assert_eq!(log.resolution1, Some(q1));
        for k in 0..log.len() {
            let c0 = log.theta0[k] / q0;
            let c1 = log.theta1[k] / q1;
            assert!((c0 - c0.round()).abs() < 1e-9, "θ0[{k}] = {} is off the grid", log.theta0[k]);
            assert!((c1 - c1.round()).abs() < 1e-9, "θ1[{k}] = {} is off the grid", log.theta1[k]);
        }
        assert!(log.theta0.last().unwrap().abs() > 10.0 * q0, "the pulse moves the arm");
    }

    #[test]
    fn regression_a_huge_log_was_allocated_before_anything_was_checked() {
        for (duration, sample_rate) in [(1e9, 1000.0), (10.0, 1e9)] {
            let e = synthesize(&SynthSettings { duration, sample_rate, ..SynthSettings::default() }).unwrap_err();
            assert!(e.to_string().contains("at most"), "{e}");
        }
    }

    #[test]
    fn without_noise_and_quantisation_it_matches_the_model_simulation() {
        let settings = SynthSettings {
            excitation: Excitation::Pulse(Pulse::PAPER),
            duration: 1.0,
            cpr0: None,
            cpr1: None,
            torque_noise: 0.0,
            ..SynthSettings::default()
        };
        let log = synthesize(&settings).unwrap();
        let tr = furuta_model::simulate(
            &settings.parameters,
            [0.0, 0.0, PI, 0.0],
            &settings.excitation,
            1.0,
            1e-3,
            Tolerances::uniform(1e-11).unwrap(),
        )
        .unwrap();
        for k in [200, 500, 1000] {
            assert!((log.theta0[k] - tr.x[k][0]).abs() < 1e-7, "k={k}");
            assert!((log.theta1[k] - tr.x[k][2]).abs() < 1e-7, "k={k}");
        }
        assert_eq!(log.tau[100], 0.17);
        assert_eq!(log.tau[200], 0.0);
    }

    #[test]
    fn torque_noise_moves_a_resting_rig_but_is_not_logged() {
        let settings = SynthSettings { cpr0: None, cpr1: None, duration: 1.0, ..SynthSettings::default() };
        let log = synthesize(&settings).unwrap();
        assert!(log.tau.iter().all(|&t| t == 0.0));
        assert!(log.theta0.last().unwrap().abs() > 1e-4);
    }

    #[test]
    fn arm_locked_drop_test_keeps_the_arm_still_and_decays() {
        let p = Parameters { b1: 1e-4, ..Parameters::default() };
        let settings = SynthSettings {
            parameters: p,
            arm_locked: true,
            initial_state: [0.0, 0.0, PI + 1.0, 0.0],
            duration: 5.0,
            ..SynthSettings::default()
        };
        let log = synthesize(&settings).unwrap();
        assert!(log.arm_locked && log.theta0.iter().all(|&x| x == 0.0) && log.tau.iter().all(|&x| x == 0.0));
        let amp = |r: std::ops::Range<usize>| log.theta1[r].iter().map(|x| (x - PI).abs()).fold(0.0, f64::max);
        assert!(amp(4000..5001) < amp(0..1000), "the swing decays");
    }

    #[test]
    fn the_truth_comes_with_the_same_log_and_explains_it() {
        for s in [short(3), SynthSettings { arm_locked: true, initial_state: [0.0, 0.0, PI + 1.0, 0.0], ..short(4) }] {
            let (log, truth) = synthesize_with_truth(&s).unwrap();
            assert_eq!(log, synthesize(&s).unwrap());
            assert_eq!((truth.x.len(), truth.tau.len()), (log.len(), log.len() - 1));
            let q1 = 2.0 * PI / 4096.0;
            for k in 0..log.len() {
                // Quantisation floors: the logged angle is at most one count below the true one.
                let d = truth.x[k][THETA1] - log.theta1[k];
                assert!(
                    (0.0..q1 * (1.0 + 1e-9)).contains(&d),
                    "θ1 at {k}: true {} logged {}",
                    truth.x[k][THETA1],
                    log.theta1[k]
                );
            }
            let noise: Vec<f64> = truth.tau.iter().zip(&log.tau).map(|(a, c)| a - c).collect();
            if s.arm_locked {
                assert!(truth.tau.iter().all(|&t| t == 0.0));
            } else {
                let rms = (noise.iter().map(|e| e * e).sum::<f64>() / noise.len() as f64).sqrt();
                assert!(
                    (rms / s.torque_noise - 1.0).abs() < 0.1,
                    "the applied torque is the command plus noise of σ {rms}"
                );
            }
        }
    }

    #[test]
    fn gaussian_has_unit_variance() {
        let mut g = Gaussian::new(3);
        let n = 100_000;
        let xs: Vec<f64> = (0..n).map(|_| g.next()).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.01 && (var - 1.0).abs() < 0.02, "mean {mean}, var {var}");
    }

    #[test]
    fn rejects_bad_settings() {
        for s in [
            SynthSettings { duration: 0.0, ..SynthSettings::default() },
            SynthSettings { sample_rate: f64::NAN, ..SynthSettings::default() },
            SynthSettings { torque_noise: -1.0, ..SynthSettings::default() },
            SynthSettings { cpr1: Some(0), ..SynthSettings::default() },
        ] {
            assert!(matches!(synthesize(&s), Err(IdentError::InvalidOption { .. })), "{s:?}");
        }
    }
}
