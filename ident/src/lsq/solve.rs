//! The least-squares solve of stage 1 ([`solve`], [`solve_with`]): the columns scaled to unit
//! norm, the SVD, the excited subspace, the standard errors and the re-weighting of the
//! equations.

use furuta_model::state::N_JOINTS;
use nalgebra::{DMatrix, DVector};

use crate::IdentError;
use crate::regressor::{BASE_COUNT, BASE_NAMES, Equation, Regression};

/// Settings of the least-squares solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LsqSettings {
    /// Re-weight each equation by the inverse of its residual RMS after a first
    /// solve, and solve again (feasible generalised least squares). Default true.
    pub reweight: bool,
    /// Scaled singular values below this fraction of the largest count as not
    /// excited [1]. Default 1e-6 (a direction determined a million times worse
    /// than the best one carries no information at encoder resolution).
    pub rank_tolerance: f64,
    /// Columns whose RMS is below this count as zero (nothing in the logs moves
    /// them), in the column's own unit. Default 1e-9.
    pub zero_column: f64,
    /// Subtract the expected quantisation errors E[ΔΦᵀΔΦ] ([`Regression::noise`])
    /// from ΦᵀΦ: bias-compensated least squares, which removes most of the
    /// errors-in-variables bias of noisy accelerations. Default true.
    pub bias_compensation: bool,
}

impl Default for LsqSettings {
    fn default() -> Self {
        Self { reweight: true, rank_tolerance: 1e-6, zero_column: 1e-9, bias_compensation: true }
    }
}

/// A combination of base parameters the data do not determine.
#[derive(Debug, Clone, PartialEq)]
pub struct Direction {
    /// Its singular value relative to the largest (0 for a zero column) [1].
    pub relative_singular_value: f64,
    /// The direction in column-scaled base parameters, unit length.
    pub vector: [f64; BASE_COUNT],
    /// The base parameters that dominate it (|component| ≥ 0.1), largest first.
    pub parameters: Vec<&'static str>,
    /// The direction in words.
    pub description: String,
}

/// The result of stage 1.
#[derive(Debug, Clone, PartialEq)]
pub struct LeastSquares {
    /// Base parameters p1…p9 (minimum-norm solution; fixed ones at their values).
    pub p: [f64; BASE_COUNT],
    /// One standard error of each base parameter; 0 for fixed ones, `None` for not identifiable ones.
    pub stderr: [Option<f64>; BASE_COUNT],
    /// Covariance of the base parameters σ²(ΦᵀΦ)⁻¹ on the excited subspace (9 × 9).
    pub covariance: DMatrix<f64>,
    /// Residual variance σ² of the weighted rows [N²·m²].
    pub sigma2: f64,
    /// Numerical rank of the column-scaled regressor (free columns only).
    pub rank: usize,
    /// Number of free base parameters.
    pub free: usize,
    /// Condition number of the column-scaled regressor over its excited subspace [1].
    pub condition: f64,
    /// Singular values of the column-scaled regressor, largest first.
    pub singular_values: Vec<f64>,
    /// The directions the data do not excite.
    pub unexcited: Vec<Direction>,
    /// Whether each base parameter is determined by the data (fixed ones count as determined).
    pub identifiable: [bool; BASE_COUNT],
    /// Rows of the regression.
    pub rows: usize,
    /// Residual RMS of the (arm, pendulum) equation [N·m], unweighted.
    pub residual_rms: [f64; N_JOINTS],
    /// Row weights of the final solve (arm, pendulum).
    pub weights: [f64; N_JOINTS],
    /// Base parameters held at given values.
    pub fixed: [Option<f64>; BASE_COUNT],
    /// The logs carry no torque, so nothing sets the scale of the parameters.
    pub no_torque: bool,
    /// The logs' sources.
    pub logs: Vec<String>,
    /// Whether the quantisation bias was subtracted (it is not when the
    /// compensated normal matrix is not positive definite: the noise would dominate).
    pub bias_compensated: bool,
    /// The fraction of the variance of the arm equation's torque that the fit explains,
    /// R² = 1 − Σ r² / Σ (τ − τ̄)² over the arm rows [1]; NaN when the logs carry no varying torque.
    /// Below [`POOR_FIT_EXPLAINED`] the fit is a poor one ([`crate::FitStatus::PoorFit`]).
    pub explained: f64,
    /// Why the logs' input is too small to fit, when it is (set by the pipeline, which knows the
    /// rig's nominal parameters): the reason of a poor fit in place of the hint on the units.
    pub weak_input: Option<String>,
}

/// The fraction of the torque variance (R², [`LeastSquares::explained`]) below which a
/// least-squares fit is reported as a poor fit [1].
///
/// Measured (`furuta identify --method ls`, 10 s at 1 kHz, ×4 encoders of 500 and 1024 lines,
/// 1 mN·m of unlogged torque noise unless said): `furuta synth` default (0.05 N·m RMS multisine)
/// R² = 0.886 (seed 1), 0.998 and 0.997 (seeds 2, 3); the same with 10 mN·m of torque noise
/// 0.587 (seed 1), 0.989, 0.994; with 20 mN·m 0.989; the synthetic rig of the tests 0.996;
/// a ±0.08 N·m pulse train 0.998, the same noise-free with exact angles 1.000; a chirp 0.995;
/// the paper's 0.17 N·m pulse (6 s) 0.989. Logs of pure noise (5 s of uniform random angles in
/// ±3 rad and torque in ±0.1 N·m, or Gaussian ones of 0.01 rad and 0.05 N·m) give R² from −0.01
/// to 0.027; the multisine log read with θ0 and θ1 swapped 0.062. (The real drop test has no
/// torque: it is not checked.) A fifth of the variance sits well between the two populations.
pub const POOR_FIT_EXPLAINED: f64 = 0.2;

/// Solves the regression with every base parameter free.
///
/// # Errors
/// As [`solve_with`].
pub fn solve(reg: &Regression, settings: &LsqSettings) -> Result<LeastSquares, IdentError> {
    solve_with(reg, &[None; BASE_COUNT], settings)
}

/// Solves the regression with some base parameters held at given values
/// (their columns move to the right-hand side); see `fixed_base_parameters` (the physical reading).
///
/// # Errors
/// [`IdentError::InvalidOption`] for a non-finite fixed value or a bad setting,
/// [`IdentError::Solver`] if the SVD fails or the regression is not finite.
pub fn solve_with(
    reg: &Regression,
    fixed: &[Option<f64>; BASE_COUNT],
    settings: &LsqSettings,
) -> Result<LeastSquares, IdentError> {
    if !(settings.rank_tolerance > 0.0 && settings.rank_tolerance < 1.0) {
        return Err(IdentError::InvalidOption {
            name: "rank-tolerance".into(),
            message: format!("{} is not in (0, 1)", settings.rank_tolerance),
        });
    }
    if fixed.iter().flatten().any(|v| !v.is_finite()) {
        return Err(IdentError::InvalidOption { name: "fixed".into(), message: "a fixed value is not finite".into() });
    }
    if !reg.phi.iter().chain(reg.y.iter()).all(|v| v.is_finite()) {
        return Err(IdentError::Solver {
            stage: "least squares",
            message: "the regression has non-finite entries".into(),
        });
    }
    let first = solve_once(reg, fixed, settings)?;
    if !settings.reweight || first.no_torque || reg.arm_rows() == 0 || reg.arm_rows() == reg.rows() {
        return Ok(first);
    }
    let [ra, rp] = first.residual_rms;
    let scale = reg.y.amax().max(f64::MIN_POSITIVE);
    if ra <= 1e-12 * scale || rp <= 1e-12 * scale {
        return Ok(first); // exact data: nothing to balance
    }
    let weighted = reg.weighted([1.0, ra / rp])?;
    solve_once(&weighted, fixed, settings)
}

/// The SVD of the column-scaled free columns A (A_ic = Φ_i,moving[c] / scale[c]) without
/// forming A: A = QR by Householder QR of the rows in blocks, each block stacked under the R
/// so far (Golub & Van Loan, "Matrix Computations", 4th ed., §5.2 and §5.3.8), then the SVD
/// of the small R. Returns that SVD (its U is R's, so Uᵀ(Qᵀy) stands for Uᵀy of A's) and Qᵀy
/// restricted to R's rows. A and its m × k factor U would take two more copies of the
/// regression matrix (350 MB for a 30-minute log at 1 kHz).
fn compressed_svd(
    reg: &Regression,
    moving: &[usize],
    scale: &[f64],
    y: &DVector<f64>,
) -> (nalgebra::SVD<f64, nalgebra::Dyn, nalgebra::Dyn>, DVector<f64>) {
    const BLOCK: usize = 4096;
    let k = moving.len();
    let m = reg.rows();
    // The upper-triangular factor of [A | y] so far, (k + 1) × (k + 1).
    let mut r = DMatrix::<f64>::zeros(0, k + 1);
    let mut start = 0;
    while start < m {
        let rows = BLOCK.min(m - start);
        let top = r.nrows();
        let mut stack = DMatrix::<f64>::zeros(top + rows, k + 1);
        stack.view_mut((0, 0), (top, k + 1)).copy_from(&r);
        for i in 0..rows {
            for (c, &j) in moving.iter().enumerate() {
                stack[(top + i, c)] = reg.phi[(start + i, j)] / scale[c];
            }
            stack[(top + i, k)] = y[start + i];
        }
        r = stack.qr().r();
        start += rows;
    }
    let n = r.nrows().min(k);
    let rk = r.view((0, 0), (n, k)).into_owned();
    let qty = r.view((0, k), (n, 1)).column(0).into_owned();
    (rk.svd(true, true), qty)
}

fn solve_once(
    reg: &Regression,
    fixed: &[Option<f64>; BASE_COUNT],
    settings: &LsqSettings,
) -> Result<LeastSquares, IdentError> {
    let m = reg.rows();
    let mut y = reg.y.clone();
    for (j, v) in fixed.iter().enumerate() {
        if let Some(v) = v {
            y -= reg.phi.column(j) * *v;
        }
    }
    let arm_torque = reg
        .equation
        .iter()
        .zip(reg.y.iter())
        .filter(|(e, _)| **e == Equation::Arm)
        .fold(0.0f64, |a, (_, v)| a.max(v.abs()));
    // A base parameter held at a value other than 0 sets the scale as a torque would; one held
    // at 0 (an optional term left off) does not.
    let no_torque = arm_torque == 0.0 && fixed.iter().flatten().all(|&v| v == 0.0);

    // Free columns, and among them the ones the logs move at all.
    let rms = |j: usize| (reg.phi.column(j).norm_squared() / m.max(1) as f64).sqrt();
    let free: Vec<usize> = (0..BASE_COUNT).filter(|&j| fixed[j].is_none()).collect();
    let moving: Vec<usize> = free.iter().copied().filter(|&j| rms(j) > settings.zero_column).collect();
    let mut unexcited: Vec<Direction> = free
        .iter()
        .filter(|j| !moving.contains(j))
        .map(|&j| {
            let mut vector = [0.0; BASE_COUNT];
            vector[j] = 1.0;
            Direction {
                relative_singular_value: 0.0,
                vector,
                parameters: vec![BASE_NAMES[j]],
                description: format!("{} does not appear in the logs: its regressor column is zero", BASE_NAMES[j]),
            }
        })
        .collect();

    let mut p = [0.0; BASE_COUNT];
    for (j, v) in fixed.iter().enumerate() {
        if let Some(v) = v {
            p[j] = *v;
        }
    }
    let mut covariance = DMatrix::zeros(BASE_COUNT, BASE_COUNT);
    let mut singular_values = Vec::new();
    let mut rank = 0;
    let mut condition = f64::INFINITY;
    let mut sigma2 = y.norm_squared() / m.max(1) as f64;
    let mut compensated = false;
    let mut explained = f64::NAN;
    if !moving.is_empty() && m > 0 {
        let scale: Vec<f64> = moving.iter().map(|&j| reg.phi.column(j).norm()).collect();
        let (svd, qty) = compressed_svd(reg, &moving, &scale, &y);
        let (Some(u), Some(vt)) = (svd.u.as_ref(), svd.v_t.as_ref()) else {
            return Err(IdentError::Solver {
                stage: "least squares",
                message: "the SVD did not produce its factors".into(),
            });
        };
        let s = &svd.singular_values;
        // nalgebra sorts singular values in decreasing order.
        let smax = s.iter().copied().fold(0.0, f64::max);
        singular_values = s.iter().copied().collect();
        let keep: Vec<usize> = (0..s.len()).filter(|&i| s[i] > settings.rank_tolerance * smax).collect();
        rank = keep.len();
        let smin = keep.iter().map(|&i| s[i]).fold(f64::INFINITY, f64::min);
        condition = if rank > 0 { smax / smin } else { f64::INFINITY };
        let uty = u.transpose() * &qty;
        let mut z = DVector::zeros(moving.len());
        let mut cov_z = DMatrix::zeros(moving.len(), moving.len());
        for &i in &keep {
            let v = vt.row(i).transpose();
            z += &v * (uty[i] / s[i]);
            cov_z += &v * v.transpose() / (s[i] * s[i]);
        }
        if settings.bias_compensation && rank > 0 {
            // (AᵀA − N) z = Aᵀy + N_free,fixed·p_fixed on the excited subspace V_k.
            let noise = reg.weighted_noise();
            let nz = DMatrix::from_fn(moving.len(), moving.len(), |a, b| {
                noise[(moving[a], moving[b])] / (scale[a] * scale[b])
            });
            let rhs = DVector::from_fn(moving.len(), |a, _| {
                fixed.iter().enumerate().filter_map(|(j, v)| v.map(|v| noise[(moving[a], j)] * v)).sum::<f64>()
                    / scale[a]
            });
            let vk = DMatrix::from_fn(moving.len(), rank, |c, i| vt[(keep[i], c)]);
            let mut m_k = -(vk.transpose() * &nz * &vk);
            for (i, &k) in keep.iter().enumerate() {
                m_k[(i, i)] += s[k] * s[k];
            }
            let b = vk.transpose() * &rhs + DVector::from_fn(rank, |i, _| s[keep[i]] * uty[keep[i]]);
            if let Some(ch) = m_k.clone().cholesky() {
                let c = ch.solve(&b);
                z = &vk * c;
                cov_z = &vk * ch.inverse() * vk.transpose();
                compensated = true;
            }
        }
        for (c, &j) in moving.iter().enumerate() {
            p[j] = z[c] / scale[c];
        }
        let r = &reg.phi * DVector::from_column_slice(&p) - &reg.y;
        explained = explained_fraction(reg, &r);
        let dof = m.saturating_sub(rank).max(1);
        sigma2 = r.norm_squared() / dof as f64;
        for (c1, &j1) in moving.iter().enumerate() {
            for (c2, &j2) in moving.iter().enumerate() {
                covariance[(j1, j2)] = sigma2 * cov_z[(c1, c2)] / (scale[c1] * scale[c2]);
            }
        }
        for i in (0..s.len()).filter(|i| !keep.contains(i)) {
            let mut vector = [0.0; BASE_COUNT];
            for (c, &j) in moving.iter().enumerate() {
                vector[j] = vt[(i, c)];
            }
            unexcited.push(describe(vector, if smax > 0.0 { s[i] / smax } else { 0.0 }));
        }
    }
    let mut identifiable = [true; BASE_COUNT];
    for d in &unexcited {
        for (j, v) in d.vector.iter().enumerate() {
            if v.abs() >= 0.1 {
                identifiable[j] = false;
            }
        }
    }
    if no_torque {
        identifiable = [false; BASE_COUNT];
    }
    let stderr = std::array::from_fn(|j| {
        if fixed[j].is_some() {
            Some(0.0)
        } else if identifiable[j] {
            Some(covariance[(j, j)].max(0.0).sqrt())
        } else {
            None
        }
    });
    Ok(LeastSquares {
        p,
        stderr,
        covariance,
        sigma2,
        rank,
        free: free.len(),
        condition,
        singular_values,
        unexcited,
        identifiable,
        rows: m,
        residual_rms: reg.residual_rms(&DVector::from_column_slice(&p)),
        weights: reg.weights,
        fixed: *fixed,
        no_torque,
        logs: reg.logs.clone(),
        bias_compensated: compensated,
        explained,
        weak_input: None,
    })
}

/// R² of the arm rows of `reg` for the residuals `r` (see [`LeastSquares::explained`]); NaN when
/// the arm rows' torque does not vary.
fn explained_fraction(reg: &Regression, r: &DVector<f64>) -> f64 {
    let arm: Vec<usize> = (0..reg.rows()).filter(|&i| reg.equation[i] == Equation::Arm).collect();
    if arm.is_empty() {
        return f64::NAN;
    }
    let mean = arm.iter().map(|&i| reg.y[i]).sum::<f64>() / arm.len() as f64;
    let total: f64 = arm.iter().map(|&i| (reg.y[i] - mean).powi(2)).sum();
    let residual: f64 = arm.iter().map(|&i| r[i] * r[i]).sum();
    if total > 0.0 && total.is_finite() { 1.0 - residual / total } else { f64::NAN }
}

fn describe(vector: [f64; BASE_COUNT], relative: f64) -> Direction {
    let mut idx: Vec<usize> = (0..BASE_COUNT).filter(|&j| vector[j].abs() >= 0.1).collect();
    idx.sort_by(|&a, &b| vector[b].abs().total_cmp(&vector[a].abs()));
    let terms: Vec<String> = idx.iter().map(|&j| format!("{:+.2}·{}", vector[j], BASE_NAMES[j])).collect();
    Direction {
        relative_singular_value: relative,
        vector,
        parameters: idx.iter().map(|&j| BASE_NAMES[j]).collect(),
        description: format!(
            "the combination {} (column-scaled) is not excited (relative singular value {relative:.1e})",
            terms.join(" ")
        ),
    }
}

/// The correlation matrix of the quantities `idx` of a covariance matrix; zero
/// variance gives zero correlation (and 1 on the diagonal).
pub(crate) fn correlation(cov: &DMatrix<f64>, idx: &[usize]) -> Vec<Vec<f64>> {
    idx.iter()
        .map(|&a| {
            idx.iter()
                .map(|&b| {
                    if a == b {
                        return 1.0;
                    }
                    let d = (cov[(a, a)] * cov[(b, b)]).sqrt();
                    if d > 0.0 && d.is_finite() { (cov[(a, b)] / d).clamp(-1.0, 1.0) } else { 0.0 }
                })
                .collect()
        })
        .collect()
}
