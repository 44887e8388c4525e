//! Stage 1: the base parameters by ordinary least squares, solved by SVD.
//!
//! The columns of Φ are first scaled to unit norm (their units differ: rad/s²,
//! rad/s, 1), so that the singular values, the numerical rank and the
//! condition number describe the excitation rather than the choice of units.
//! Directions whose scaled singular value is below
//! [`LsqSettings::rank_tolerance`] times the largest, and columns that are
//! zero, are *not excited*: the solution is the minimum-norm one, and the
//! parameters those directions involve are reported as not identifiable,
//! never as numbers. Standard errors are σ²(ΦᵀΦ)⁻¹ on the excited subspace,
//! with σ² the residual variance.
//!
//! With m1, L0 and g known the physical values follow: l1 = p5/(m1 g),
//! I0 = p1 − m1L0², J1 = p4 − m1l1²; p2 and p3 predict l1 again and are
//! reported as consistency checks.

use furuta_model::{PARAMETERS, Parameters};
use nalgebra::{DMatrix, DVector};

use crate::regressor::{BASE_COUNT, BASE_NAMES, BASE_UNITS, Equation, Regression, base_parameters};
use crate::{Estimate, Fit, FitQuality, FitStatus, IdentError, Method, ParameterMask};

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
    pub residual_rms: [f64; 2],
    /// Row weights of the final solve (arm, pendulum).
    pub weights: [f64; 2],
    /// Base parameters held at given values.
    pub fixed: [Option<f64>; BASE_COUNT],
    /// The logs carry no torque, so nothing sets the scale of the parameters.
    pub no_torque: bool,
    /// The logs' sources.
    pub logs: Vec<String>,
    /// Whether the quantisation bias was subtracted (it is not when the
    /// compensated normal matrix is not positive definite: the noise would dominate).
    pub bias_compensated: bool,
}

/// Solves the regression with every base parameter free.
///
/// # Errors
/// As [`solve_with`].
pub fn solve(reg: &Regression, settings: &LsqSettings) -> Result<LeastSquares, IdentError> {
    solve_with(reg, &[None; BASE_COUNT], settings)
}

/// Solves the regression with some base parameters held at given values
/// (their columns move to the right-hand side); see [`fixed_base_parameters`].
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
    let no_torque = arm_torque == 0.0 && fixed.iter().all(Option::is_none);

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
    if !moving.is_empty() && m > 0 {
        let scale: Vec<f64> = moving.iter().map(|&j| reg.phi.column(j).norm()).collect();
        let a = DMatrix::from_fn(m, moving.len(), |i, c| reg.phi[(i, moving[c])] / scale[c]);
        let svd = a.svd(true, true);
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
        let uty = u.transpose() * &y;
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
    })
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

/// The base parameters a [`ParameterMask`] fixes, given the known values in
/// `known`: I0 fixes p1, l1 fixes p2, p3 and p5, J1 fixes p4 when l1 is fixed
/// too, and each friction parameter its own. Also returns notes on what could
/// not be expressed (J1 fixed with l1 free is left to stages 2 and 3).
pub fn fixed_base_parameters(mask: &ParameterMask, known: &Parameters) -> ([Option<f64>; BASE_COUNT], Vec<String>) {
    let base = base_parameters(known);
    let mut fixed = [None; BASE_COUNT];
    let mut notes = Vec::new();
    let fixed_name = |n: &str| !mask.is_free(n);
    if fixed_name("I0") {
        fixed[0] = Some(base[0]);
    }
    if fixed_name("l1") {
        fixed[1] = Some(base[1]);
        fixed[2] = Some(base[2]);
        fixed[4] = Some(base[4]);
        if fixed_name("J1") {
            fixed[3] = Some(base[3]);
        }
    } else if fixed_name("J1") {
        notes.push(
            "stage 1 cannot hold J1 fixed while l1 is free (J1 + m1·l1² is one base parameter); it is fitted here"
                .into(),
        );
    }
    for (j, n) in [(5, "b0"), (6, "fc0"), (7, "b1"), (8, "fc1")] {
        if fixed_name(n) {
            fixed[j] = Some(base[j]);
        }
    }
    for n in ["L0", "m1", "g", "eps"] {
        if mask.is_free(n) {
            notes.push(format!("stage 1 uses the given {n}; only the output-error stage can free it"));
        }
    }
    (fixed, notes)
}

/// Physical values from base parameters, with m1, L0 and g taken from `known`.
#[derive(Debug, Clone, PartialEq)]
pub struct Physical {
    /// The full parameter set: l1 = p5/(m1 g), I0 = p1 − m1L0², J1 = p4 − m1l1², friction = p6…p9;
    /// the rest from `known`. Values may be unphysical (negative) in stage 1.
    pub parameters: Parameters,
    /// Covariance of (I0, l1, J1, b0, fc0, b1, fc1) [SI units²] (7 × 7).
    pub covariance: DMatrix<f64>,
    /// l1 implied by p2: √(p2/m1) [m] (`None` if p2 ≤ 0).
    pub l1_from_p2: Option<f64>,
    /// l1 implied by p3: p3/(m1 L0) [m].
    pub l1_from_p3: f64,
}

/// The fitted physical quantities, in the order of [`Physical::covariance`].
pub const PHYSICAL_FITTED: [&str; 7] = ["I0", "l1", "J1", "b0", "fc0", "b1", "fc1"];

impl LeastSquares {
    /// The physical parameters with m1, L0, g (and eps) from `known`.
    pub fn physical(&self, known: &Parameters) -> Physical {
        let p = &self.p;
        let (m1, l0, g) = (known.m1, known.l0, known.g);
        let l1 = p[4] / (m1 * g);
        let mut out = *known;
        out.i0 = p[0] - m1 * l0 * l0;
        out.l1 = l1;
        out.j1 = p[3] - m1 * l1 * l1;
        out.b0 = p[5];
        out.fc0 = p[6];
        out.b1 = p[7];
        out.fc1 = p[8];
        // Jacobian of (I0, l1, J1, b0, fc0, b1, fc1) with respect to p.
        let mut jac = DMatrix::zeros(7, BASE_COUNT);
        jac[(0, 0)] = 1.0;
        jac[(1, 4)] = 1.0 / (m1 * g);
        jac[(2, 3)] = 1.0;
        jac[(2, 4)] = -2.0 * p[4] / (m1 * g * g);
        for k in 0..4 {
            jac[(3 + k, 5 + k)] = 1.0;
        }
        let covariance = &jac * &self.covariance * jac.transpose();
        Physical {
            parameters: out,
            covariance,
            l1_from_p2: (p[1] > 0.0).then(|| (p[1] / m1).sqrt()),
            l1_from_p3: p[2] / (m1 * l0),
        }
    }

    /// Whether the fitted physical quantity `name` (one of [`PHYSICAL_FITTED`]) is determined.
    pub fn physical_identifiable(&self, name: &str) -> bool {
        let deps: &[usize] = match name {
            "I0" => &[0],
            "l1" => &[4],
            "J1" => &[3, 4],
            "b0" => &[5],
            "fc0" => &[6],
            "b1" => &[7],
            "fc1" => &[8],
            _ => &[],
        };
        deps.iter().all(|&j| self.identifiable[j])
    }

    /// How the fit ended: converged, or not identifiable naming the parameters
    /// among `mask`'s free ones that the data do not determine.
    pub fn status(&self, mask: &ParameterMask) -> FitStatus {
        let missing: Vec<String> = PHYSICAL_FITTED
            .iter()
            .filter(|n| mask.is_free(n) && !self.physical_identifiable(n))
            .map(|n| n.to_string())
            .collect();
        if missing.is_empty() {
            return FitStatus::Converged;
        }
        let reason = if self.no_torque {
            "the logs carry no torque, so nothing sets the scale of the parameters (the pendulum equation alone fixes ratios only)".to_string()
        } else {
            let mut r: Vec<String> = self.unexcited.iter().map(|d| d.description.clone()).collect();
            r.dedup();
            format!("the logs do not excite them: {}", r.join("; "))
        };
        FitStatus::NotIdentifiable { parameters: missing, reason }
    }

    /// Notes for the reader: rank, condition, unexcited directions, residuals and the p2/p3 checks.
    pub fn notes(&self, known: &Parameters) -> Vec<String> {
        // A rank-0 regression has no finite condition number: say so in words, not `inf`.
        let condition = if self.condition.is_finite() {
            format!("condition number {:.3e} (column-scaled)", self.condition)
        } else {
            "no condition number (no direction is excited)".to_string()
        };
        let mut notes = vec![format!(
            "least squares: {} rows, rank {} of {} free base parameters, {condition}",
            self.rows, self.rank, self.free
        )];
        if self.bias_compensated {
            notes.push("least squares: encoder quantisation bias compensated".into());
        }
        for d in &self.unexcited {
            notes.push(format!("not excited: {}", d.description));
        }
        notes.push(format!(
            "residual RMS: arm equation {:.3e} N.m, pendulum equation {:.3e} N.m; row weights {:.3} / {:.3}",
            self.residual_rms[0], self.residual_rms[1], self.weights[0], self.weights[1]
        ));
        if self.identifiable[4] && !self.no_torque {
            let ph = self.physical(known);
            if self.identifiable[2] {
                notes.push(format!(
                    "consistency: l1 = {:.5} m from m1*g*l1, {:.5} m from m1*L0*l1",
                    ph.parameters.l1, ph.l1_from_p3
                ));
            }
            if self.identifiable[1] {
                match ph.l1_from_p2 {
                    Some(l) => notes.push(format!("consistency: l1 = {l:.5} m from m1*l1^2")),
                    None => notes.push("consistency: m1*l1^2 came out ≤ 0 (unphysical)".into()),
                }
            }
        }
        notes
    }

    /// The stage-1 result as a [`Fit`]: estimates for every parameter (fixed
    /// ones from `known`; not identifiable ones without a value), the
    /// correlation of the fitted quantities, status and notes. Fit quality is
    /// not computed here (a free-run simulation is the pipeline's job): its
    /// fields are NaN, which reports print as "not computed" / null.
    pub fn to_fit(&self, known: &Parameters, mask: &ParameterMask) -> Fit {
        let ph = self.physical(known);
        let status = self.status(mask);
        let fitted_index = |n: &str| PHYSICAL_FITTED.iter().position(|x| *x == n);
        let mut estimates = Vec::new();
        let mut parameters = *known;
        for info in PARAMETERS.iter() {
            let name = info.name;
            let given = known.get(name).unwrap_or(f64::NAN);
            let est = match fitted_index(name) {
                Some(i) if mask.is_free(name) => {
                    let ok = self.physical_identifiable(name);
                    let value = ph.parameters.get(name).unwrap_or(f64::NAN);
                    if ok {
                        // Stage 1 may give unphysical values: the estimate shows them, while the
                        // parameter set to simulate with keeps the given value (`set` rejects it).
                        let _ = parameters.set(name, value);
                    }
                    Estimate {
                        name: name.into(),
                        unit: info.unit.into(),
                        value: ok.then_some(value),
                        stderr: if ok { Some(ph.covariance[(i, i)].max(0.0).sqrt()) } else { None },
                        fixed: false,
                    }
                }
                _ => Estimate {
                    name: name.into(),
                    unit: info.unit.into(),
                    value: Some(given),
                    stderr: None,
                    fixed: true,
                },
            };
            estimates.push(est);
        }
        let names: Vec<usize> = (0..7)
            .filter(|&i| mask.is_free(PHYSICAL_FITTED[i]) && self.physical_identifiable(PHYSICAL_FITTED[i]))
            .collect();
        let correlation = correlation(&ph.covariance, &names);
        let mut notes = self.notes(known);
        if !matches!(status, FitStatus::NotIdentifiable { .. }) {
            for e in &estimates {
                if let Some(v) = e.value {
                    if !e.fixed && {
                        let mut k = *known;
                        k.set(&e.name, v).is_err()
                    } {
                        notes.push(format!(
                            "{} = {v:.4e} {} is unphysical; physically consistent least squares (method cls) constrains it",
                            e.name, e.unit
                        ));
                    }
                }
            }
        }
        Fit {
            parameters,
            estimates,
            correlation_names: names.iter().map(|&i| PHYSICAL_FITTED[i].to_string()).collect(),
            correlation,
            quality: not_computed(),
            status,
            method: Method::LeastSquares,
            logs: self.logs.clone(),
            notes,
            initial_states: Vec::new(),
        }
    }

    /// The base parameters with their names, units and standard errors, as estimates (for reports).
    pub fn base_estimates(&self) -> Vec<Estimate> {
        (0..BASE_COUNT)
            .map(|j| Estimate {
                name: BASE_NAMES[j].into(),
                unit: BASE_UNITS[j].into(),
                value: self.identifiable[j].then_some(self.p[j]),
                stderr: self.stderr[j],
                fixed: self.fixed[j].is_some(),
            })
            .collect()
    }
}

/// Fit quality marked as not computed (NaN in every field).
pub(crate) fn not_computed() -> FitQuality {
    FitQuality {
        nrmse_theta0: f64::NAN,
        nrmse_theta1: f64::NAN,
        nrmse_theta0_prediction: f64::NAN,
        nrmse_theta1_prediction: f64::NAN,
        prediction_horizon: f64::NAN,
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

/// What an arm-locked log (a pendulum drop test) determines: the dynamics
/// θ̈1 = ω² sinθ1 − β1 θ̇1 − γ1 tanh(θ̇1/eps), with everything relative to the
/// pendulum's inertia about its pivot, J1 + m1l1².
#[derive(Debug, Clone, PartialEq)]
pub struct PendulumRatios {
    /// Small-angle natural frequency squared ω² = m1 g l1/(J1 + m1l1²) [1/s²].
    pub omega_sq: f64,
    /// Viscous friction relative to the inertia, β1 = b1/(J1 + m1l1²) [1/s].
    pub viscous: f64,
    /// Coulomb friction relative to the inertia, γ1 = fc1/(J1 + m1l1²) [1/s²].
    pub coulomb: f64,
    /// Standard errors of (ω², β1, γ1).
    pub stderr: [f64; 3],
    /// Residual RMS of θ̈1 [rad/s²].
    pub residual_rms: f64,
}

/// Fits [`PendulumRatios`] to the pendulum rows of a regression by least
/// squares (divided through by J1 + m1l1², so the rows need no torque).
///
/// # Errors
/// [`IdentError::Solver`] if there are fewer than 3 pendulum rows or the
/// pendulum does not move enough to separate the three terms.
pub fn pendulum_ratios(reg: &Regression) -> Result<PendulumRatios, IdentError> {
    let rows: Vec<usize> = (0..reg.rows()).filter(|&i| reg.equation[i] == Equation::Pendulum).collect();
    let fail = |message: String| Err(IdentError::Solver { stage: "least squares", message });
    if rows.len() < 3 {
        return fail(format!("{} pendulum rows are too few for three ratios", rows.len()));
    }
    let w = reg.weights[1];
    // Row: p4·α1 − p5·sin + p8·ω1 + p9·tanh = 0  ⇒  α1 = ω²·sin − β1·ω1 − γ1·tanh.
    let a = DMatrix::from_fn(rows.len(), 3, |i, c| {
        let r = rows[i];
        [-reg.phi[(r, 4)], -reg.phi[(r, 7)], -reg.phi[(r, 8)]][c] / w
    });
    let y = DVector::from_iterator(rows.len(), rows.iter().map(|&r| reg.phi[(r, 3)] / w));
    let scale: Vec<f64> = (0..3).map(|c| a.column(c).norm()).collect();
    if scale.iter().any(|s| s.is_nan() || *s <= 0.0) {
        return fail("the pendulum does not move: its swing determines nothing".into());
    }
    let an = DMatrix::from_fn(rows.len(), 3, |i, c| a[(i, c)] / scale[c]);
    let svd = an.clone().svd(true, true);
    let s = &svd.singular_values;
    let smax = s.max();
    if s.min() <= 1e-8 * smax {
        return fail("the swing does not separate gravity, viscous and Coulomb terms".into());
    }
    let z = svd.solve(&y, 0.0).map_err(|e| IdentError::Solver { stage: "least squares", message: e.to_string() })?;
    let x: Vec<f64> = (0..3).map(|c| z[c] / scale[c]).collect();
    let r = &a * DVector::from_column_slice(&x) - &y;
    let sigma2 = r.norm_squared() / (rows.len() - 3).max(1) as f64;
    let cov = (an.transpose() * &an).try_inverse().unwrap_or_else(|| DMatrix::zeros(3, 3));
    Ok(PendulumRatios {
        omega_sq: x[0],
        viscous: x[1],
        coulomb: x[2],
        stderr: std::array::from_fn(|c| (sigma2 * cov[(c, c)]).max(0.0).sqrt() / scale[c]),
        residual_rms: (r.norm_squared() / rows.len() as f64).sqrt(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::regressor::{RegressionSettings, Sample};
    use crate::synth::{SynthSettings, synthesize};
    use furuta_model::{Excitation, Tolerances, accelerations, simulate, table1};

    fn rig() -> Parameters {
        Parameters { i0: 6e-4, l1: 0.13, j1: 2.2e-4, b0: 4e-4, fc0: 3e-3, b1: 2e-5, fc1: 1e-4, ..table1() }
    }

    /// Exact kinematics of a simulated multisine run, accelerations from the model.
    fn exact_samples(p: &Parameters) -> Vec<Sample> {
        let input = Excitation::Multisine { rms: 0.04, f_min: 0.2, f_max: 3.0, count: 8 };
        let tr =
            simulate(p, [0.0, 0.0, std::f64::consts::PI, 0.0], &input, 6.0, 2e-3, Tolerances::uniform(1e-10).unwrap())
                .unwrap();
        tr.x.iter()
            .zip(&tr.tau)
            .map(|(x, &tau)| {
                let (a0, a1) = accelerations(p, x[2], x[1], x[3], tau);
                Sample { theta1: x[2], omega0: x[1], omega1: x[3], alpha0: a0, alpha1: a1, tau }
            })
            .collect()
    }

    #[test]
    fn recovers_p_exactly_from_noise_free_data_with_exact_derivatives() {
        let p = rig();
        let reg = Regression::from_samples(&exact_samples(&p), false, p.eps, 2e-3, "exact").unwrap();
        let ls = solve(&reg, &LsqSettings::default()).unwrap();
        let truth = base_parameters(&p);
        assert_eq!(ls.rank, 9, "{:?}", ls.singular_values);
        for j in 0..9 {
            assert!(
                (ls.p[j] - truth[j]).abs() <= 1e-7 * truth[j].abs(),
                "{}: {} vs {}",
                BASE_NAMES[j],
                ls.p[j],
                truth[j]
            );
        }
        let ph = ls.physical(&p).parameters;
        for n in PHYSICAL_FITTED {
            let (a, b) = (ph.get(n).unwrap(), p.get(n).unwrap());
            assert!((a - b).abs() <= 1e-6 * b, "{n}: {a} vs {b}");
        }
        assert_eq!(ls.status(&ParameterMask::default()), FitStatus::Converged);
    }

    #[test]
    fn fixed_base_parameters_are_kept_and_the_rest_still_recovered() {
        let p = rig();
        let reg = Regression::from_samples(&exact_samples(&p), false, p.eps, 2e-3, "exact").unwrap();
        let mut mask = ParameterMask::default();
        mask.set("fc1", false);
        mask.set("l1", false);
        let (fixed, _) = fixed_base_parameters(&mask, &p);
        let ls = solve_with(&reg, &fixed, &LsqSettings::default()).unwrap();
        let truth = base_parameters(&p);
        assert_eq!(ls.p[8], truth[8]);
        assert_eq!(ls.free, 5);
        assert!((ls.p[0] - truth[0]).abs() < 1e-7 * truth[0]);
    }

    #[test]
    fn a_rig_at_rest_without_torque_is_not_identifiable() {
        let log = synthesize(&SynthSettings { torque_noise: 0.0, duration: 2.0, ..SynthSettings::default() }).unwrap();
        let reg = Regression::from_logs(&[log], 0.01, &RegressionSettings::default()).unwrap();
        let ls = solve(&reg, &LsqSettings::default()).unwrap();
        assert_eq!(ls.rank, 0);
        let FitStatus::NotIdentifiable { parameters, reason } = ls.status(&ParameterMask::default()) else {
            panic!("expected not identifiable")
        };
        for n in ["I0", "J1", "l1", "b0", "fc0", "b1", "fc1"] {
            assert!(parameters.iter().any(|x| x == n), "{n} missing from {parameters:?}");
        }
        assert!(!reason.is_empty());
        let fit = ls.to_fit(&table1(), &ParameterMask::default());
        for e in fit.estimates.iter().filter(|e| !e.fixed) {
            assert_eq!(e.value, None, "{} must have no number", e.name);
        }
    }

    #[test]
    fn regression_rank_zero_note_printed_an_infinite_condition_number() {
        let log = synthesize(&SynthSettings { torque_noise: 0.0, duration: 2.0, ..SynthSettings::default() }).unwrap();
        let reg = Regression::from_logs(&[log], 0.01, &RegressionSettings::default()).unwrap();
        let ls = solve(&reg, &LsqSettings::default()).unwrap();
        assert_eq!(ls.rank, 0);
        let notes = ls.notes(&table1());
        assert!(notes[0].contains("no condition number"), "{}", notes[0]);
        for n in &notes {
            assert!(!n.contains("inf") && !n.contains("NaN"), "{n}");
        }
    }

    #[test]
    fn an_arm_that_never_moves_leaves_arm_parameters_unexcited() {
        // Free swing of the pendulum with the arm locked, and no torque: only ratios.
        let log = synthesize(&SynthSettings {
            arm_locked: true,
            initial_state: [0.0, 0.0, std::f64::consts::PI + 1.2, 0.0],
            duration: 4.0,
            parameters: rig(),
            ..SynthSettings::default()
        })
        .unwrap();
        let reg = Regression::from_logs(&[log], 0.01, &RegressionSettings::default()).unwrap();
        let ls = solve(&reg, &LsqSettings::default()).unwrap();
        assert!(ls.no_torque);
        let status = ls.status(&ParameterMask::default());
        assert!(
            matches!(status, FitStatus::NotIdentifiable { ref parameters, .. } if parameters.contains(&"I0".to_string()))
        );
        let r = pendulum_ratios(&reg).unwrap();
        let p = rig();
        let m22 = p.j1 + p.m1 * p.l1 * p.l1;
        let w2 = p.m1 * p.g * p.l1 / m22;
        assert!((r.omega_sq - w2).abs() < 2e-3 * w2, "ω² {} vs {w2}", r.omega_sq);
        assert!((r.viscous - p.b1 / m22).abs() < 0.5 * p.b1 / m22 + 0.01, "β1 {}", r.viscous);
    }

    #[test]
    fn correlation_is_unit_on_the_diagonal_and_bounded() {
        let cov = DMatrix::from_row_slice(2, 2, &[4.0, 1.0, 1.0, 1.0]);
        let c = correlation(&cov, &[0, 1]);
        assert_eq!(c[0][0], 1.0);
        assert!((c[0][1] - 0.5).abs() < 1e-15);
    }
}
