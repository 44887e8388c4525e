//! The physical reading of stage 1's base parameters and its checks: physical
//! values with their covariance, which of them the data determine, the
//! consistency of p2 and p3 with p5, the stage's status, notes and results.

use furuta_model::{ParameterId, Parameters};
use nalgebra::DMatrix;

use super::solve::{LeastSquares, POOR_FIT_EXPLAINED, correlation};
use crate::regressor::{BASE_COUNT, DIRECT, base, base_parameters, friction_column};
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
    for id in DIRECT {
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
    /// Covariance of (I0, l1, J1, b0, fc0, b1, fc1, k0, τ_b) [SI units²] (9 × 9).
    pub covariance: DMatrix<f64>,
    /// l1 implied by p2: √(p2/m1) [m] (`None` if p2 ≤ 0).
    pub l1_from_p2: Option<f64>,
    /// l1 implied by p3: p3/(m1 L0) [m].
    pub l1_from_p3: f64,
}

/// The physical parameters stages 1 and 2 fit, in the order of [`Physical::covariance`]; the
/// others (L0, m1, g, eps) are given (measured on the rig).
pub const PHYSICAL_FITTED: [ParameterId; 9] = {
    use ParameterId::*;
    [I0, L1, J1, B0, Fc0, B1, Fc1, K0, TauBias]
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
        for id in DIRECT {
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
            K0 => &[base::K0],
            TauBias => &[base::TAU_BIAS],
            L0 | M1 | G | Eps | Fs0 | Fs1 | Vs0 | Vs1 => &[],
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
            if self.explained < POOR_FIT_EXPLAINED {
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

    /// Why the fit is a poor one, in words: how little of the torque variance it explains, or
    /// [`LeastSquares::weak_input`] when the input is too small for the encoders.
    fn poor_fit_reason(&self) -> String {
        if let Some(weak) = &self.weak_input {
            return weak.clone();
        }
        format!(
            "least squares explains {:.1} % of the variance of the logged torque (R² = {:.3} < {}): the model does \
             not describe the logs as read; check the columns, the units (--degrees, the encoder resolution \
             --lines0/--lines1, --tau-scale) and the angle directions",
            100.0 * self.explained.max(0.0),
            self.explained,
            POOR_FIT_EXPLAINED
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
        if self.explained < POOR_FIT_EXPLAINED {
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
        self.result_with(known, mask, self.status(mask))
    }

    /// [`LeastSquares::result`] with the status `status` (a failed plausibility check's poor fit);
    /// a poor fit's unphysical values are not pointed to stage 2: the logs are what is wrong.
    pub fn result_with(&self, known: &Parameters, mask: &ParameterMask, status: FitStatus) -> StageResult {
        let ph = self.physical(known);
        let determined = matches!(status, FitStatus::Converged | FitStatus::IterationLimit);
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
            drive: None,
            theta1_offsets: Vec::new(),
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
                            kept: false,
                        }
                    }
                    None => Estimate {
                        name: info.name.into(),
                        unit: info.unit.into(),
                        value: Some(known[id]),
                        stderr: None,
                        fixed: true,
                        kept: false,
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
            drive: None,
            theta1_offsets: Vec::new(),
            tau_delay: None,
            rig: Default::default(),
        }
    }
}

/// How many standard errors a base parameter must lie from zero for the sign of its estimate to
/// count in [`LeastSquares::plausibility`] [1]. Three keep a sign that noise alone gives (0.3 % of
/// the time for a Gaussian estimate) from naming a slip.
pub const SIGN_SIGMAS: f64 = 3.0;

/// The ratio of two estimates of l1 (largest over smallest) above which
/// [`LeastSquares::plausibility`] calls them inconsistent [1], when they also differ by more
/// than [`L1_SPREAD_SIGMAS`] combined standard errors.
///
/// The standard errors alone cannot decide: they take the filtered derivatives as exact, and
/// the errors in variables that the quantisation and the prefilter put into them bias the three
/// estimates by far more than their standard errors on logs of the rig as they should be read.
/// Measured with `furuta identify --method ls` on `furuta synth` logs (seeds 1–6; the rig of the
/// tests and Table I; multisine, pulse train, chirp, the paper's pulse; 0.02–0.08 N·m; 1 and 10 mN·m
/// of torque noise; 50, 100 and 1000 Hz), the largest ratio of two of the three estimates is 1.13
/// at 100 Hz and 1 kHz and 1.53 at 50 Hz, while they lie up to a hundred combined standard errors
/// apart. (At 20 Hz it is 1.5 to 11: too coarse for the regression's derivatives, which the
/// pipeline checks first and names.) Slips scale them apart: a θ0 read 4× too small (a 500-line
/// encoder read as 2000 lines) gives 0.032, 0.129 and 0.258 m (a ratio of 8); a torque scaled by c
/// moves m1·g·l1 and m1·L0·l1 by c but m1·l1² by c, so l1 from it by √c (a ratio of √c). Two
/// separates them with room on both sides: a torque scale wrong by 4 or more, or a resolution
/// wrong by ×4 decoding, is caught.
pub const L1_SPREAD_RATIO: f64 = 2.0;

/// Combined standard errors by which two estimates of l1 must differ, besides
/// [`L1_SPREAD_RATIO`], to be called inconsistent [1]: on a log too short or too quiet to fix
/// them, a large ratio within its noise is no evidence of a slip.
pub const L1_SPREAD_SIGMAS: f64 = 5.0;

/// One estimate of the pendulum's l1 from one base parameter (see [`LeastSquares::l1_estimates`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct L1Estimate {
    /// The base parameter, as the notes write it: `m1*g*l1`, `m1*L0*l1` or `m1*l1^2`.
    pub base: &'static str,
    /// The base parameter's estimate [its unit: N·m, kg·m², kg·m²].
    pub p: f64,
    /// Its standard error [same unit].
    pub p_stderr: f64,
    /// l1 from it [m]: p5/(m1·g), p3/(m1·L0), √(|p2|/m1) with the sign of p2.
    pub l1: f64,
    /// The standard error of `l1` [m] (first order).
    pub l1_stderr: f64,
}

impl L1Estimate {
    /// The sign of the estimate when it lies at least [`SIGN_SIGMAS`] standard errors from zero.
    pub fn sign(&self) -> Option<f64> {
        (self.p.is_finite() && self.p.abs() > SIGN_SIGMAS * self.p_stderr).then(|| self.p.signum())
    }
}

/// A slip of the log's reading that flips the signs of (p5, p3, p2) = (m1·g·l1, m1·L0·l1, m1·l1²):
/// what it is in words, the option that repairs it, and the flips. With θ1 + π for θ1 (its zero
/// hanging) sin θ1 and cos θ1 change sign, so p5 and p3 do; with −θ1 only cos θ1·θ̈1 and the
/// terms with it keep their sign, so p3 alone does; a torque of the opposite sign flips every
/// base parameter (the pendulum equation is homogeneous); −θ0 flips the arm equation's
/// terms in θ̈0 and θ̇0 against the torque: p5 and p2, and p3 twice (no change).
const SLIPS: [(&str, &str, [f64; 3]); 4] = [
    ("θ1 is measured from the hanging position", "--theta1-zero-hanging", [-1.0, -1.0, 1.0]),
    ("θ1 turns the other way", "--reverse-theta1", [1.0, -1.0, 1.0]),
    ("θ0 turns the other way", "--reverse-theta0", [-1.0, 1.0, -1.0]),
    ("the torque has the opposite sign", "--tau-scale -1, or the negative of the scale given", [-1.0, -1.0, -1.0]),
];

/// A failed plausibility check of stage 1 (see [`LeastSquares::plausibility`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Implausible {
    /// What the base parameters show, in words (with the numbers).
    pub finding: String,
    /// The likely causes, each with the option that repairs it.
    pub causes: Vec<String>,
    /// Whether the finding is one a too coarse sampling also gives (no gravity torque, l1
    /// estimates that disagree), rather than a sign only a slip explains.
    pub rate_may_explain: bool,
}

impl LeastSquares {
    /// The three estimates of l1 the base parameters give, p5 = m1·g·l1, p3 = m1·L0·l1 and
    /// p2 = m1·l1², with m1, L0 and g from `known`; only those the data determine and the
    /// identification fits (not held at given values).
    pub fn l1_estimates(&self, known: &Parameters) -> Vec<L1Estimate> {
        let se = |j: usize| self.stderr[j].filter(|_| self.fixed[j].is_none() && self.identifiable[j]);
        let mut out = Vec::new();
        if let Some(s) = se(base::GRAVITY) {
            let k = known.m1 * known.g;
            let p = self.p[base::GRAVITY];
            out.push(L1Estimate { base: "m1*g*l1", p, p_stderr: s, l1: p / k, l1_stderr: s / k });
        }
        if let Some(s) = se(base::COUPLING) {
            let k = known.m1 * known.l0;
            let p = self.p[base::COUPLING];
            out.push(L1Estimate { base: "m1*L0*l1", p, p_stderr: s, l1: p / k, l1_stderr: s / k });
        }
        if let Some(s) = se(base::MASS_MOMENT) {
            let p = self.p[base::MASS_MOMENT];
            let l1 = p.signum() * (p.abs() / known.m1).sqrt();
            // dl1/dp2 = 1/(2·m1·l1)
            let l1_stderr = if l1 != 0.0 { s / (2.0 * known.m1 * l1.abs()) } else { f64::INFINITY };
            out.push(L1Estimate { base: "m1*l1^2", p, p_stderr: s, l1, l1_stderr });
        }
        out
    }

    /// The plausibility check of stage 1: whether the base parameters can be those of a
    /// pendulum whose log was read as the options say. `None` when they can, or when the check
    /// does not apply (l1 given, no torque, too little determined).
    ///
    /// Three findings fail it, checked in order:
    /// - a base parameter among p5 = m1·g·l1, p3 = m1·L0·l1, p2 = m1·l1² that is negative by at
    ///   least [`SIGN_SIGMAS`] standard errors: the pattern of signs names the slip (`SLIPS`:
    ///   θ1 zero hanging, θ1 or θ0 reversed, the torque negated, or two of them);
    /// - p5 within [`SIGN_SIGMAS`] standard errors of zero: the pendulum equation finds no gravity
    ///   torque, which the θ1 of a swinging pendulum read in its units always shows;
    /// - two estimates of l1 from them in a ratio above [`L1_SPREAD_RATIO`] and apart by more than
    ///   [`L1_SPREAD_SIGMAS`] combined standard errors.
    pub fn plausibility(&self, known: &Parameters) -> Option<Implausible> {
        if self.no_torque {
            return None;
        }
        let est = self.l1_estimates(known);
        let gravity = est.iter().find(|e| e.base == "m1*g*l1")?;
        let list = |est: &[L1Estimate]| {
            est.iter()
                .map(|e| format!("{:.4} ± {:.1e} m from {}", e.l1, e.l1_stderr, e.base))
                .collect::<Vec<_>>()
                .join(", ")
        };
        // The signs of (p5, p3, p2); None where not determined or not estimated.
        let sign_of = |base: &str| est.iter().find(|e| e.base == base).and_then(L1Estimate::sign);
        let signs = [sign_of("m1*g*l1"), sign_of("m1*L0*l1"), sign_of("m1*l1^2")];
        if signs.iter().flatten().any(|&s| s < 0.0) {
            let matches = |flips: [f64; 3]| signs.iter().zip(flips).all(|(s, f)| s.is_none_or(|s| s == f));
            let mut causes: Vec<String> = SLIPS
                .iter()
                .filter(|(_, _, f)| matches(*f))
                .map(|(what, option, _)| format!("{what} (give {option})"))
                .collect();
            if causes.is_empty() {
                for (i, a) in SLIPS.iter().enumerate() {
                    for b in &SLIPS[i + 1..] {
                        let both = std::array::from_fn(|k| a.2[k] * b.2[k]);
                        if matches(both) {
                            causes.push(format!("{} and {} (give {} and {})", a.0, b.0, a.1, b.1));
                        }
                    }
                }
            }
            let shown: Vec<String> = est
                .iter()
                .map(|e| format!("{} {} 0", e.base, if e.sign() == Some(-1.0) { "<" } else { ">" }))
                .collect();
            return Some(Implausible {
                finding: format!(
                    "the base parameters have the signs of a log read with a slip ({}; l1 = {})",
                    shown.join(", "),
                    list(&est)
                ),
                causes,
                rate_may_explain: false,
            });
        }
        let resolution = "a wrong encoder resolution (--lines0/--lines1 count lines, --counts0/--counts1 counts \
                          per revolution: a 500-line encoder's ×4 counts are 2000 per revolution)"
            .to_string();
        let degrees = "angles in degrees read as radians (give --degrees)".to_string();
        let column = "a column that is not the angle it is read as (--theta0-column, --theta1-column)".to_string();
        if gravity.sign().is_none() {
            return Some(Implausible {
                finding: format!(
                    "the pendulum equation finds no gravity torque: m1*g*l1 = {:.3e} ± {:.1e} N.m (l1 = {}), \
                     which a swinging pendulum read in its units always shows",
                    gravity.p,
                    gravity.p_stderr,
                    list(&est)
                ),
                causes: vec![degrees, resolution, column],
                rate_may_explain: true,
            });
        }
        let significant: Vec<&L1Estimate> = est.iter().filter(|e| e.sign().is_some()).collect();
        // The pair furthest apart in ratio among those apart beyond their noise.
        let mut worst: Option<(f64, f64, &L1Estimate, &L1Estimate)> = None;
        for (i, a) in significant.iter().enumerate() {
            for b in &significant[i + 1..] {
                let ratio = a.l1.max(b.l1) / a.l1.min(b.l1);
                let sigmas = (a.l1 - b.l1).abs() / a.l1_stderr.hypot(b.l1_stderr);
                if ratio > L1_SPREAD_RATIO && sigmas > L1_SPREAD_SIGMAS && worst.is_none_or(|w| ratio > w.0) {
                    worst = Some((ratio, sigmas, a, b));
                }
            }
        }
        let (ratio, sigmas, a, b) = worst?;
        let torque = "a torque in other units than N·m (give --tau-scale: the N·m per logged unit)".to_string();
        // A torque scaled by c moves the l1 of m1*g*l1 and of m1*L0*l1 together (by c); an angle
        // scaled by a wrong resolution parts them. Name the likelier cause first.
        let by = |base: &str| est.iter().find(|e| e.base == base && e.sign().is_some()).map(|e| e.l1);
        let together = match (by("m1*g*l1"), by("m1*L0*l1")) {
            (Some(x), Some(y)) => x.max(y) / x.min(y) <= L1_SPREAD_RATIO,
            _ => false,
        };
        let causes = if together { vec![torque, resolution, degrees] } else { vec![resolution, degrees, torque] };
        Some(Implausible {
            finding: format!(
                "the estimates of l1 disagree ({}: {} and {} in a ratio of {ratio:.2}, above {L1_SPREAD_RATIO}, and \
                 {sigmas:.0} standard errors apart)",
                list(&est),
                a.base,
                b.base
            ),
            causes,
            rate_may_explain: true,
        })
    }

    /// The fitted parameters among `mask`'s free ones whose stage-1 value is not physical
    /// (an inertia or l1 ≤ 0, a friction < 0), with the value [SI unit]; determined ones only.
    pub fn unphysical(&self, known: &Parameters, mask: &ParameterMask) -> Vec<(ParameterId, f64)> {
        let ph = self.physical(known);
        PHYSICAL_FITTED
            .into_iter()
            .filter(|&id| mask.is_free(id) && self.physical_identifiable(id))
            .map(|id| (id, ph.parameters[id]))
            .filter(|&(id, v)| known.clone().set_id(id, v).is_err())
            .collect()
    }
}

/// Row of `id` in [`Physical::covariance`] (its position in [`PHYSICAL_FITTED`]); 0 for a given parameter.
fn physical_row(id: ParameterId) -> usize {
    PHYSICAL_FITTED.iter().position(|&f| f == id).unwrap_or(0)
}
