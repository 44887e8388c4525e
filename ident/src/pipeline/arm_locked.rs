//! The arm-locked pipeline: logs of a pendulum drop test (the arm held), fitted by output error
//! alone through an equivalent surrogate pendulum ([`Surrogate`]) whose J1 stays positive, the
//! result mapped back to the given l1, with the combinations such a log determines whatever l1
//! is (ω², b1_rel, fc1_rel, l1_max).

use furuta_model::{ParameterId, Parameters};

use super::sampling::{combine_offsets, shift_theta1};
use super::settings::IdentifySettings;
use super::verdict::{finish, poor_prediction};
use crate::oe;
use crate::quality::with_free_run;
use crate::stage::StageResult;
use crate::{Estimate, Fit, FitStatus, IdentError, Method, ParameterMask, RigLog};
use crate::{Theta1Offset, Theta1OffsetMode};

/// Parameters an arm-locked log can inform: J1 (given l1), b1 and fc1, and the pendulum's
/// Stribeck pair fs1, vs1 where a fit frees them.
const LOCKED_FREE: [ParameterId; 5] =
    [ParameterId::J1, ParameterId::B1, ParameterId::Fc1, ParameterId::Fs1, ParameterId::Vs1];

/// The identification of `logs` that are all arm-locked (read, their resolutions inferred, with
/// the reading's `notes`): no stage 1 on a drop test, so each log's pendulum zero offset is the
/// given one or the output-error stage's alone; the logs shifted by the given offsets go to
/// [`identify_arm_locked`], and the fit's offsets are the sums.
///
/// # Errors
/// Those of [`identify_arm_locked`].
pub(super) fn identify_locked(
    logs: &[RigLog],
    settings: &IdentifySettings,
    on_stage: &mut dyn FnMut(&str),
    notes: Vec<String>,
) -> Result<Fit, IdentError> {
    // No stage 1 on a drop test: its offset is the output-error stage's alone.
    let start: Vec<Theta1Offset> = match settings.theta1_offset {
        Theta1OffsetMode::Given(v) => vec![Theta1Offset::given(v); logs.len()],
        Theta1OffsetMode::Estimated => {
            vec![Theta1Offset::unknown(); logs.len()]
        }
    };
    let shifted = shift_theta1(logs, &start);
    let mut s = settings.clone();
    s.output_error.estimate_theta1_offset &= s.theta1_offset == Theta1OffsetMode::Estimated;
    let mut fit = identify_arm_locked(&shifted, &s, on_stage, notes)?;
    fit.theta1_offsets = combine_offsets(&start, &fit.theta1_offsets);
    Ok(fit)
}

/// Arm-locked logs only: the pendulum equation alone, fitted by output error.
///
/// A locked arm leaves θ̈1 = (m1·g·l1·sin θ1 − b1·θ̇1 − fc1·tanh(θ̇1/eps)) / M with M = J1 + m1·l1²:
/// the log determines ω² = m1·g·l1/M, b1/M and fc1/M, and J1 = M − m1·l1² = m1·l1·(g/ω² − l1)
/// follows for the given l1 only when l1 ≤ g/ω². So the fit runs in an equivalent surrogate
/// pendulum ([`Surrogate`]) whose J1 stays positive for any frequency the samples resolve, and
/// its result is mapped back to the given l1; it starts at the frequency a regression of the
/// log's second differences gives ([`omega_sq_estimate`]), not at the given J1's. When the given l1 is too long for the measured
/// frequency (J1 would be ≤ 0), J1 and the absolute friction b1, fc1 (which scale with M, and
/// so with the l1 that is wrong) are reported without a value; a note gives the reason, the
/// bound l1 ≤ g/ω² and the friction's upper bounds, and ω², b1_rel, fc1_rel, l1_max and the
/// fit quality are reported as always. The parameter set keeps the given J1, b1, fc1 then.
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
            message: "an arm-locked log can fit only J1, b1 and fc1 (and fs1, vs1 of the Stribeck term), and none of \
                      them is free"
                .into(),
        });
    }
    // A log that cannot be a pendulum's as read is not fitted: the fit would fail or mislead.
    if let Some(reason) = locked_swing_check(logs) {
        let result = StageResult::unfitted(settings.known, mask.free_ids(), FitStatus::PoorFit { reason });
        let mut out = finish(result, notes, logs, &mask, Method::OutputError);
        for e in out.estimates.iter_mut().filter(|e| dropped.contains(&e.name.as_str())) {
            e.kept = true;
        }
        return Ok(out);
    }
    on_stage("output error (arm locked)");
    // The continuity defects make the default segments fit a drop test as one simulation: no
    // longer horizons are needed.
    let oe_settings = settings.output_error.clone();
    let known = settings.known;
    let dt = logs.iter().map(|l| l.dt).fold(f64::INFINITY, f64::min);
    let w2_start = mask.is_free(ParameterId::J1).then(|| omega_sq_estimate(logs)).flatten();
    let surrogate = Surrogate::new(&known, dt, w2_start)?;
    let mut result = oe::stage(logs, &surrogate.start, &mask, &oe_settings)?;
    // The surrogate simulates exactly the fitted pendulum: the fit quality comes from it.
    let refined = shift_theta1(logs, &result.theta1_offsets);
    result.quality = with_free_run(&refined, &result.parameters, &result.initial_states, result.quality)?;
    notes.append(&mut result.notes);
    if let Some(reason) = poor_prediction(&result.quality, None) {
        result.status = FitStatus::PoorFit { reason };
    }
    let ps = result.parameters;
    let se = |id: ParameterId| result.stderr_of(id).filter(|s| s.is_finite());
    let (se_j1, se_b1, se_fc1) = (se(ParameterId::J1), se(ParameterId::B1), se(ParameterId::Fc1));
    let rho = |a: ParameterId, b: ParameterId| {
        let (i, j) = (result.free.iter().position(|&f| f == a)?, result.free.iter().position(|&f| f == b)?);
        result.correlation.as_ref().map(|c| c[(i, j)]).filter(|r| r.is_finite())
    };
    let (rho_b1, rho_fc1) = (rho(ParameterId::J1, ParameterId::B1), rho(ParameterId::J1, ParameterId::Fc1));
    let (se_fs1, rho_fs1) = (se(ParameterId::Fs1), rho(ParameterId::J1, ParameterId::Fs1));
    // What the log determines, in the surrogate (M_s = J1_s + m1·l1_s²).
    let ms = ps.j1 + ps.m1 * ps.l1 * ps.l1;
    let w2 = ps.m1 * ps.g * ps.l1 / ms;
    let (b1_rel, fc1_rel, fs1_rel) = (ps.b1 / ms, ps.fc1 / ms, ps.fs1 / ms);
    // δ(f/M_s) = δf/M_s − (f/M_s)·δJ1_s/M_s, with the fit's correlation of f and J1_s.
    let rel_se = |ratio: f64, se_f: Option<f64>, rho: Option<f64>| {
        let sf = se_f? / ms;
        let sj = se_j1.map_or(0.0, |s| ratio * s / ms);
        Some((sf * sf + sj * sj - 2.0 * rho.unwrap_or(0.0) * sf * sj).max(0.0).sqrt())
    };
    let w2_se = se_j1.map(|s| w2 * s / ms);
    // Back to the given l1: every fitted parameter is a linear map of the surrogate's.
    let given = surrogate.to_given(&ps);
    let consistent = given.j1 > 0.0;
    let mut stderr = result.stderr.clone();
    for (s, id) in stderr.iter_mut().zip(&result.free) {
        *s = surrogate.stderr_to_given(*id, *s);
    }
    result.stderr = stderr;
    result.parameters = if consistent { given } else { known };
    if !consistent {
        result.correlation = None;
    }
    let poor = matches!(result.status, FitStatus::PoorFit { .. });
    let mut out = finish(result, notes, logs, &mask, Method::OutputError);
    // Asked for, but not in an arm-locked log: the given values are kept, not identified.
    for e in out.estimates.iter_mut().filter(|e| dropped.contains(&e.name.as_str())) {
        e.kept = true;
    }
    if !consistent {
        let undetermined = [ParameterId::J1, ParameterId::B1, ParameterId::Fc1, ParameterId::Fs1];
        for e in out.estimates.iter_mut().filter(|e| undetermined.iter().any(|id| id.name() == e.name)) {
            e.value = None;
            e.stderr = None;
        }
        let l1_max = known.g / w2;
        let m_max = known.m1 * known.g * l1_max / w2;
        out.notes.push(format!(
            "J1 not determined: for the given l1 = {} m it would be m1·l1·(g/ω² − l1) = {:.4e} kg·m² ≤ 0, \
             but the pendulum swings at ω² = {w2:.4} rad²/s², which needs l1 ≤ g/ω² = {l1_max:.4} m (l1_max). The \
             given l1 is too long for this pendulum: give its measured l1 with --known l1=… for J1, b1 and fc1. \
             b1 and fc1 scale with J1 + m1·l1² = m1·g·l1/ω² and so with l1: they are not given either; what \
             the log determines is b1_rel = b1/(J1 + m1·l1²) and fc1_rel = fc1/(J1 + m1·l1²), and for any \
             l1 ≤ l1_max, b1 ≤ {:.4e} N·m·s/rad and fc1 ≤ {:.4e} N·m",
            known.l1,
            given.j1,
            b1_rel * m_max,
            fc1_rel * m_max
        ));
    }
    let l1_max = known.g / w2;
    // The combinations an arm-locked log determines whatever l1 is: (name, unit, value, stderr, fixed).
    let mut combinations = vec![
        ("omega1_sq", "rad2/s2", w2, w2_se, false),
        ("b1_rel", "1/s", b1_rel, rel_se(b1_rel, se_b1, rho_b1), !mask.is_free(ParameterId::B1)),
        ("fc1_rel", "rad/s2", fc1_rel, rel_se(fc1_rel, se_fc1, rho_fc1), !mask.is_free(ParameterId::Fc1)),
        ("l1_max", "m", l1_max, w2_se.map(|s| l1_max * s / w2), false),
    ];
    // The Stribeck term's static torque scales with J1 + m1·l1² like fc1 (its speed does not).
    if mask.is_free(ParameterId::Fs1) {
        combinations.insert(3, ("fs1_rel", "rad/s2", fs1_rel, rel_se(fs1_rel, se_fs1, rho_fs1), false));
    }
    for (name, unit, value, stderr, fixed) in combinations {
        let (value, stderr) = if poor { (None, None) } else { (Some(value), stderr) };
        out.estimates.push(Estimate { name: name.into(), unit: unit.into(), value, stderr, fixed, kept: false });
    }
    Ok(out)
}

/// Standard errors by which the ω² of [`locked_swing_check`] must lie from zero to count [1].
/// On logs read right it lies 40–280 standard errors above zero (the real drop test 260; `furuta
/// synth --arm-locked` at 100 Hz and 1 kHz, released at 1.6 and 3 rad, 43–280), and the same
/// below zero with θ1 zero hanging read as upright; degrees read as radians give −0.7 to 6.5.
const LOCKED_SWING_SIGMAS: f64 = 3.0;

/// The poor-fit reason when arm-locked `logs` cannot be a pendulum's as read; `None` when they
/// can (or the check cannot tell). The least-squares fit of θ̈1 = ω²·sin θ1 (friction neglected;
/// θ̈1 from second differences over ±h samples, h·Δt ≈ 20 ms so that the encoder steps do not
/// drown the acceleration, and its standard error counting one independent residual per h
/// samples) must give an ω² at least [`LOCKED_SWING_SIGMAS`] standard errors above zero: a
/// pendulum falls towards hanging. Significantly below zero, it swings about what the model takes
/// as upright (θ1 measured from hanging); within the noise while θ1 moves by more than 0.1 rad,
/// its acceleration does not follow sin θ1 at all (degrees read as radians, a wrong resolution
/// or column).
fn locked_swing_check(logs: &[RigLog]) -> Option<String> {
    let (mut num, mut den, mut yy, mut n, mut h_max) = (0.0, 0.0, 0.0, 0usize, 1usize);
    let mut span = 0.0f64;
    for l in logs.iter().filter(|l| l.arm_locked) {
        let y = &l.theta1;
        let h = ((0.02 / l.dt).round() as usize).max(2);
        h_max = h_max.max(h);
        let dt2 = (h as f64 * l.dt).powi(2);
        for k in h..y.len().saturating_sub(h) {
            let a = (y[k + h] - 2.0 * y[k] + y[k - h]) / dt2;
            let s = y[k].sin();
            num += a * s;
            den += s * s;
            yy += a * a;
            n += 1;
        }
        let (lo, hi) = y.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)));
        span = span.max(hi - lo);
    }
    if n < 2 || !(den > 0.0) {
        return None;
    }
    let w2 = num / den;
    let residual = ((yy - 2.0 * w2 * num + w2 * w2 * den) / (n - 1) as f64).max(0.0);
    let se = (residual / den * h_max as f64).sqrt();
    if !(se > 0.0 && se.is_finite() && w2.is_finite()) {
        return None;
    }
    let sigmas = w2 / se;
    if sigmas < -LOCKED_SWING_SIGMAS {
        Some(format!(
            "not plausible: the pendulum swings about θ1 = 0, which the model takes as upright (θ̈1 = ω²·sin θ1 \
             gives ω² = {w2:.4} ± {se:.1e} rad²/s², below zero: a pendulum falls towards hanging); check: θ1 is \
             measured from the hanging position (give --theta1-zero-hanging)"
        ))
    } else if sigmas.abs() < LOCKED_SWING_SIGMAS && span > 0.1 {
        Some(format!(
            "not plausible: the pendulum's acceleration does not follow sin θ1 (θ̈1 = ω²·sin θ1 gives ω² = {w2:.4} ± \
             {se:.1e} rad²/s², within the noise of zero, while θ1 moves over {span:.3} rad); check: angles in \
             degrees read as radians (give --degrees); or a wrong encoder resolution (--lines1 counts lines, \
             --counts1 counts per revolution); or a θ1 column that is not the pendulum's angle (--theta1-column)"
        ))
    } else {
        None
    }
}

/// A starting value of ω² = m1·g·l1/(J1 + m1·l1²) [rad²/s²] from arm-locked `logs`: the least-squares
/// fit of θ̈1 = ω²·sin θ1 (friction neglected) with θ̈1 from second differences over ±2 samples;
/// `None` when the logs do not give a positive, finite one.
fn omega_sq_estimate(logs: &[RigLog]) -> Option<f64> {
    let (mut num, mut den) = (0.0, 0.0);
    for l in logs.iter().filter(|l| l.arm_locked) {
        let y = &l.theta1;
        for k in 2..y.len().saturating_sub(2) {
            let a = (y[k + 2] - 2.0 * y[k] + y[k - 2]) / (4.0 * l.dt * l.dt);
            let s = y[k].sin();
            num += a * s;
            den += s * s;
        }
    }
    let w2 = num / den;
    (w2.is_finite() && w2 > 0.0).then_some(w2)
}

/// An arm-locked pendulum equivalent to the given one, in which the fit cannot drive J1 through
/// zero: l1_s = κ·l1, J1_s + m1·l1_s² = κ·(J1 + m1·l1²), b1_s = κ·b1, fc1_s = κ·fc1 [κ: 1] give
/// the same θ̈1 for every state, and J1_s = M_s − m1·l1_s² > 0 for every ω² = m1·g·l1_s/M_s below
/// g/l1_s = 2·(π/Δt)², twice the square of the Nyquist frequency of the samples (Δt [s]): any
/// pendulum frequency the log resolves. Every fitted value maps back linearly ([`Surrogate::to_given`]).
struct Surrogate {
    /// κ = l1_s / l1 [1], at most 1.
    kappa: f64,
    /// The given parameters [SI units].
    given: Parameters,
    /// The given parameters as the surrogate: the starting point of the fit [SI units].
    start: Parameters,
}

impl Surrogate {
    /// The surrogate of `given` for logs sampled every `dt` [s], starting at the pendulum
    /// frequency `w2_start` [rad²/s²] when one is given (J1 is then the surrogate's that gives it)
    /// and at the given J1 otherwise.
    ///
    /// # Errors
    /// [`IdentError::Model`] if the surrogate is not a valid parameter set (a non-positive sample period).
    fn new(given: &Parameters, dt: f64, w2_start: Option<f64>) -> Result<Self, IdentError> {
        let l1_s = (0.5 * given.g * (dt / std::f64::consts::PI).powi(2)).min(given.l1);
        let kappa = l1_s / given.l1;
        let mut start = *given;
        start.set_id(ParameterId::L1, l1_s)?;
        let j1_s = match w2_start {
            // M_s = m1·g·l1_s/ω²; J1_s = M_s − m1·l1_s² > 0 below the frequency bound (else the given J1).
            Some(w2) if given.g / w2 > 2.0 * l1_s => given.m1 * l1_s * (given.g / w2 - l1_s),
            _ => kappa * (given.j1 + given.m1 * given.l1 * given.l1 * (1.0 - kappa)),
        };
        start.set_id(ParameterId::J1, j1_s)?;
        start.set_id(ParameterId::B1, kappa * given.b1)?;
        start.set_id(ParameterId::Fc1, kappa * given.fc1)?;
        start.set_id(ParameterId::Fs1, kappa * given.fs1)?;
        Ok(Self { kappa, given: *given, start })
    }

    /// The parameters at the given l1 of the surrogate's `s`: J1 = M_s/κ − m1·l1², b1 = b1_s/κ,
    /// fc1 = fc1_s/κ. J1 may come out ≤ 0 (the given l1 is too long): the result is not validated.
    fn to_given(&self, s: &Parameters) -> Parameters {
        let g = self.given;
        let ms = s.j1 + s.m1 * s.l1 * s.l1;
        Parameters {
            j1: ms / self.kappa - g.m1 * g.l1 * g.l1,
            b1: s.b1 / self.kappa,
            fc1: s.fc1 / self.kappa,
            fs1: s.fs1 / self.kappa,
            vs1: s.vs1,
            ..g
        }
    }

    /// The standard error `se` of the surrogate's `id` as one of the given parameter set [its unit].
    fn stderr_to_given(&self, id: ParameterId, se: f64) -> f64 {
        match id {
            ParameterId::J1 | ParameterId::B1 | ParameterId::Fc1 | ParameterId::Fs1 => se / self.kappa,
            _ => se,
        }
    }
}
