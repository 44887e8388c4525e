//! The search of a design: the optimiser's start (the flat multisine and one probe per
//! frequency), the (1+1) evolution strategy ([`design`]), the comparisons, and the [`Design`]
//! it returns.

use super::evaluate::{Evaluator, Prediction, std_of};
use super::limits::{LIMIT_MARGIN, input_limit_option, input_unit};
use super::settings::{DesignSettings, SignalKind, check, sample_times};
use super::signals::{FADE_IN, Shapes};
use crate::IdentError;
use crate::synth::Gaussian;
use core::f64::consts::PI;
use furuta_model::{DriveKind, Excitation};

/// Log-amplitude of the one frequency a probe of the optimiser's start stresses (the others
/// at 0): ln 10, most of the power on it when the band has up to 20 sines [1].
const PROBE_LOG_AMPLITUDE: f64 = core::f64::consts::LN_10;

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
