//! The current equation of a voltage drive and the recursion of a current drive's loop: the
//! channels' sample delays ([`Delays`]), the least-squares fits of km and Rm ([`fit_current`])
//! and of the loop's bandwidth wc ([`fit_loop`]), and the delays they tell ([`estimate_delays`],
//! [`estimate_loop_delays`]).
//!
//! Delays: the command logged at row k is applied d_u samples later, and row k logs the current
//! of row k − d_i. Shifting the input by d_u and the current by −d_i (the last d_i rows, which
//! have no current, are dropped) gives a log without delays.

use furuta_model::DriveKind;

use crate::filter::{FilterSettings, LowPass, derivative};
use crate::{IdentError, RigLog};

/// Longest delay the identification considers [samples]: the longest a parameter file gives.
pub const MAX_DELAY: usize = furuta_model::MAX_SAMPLE_DELAY as usize;

/// The integer sample delays of a drive log's channels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Delays {
    /// Input delay d_u [samples]: the command logged at row k acts over [t_{k+d_u}, t_{k+d_u+1})
    /// (0 before t_{d_u}).
    pub input: usize,
    /// Current delay d_i [samples]: row k logs the motor current at t_{k−d_i}.
    pub current: usize,
}

impl From<furuta_model::SampleDelays> for Delays {
    /// A parameter file's delays, a channel it does not give undelayed.
    fn from(d: furuta_model::SampleDelays) -> Self {
        Delays { input: d.input.unwrap_or(0) as usize, current: d.current.unwrap_or(0) as usize }
    }
}

impl Delays {
    /// Parses `voltage=1,current=1` (the input also as `current_command` or `input`); a
    /// channel not named has no delay.
    ///
    /// # Errors
    /// [`IdentError::InvalidOption`] (`delay`) for an unknown channel, a malformed item or a
    /// delay that is not a whole number from 0 to [`MAX_DELAY`].
    pub fn parse(text: &str) -> Result<Self, IdentError> {
        let bad = |message: String| IdentError::InvalidOption { name: "delay".into(), message };
        let mut d = Delays::default();
        for item in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let (name, value) = item
                .split_once('=')
                .ok_or_else(|| bad(format!("`{item}` is not NAME=SAMPLES (e.g. voltage=1,current=1)")))?;
            let v: usize =
                value.trim().parse().ok().filter(|v| *v <= MAX_DELAY).ok_or_else(|| {
                    bad(format!("{item}: a delay is a whole number of samples from 0 to {MAX_DELAY}"))
                })?;
            match name.trim() {
                "voltage" | "current_command" | "input" => d.input = v,
                "current" => d.current = v,
                other => {
                    return Err(bad(format!(
                        "unknown channel `{other}`: the delays are of `voltage` (or `current_command`, the drive's \
                         input) and `current`"
                    )));
                }
            }
        }
        Ok(d)
    }
}

/// `log` with its channels' delays removed: the input shifted later by `d.input` samples (0
/// before), the current earlier by `d.current` samples, and the last `d.current` samples
/// dropped (their current was not logged). A log of the torque drive is returned unchanged.
pub fn undelayed(log: &RigLog, d: Delays) -> RigLog {
    if log.drive == DriveKind::Torque || (d.input == 0 && d.current == 0) {
        return log.clone();
    }
    let n = log.len();
    let keep = n.saturating_sub(if log.current.is_some() { d.current } else { 0 });
    let mut out = log.clone();
    out.tau = (0..keep).map(|k| if k >= d.input { log.tau[k - d.input] } else { 0.0 }).collect();
    out.current = log.current.as_ref().map(|i| (0..keep).map(|k| i[k + d.current]).collect());
    out.t.truncate(keep);
    out.theta0.truncate(keep);
    out.theta1.truncate(keep);
    out
}

/// The arm rate θ̇0 [rad/s] at every sample: the derivative of the arm angle smoothed by the
/// zero-phase low-pass of stage 1 ([`FilterSettings::default`]).
///
/// # Errors
/// Those of [`LowPass::new`] (a log sampled too slowly for the filter).
pub fn arm_rate(log: &RigLog) -> Result<Vec<f64>, IdentError> {
    let filter = LowPass::new(&FilterSettings::default(), log.dt)?;
    Ok(derivative(&filter.filtfilt(&log.theta0), log.dt))
}

/// The least-squares fit of the current equation i = (clamp(v, ±v_max) − km·θ̇0)/Rm of
/// voltage-drive logs with a logged current.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurrentFit {
    /// Torque constant km [N·m/A].
    pub km: f64,
    /// Winding resistance Rm [Ω].
    pub rm: f64,
    /// RMS of the current's residuals [A]: its noise level.
    pub rms: f64,
    /// Number of samples fitted.
    pub samples: usize,
}

/// Fits the current equation over `logs` (voltage drive, with a current; others are skipped)
/// with the voltage limit `v_max` [V], each log with the delays `delays` removed, its rate from
/// [`arm_rate`] and the filter's edges left out. `None` when no log has a current or the fit
/// is degenerate (no voltage, or 1/Rm ≤ 0).
pub fn fit_current(logs: &[RigLog], v_max: f64, delays: Delays) -> Option<CurrentFit> {
    let (mut a11, mut a12, mut a22, mut b1, mut b2, mut ii, mut n) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0usize);
    for log in logs.iter().filter(|l| l.drive == DriveKind::Voltage && l.current.is_some()) {
        let l = undelayed(log, delays);
        let Some(i) = &l.current else { continue };
        let Ok(w) = arm_rate(&l) else { continue };
        let edge = LowPass::new(&FilterSettings::default(), l.dt).map_or(0, |f| f.edge_samples()).min(l.len() / 4);
        for k in edge.max(delays.input)..l.len().saturating_sub(edge) {
            // i = a·v − b·θ̇0 with a = 1/Rm, b = km/Rm.
            let v = l.tau[k].clamp(-v_max, v_max);
            let (x1, x2) = (v, -w[k]);
            a11 += x1 * x1;
            a12 += x1 * x2;
            a22 += x2 * x2;
            b1 += x1 * i[k];
            b2 += x2 * i[k];
            ii += i[k] * i[k];
            n += 1;
        }
    }
    let det = a11 * a22 - a12 * a12;
    if n < 3 || !(det > 1e-12 * a11 * a22) {
        return None;
    }
    let a = (a22 * b1 - a12 * b2) / det;
    let b = (a11 * b2 - a12 * b1) / det;
    let ss = (ii - a * b1 - b * b2).max(0.0);
    (a > 0.0 && a.is_finite() && b.is_finite()).then(|| CurrentFit {
        km: b / a,
        rm: 1.0 / a,
        rms: (ss / (n - 2) as f64).sqrt(),
        samples: n,
    })
}

/// The delays of voltage-drive `logs` with a current: the pair (d_u, d_i) in 0..=[`MAX_DELAY`]
/// whose current equation ([`fit_current`]) leaves the least residual, with that residual [A],
/// and the least residual of a pair of another sum d_u + d_i [A] (the sum is what the current
/// equation tells sharply). `None` when no log has a current.
pub fn estimate_delays(logs: &[RigLog], v_max: f64) -> Option<(Delays, f64, f64)> {
    let mut found: Vec<(Delays, f64)> = Vec::new();
    for input in 0..=MAX_DELAY {
        for current in 0..=MAX_DELAY {
            let d = Delays { input, current };
            if let Some(f) = fit_current(logs, v_max, d) {
                found.push((d, f.rms));
            }
        }
    }
    found.sort_by(|a, b| a.1.total_cmp(&b.1));
    let best = *found.first()?;
    let sum = |d: &Delays| d.input + d.current;
    let next = found.iter().find(|(d, _)| sum(d) != sum(&best.0)).map_or(f64::NAN, |s| s.1);
    Some((best.0, best.1, next))
}

/// The least-squares fit of a current loop's recursion on current-drive logs with a logged
/// current: i_{k+1} − u_c,k = a·(i_k − u_c,k) with u_c,k = clamp(u_k, ±i_max), a = e^{−wc·T}.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopFit {
    /// Loop bandwidth wc = −ln(a)/T [rad/s].
    pub wc: f64,
    /// RMS of the recursion's residuals [A]: √(1 + a²) times the current's noise level (the
    /// recursion holds two noisy samples); [`loop_residual`] gives the noise itself.
    pub rms: f64,
    /// Number of sample pairs fitted.
    pub samples: usize,
}

/// Fits the current loop's recursion over `logs` (current drive, with a current; others are
/// skipped) with the current limit `i_max` [A], each log with the delays `delays` removed.
/// `None` when no log has a current or the fit gives no decay 0 < a < 1.
pub fn fit_loop(logs: &[RigLog], i_max: f64, delays: Delays) -> Option<LoopFit> {
    let (mut xx, mut xy, mut yy, mut n, mut dt) = (0.0, 0.0, 0.0, 0usize, f64::NAN);
    for log in logs.iter().filter(|l| l.drive == DriveKind::Current && l.current.is_some()) {
        let l = undelayed(log, delays);
        let Some(i) = &l.current else { continue };
        dt = l.dt;
        for k in delays.input..l.len().saturating_sub(1) {
            let uc = l.tau[k].clamp(-i_max, i_max);
            let (x, y) = (i[k] - uc, i[k + 1] - uc);
            xx += x * x;
            xy += x * y;
            yy += y * y;
            n += 1;
        }
    }
    if n < 3 || !(xx > 0.0) {
        return None;
    }
    let a = xy / xx;
    let ss = (yy - a * xy).max(0.0);
    (a > 0.0 && a < 1.0).then(|| LoopFit { wc: -a.ln() / dt, rms: (ss / (n - 1) as f64).sqrt(), samples: n })
}

/// The RMS [A] of a current drive's logged current against the loop's current simulated from
/// the commands of `logs` (current drive, with a current; others are skipped), each log with
/// the delays `delays` removed, and the number of samples: the loop of bandwidth `wc` [rad/s]
/// from rest (i_(k+1) = a·i_k + (1 − a)·clamp(u_k, ±i_max), a = e^{−wc·T},
/// [`furuta_model::LOOP_INITIAL_CURRENT`] at the log's start), or the ideal loop
/// i_k = clamp(u_k, ±i_max) for wc = 0. The simulated current carries no noise, so the
/// residual is the current's noise at the right delays and wc, unlike that of [`fit_loop`]'s
/// recursion, whose regressor is the noisy logged current. `None` when no log has a current.
pub fn loop_residual(logs: &[RigLog], i_max: f64, wc: f64, delays: Delays) -> Option<(f64, usize)> {
    shifted_loop_residual(&shifted_current_logs(logs, delays), i_max, wc, delays.input)
}

/// The current-drive logs of `logs` with a logged current, shifted by `delays` ([`undelayed`]):
/// what [`shifted_loop_residual`] reads, made once for a search over the bandwidth.
fn shifted_current_logs(logs: &[RigLog], delays: Delays) -> Vec<RigLog> {
    logs.iter().filter(|l| l.drive == DriveKind::Current && l.current.is_some()).map(|l| undelayed(l, delays)).collect()
}

/// [`loop_residual`] of logs already shifted by their delays, the first `input_delay` samples of
/// each left out.
fn shifted_loop_residual(shifted: &[RigLog], i_max: f64, wc: f64, input_delay: usize) -> Option<(f64, usize)> {
    let (mut ss, mut n) = (0.0, 0usize);
    for l in shifted {
        let Some(i) = &l.current else { continue };
        let a = if wc > 0.0 { (-wc * l.dt).exp() } else { 0.0 };
        let mut sim = furuta_model::LOOP_INITIAL_CURRENT;
        for k in 0..l.len() {
            let uc = l.tau[k].clamp(-i_max, i_max);
            let now = if wc > 0.0 { sim } else { uc };
            if k >= input_delay {
                let r = i[k] - now;
                ss += r * r;
                n += 1;
            }
            sim = a * sim + (1.0 - a) * uc;
        }
    }
    (n >= 3).then(|| ((ss / n as f64).sqrt(), n))
}

/// [`loop_residual`] at the bandwidth that makes it least, found by golden-section search on
/// ln wc from `wc0`/30 to 30·`wc0` [rad/s] (`wc0` > 0): the residual [A], the number of samples
/// and that bandwidth [rad/s]; the ideal loop's residual and 0 for `wc0` = 0.
pub fn loop_residual_best(logs: &[RigLog], i_max: f64, wc0: f64, delays: Delays) -> Option<(f64, usize, f64)> {
    if !(wc0 > 0.0) {
        return loop_residual(logs, i_max, 0.0, delays).map(|(r, n)| (r, n, 0.0));
    }
    let shifted = shifted_current_logs(logs, delays);
    let f = |x: f64| shifted_loop_residual(&shifted, i_max, x.exp(), delays.input).map_or(f64::INFINITY, |r| r.0);
    let (mut lo, mut hi) = ((wc0 / 30.0).ln(), (wc0 * 30.0).ln());
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut x1, mut x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..60 {
        if f1 < f2 {
            (hi, x2, f2) = (x2, x1, f1);
            x1 = hi - g * (hi - lo);
            f1 = f(x1);
        } else {
            (lo, x1, f1) = (x1, x2, f2);
            x2 = lo + g * (hi - lo);
            f2 = f(x2);
        }
    }
    let wc = (0.5 * (lo + hi)).exp();
    shifted_loop_residual(&shifted, i_max, wc, delays.input).map(|(r, n)| (r, n, wc))
}

/// Least rise of the current's sum of squared residuals, in units of its noise variance, that
/// a larger delay must buy over a smaller one to be taken (a likelihood-ratio test at
/// χ²₁ ≈ 10, p ≈ 0.0016): where the excitation is too smooth to tell a delay from the loop's
/// lag 1/wc, the smaller delay stands.
const DELAY_EVIDENCE: f64 = 10.0;

/// The delays of current-drive `logs` with a logged current, as [`estimate_delays`] finds them
/// for a voltage drive: the pair (d_u, d_i) in 0..=[`MAX_DELAY`] whose loop current, simulated
/// from the commands with the current limit `i_max` [A] and its best bandwidth near `wc0`
/// [rad/s] (the ideal loop for `wc0` = 0; [`loop_residual`]), leaves the least residual, of
/// the least sum d_u + d_i whose sum of squares is within `DELAY_EVIDENCE` noise variances
/// of the best; that residual [A]; and the least residual of a pair of another sum [A]. The
/// loop tells only the sum: its current follows the command d_u + d_i samples after its row.
/// `None` when no log has a current.
pub fn estimate_loop_delays(logs: &[RigLog], i_max: f64, wc0: f64) -> Option<(Delays, f64, f64)> {
    let mut found: Vec<(Delays, f64, usize)> = Vec::new();
    for input in 0..=MAX_DELAY {
        for current in 0..=MAX_DELAY {
            let d = Delays { input, current };
            if let Some((rms, n, _)) = loop_residual_best(logs, i_max, wc0, d) {
                found.push((d, rms, n));
            }
        }
    }
    let sum = |d: &Delays| d.input + d.current;
    let (_, best_rms, _) = *found.iter().min_by(|a, b| a.1.total_cmp(&b.1))?;
    let variance = best_rms * best_rms;
    // Each sum's best pair, and of those the least sum whose fit is as good as the best's.
    let mut by_sum: Vec<(Delays, f64, usize)> = Vec::new();
    for &(d, rms, n) in &found {
        match by_sum.iter_mut().find(|b| sum(&b.0) == sum(&d)) {
            Some(b) if rms < b.1 => *b = (d, rms, n),
            Some(_) => {}
            None => by_sum.push((d, rms, n)),
        }
    }
    by_sum.sort_by_key(|b| sum(&b.0));
    let ss = |rms: f64, n: usize| rms * rms * n as f64;
    let best_ss = by_sum.iter().map(|b| ss(b.1, b.2)).fold(f64::INFINITY, f64::min);
    let chosen = *by_sum.iter().find(|b| ss(b.1, b.2) <= best_ss + DELAY_EVIDENCE * variance)?;
    let next = by_sum.iter().filter(|b| sum(&b.0) != sum(&chosen.0)).map(|b| b.1).fold(f64::NAN, f64::min);
    Some((chosen.0, chosen.1, next))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn log(n: usize) -> RigLog {
        let mut l = RigLog::torque_log(
            "x",
            0.002,
            (0..n).map(|k| k as f64 * 0.002).collect(),
            (0..n).map(|k| (k as f64 * 0.37).sin()).collect(),
            (0..n).map(|k| (k as f64 * 0.01).sin()).collect(),
            vec![0.0; n],
        );
        l.drive = DriveKind::Voltage;
        l
    }

    #[test]
    fn delays_parse_and_refuse() {
        assert_eq!(Delays::parse("voltage=1,current=2").unwrap(), Delays { input: 1, current: 2 });
        assert_eq!(Delays::parse("current_command=3").unwrap(), Delays { input: 3, current: 0 });
        for bad in ["voltage=4", "volts=1", "voltage", "current=-1"] {
            let e = Delays::parse(bad).unwrap_err().to_string();
            assert!(e.contains("delay"), "{bad}: {e}");
        }
    }

    #[test]
    fn undelayed_shifts_each_channel() {
        let mut l = log(50);
        l.current = Some((0..50).map(|k| k as f64).collect());
        let u = undelayed(&l, Delays { input: 2, current: 1 });
        assert_eq!(u.len(), 49);
        assert_eq!(&u.tau[..2], &[0.0, 0.0]);
        assert_eq!(u.tau[5], l.tau[3]);
        assert_eq!(u.current.as_ref().unwrap()[5], 6.0);
        assert_eq!(u.theta0[7], l.theta0[7]);
    }

    #[test]
    fn the_current_equation_gives_km_and_rm_and_the_delays() {
        // i = (v − km·θ̇0)/Rm with θ̇0 the derivative of the smooth θ0 (the filter passes it).
        let (km, rm) = (0.042, 8.4);
        let mut l = log(3000);
        l.theta0 = (0..3000).map(|k| 2.0 * (k as f64 * 0.002 * 3.0).sin()).collect();
        let w: Vec<f64> = (0..3000).map(|k| 6.0 * (k as f64 * 0.002 * 3.0).cos()).collect();
        let truth = Delays { input: 1, current: 2 };
        let applied: Vec<f64> = (0..3000).map(|k| if k >= 1 { l.tau[k - 1] } else { 0.0 }).collect();
        let true_i: Vec<f64> = (0..3000).map(|k| (applied[k] - km * w[k]) / rm).collect();
        l.current = Some((0..3000usize).map(|k| true_i[k.saturating_sub(2)]).collect());
        let (d, rms, next) = estimate_delays(&[l.clone()], f64::INFINITY).unwrap();
        assert_eq!(d, truth);
        assert!(rms < 0.1 * next, "{rms} {next}");
        let f = fit_current(&[l], f64::INFINITY, d).unwrap();
        assert!((f.km / km - 1.0).abs() < 1e-3 && (f.rm / rm - 1.0).abs() < 1e-3, "{f:?}");
    }
}

#[cfg(test)]
mod loop_tests {
    use super::*;
    use furuta_model::{Drive, DriveParameters};

    /// A square command's current loop and its logging, for [`square_loop_log`].
    struct SquareLoop {
        /// The loop's bandwidth [rad/s].
        wc: f64,
        /// The sample period [s].
        dt: f64,
        /// The number of samples.
        n: usize,
        /// The samples of each half period of the command.
        half: usize,
        /// The command's two levels (high, low) [A].
        levels: (f64, f64),
        /// The RMS of the current's uniform noise [A].
        noise: f64,
        /// The noise's seed.
        seed: u64,
        /// The samples the current is logged late.
        late: usize,
    }

    /// A current-drive log of a loop of bandwidth `wc` [rad/s] sampled every `dt` [s] for `n`
    /// samples under a square command (`hi` / `lo` [A], `half` samples each), its exact current
    /// logged `late` samples late with uniform noise of RMS `noise` [A] (seeded by `seed`).
    fn square_loop_log(s: SquareLoop) -> RigLog {
        let SquareLoop { wc, dt, n, half, levels: (hi, lo), noise, seed, late } = s;
        let d = Drive { kind: DriveKind::Current, parameters: DriveParameters { wc, ..DriveParameters::DEFAULT } };
        let u: Vec<f64> = (0..n).map(|k| if (k / half) % 2 == 0 { hi } else { lo }).collect();
        let mut i = vec![0.0; n];
        for k in 1..n {
            i[k] = d.loop_current(i[k - 1], u[k - 1], dt);
        }
        let mut seed = seed;
        let mut noise = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * noise * 12f64.sqrt()
        };
        let mut l = RigLog::torque_log("x", dt, (0..n).map(|k| k as f64 * dt).collect(), u, vec![0.0; n], vec![0.0; n]);
        l.drive = DriveKind::Current;
        l.current = Some((0..n).map(|k| i[k.saturating_sub(late)] + noise()).collect());
        l
    }

    #[test]
    fn the_loop_recursion_gives_wc() {
        // the loop's exact current for a square-wave command, with 1 mA of noise
        let wc = 200.0;
        let l = square_loop_log(SquareLoop {
            wc,
            dt: 1e-3,
            n: 4000,
            half: 50,
            levels: (1.0, -0.5),
            noise: 1e-3,
            seed: 1,
            late: 0,
        });
        let f = fit_loop(&[l], f64::INFINITY, Delays::default()).unwrap();
        assert!((f.wc / wc - 1.0).abs() < 0.02, "{f:?}");
        assert!(f.rms > 1e-3 && f.rms < 2e-3, "{f:?}");
    }

    #[test]
    fn the_loop_run_from_the_commands_finds_a_current_delay_and_the_bandwidth() {
        // A loop of wc = 200 rad/s under square steps, its current logged one sample late with
        // 1 mA of uniform noise; the search starts from wc = 100 rad/s.
        let wc = 200.0;
        let l = square_loop_log(SquareLoop {
            wc,
            dt: 1e-3,
            n: 4000,
            half: 37,
            levels: (0.8, -0.3),
            noise: 1e-3,
            seed: 7,
            late: 1,
        });
        let logs = [l];
        let (found, rms, next) = estimate_loop_delays(&logs, 2.0, 100.0).unwrap();
        assert_eq!(found.input + found.current, 1, "{found:?}");
        assert!((rms / 1e-3 - 1.0).abs() < 0.1 && next > 3.0 * rms, "{rms} A, next {next} A");
        let (_, _, best) = loop_residual_best(&logs, 2.0, 100.0, Delays { input: 0, current: 1 }).unwrap();
        assert!((best / wc - 1.0).abs() < 0.01, "wc {best}");
        // Without the delay the residual is the steps' misfit, far above the noise.
        let (r0, _) = loop_residual(&logs, 2.0, wc, Delays::default()).unwrap();
        assert!(r0 > 10.0 * rms, "{r0} A");
    }
}
