//! The closed loop: the model under a [`Controller`] sampled at its own rate, its torque held
//! between samples, written on an output grid.

use super::controller::Controller;
use crate::error::ModelError;
use crate::integrate::{DormandPrince, Tolerances};
use crate::params::Parameters;
use crate::simulate::{Hold, MAX_SAMPLES, Trajectory, advance};
use crate::state::State;

/// Most controller samples one closed-loop simulation takes (10⁸).
pub const MAX_CONTROL_SAMPLES: f64 = 1e8;

/// A closed-loop run: the trajectory on the output grid and the controller's mode there.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ClosedLoopRun {
    /// Times [s], the torque [N·m] held from each output sample, and the states there.
    pub trajectory: Trajectory,
    /// Whether the LQR was acting at each output sample ([`Controller::balancing`] after the
    /// controller's latest sample).
    pub balancing: Vec<bool>,
}

/// Simulates the model with parameters `p` under `controller` from `x0` at t = 0 to `stop`
/// [s]: the controller is sampled every `period` [s] (from t = 0) and its torque held
/// between samples (zero-order hold), the model integrated by [`advance`] across every
/// sample; the output is sampled every `step` [s] and at `stop`.
///
/// # Errors
/// [`ModelError::InvalidSetting`] for a step or period not positive, a stop time not ≥ 0,
/// more than [`MAX_SAMPLES`] output samples or [`MAX_CONTROL_SAMPLES`] controller samples,
/// or a controller torque that is not finite; [`ModelError::InvalidParameter`] for invalid
/// parameters; any error of the integrator.
pub fn simulate_closed_loop(
    p: &Parameters,
    controller: &mut dyn Controller,
    x0: State,
    stop: f64,
    step: f64,
    period: f64,
    tol: Tolerances,
) -> Result<ClosedLoopRun, ModelError> {
    p.validate()?;
    for (name, v) in [("step", step), ("period", period)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(ModelError::InvalidSetting { name, value: v, reason: "must be > 0" });
        }
    }
    if !(stop.is_finite() && stop >= 0.0) {
        return Err(ModelError::InvalidSetting { name: "stop", value: stop, reason: "must be >= 0" });
    }
    if stop / step >= MAX_SAMPLES as f64 {
        return Err(ModelError::InvalidSetting {
            name: "stop / step",
            value: stop / step,
            reason: "more samples than one simulation returns (5 million)",
        });
    }
    if stop / period >= MAX_CONTROL_SAMPLES {
        return Err(ModelError::InvalidSetting {
            name: "stop / period",
            value: stop / period,
            reason: "more controller samples than one simulation takes (1e8)",
        });
    }
    if !x0.iter().all(|v| v.is_finite()) {
        return Err(ModelError::NonFiniteState { time: 0.0 });
    }
    let whole = (stop / step * (1.0 + 1e-12)).floor() as usize;
    let partial = stop - whole as f64 * step > 1e-9 * step;
    let n = whole + usize::from(partial);
    let out_time = |k: usize| if k > whole { stop } else { (k as f64 * step).min(stop) };
    // Two instants closer than this are one (an output sample that is also a controller sample).
    let same = 1e-9 * step.min(period);
    let sample = |controller: &mut dyn Controller, x: &State, t: f64| -> Result<f64, ModelError> {
        let tau = controller.torque(x);
        if tau.is_finite() {
            Ok(tau)
        } else {
            Err(ModelError::InvalidSetting {
                name: "controller torque",
                value: t,
                reason: "is not finite at this time",
            })
        }
    };
    let mut dp = DormandPrince::new(tol);
    let mut run = ClosedLoopRun::default();
    run.trajectory.t.reserve(n + 1);
    run.trajectory.tau.reserve(n + 1);
    run.trajectory.x.reserve(n + 1);
    run.balancing.reserve(n + 1);
    let mut x = x0;
    let mut tau = sample(controller, &x, 0.0)?;
    let mut t = 0.0;
    let mut j = 1usize; // the next controller sample, at j·period
    let push = |run: &mut ClosedLoopRun, t: f64, tau: f64, x: State, balancing: bool| {
        run.trajectory.t.push(t);
        run.trajectory.tau.push(tau);
        run.trajectory.x.push(x);
        run.balancing.push(balancing);
    };
    push(&mut run, 0.0, tau, x, controller.balancing());
    let mut k = 1usize;
    while k <= n {
        let t_out = out_time(k);
        let t_ctl = j as f64 * period;
        if t_ctl < t_out - same {
            advance(&mut dp, p, &mut x, Hold { t0: t, t1: t_ctl, u: tau }, false)?;
            t = t_ctl;
            tau = sample(controller, &x, t)?;
            j += 1;
        } else {
            advance(&mut dp, p, &mut x, Hold { t0: t, t1: t_out, u: tau }, false)?;
            t = t_out;
            if (t_ctl - t_out).abs() <= same {
                tau = sample(controller, &x, t)?;
                j += 1;
            }
            push(&mut run, t, tau, x, controller.balancing());
            k += 1;
        }
    }
    Ok(run)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::lqr::tests::with_friction;
    use crate::control::lqr::{Balance, Lqr, LqrWeights, StateMatrix, dare, wrap_angle};
    use crate::control::swing_up::{SwingUp, SwingUpSettings};
    use crate::linearize::{Linearization, N_INPUTS};
    use crate::state::{N as N_STATES, THETA0, THETA1};
    use nalgebra::{SMatrix, SVector};

    /// The LQR from 0.1 rad off upright on the nonlinear model with friction settles, and the
    /// closed loop's output grid and held torques are those asked for.
    #[test]
    fn lqr_balances_the_nonlinear_model() {
        let p = with_friction();
        let lqr = Lqr::design(&p, &LqrWeights::default(), 1e-3).unwrap();
        let mut c = Balance { lqr, max_torque: 0.2 };
        let run =
            simulate_closed_loop(&p, &mut c, [0.0, 0.0, 0.1, 0.0], 3.0, 2e-3, 1e-3, Tolerances::default()).unwrap();
        let tr = &run.trajectory;
        assert_eq!(tr.t.len(), 1501);
        assert!((tr.t[1500] - 3.0).abs() < 1e-12);
        for (t, x) in tr.t.iter().zip(&tr.x) {
            if *t >= 2.0 {
                assert!(x[THETA1].abs() <= 1e-3, "t = {t}: θ1 = {}", x[THETA1]);
            }
        }
        assert!(tr.tau.iter().all(|tau| tau.abs() <= 0.2));
    }

    /// Zero-order hold: between two controller samples the torque is constant, so a run
    /// sampled at 100 Hz and written at 1 kHz holds each torque for ten rows, and equals the
    /// open-loop integration of those held torques.
    #[test]
    fn the_torque_is_held_between_controller_samples() {
        let p = with_friction();
        let lqr = Lqr::design(&p, &LqrWeights::default(), 1e-2).unwrap();
        let mut c = Balance { lqr, max_torque: 0.2 };
        let x0 = [0.0, 0.0, 0.05, 0.0];
        let tol = Tolerances::uniform(1e-12).unwrap();
        let run = simulate_closed_loop(&p, &mut c, x0, 0.5, 1e-3, 1e-2, tol).unwrap();
        let tr = &run.trajectory;
        for k in 0..tr.t.len() - 1 {
            if k % 10 != 0 {
                assert_eq!(tr.tau[k], tr.tau[k - 1], "row {k}");
            }
        }
        let mut dp = DormandPrince::new(tol);
        let mut x = x0;
        for k in 0..50 {
            let hold = Hold { t0: k as f64 * 1e-2, t1: (k + 1) as f64 * 1e-2, u: tr.tau[10 * k] };
            advance(&mut dp, &p, &mut x, hold, false).unwrap();
        }
        for i in 0..N_STATES {
            assert!((x[i] - tr.x[500][i]).abs() < 1e-9, "{i}: {} vs {}", x[i], tr.x[500][i]);
        }
    }

    /// The arm term keeps the arm within half a turn of its start through the swing-up and
    /// the catch; without it the arm wanders off further.
    #[test]
    fn the_arm_term_keeps_the_arm_from_drifting() {
        let p = with_friction();
        let lqr = Lqr::design(&p, &LqrWeights::default(), 1e-3).unwrap();
        let x0 = [0.0, 0.0, core::f64::consts::PI, 0.0];
        let arm_travel = |settings: SwingUpSettings| {
            let mut c = SwingUp::new(&p, settings, lqr.clone()).unwrap();
            let run = simulate_closed_loop(&p, &mut c, x0, 10.0, 1e-3, 1e-3, Tolerances::default()).unwrap();
            run.trajectory.x.iter().fold(0.0f64, |m, x| m.max(x[THETA0].abs()))
        };
        let with = arm_travel(SwingUpSettings::for_rig(&p, 0.2));
        let without = arm_travel(SwingUpSettings {
            arm_position_gain: 0.0,
            arm_rate_gain: 0.0,
            ..SwingUpSettings::for_rig(&p, 0.2)
        });
        assert!(with < core::f64::consts::PI, "the arm went {with} rad from its start");
        assert!(without > 1.5 * with, "without the arm term: {without} rad, with it {with} rad");
    }

    #[test]
    fn swing_up_from_rest_is_caught() {
        let p = with_friction();
        let lqr = Lqr::design(&p, &LqrWeights::default(), 1e-3).unwrap();
        let mut c = SwingUp::new(&p, SwingUpSettings::for_rig(&p, 0.2), lqr).unwrap();
        let x0 = [0.0, 0.0, core::f64::consts::PI, 0.0];
        let run = simulate_closed_loop(&p, &mut c, x0, 10.0, 1e-3, 1e-3, Tolerances::default()).unwrap();
        let tr = &run.trajectory;
        let last_out = tr.x.iter().rposition(|x| wrap_angle(x[THETA1]).abs() > 0.1).unwrap_or(0);
        assert!(tr.t[last_out] < 8.0, "upright only from {} s", tr.t[last_out]);
        assert!(run.balancing[tr.t.len() - 1]);
        assert!(tr.tau.iter().all(|tau| tau.abs() <= 0.2));
        assert!(tr.tau[0] != 0.0, "from exact rest the law starts the pendulum itself");
    }

    /// Why the design drops the Coulomb friction: the gain designed on the linearisation
    /// with the tanh law's slope fc/eps at rest (a damping the moving rig does not have)
    /// loses the pendulum the swing-up hands over, where the gain of [`design_parameters`]
    /// catches it.
    #[test]
    fn a_gain_designed_on_the_coulomb_slope_loses_the_catch() {
        let p = with_friction();
        let w = LqrWeights::default();
        let h = 1e-3;
        let (ad, bd) = Linearization::upright(&p).discretize(h);
        let q = StateMatrix::from_diagonal(&SVector::from(w.q));
        let r = SMatrix::<f64, N_INPUTS, N_INPUTS>::from_element(w.r);
        let pm = dare(&ad, &bd, &q, &r).unwrap();
        let gain = (r + bd.transpose() * pm * bd).try_inverse().unwrap() * bd.transpose() * pm * ad;
        let on_slope = Lqr { weights: w, period: h, ad, bd, p: pm, k: core::array::from_fn(|j| gain[(0, j)]) };
        let designed = Lqr::design(&p, &w, h).unwrap();
        assert!(on_slope.closed_loop_spectral_radius() < 1.0, "stable on its own linear model");
        let x0 = [0.0, 0.0, core::f64::consts::PI, 0.0];
        let upright_at_end = |lqr: Lqr| {
            let mut c = SwingUp::new(&p, SwingUpSettings::for_rig(&p, 0.2), lqr).unwrap();
            let run = simulate_closed_loop(&p, &mut c, x0, 14.0, 1e-3, h, Tolerances::default()).unwrap();
            wrap_angle(run.trajectory.x.last().unwrap()[THETA1]).abs() < 0.1
        };
        assert!(upright_at_end(designed), "the design without the Coulomb slope catches the pendulum");
        assert!(
            !upright_at_end(on_slope),
            "the design on the Coulomb slope catches it too ([`design_parameters`]' reason no longer holds)"
        );
    }
}
