//! Stage 2: physically consistent least squares, a convex cone program solved
//! with clarabel.
//!
//! minimise ½‖Φp − y‖² (as ½pᵀPp + qᵀp; with the quantisation bias of
//! [`crate::lsq`] subtracted from P when stage 1 did so) subject to
//! - friction b0, fc0, b1, fc1 ≥ 0,
//! - I0 > 0: p1 ≥ m1L0² (+ a margin), and l1 > 0: p5 > 0,
//! - J1 > 0 as the rotated second-order cone m1g²·p4 ≥ p5² (+ margin): J1 = p4 − m1l1² with l1 = p5/(m1g),
//! - M(θ1) positive definite for every θ1: p1·p4 ≥ p3², a rotated second-order cone,
//! - consistency with the known m1, L0, g: p3 = (L0/g)·p5, and p2 = m1l1²,
//! - fixed parameters of a [`ParameterMask`] as equalities at their given values.
//!
//! p2 = m1l1² = p5²/(m1g²) is not convex. It is linearised as p2 = (l1_k/g)·p5
//! with l1_k from the previous iterate, and the convex problem is solved again
//! until l1 settles (sequential convex programming: each solve is a convex
//! cone program; the fixed point satisfies the exact constraint). The same
//! linearisation serves a fixed J1 (p4 = J1 + (l1_k/g)·p5).
//!
//! Variables are the column-scaled base parameters of stage 1 (unit-norm
//! columns of Φ) and the cones are normalised by the known scales of p3 and p5,
//! so the solver sees numbers of order one.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
    SupportedConeT::{NonnegativeConeT, SecondOrderConeT, ZeroConeT},
};
use furuta_model::{ParameterId, Parameters};
use nalgebra::{DMatrix, DVector};

use crate::lsq::{self, LeastSquares, PHYSICAL_FITTED};
use crate::regressor::{BASE_COUNT, DIRECT, FRICTION, Regression, base, friction_column};
use crate::stage::StageResult;
use crate::{Fit, FitQuality, FitStatus, IdentError, Method, ParameterMask};

/// Settings of stage 2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConsistentSettings {
    /// Most convex solves of the sequential linearisation of p2 = m1l1². Default 30.
    pub max_iterations: usize,
    /// l1 has settled when it changes by less than this, relative [1]. Default 1e-10.
    pub l1_tolerance: f64,
    /// Margin that keeps I0, J1 and l1 strictly positive, relative to their
    /// scales m1L0², m1l1², l1 [1]. Default 1e-6.
    pub margin: f64,
    /// Iteration limit of each clarabel solve. Default 200.
    pub solver_max_iter: u32,
}

impl Default for ConsistentSettings {
    fn default() -> Self {
        Self { max_iterations: 30, l1_tolerance: 1e-10, margin: 1e-6, solver_max_iter: 200 }
    }
}

/// The result of stage 2.
#[derive(Debug, Clone, PartialEq)]
pub struct Consistent {
    /// The full, physically valid parameter set (given values where not fitted).
    pub parameters: Parameters,
    /// The base parameters p1…p9 of the solution.
    pub base: [f64; BASE_COUNT],
    /// The fitted physical parameters, in the order of `stderr` and `covariance`.
    pub free: Vec<ParameterId>,
    /// One standard error of each fitted parameter (Gauss–Newton at the solution, constraints ignored).
    pub stderr: Vec<f64>,
    /// Covariance of the fitted parameters.
    pub covariance: DMatrix<f64>,
    /// How stage 2 ended.
    pub status: FitStatus,
    /// Convex solves made.
    pub iterations: usize,
    /// clarabel's status of the last solve (`Solved`, `AlmostSolved`, `MaxIterations`, …).
    pub solver_status: String,
    /// Inequality constraints active at the solution, in words.
    pub active: Vec<String>,
    /// Notes for the reader.
    pub notes: Vec<String>,
    /// The logs' sources.
    pub logs: Vec<String>,
}

/// Solves stage 2 on `reg`, starting the linearisation from stage 1's `ls`.
/// m1, L0, g, eps and the values of fixed parameters come from `known`.
///
/// Data that stage 1 found not identifiable give `Ok` with that status and
/// the given values (no numbers are invented).
///
/// # Errors
/// [`IdentError::InvalidOption`] for invalid `known` values or settings;
/// [`IdentError::Solver`] if clarabel finds the constraints infeasible (for
/// example fixed values that contradict each other), fails numerically, or the
/// result is not a valid parameter set.
pub fn solve(
    reg: &Regression,
    ls: &LeastSquares,
    known: &Parameters,
    mask: &ParameterMask,
    settings: &ConsistentSettings,
) -> Result<Consistent, IdentError> {
    known.validate()?;
    if !(settings.margin >= 0.0 && settings.margin < 1.0 && settings.l1_tolerance > 0.0 && settings.max_iterations > 0)
    {
        return Err(IdentError::InvalidOption {
            name: "consistent".into(),
            message: format!("unusable settings {settings:?}"),
        });
    }
    let free: Vec<ParameterId> = PHYSICAL_FITTED.into_iter().filter(|&id| mask.is_free(id)).collect();
    let ls_status = ls.status(mask);
    if let FitStatus::NotIdentifiable { .. } = ls_status {
        return Ok(Consistent {
            parameters: *known,
            base: crate::regressor::base_parameters(known),
            stderr: vec![f64::NAN; free.len()],
            covariance: DMatrix::from_element(free.len(), free.len(), f64::NAN),
            free,
            status: ls_status,
            iterations: 0,
            solver_status: "not run".into(),
            active: Vec::new(),
            notes: vec!["consistent least squares not run: the data do not determine the parameters".into()],
            logs: reg.logs.clone(),
        });
    }
    let (m1, l0, g) = (known.m1, known.l0, known.g);
    // Column scaling as in stage 1 (zero columns keep scale 1: they are constrained by consistency).
    let d: Vec<f64> = (0..BASE_COUNT)
        .map(|j| {
            let n = reg.phi.column(j).norm();
            if n > 0.0 && n.is_finite() { 1.0 / n } else { 1.0 }
        })
        .collect();
    // ΦᵀΦ and Φᵀy without a scaled copy of Φ (m × 9: 130 MB for a 30-minute log at 1 kHz).
    let gram = reg.phi.tr_mul(&reg.phi);
    let mut p_mat = DMatrix::from_fn(BASE_COUNT, BASE_COUNT, |i, j| gram[(i, j)] * d[i] * d[j]);
    if ls.bias_compensated {
        let noise = reg.weighted_noise();
        let compensated = DMatrix::from_fn(BASE_COUNT, BASE_COUNT, |i, j| p_mat[(i, j)] - noise[(i, j)] * d[i] * d[j]);
        if compensated.clone().cholesky().is_some() {
            p_mat = compensated;
        }
    }
    let q: Vec<f64> = reg.phi.tr_mul(&reg.y).iter().zip(&d).map(|(v, d)| -v * d).collect();
    let p_csc = dense_upper_csc(&p_mat);

    let l1_fixed = !mask.is_free(ParameterId::L1);
    let ls_l1 = ls.physical(known).parameters.l1;
    let mut l1_k = if l1_fixed || !(ls_l1.is_finite() && ls_l1 > 0.0) { known.l1 } else { ls_l1 };
    let scales = Scales { p3: m1 * l0 * known.l1, p5: m1 * g * known.l1 };
    let mut iterations = 0;
    let mut last_status = SolverStatus::Unsolved;
    let mut z = [0.0; BASE_COUNT];
    let mut settled = false;
    while iterations < settings.max_iterations {
        iterations += 1;
        let (a_csc, b, cones) = constraints(known, mask, l1_k, &d, scales, settings.margin);
        let solver_settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .max_iter(settings.solver_max_iter)
            .tol_gap_abs(1e-12)
            .tol_gap_rel(1e-12)
            .tol_feas(1e-12)
            .build()
            .map_err(|e| IdentError::Solver {
                stage: "consistent least squares",
                message: format!("settings: {e:?}"),
            })?;
        let mut solver = DefaultSolver::new(&p_csc, &q, &a_csc, &b, &cones, solver_settings).map_err(|e| {
            IdentError::Solver { stage: "consistent least squares", message: format!("problem setup: {e}") }
        })?;
        solver.solve();
        last_status = solver.solution.status;
        match last_status {
            SolverStatus::Solved | SolverStatus::AlmostSolved | SolverStatus::MaxIterations | SolverStatus::MaxTime => {
            }
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                return Err(IdentError::Solver {
                    stage: "consistent least squares",
                    message: "the physical constraints and the fixed values cannot all hold (primal infeasible): \
                              check the values given for fixed parameters"
                        .into(),
                });
            }
            other => {
                return Err(IdentError::Solver {
                    stage: "consistent least squares",
                    message: format!("clarabel ended with status {other:?}"),
                });
            }
        }
        if !solver.solution.x.iter().all(|v| v.is_finite()) {
            return Err(IdentError::Solver {
                stage: "consistent least squares",
                message: format!("clarabel returned a non-finite solution (status {last_status:?})"),
            });
        }
        z.copy_from_slice(&solver.solution.x);
        let l1_new = z[base::GRAVITY] * d[base::GRAVITY] / (m1 * g);
        if matches!(last_status, SolverStatus::MaxIterations | SolverStatus::MaxTime) {
            break;
        }
        if l1_fixed || (l1_new - l1_k).abs() <= settings.l1_tolerance * l1_k.abs() {
            settled = true;
            break;
        }
        l1_k = l1_new;
    }
    let base: [f64; BASE_COUNT] = std::array::from_fn(|j| z[j] * d[j]);

    // Physical values; friction clamped at 0 against the interior point's last digits.
    let mut parameters = *known;
    let l1 = if l1_fixed { known.l1 } else { base[base::GRAVITY] / (m1 * g) };
    for &id in &free {
        if let Some(v) = physical_value(id, &base, known, l1) {
            parameters.set_id(id, v).map_err(|e| IdentError::Solver {
                stage: "consistent least squares",
                message: format!("the solution is not physical: {e}"),
            })?;
        }
    }

    // Which inequalities are active.
    let mut active = Vec::new();
    let friction_scale = ls.p[base::B0..=base::FC1].iter().fold(1e-12f64, |a, b| a.max(b.abs()));
    for id in FRICTION {
        if let Some(j) = friction_column(id) {
            if free.contains(&id) && base[j] <= 1e-6 * friction_scale {
                active.push(format!("{id} ≥ 0"));
            }
        }
    }
    let rel = |v: f64, s: f64| v <= 1e-4 * s;
    if free.contains(&ParameterId::I0) && rel(parameters.i0, m1 * l0 * l0) {
        active.push("I0 > 0".into());
    }
    if free.contains(&ParameterId::J1) && rel(parameters.j1, m1 * l1 * l1) {
        active.push("J1 > 0".into());
    }

    // Gauss–Newton covariance in the fitted physical parameters.
    let (stderr, covariance, sigma2) = covariance(reg, ls, &base, &parameters, &free);
    let status = if matches!(last_status, SolverStatus::MaxIterations | SolverStatus::MaxTime) || !settled {
        FitStatus::IterationLimit
    } else {
        FitStatus::Converged
    };
    let mut notes = vec![format!(
        "consistent least squares: {iterations} convex solve(s), clarabel status {last_status:?}, l1 {} (residual variance {sigma2:.3e} N2.m2)",
        if settled { "settled" } else { "not settled" }
    )];
    if !active.is_empty() {
        notes.push(format!("active constraints: {}", active.join(", ")));
    }
    Ok(Consistent {
        parameters,
        base,
        free,
        stderr,
        covariance,
        status,
        iterations,
        solver_status: format!("{last_status:?}"),
        active,
        notes,
        logs: reg.logs.clone(),
    })
}

#[derive(Clone, Copy)]
struct Scales {
    p3: f64,
    p5: f64,
}

/// A x + s = b, s ∈ K: rows in base-parameter space, converted to the scaled variables z (p = D z).
fn constraints(
    known: &Parameters,
    mask: &ParameterMask,
    l1_k: f64,
    d: &[f64],
    sc: Scales,
    margin: f64,
) -> (CscMatrix<f64>, Vec<f64>, Vec<SupportedConeT<f64>>) {
    let (m1, l0, g) = (known.m1, known.l0, known.g);
    let base_known = crate::regressor::base_parameters(known);
    let mut rows: Vec<[f64; BASE_COUNT]> = Vec::new();
    let mut b = Vec::new();
    let mut cones = Vec::new();
    let e = |j: usize, c: f64| {
        let mut r = [0.0; BASE_COUNT];
        r[j] = c;
        r
    };
    // Equalities: A p = b.
    let mut n_eq = 0;
    let mut eq = |r: [f64; BASE_COUNT], v: f64, rows: &mut Vec<[f64; BASE_COUNT]>, b: &mut Vec<f64>| {
        rows.push(r);
        b.push(v);
        n_eq += 1;
    };
    let mut r = e(base::COUPLING, 1.0);
    r[base::GRAVITY] = -l0 / g;
    eq(r, 0.0, &mut rows, &mut b);
    let mut r = e(base::MASS_MOMENT, 1.0);
    r[base::GRAVITY] = -l1_k / g;
    eq(r, 0.0, &mut rows, &mut b);
    if !mask.is_free(ParameterId::I0) {
        eq(e(base::ARM_INERTIA, 1.0), base_known[base::ARM_INERTIA], &mut rows, &mut b);
    }
    if !mask.is_free(ParameterId::L1) {
        eq(e(base::GRAVITY, 1.0), base_known[base::GRAVITY], &mut rows, &mut b);
    }
    if !mask.is_free(ParameterId::J1) {
        let mut r = e(base::PENDULUM_INERTIA, 1.0);
        r[base::GRAVITY] = -l1_k / g;
        eq(r, known.j1, &mut rows, &mut b);
    }
    for id in DIRECT {
        if let (false, Some(j)) = (mask.is_free(id), friction_column(id)) {
            eq(e(j, 1.0), base_known[j], &mut rows, &mut b);
        }
    }
    cones.push(ZeroConeT(n_eq));
    // Non-negative: s = b − A p ≥ 0, i.e. A = −(coefficients of g(p) ≥ c), b = −c.
    let mut n_nn = 0;
    for id in FRICTION {
        if let (true, Some(j)) = (mask.is_free(id), friction_column(id)) {
            rows.push(e(j, -1.0));
            b.push(0.0);
            n_nn += 1;
        }
    }
    rows.push(e(base::ARM_INERTIA, -1.0));
    b.push(-(m1 * l0 * l0) * (1.0 + margin));
    rows.push(e(base::GRAVITY, -1.0));
    b.push(-m1 * g * known.l1 * margin);
    n_nn += 2;
    cones.push(NonnegativeConeT(n_nn));
    // J1 > 0: (p5/c)² ≤ a (p4 − δ), a = m1g²/c², as (u + 1, u − 1, p5/c) ∈ SOC with u = a(p4 − δ)/4.
    let c = sc.p5;
    let a = m1 * g * g / (c * c);
    let delta = margin * m1 * l1_k * l1_k;
    rows.push(e(base::PENDULUM_INERTIA, -a / 4.0));
    b.push(1.0 - a * delta / 4.0);
    rows.push(e(base::PENDULUM_INERTIA, -a / 4.0));
    b.push(-1.0 - a * delta / 4.0);
    rows.push(e(base::GRAVITY, -1.0 / c));
    b.push(0.0);
    cones.push(SecondOrderConeT(3));
    // M(θ1) ≻ 0: p1 p4 ≥ p3², as ((p1 + p4)/r, (p1 − p4)/r, 2 p3/r) ∈ SOC.
    let r = sc.p3;
    let mut s1 = e(base::ARM_INERTIA, -1.0 / r);
    s1[base::PENDULUM_INERTIA] = -1.0 / r;
    let mut s2 = e(base::ARM_INERTIA, -1.0 / r);
    s2[base::PENDULUM_INERTIA] = 1.0 / r;
    rows.push(s1);
    rows.push(s2);
    rows.push(e(base::COUPLING, -2.0 / r));
    b.extend([0.0, 0.0, 0.0]);
    cones.push(SecondOrderConeT(3));
    // To the scaled variables.
    let (mut ii, mut jj, mut vv) = (Vec::new(), Vec::new(), Vec::new());
    for (i, row) in rows.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            if *v != 0.0 {
                ii.push(i);
                jj.push(j);
                vv.push(v * d[j]);
            }
        }
    }
    (CscMatrix::new_from_triplets(rows.len(), BASE_COUNT, ii, jj, vv), b, cones)
}

fn dense_upper_csc(p: &DMatrix<f64>) -> CscMatrix<f64> {
    let (mut ii, mut jj, mut vv) = (Vec::new(), Vec::new(), Vec::new());
    for j in 0..p.ncols() {
        for i in 0..=j {
            if p[(i, j)] != 0.0 {
                ii.push(i);
                jj.push(j);
                vv.push(p[(i, j)]);
            }
        }
    }
    CscMatrix::new_from_triplets(p.nrows(), p.ncols(), ii, jj, vv)
}

/// σ²(Jᵀ(ΦᵀΦ − N)J)⁻¹ with J = ∂p/∂θ over the fitted physical parameters θ.
fn covariance(
    reg: &Regression,
    ls: &LeastSquares,
    base: &[f64; BASE_COUNT],
    p: &Parameters,
    free: &[ParameterId],
) -> (Vec<f64>, DMatrix<f64>, f64) {
    let n = free.len();
    let mut jac = DMatrix::zeros(BASE_COUNT, n);
    for (c, &id) in free.iter().enumerate() {
        for (j, v) in base_sensitivity(id, p).into_iter().enumerate() {
            jac[(j, c)] = v;
        }
    }
    let pv = DVector::from_column_slice(base);
    let r = &reg.phi * &pv - &reg.y;
    let sigma2 = r.norm_squared() / reg.rows().saturating_sub(n).max(1) as f64;
    // JᵀΦᵀΦJ without the m × n product ΦJ.
    let mut info = jac.transpose() * reg.phi.tr_mul(&reg.phi) * &jac;
    if ls.bias_compensated {
        let comp = &info - jac.transpose() * reg.weighted_noise() * &jac;
        if comp.clone().cholesky().is_some() {
            info = comp;
        }
    }
    let s = DVector::from_fn(n, |i, _| {
        let v = info[(i, i)];
        if v > 0.0 { 1.0 / v.sqrt() } else { 0.0 }
    });
    let scaled = DMatrix::from_fn(n, n, |i, j| info[(i, j)] * s[i] * s[j]);
    let cov = match scaled.try_inverse() {
        Some(inv) => DMatrix::from_fn(n, n, |i, j| sigma2 * inv[(i, j)] * s[i] * s[j]),
        None => DMatrix::from_element(n, n, f64::NAN),
    };
    let se = (0..n).map(|i| if cov[(i, i)] >= 0.0 { cov[(i, i)].sqrt() } else { f64::NAN }).collect();
    (se, cov, sigma2)
}

/// The physical parameter `id` from the base parameters `p` of the solution, with
/// m1 and L0 from `known` and the solution's `l1` [m]; friction clamped at 0 against the
/// interior point's last digits. `None` for a parameter that stage 2 takes as given.
fn physical_value(id: ParameterId, p: &[f64; BASE_COUNT], known: &Parameters, l1: f64) -> Option<f64> {
    use ParameterId::*;
    let (m1, l0) = (known.m1, known.l0);
    match id {
        I0 => Some(p[base::ARM_INERTIA] - m1 * l0 * l0),
        L1 => Some(l1),
        J1 => Some(p[base::PENDULUM_INERTIA] - m1 * l1 * l1),
        B0 | Fc0 | B1 | Fc1 => friction_column(id).map(|j| p[j].max(0.0)),
        K0 | TauBias => friction_column(id).map(|j| p[j]),
        L0 | M1 | G | Eps | Fs0 | Fs1 | Vs0 | Vs1 => None,
    }
}

/// ∂p/∂θ: how the base parameters p move with the physical parameter `id` at `p` (a zero
/// column for a parameter stage 2 takes as given).
fn base_sensitivity(id: ParameterId, p: &Parameters) -> [f64; BASE_COUNT] {
    use ParameterId::*;
    let (m1, l0, g, l1) = (p.m1, p.l0, p.g, p.l1);
    let mut col = [0.0; BASE_COUNT];
    match id {
        I0 => col[base::ARM_INERTIA] = 1.0,
        L1 => {
            col[base::MASS_MOMENT] = 2.0 * m1 * l1;
            col[base::COUPLING] = m1 * l0;
            col[base::PENDULUM_INERTIA] = 2.0 * m1 * l1;
            col[base::GRAVITY] = m1 * g;
        }
        J1 => col[base::PENDULUM_INERTIA] = 1.0,
        B0 | Fc0 | B1 | Fc1 | K0 | TauBias => {
            if let Some(j) = friction_column(id) {
                col[j] = 1.0;
            }
        }
        L0 | M1 | G | Eps | Fs0 | Fs1 | Vs0 | Vs1 => {}
    }
    col
}

impl Consistent {
    /// Stage 2's [`StageResult`]: the physically valid parameter set, the fitted
    /// parameters' standard errors and correlation, status and notes. Fit quality
    /// is not computed here (NaN).
    pub fn result(&self) -> StageResult {
        let n = self.free.len();
        let correlation = self.covariance.iter().all(|v| v.is_finite()).then(|| {
            let c = lsq::correlation(&self.covariance, &(0..n).collect::<Vec<_>>());
            DMatrix::from_fn(n, n, |i, j| c[i][j])
        });
        StageResult {
            method: Method::Consistent,
            parameters: self.parameters,
            free: self.free.clone(),
            stderr: self.stderr.clone(),
            correlation,
            quality: FitQuality::not_computed(),
            status: self.status.clone(),
            notes: self.notes.clone(),
            initial_states: Vec::new(),
            noise: None,
            drive: None,
            theta1_offsets: Vec::new(),
        }
    }

    /// The stage-2 result as a [`Fit`]: fixed parameters at the given values the solution
    /// keeps, undetermined ones without a number, free ones those of [`Consistent::free`].
    /// Fit quality is not computed here (NaN: the pipeline simulates).
    pub fn to_fit(&self) -> Fit {
        self.result().into_fit(self.logs.clone(), &ParameterMask::with_free(&self.free), Method::Consistent)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lsq::LsqSettings;
    use crate::regressor::{RegressionSettings, Sample};
    use crate::synth::{SynthSettings, synthesize};
    use furuta_model::{Excitation, Tolerances, accelerations, simulate, table1};

    use crate::synth::example_rig as rig;

    fn exact_regression(p: &Parameters) -> Regression {
        let input = Excitation::Multisine { rms: 0.04, f_min: 0.2, f_max: 3.0, count: 8 };
        let tr =
            simulate(p, [0.0, 0.0, std::f64::consts::PI, 0.0], &input, 6.0, 2e-3, Tolerances::uniform(1e-10).unwrap())
                .unwrap();
        let samples: Vec<Sample> =
            tr.x.iter()
                .zip(&tr.tau)
                .map(|(x, &tau)| {
                    let (a0, a1) = accelerations(p, x[2], x[1], x[3], furuta_model::arm_torque(p, x[0], tau));
                    Sample { theta0: x[0], theta1: x[2], omega0: x[1], omega1: x[3], alpha0: a0, alpha1: a1, tau }
                })
                .collect();
        Regression::from_samples(&samples, false, p.eps, 2e-3, "exact").unwrap()
    }

    #[test]
    fn agrees_with_least_squares_when_that_is_already_consistent() {
        let p = rig();
        let reg = exact_regression(&p);
        let ls = lsq::solve(&reg, &LsqSettings::default()).unwrap();
        let c = solve(&reg, &ls, &p, &ParameterMask::default(), &ConsistentSettings::default()).unwrap();
        assert_eq!(c.status, FitStatus::Converged, "{:?}", c.notes);
        for n in PHYSICAL_FITTED {
            let (a, b) = (c.parameters[n], p[n]);
            assert!((a - b).abs() <= 1e-5 * b, "{n}: {a} vs {b}");
        }
        assert!(c.iterations <= 10, "{} solves", c.iterations);
        assert!(c.stderr.iter().all(|s| s.is_finite()));
    }

    #[test]
    fn gives_a_physical_set_when_least_squares_is_not() {
        // A pendulum with J1 almost 0 and no pendulum friction, heavy quantisation
        // and a coarse filter: least squares lands on J1 < 0 or negative friction.
        let truth = Parameters { j1: 2e-7, b1: 0.0, fc1: 0.0, ..rig() };
        let log = synthesize(&SynthSettings {
            parameters: truth,
            excitation: Excitation::Multisine { rms: 0.03, f_min: 0.2, f_max: 4.0, count: 12 },
            cpr0: Some(100),
            cpr1: Some(100),
            torque_noise: 5e-3,
            duration: 5.0,
            seed: 11,
            ..SynthSettings::default()
        })
        .unwrap();
        let rs = RegressionSettings {
            filter: crate::filter::FilterSettings { order: 2, cutoff: 30.0 },
            ..Default::default()
        };
        let reg = Regression::from_logs(&[log], truth.eps, &rs).unwrap();
        let ls = lsq::solve(&reg, &LsqSettings { bias_compensation: false, ..LsqSettings::default() }).unwrap();
        let ph = ls.physical(&truth).parameters;
        assert!(ph.validate().is_err(), "least squares happened to be physical: {ph:?}");
        let c = solve(&reg, &ls, &truth, &ParameterMask::default(), &ConsistentSettings::default()).unwrap();
        c.parameters.validate().unwrap();
        assert!(c.parameters.j1 > 0.0 && c.parameters.b1 >= 0.0 && c.parameters.fc1 >= 0.0);
        let b = c.base;
        assert!(b[0] * b[3] >= b[2] * b[2] * (1.0 - 1e-9), "mass matrix must be positive definite");
        assert!(!c.active.is_empty(), "a constraint must be active: {:?}", c.notes);
    }

    #[test]
    fn fixed_parameters_are_held() {
        let p = rig();
        let reg = exact_regression(&p);
        let ls = lsq::solve(&reg, &LsqSettings::default()).unwrap();
        let mut mask = ParameterMask::default();
        mask.set(ParameterId::B1, false);
        let known = Parameters { b1: 5e-5, ..p };
        let c = solve(&reg, &ls, &known, &mask, &ConsistentSettings::default()).unwrap();
        assert_eq!(c.parameters.b1, 5e-5);
        assert!(!c.free.contains(&ParameterId::B1));
        let fit = c.to_fit();
        let e = fit.estimates.iter().find(|e| e.name == "b1").unwrap();
        assert!(e.fixed && e.value == Some(5e-5));
    }

    #[test]
    fn not_identifiable_data_give_no_numbers() {
        let log = synthesize(&SynthSettings { torque_noise: 0.0, duration: 2.0, ..SynthSettings::default() }).unwrap();
        let reg = Regression::from_logs(&[log], 0.01, &RegressionSettings::default()).unwrap();
        let ls = lsq::solve(&reg, &LsqSettings::default()).unwrap();
        let c = solve(&reg, &ls, &table1(), &ParameterMask::default(), &ConsistentSettings::default()).unwrap();
        assert!(matches!(c.status, FitStatus::NotIdentifiable { .. }));
        let fit = c.to_fit();
        assert!(fit.estimates.iter().filter(|e| !e.fixed).all(|e| e.value.is_none()));
    }
}
