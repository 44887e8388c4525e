//! Stage 1's estimate of each log's pendulum zero offset c1 [rad] (θ1 as logged = θ1 + c1).
//!
//! The gravity torque of the pendulum equation at the physical angle θ1 − c1 is linear in two
//! coefficients: m1·g·l1·sin(θ1 − c1) = (m1·g·l1·cos c1)·sin θ1 − (m1·g·l1·sin c1)·cos θ1. So
//! the regression of [`crate::regressor`] gains one column per log, cos θ1 in that log's
//! pendulum rows, whose coefficient S = m1·g·l1·sin c1 gives c1 = atan2(S, P5) with P5 the
//! gravity column's coefficient m1·g·l1·cos c1. The other terms of the model hold θ1 too
//! (sin²θ1, cos θ1 of the coupling), but with a far smaller weight near the hanging rest; the
//! output-error stage then estimates the offset in the whole model, started from this one.

use furuta_model::state::N_JOINTS;
use nalgebra::{DMatrix, DVector};

use crate::filter::LowPass;
use crate::regressor::{CORE_BASE_COUNT as BASE_COUNT, Equation, Regression, RegressionSettings, base};
use crate::{IdentError, RigLog};

/// One log's offset from stage 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OffsetEstimate {
    /// c1 [rad].
    pub value: f64,
    /// Its standard error from the regression's residuals [rad] (the filtered derivatives
    /// taken as exact).
    pub stderr: f64,
}

/// The pendulum zero offset of every log of `logs` by least squares on the regression of stage
/// 1 with a cos θ1 column per log (see the module's text); `eps` [rad/s] is the Coulomb law's
/// velocity scale. Each equation is weighed by the inverse of its residual RMS after a first
/// solve.
///
/// # Errors
/// The errors of [`Regression::from_logs`]; [`IdentError::Solver`] when the augmented
/// regression cannot be solved (no finite solution).
pub fn theta1_offsets(
    logs: &[RigLog],
    eps: f64,
    settings: &RegressionSettings,
) -> Result<Vec<OffsetEstimate>, IdentError> {
    let reg = Regression::from_logs(logs, eps, settings)?;
    let cos = cos_columns(logs, &reg, settings)?;
    let k = logs.len();
    let n = BASE_COUNT + k;
    let m = reg.y.len();
    // The augmented row r: the regression's row, and cos θ1 in its log's column (pendulum rows).
    // The paper's model's columns only: the spring's and the bias's (p10, p11) are left out, as
    // in a fit without those terms; the output-error stage estimates the offsets with them.
    let row = |r: usize| {
        let mut v = DVector::zeros(n);
        for c in 0..BASE_COUNT {
            v[c] = reg.phi[(r, c)];
        }
        if reg.equation[r] == Equation::Pendulum {
            v[BASE_COUNT + reg.log_index[r]] = cos[r];
        }
        v
    };
    // Normal equations accumulated row by row (a 30-minute log has millions of rows: no
    // second copy of the regression), in columns scaled to unit norm.
    let mut weights = [1.0, 1.0];
    let mut solution = None;
    for pass in 0..2 {
        let w = |r: usize| if reg.equation[r] == Equation::Arm { weights[0] } else { weights[1] };
        let mut ata = DMatrix::<f64>::zeros(n, n);
        let mut aty = DVector::<f64>::zeros(n);
        let mut yy = 0.0;
        for r in 0..m {
            let v = row(r) * w(r);
            let yr = reg.y[r] * w(r);
            ata.ger(1.0, &v, &v, 1.0);
            aty.axpy(yr, &v, 1.0);
            yy += yr * yr;
        }
        let norms: Vec<f64> = (0..n).map(|c| ata[(c, c)].sqrt()).map(|v| if v > 0.0 { v } else { 1.0 }).collect();
        let scaled = DMatrix::from_fn(n, n, |i, j| ata[(i, j)] / (norms[i] * norms[j]));
        let rhs = DVector::from_fn(n, |i, _| aty[i] / norms[i]);
        let svd = scaled.clone().svd(true, true);
        let max = svd.singular_values.max();
        let z = svd.solve(&rhs, 1e-12 * max).map_err(|e| IdentError::Solver {
            stage: "least squares",
            message: format!("the regression of the pendulum's zero offset cannot be solved: {e}"),
        })?;
        let x = DVector::from_fn(n, |c, _| z[c] / norms[c]);
        // Residuals of each equation, unweighted, for the next pass's weights.
        let mut ss = [0.0; N_JOINTS];
        let mut count = [0usize; N_JOINTS];
        for r in 0..m {
            let e = if reg.equation[r] == Equation::Arm { 0 } else { 1 };
            ss[e] += (reg.y[r] - row(r).dot(&x)).powi(2);
            count[e] += 1;
        }
        let weighted_ss = (yy - 2.0 * rhs.dot(&z) + z.dot(&(&scaled * &z))).max(0.0);
        let sigma2 = weighted_ss / m.saturating_sub(n).max(1) as f64;
        let cov = svd.pseudo_inverse(1e-12 * max).ok().map(|c| c * sigma2);
        solution = Some((x, cov, norms));
        if count[0] == 0 || pass == 1 {
            // Arm-locked logs only: nothing to weigh against.
            break;
        }
        for e in 0..N_JOINTS {
            let rms = (ss[e] / count[e].max(1) as f64).sqrt();
            if rms > 0.0 && rms.is_finite() {
                weights[e] = 1.0 / rms;
            }
        }
    }
    let Some((x, cov, norms)) = solution else {
        return Err(IdentError::Solver { stage: "least squares", message: "no solution".into() });
    };
    let p5 = x[base::GRAVITY];
    let g = BASE_COUNT;
    Ok((0..k)
        .map(|l| {
            let s = x[g + l];
            let value = s.atan2(p5);
            // δc = (P5·δS − S·δP5)/(P5² + S²), with the covariance of (P5, S).
            let stderr = cov.as_ref().map_or(f64::NAN, |c| {
                let (i, j) = (base::GRAVITY, g + l);
                let var = |a: usize, b: usize| c[(a, b)] / (norms[a] * norms[b]);
                let d = p5 * p5 + s * s;
                let v = (p5 * p5 * var(j, j) + s * s * var(i, i) - 2.0 * p5 * s * var(i, j)) / (d * d);
                v.max(0.0).sqrt()
            });
            OffsetEstimate { value, stderr }
        })
        .collect())
}

/// Most regressions [`refined_theta1_offsets`] builds [1].
const MAX_PASSES: usize = 5;

/// [`theta1_offsets`] refined over the other terms that hold θ1: the gravity columns alone give
/// a fraction of the offset where the coupling torque m1·L0·l1·cos θ1·θ̈0 is of the gravity
/// torque's size (measured: 45 % of a 0.01 rad offset on a 50 mN·m multisine of the example
/// rig), so the logs are shifted by the estimate and estimated again, the geometric series of
/// the corrections summed from the ratio of the last two, until a correction is below a tenth
/// of its standard error (at most [`MAX_PASSES`] regressions). A log whose corrections do not
/// shrink ([`MAX_RATIO`]) gets 0 and a NaN standard error: stage 1 does not tell its offset.
///
/// # Errors
/// Those of [`theta1_offsets`].
pub fn refined_theta1_offsets(
    logs: &[RigLog],
    eps: f64,
    settings: &RegressionSettings,
) -> Result<Vec<OffsetEstimate>, IdentError> {
    let mut total = vec![0.0; logs.len()];
    let mut previous: Vec<Option<f64>> = vec![None; logs.len()];
    // A log whose corrections do not shrink is one stage 1 cannot tell the offset of: 0, untrusted.
    let mut untrusted = vec![false; logs.len()];
    let mut shifted = logs.to_vec();
    let mut last = Vec::new();
    for _ in 0..MAX_PASSES {
        let found = theta1_offsets(&shifted, eps, settings)?;
        if std::env::var_os("FURUTA_DEBUG_OFFSET").is_some() {
            eprintln!("offset pass: total {total:?} found {found:?}");
        }
        let mut done = true;
        for (i, o) in found.iter().enumerate() {
            if untrusted[i] || !(o.value.abs() > 0.1 * o.stderr) {
                continue;
            }
            done = false;
            let ratio = previous[i].map(|p| o.value / p);
            if ratio.is_some_and(|r| !(r.abs() <= MAX_RATIO)) {
                untrusted[i] = true;
                total[i] = 0.0;
                continue;
            }
            // The corrections shrink by a ratio ρ each pass: what is left is step·ρ/(1 − ρ).
            let rho = ratio.map_or(0.0, |r| r.max(0.0));
            total[i] += o.value / (1.0 - rho);
            previous[i] = Some(o.value);
        }
        last = found;
        if done {
            break;
        }
        for (l, (orig, &c)) in shifted.iter_mut().zip(logs.iter().zip(&total)) {
            for (v, &y) in l.theta1.iter_mut().zip(&orig.theta1) {
                *v = y - c;
            }
        }
    }
    Ok(total
        .iter()
        .zip(&last)
        .zip(&untrusted)
        .map(|((&value, o), &bad)| OffsetEstimate { value, stderr: if bad { f64::NAN } else { o.stderr } })
        .collect())
}

/// Largest ratio of two successive corrections of [`refined_theta1_offsets`] [1]: a larger one
/// does not converge (measured: 0.0049 then 0.0199 rad on a 1.2 s piece of a frictionless log,
/// whose extrapolation then ran to 5 rad).
const MAX_RATIO: f64 = 0.7;

/// cos θ1 of the filtered pendulum angle at every row of `reg` (built from `logs` with
/// `settings`), in the regression's row order: per log, per kept sample, the arm row (unless
/// arm-locked), then the pendulum row.
fn cos_columns(logs: &[RigLog], reg: &Regression, settings: &RegressionSettings) -> Result<Vec<f64>, IdentError> {
    let dt = reg.dt;
    let filter = LowPass::new(&settings.filter, dt)?;
    let edge = filter.edge_samples();
    let step = settings.decimate.max(1);
    let mut out = Vec::with_capacity(reg.y.len());
    for log in logs {
        let th1 = filter.filtfilt(&log.theta1);
        for k in (edge..log.len().saturating_sub(edge)).step_by(step) {
            let c = th1[k].cos();
            if !log.arm_locked {
                out.push(c);
            }
            out.push(c);
        }
    }
    if out.len() != reg.y.len() {
        return Err(IdentError::Solver {
            stage: "least squares",
            message: format!("the offset columns have {} rows, the regression {}", out.len(), reg.y.len()),
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::{SynthSettings, example_rig, synthesize};
    use furuta_model::Excitation;

    #[test]
    fn the_offset_of_a_log_zeroed_off_hanging_is_found_by_the_gravity_columns() {
        let s = SynthSettings {
            parameters: example_rig(),
            duration: 10.0,
            cpr0: None,
            cpr1: None,
            torque_noise: 0.0,
            excitation: Excitation::Multisine { rms: 0.05, f_min: 0.2, f_max: 4.0, count: 8 },
            ..Default::default()
        };
        let log = synthesize(&s).unwrap();
        for c in [0.0, 0.01, -0.3] {
            let mut l = log.clone();
            l.theta1.iter_mut().for_each(|v| *v += c);
            let one = theta1_offsets(&[l.clone()], example_rig().eps, &RegressionSettings::default()).unwrap();
            let e = refined_theta1_offsets(&[l], example_rig().eps, &RegressionSettings::default()).unwrap();
            // The gravity columns alone give a part of it; refined over the whole regression, all.
            eprintln!("{c}: {:?} {:?}", e[0], one[0]);
            assert!(
                (e[0].value - c).abs() < 0.02 * c.abs() + e[0].stderr,
                "offset {c}: {:?} (one pass {:?})",
                e[0],
                one[0]
            );
            assert!(e[0].stderr.is_finite() && e[0].stderr > 0.0, "{:?}", e[0]);
        }
    }
}
