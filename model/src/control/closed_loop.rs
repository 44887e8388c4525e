//! The closed loop: the model under a [`Controller`] sampled at its own rate, its input held
//! between samples, written on an output grid; through a drive, the controller's input is the
//! drive's command and the model integrates the drive (the motor current as a fifth state
//! where the drive has one).

use super::controller::Controller;
use crate::drive::{Drive, LOOP_INITIAL_CURRENT};
use crate::error::ModelError;
use crate::integrate::{DormandPrince, Tolerances};
use crate::params::Parameters;
use crate::simulate::{Hold, MAX_SAMPLES, Trajectory, advance_state_with_current, advance_with_drive};
use crate::state::{self, OMEGA0, State, StateWithCurrent};

/// Most controller samples one closed-loop simulation takes (10⁸).
pub const MAX_CONTROL_SAMPLES: f64 = 1e8;

/// A closed-loop run: the trajectory on the output grid, the controller's mode there, and what
/// the controller's input did.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ClosedLoopRun {
    /// Times \[s\], the input held from each output sample (the torque [N·m] on a torque rig, the
    /// drive's command \[A\] or \[V\] through a drive), and the states there.
    pub trajectory: Trajectory,
    /// The torque τ [N·m] on the arm at each output sample (through a drive, the drive's
    /// torque at the sample's state and current).
    pub torque: Vec<f64>,
    /// The motor current i \[A\] at each output sample, for a drive whose current is a state.
    pub current: Option<Vec<f64>>,
    /// Whether the LQR was acting at each output sample ([`Controller::balancing`] after the
    /// controller's latest sample).
    pub balancing: Vec<bool>,
    /// How many times the controller was sampled.
    pub controller_samples: usize,
    /// How many of those samples held the input at the controller's limit ([`Controller::limit`]).
    pub samples_at_limit: usize,
    /// The largest |u| the controller held (u's unit).
    pub peak_input: f64,
}

/// [`simulate_closed_loop_with_drive`] on the torque-driven model: the controller's input is the torque [N·m].
///
/// # Errors
/// Those of [`simulate_closed_loop_with_drive`].
pub fn simulate_closed_loop(
    p: &Parameters,
    controller: &mut dyn Controller,
    x0: State,
    stop: f64,
    step: f64,
    period: f64,
    tol: Tolerances,
) -> Result<ClosedLoopRun, ModelError> {
    simulate_closed_loop_with_drive(p, &Drive::TORQUE, controller, x0, stop, step, period, tol)
}

/// Simulates the model with parameters `p` driven by `drive` under `controller` from `x0` at
/// t = 0 to `stop` \[s\]: the controller is sampled every `period` \[s\] (from t = 0) and its input
/// (the drive's command) held between samples (zero-order hold), the model integrated across
/// every sample ([`advance_with_drive`], or [`advance_state_with_current`] with the motor
/// current from rest, [`LOOP_INITIAL_CURRENT`], for a drive with a current state); the output
/// is sampled every `step` \[s\] and at `stop`.
///
/// # Errors
/// [`ModelError::InvalidSetting`] for a step or period not positive, a stop time not ≥ 0,
/// more than [`MAX_SAMPLES`] output samples or [`MAX_CONTROL_SAMPLES`] controller samples,
/// or a controller input that is not finite; [`ModelError::InvalidParameter`] for invalid
/// parameters; any error of the integrator.
#[allow(clippy::too_many_arguments)]
pub fn simulate_closed_loop_with_drive(
    p: &Parameters,
    drive: &Drive,
    controller: &mut dyn Controller,
    x0: State,
    stop: f64,
    step: f64,
    period: f64,
    tol: Tolerances,
) -> Result<ClosedLoopRun, ModelError> {
    p.validate()?;
    drive.validate_with_current()?;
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
    let mut run = ClosedLoopRun::default();
    let sample = |controller: &mut dyn Controller, run: &mut ClosedLoopRun, x: &State, t: f64| {
        let u = controller.input(x);
        if !u.is_finite() {
            return Err(ModelError::InvalidSetting {
                name: "controller input",
                value: t,
                reason: "is not finite at this time",
            });
        }
        run.controller_samples += 1;
        run.samples_at_limit += usize::from(u.abs() >= controller.limit());
        run.peak_input = run.peak_input.max(u.abs());
        Ok(u)
    };
    let with_current = drive.has_current_state();
    let mut dp = DormandPrince::new(tol);
    run.trajectory.t.reserve(n + 1);
    run.trajectory.tau.reserve(n + 1);
    run.trajectory.x.reserve(n + 1);
    run.torque.reserve(n + 1);
    run.balancing.reserve(n + 1);
    if with_current {
        run.current = Some(Vec::with_capacity(n + 1));
    }
    // The state with the motor current (frozen at 0 and unused for a drive without one).
    let mut y = state::join(&x0, LOOP_INITIAL_CURRENT);
    let advance = |dp: &mut DormandPrince, y: &mut StateWithCurrent, hold: Hold| -> Result<(), ModelError> {
        if with_current {
            advance_state_with_current(dp, p, drive, y, hold)
        } else {
            let (mut x, i) = state::split(y);
            advance_with_drive(dp, p, drive, &mut x, hold, false)?;
            *y = state::join(&x, i);
            Ok(())
        }
    };
    let push = |run: &mut ClosedLoopRun, t: f64, u: f64, y: &StateWithCurrent, balancing: bool| {
        let (x, i) = state::split(y);
        run.trajectory.t.push(t);
        run.trajectory.tau.push(u);
        run.trajectory.x.push(x);
        run.torque.push(if with_current { drive.parameters.km * i } else { drive.torque(u, x[OMEGA0]) });
        if let Some(c) = run.current.as_mut() {
            c.push(i);
        }
        run.balancing.push(balancing);
    };
    let mut u = sample(controller, &mut run, &x0, 0.0)?;
    let mut t = 0.0;
    let mut j = 1usize; // the next controller sample, at j·period
    push(&mut run, 0.0, u, &y, controller.balancing());
    let mut k = 1usize;
    while k <= n {
        let t_out = out_time(k);
        let t_ctl = j as f64 * period;
        if t_ctl < t_out - same {
            advance(&mut dp, &mut y, Hold { t0: t, t1: t_ctl, u })?;
            t = t_ctl;
            u = sample(controller, &mut run, &state::split(&y).0, t)?;
            j += 1;
        } else {
            advance(&mut dp, &mut y, Hold { t0: t, t1: t_out, u })?;
            t = t_out;
            if (t_ctl - t_out).abs() <= same {
                u = sample(controller, &mut run, &state::split(&y).0, t)?;
                j += 1;
            }
            push(&mut run, t, u, &y, controller.balancing());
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
    use crate::simulate::advance;
    use crate::state::{N as N_STATES, THETA0, THETA1};
    use nalgebra::{SMatrix, SVector};

    /// The LQR from 0.1 rad off upright on the nonlinear model with friction settles, and the
    /// closed loop's output grid and held torques are those asked for.
    #[test]
    fn lqr_balances_the_nonlinear_model() {
        let p = with_friction();
        let lqr = Lqr::design(&p, &LqrWeights::default(), 1e-3).unwrap();
        let mut c = Balance { lqr, limit: 0.2 };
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
        let mut c = Balance { lqr, limit: 0.2 };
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
        let (ad, bd) = (StateMatrix::from_fn(|i, j| ad[(i, j)]), SMatrix::from_fn(|i, j| bd[(i, j)]));
        let q = StateMatrix::from_diagonal(&SVector::from(w.q));
        let r = SMatrix::<f64, N_INPUTS, N_INPUTS>::from_element(w.r);
        let pm = dare(&ad, &bd, &q, &r).unwrap();
        let gain = (r + bd.transpose() * pm * bd).try_inverse().unwrap() * bd.transpose() * pm * ad;
        let k = core::array::from_fn(|j| gain[(0, j)]);
        let on_slope = Lqr { weights: w, period: h, drive: Drive::TORQUE, input_weight: w.r, ad, bd, p: pm, k };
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

    /// In front of a current loop of finite bandwidth the compensation's predicted current is
    /// the simulated loop's: the current at each controller sample is the one asked for at the
    /// sample before, wherever the command was within ±i_max.
    #[test]
    fn the_current_loop_compensation_reaches_the_asked_current_by_the_next_sample() {
        use crate::control::controller::ThroughCurrentLoop;
        let p = with_friction();
        let mut drive = Drive::current_drive(0.05, 2.0);
        drive.parameters.wc = 200.0;
        let h = 1e-3;
        let lqr = Lqr::design_through(&p, &drive, &LqrWeights::default(), h).unwrap();
        assert_eq!(lqr.drive.parameters.wc, 0.0, "designed on the ideal loop");
        assert!((lqr.input_weight - 0.1 * 0.05 * 0.05).abs() < 1e-15, "R scaled by km²");
        let asked = lqr.clone();
        let mut c = ThroughCurrentLoop::new(Balance { lqr, limit: 2.0 }, drive, h);
        let tol = Tolerances::uniform(1e-10).unwrap();
        let run = simulate_closed_loop_with_drive(&p, &drive, &mut c, [0.0, 0.0, 0.05, 0.0], 2.0, h, h, tol).unwrap();
        let current = run.current.as_ref().unwrap();
        let mut checked = 0;
        for k in 0..current.len() - 1 {
            let want = asked.input(&run.trajectory.x[k]);
            if run.trajectory.tau[k].abs() < 2.0 {
                assert!(
                    (current[k + 1] - want).abs() <= 1e-6 * want.abs().max(1e-3),
                    "{k}: {} vs {want}",
                    current[k + 1]
                );
                checked += 1;
            }
        }
        assert!(checked > current.len() / 2, "{checked} of {}", current.len());
        assert!(run.trajectory.x.last().unwrap()[THETA1].abs() < 1e-3);
    }
}
