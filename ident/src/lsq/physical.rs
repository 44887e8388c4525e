//! The physical reading of stage 1's base parameters and its checks: physical
//! values with their covariance, which of them the data determine, the
//! consistency of p2 and p3 with p5, the stage's status, notes and results.

use furuta_model::{ParameterId, Parameters};
use nalgebra::DMatrix;

use super::{LeastSquares, correlation};
use crate::regressor::{BASE_COUNT, FRICTION, base, base_parameters, friction_column};
use crate::stage::StageResult;
use crate::{Estimate, Fit, FitQuality, FitStatus, Method, ParameterMask};

/// The base parameters a [`ParameterMask`] fixes, given the known values in
/// `known`: I0 fixes p1, l1 fixes p2, p3 and p5, J1 fixes p4 when l1 is fixed
/// too, and each friction parameter its own. Also returns notes on what could
/// not be expressed (J1 fixed with l1 free is left to stages 2 and 3).
pub fn fixed_base_parameters(mask: &ParameterMask, known: &Parameters) -> ([Option<f64>; BASE_COUNT], Vec<String>) {
    use ParameterId::*;
    let p = base_parameters(known);
    let mut fixed = [None; BASE_COUNT];
    let mut notes = Vec::new();
    let is_fixed = |id| !mask.is_free(id);
    let mut hold = |j: usize| fixed[j] = Some(p[j]);
    if is_fixed(I0) {
        hold(base::ARM_INERTIA);
    }
    if is_fixed(L1) {
        hold(base::MASS_MOMENT);
        hold(base::COUPLING);
        hold(base::GRAVITY);
        if is_fixed(J1) {
            hold(base::PENDULUM_INERTIA);
        }
    } else if is_fixed(J1) {
        notes.push(
            "stage 1 cannot hold J1 fixed while l1 is free (J1 + m1·l1² is one base parameter); it is fitted here"
                .into(),
        );
    }
    for id in FRICTION {
        if let (true, Some(j)) = (is_fixed(id), friction_column(id)) {
            hold(j);
        }
    }
    for id in ParameterId::ALL.into_iter().filter(|id| !PHYSICAL_FITTED.contains(id)) {
        if mask.is_free(id) {
            notes.push(format!("stage 1 uses the given {id}; only the output-error stage can free it"));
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

/// The physical parameters stages 1 and 2 fit, in the order of [`Physical::covariance`]; the
/// others (L0, m1, g, eps) are given (measured on the rig).
pub const PHYSICAL_FITTED: [ParameterId; 7] = {
    use ParameterId::*;
    [I0, L1, J1, B0, Fc0, B1, Fc1]
};

impl LeastSquares {
    /// The physical parameters with m1, L0, g (and eps) from `known`.
    pub fn physical(&self, known: &Parameters) -> Physical {
        use base::*;
        let p = &self.p;
        let (m1, l0, g) = (known.m1, known.l0, known.g);
        let l1 = p[GRAVITY] / (m1 * g);
        let mut out = *known;
        out.i0 = p[ARM_INERTIA] - m1 * l0 * l0;
        out.l1 = l1;
        out.j1 = p[PENDULUM_INERTIA] - m1 * l1 * l1;
        // Jacobian of PHYSICAL_FITTED with respect to p.
        let row = physical_row;
        let mut jac = DMatrix::zeros(PHYSICAL_FITTED.len(), BASE_COUNT);
        jac[(row(ParameterId::I0), ARM_INERTIA)] = 1.0;
        jac[(row(ParameterId::L1), GRAVITY)] = 1.0 / (m1 * g);
        jac[(row(ParameterId::J1), PENDULUM_INERTIA)] = 1.0;
        jac[(row(ParameterId::J1), GRAVITY)] = -2.0 * p[GRAVITY] / (m1 * g * g);
        for id in FRICTION {
            if let Some(j) = friction_column(id) {
                out[id] = p[j];
                jac[(row(id), j)] = 1.0;
            }
        }
        let covariance = &jac * &self.covariance * jac.transpose();
        Physical {
            parameters: out,
            covariance,
            l1_from_p2: (p[MASS_MOMENT] > 0.0).then(|| (p[MASS_MOMENT] / m1).sqrt()),
            l1_from_p3: p[COUPLING] / (m1 * l0),
        }
    }

    /// Whether the physical parameter `id` is determined by the data: the base
    /// parameters it is computed from are (a given parameter always is).
    pub fn physical_identifiable(&self, id: ParameterId) -> bool {
        use ParameterId::*;
        let deps: &[usize] = match id {
            I0 => &[base::ARM_INERTIA],
            L1 => &[base::GRAVITY],
            J1 => &[base::PENDULUM_INERTIA, base::GRAVITY],
            B0 => &[base::B0],
            Fc0 => &[base::FC0],
            B1 => &[base::B1],
            Fc1 => &[base::FC1],
            L0 | M1 | G | Eps => &[],
        };
        deps.iter().all(|&j| self.identifiable[j])
    }

    /// How the fit ended: converged, or not identifiable naming the parameters
    /// among `mask`'s free ones that the data do not determine.
    pub fn status(&self, mask: &ParameterMask) -> FitStatus {
        let missing: Vec<String> = PHYSICAL_FITTED
            .into_iter()
            .filter(|&id| mask.is_free(id) && !self.physical_identifiable(id))
            .map(|id| id.name().to_string())
            .collect();
        if missing.is_empty() {
            if self.explained < super::POOR_FIT_EXPLAINED {
                return FitStatus::PoorFit { reason: self.poor_fit_reason() };
            }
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

    /// Why the fit is a poor one, in words: how little of the torque variance it explains.
    fn poor_fit_reason(&self) -> String {
        format!(
            "least squares explains {:.1} % of the variance of the logged torque (R² = {:.3} < {}): the model does \
             not describe the logs as read; check the columns, the units (--degrees, --cpr0/--cpr1, --tau-scale) \
             and the angle directions",
            100.0 * self.explained.max(0.0),
            self.explained,
            super::POOR_FIT_EXPLAINED
        )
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
        if self.explained.is_finite() {
            notes.push(format!(
                "least squares explains {:.2} % of the torque variance (R² = {:.4})",
                100.0 * self.explained,
                self.explained
            ));
        }
        if self.explained < super::POOR_FIT_EXPLAINED {
            notes.push(format!("poor fit: {}", self.poor_fit_reason()));
        }
        notes.push(format!(
            "residual RMS: arm equation {:.3e} N.m, pendulum equation {:.3e} N.m; row weights {:.3} / {:.3}",
            self.residual_rms[0], self.residual_rms[1], self.weights[0], self.weights[1]
        ));
        if self.identifiable[base::GRAVITY] && !self.no_torque {
            let ph = self.physical(known);
            if self.identifiable[base::COUPLING] {
                notes.push(format!(
                    "consistency: l1 = {:.5} m from m1*g*l1, {:.5} m from m1*L0*l1",
                    ph.parameters.l1, ph.l1_from_p3
                ));
            }
            if self.identifiable[base::MASS_MOMENT] {
                match ph.l1_from_p2 {
                    Some(l) => notes.push(format!("consistency: l1 = {l:.5} m from m1*l1^2")),
                    None => notes.push("consistency: m1*l1^2 came out ≤ 0 (unphysical)".into()),
                }
            }
        }
        notes
    }

    /// Stage 1's [`StageResult`]: the fitted parameters are `mask`'s free ones among
    /// [`PHYSICAL_FITTED`], with NaN standard errors where the data do not determine them.
    /// Stage 1 may give unphysical values: the parameter set keeps the given value of such
    /// a parameter, and a note names it. Fit quality is not computed here (NaN).
    pub fn result(&self, known: &Parameters, mask: &ParameterMask) -> StageResult {
        let ph = self.physical(known);
        let status = self.status(mask);
        let determined = !matches!(status, FitStatus::NotIdentifiable { .. });
        let free: Vec<ParameterId> = PHYSICAL_FITTED.into_iter().filter(|&id| mask.is_free(id)).collect();
        let rows: Vec<usize> = free.iter().map(|&id| physical_row(id)).collect();
        let mut parameters = *known;
        let mut notes = self.notes(known);
        let mut stderr = Vec::with_capacity(free.len());
        for (&id, &row) in free.iter().zip(&rows) {
            if !self.physical_identifiable(id) {
                stderr.push(f64::NAN);
                continue;
            }
            let value = ph.parameters[id];
            stderr.push(ph.covariance[(row, row)].max(0.0).sqrt());
            if parameters.set_id(id, value).is_err() && determined {
                notes.push(format!(
                    "{id} = {value:.4e} {} is unphysical; physically consistent least squares (method cls) constrains it",
                    id.info().unit
                ));
            }
        }
        let all_determined = free.iter().all(|&id| self.physical_identifiable(id));
        let correlation = all_determined.then(|| {
            let c = correlation(&ph.covariance, &rows);
            DMatrix::from_fn(free.len(), free.len(), |i, j| c[i][j])
        });
        StageResult {
            method: Method::LeastSquares,
            parameters,
            free,
            stderr,
            correlation,
            quality: FitQuality::not_computed(),
            status,
            notes,
            initial_states: Vec::new(),
            noise: None,
        }
    }

    /// The stage-1 result as a [`Fit`]: estimates for every parameter (fixed
    /// ones from `known`; not identifiable ones without a value; unphysical values
    /// shown as they came out), the correlation of the determined fitted quantities,
    /// status and notes. Fit quality is not computed here (a free-run simulation is
    /// the pipeline's job): its fields are NaN, which reports print as "not computed" / null.
    pub fn to_fit(&self, known: &Parameters, mask: &ParameterMask) -> Fit {
        let ph = self.physical(known);
        let result = self.result(known, mask);
        let estimates = ParameterId::ALL
            .into_iter()
            .map(|id| {
                let info = id.info();
                match result.stderr_of(id) {
                    Some(se) => {
                        let ok = self.physical_identifiable(id);
                        Estimate {
                            name: info.name.into(),
                            unit: info.unit.into(),
                            value: ok.then_some(ph.parameters[id]),
                            stderr: ok.then_some(se),
                            fixed: false,
                        }
                    }
                    None => Estimate {
                        name: info.name.into(),
                        unit: info.unit.into(),
                        value: Some(known[id]),
                        stderr: None,
                        fixed: true,
                    },
                }
            })
            .collect();
        let shown: Vec<ParameterId> =
            result.free.iter().copied().filter(|&id| self.physical_identifiable(id)).collect();
        let rows: Vec<usize> = shown.iter().map(|&id| physical_row(id)).collect();
        Fit {
            parameters: result.parameters,
            estimates,
            correlation_names: shown.iter().map(|id| id.name().to_string()).collect(),
            correlation: correlation(&ph.covariance, &rows),
            quality: result.quality,
            status: result.status,
            method: Method::LeastSquares,
            logs: self.logs.clone(),
            notes: result.notes,
            initial_states: Vec::new(),
            noise: None,
            profiles: Vec::new(),
        }
    }
}

/// Row of `id` in [`Physical::covariance`] (its position in [`PHYSICAL_FITTED`]); 0 for a given parameter.
fn physical_row(id: ParameterId) -> usize {
    PHYSICAL_FITTED.iter().position(|&f| f == id).unwrap_or(0)
}
