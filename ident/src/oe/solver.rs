//! argmin's trust-region method with a Gauss–Newton convergence test.
//!
//! argmin's `TrustRegion` has no stopping rule of its own (it runs to the
//! iteration limit). This wrapper delegates every iteration to it and stops when
//! the Gauss–Newton decrement ½ gᵀH⁻¹g — the reduction a full Gauss–Newton step
//! would still bring — is below `rtol` times the cost, or when the cost has not
//! moved for several iterations (the radius has collapsed at a minimum).

use argmin::core::{
    CostFunction, Error, Gradient, Hessian, IterState, KV, Problem, Solver, TerminationReason, TerminationStatus,
};
use argmin::solver::trustregion::{Steihaug, TrustRegion};
use nalgebra::{DMatrix, DVector};

type St = IterState<DVector<f64>, DVector<f64>, (), DMatrix<f64>, (), f64>;

/// Trust region (Steihaug–Toint CG subproblem) with a convergence test.
#[derive(Clone)]
pub(crate) struct GaussNewtonTrustRegion {
    inner: TrustRegion<Steihaug<DVector<f64>, f64>, f64>,
    rtol: f64,
    last_cost: f64,
    still: usize,
}

impl GaussNewtonTrustRegion {
    /// `radius`: initial trust radius in the scaled unknowns; `rtol`: relative decrement tolerance.
    pub fn new(n: usize, radius: f64, rtol: f64) -> Result<Self, Error> {
        let sub = Steihaug::new().with_epsilon(1e-12)?.with_max_iters(2 * n as u64 + 10);
        let inner = TrustRegion::new(sub).with_radius(radius)?.with_max_radius(radius * 1e4)?.with_eta(0.1)?;
        Ok(Self { inner, rtol, last_cost: f64::INFINITY, still: 0 })
    }
}

/// ½ gᵀ H⁻¹ g, or +∞ when H is not positive definite.
fn decrement(g: &DVector<f64>, h: &DMatrix<f64>) -> f64 {
    match h.clone().cholesky() {
        Some(ch) => 0.5 * g.dot(&ch.solve(g)),
        None => f64::INFINITY,
    }
}

impl<O> Solver<O, St> for GaussNewtonTrustRegion
where
    O: CostFunction<Param = DVector<f64>, Output = f64>
        + Gradient<Param = DVector<f64>, Gradient = DVector<f64>>
        + Hessian<Param = DVector<f64>, Hessian = DMatrix<f64>>,
{
    fn name(&self) -> &str {
        "Gauss-Newton trust region"
    }

    fn init(&mut self, problem: &mut Problem<O>, state: St) -> Result<(St, Option<KV>), Error> {
        self.inner.init(problem, state)
    }

    fn next_iter(&mut self, problem: &mut Problem<O>, state: St) -> Result<(St, Option<KV>), Error> {
        self.inner.next_iter(problem, state)
    }

    fn terminate(&mut self, state: &St) -> TerminationStatus {
        let cost = state.get_cost();
        if !cost.is_finite() {
            return TerminationStatus::Terminated(TerminationReason::SolverExit("the cost is not finite".into()));
        }
        if let (Some(g), Some(h)) = (state.get_gradient(), state.get_hessian()) {
            if decrement(g, h) <= self.rtol * cost.max(1.0) {
                return TerminationStatus::Terminated(TerminationReason::SolverConverged);
            }
        }
        if cost >= self.last_cost * (1.0 - 1e-15) {
            self.still += 1;
        } else {
            self.still = 0;
        }
        self.last_cost = cost;
        if self.still >= 12 {
            return TerminationStatus::Terminated(TerminationReason::SolverExit(
                "no further decrease of the cost (trust region collapsed)".into(),
            ));
        }
        TerminationStatus::NotTerminated
    }
}
