//! Simulation of the model over a time grid, with the adaptive integrator: one sample
//! interval ([`Hold`]) at a time, or a whole excitation on a uniform grid.

use crate::drive::{Drive, DriveKind, LOOP_INITIAL_CURRENT};
use crate::dynamics::{
    arm_locked_derivative, derivative_with_current, disturbed_derivative_with_current, driven_derivative,
    state_derivative,
};
use crate::error::ModelError;
use crate::input::Excitation;
use crate::integrate::{DormandPrince, Tolerances};
use crate::params::Parameters;
use crate::state::{self, OMEGA0, State, StateWithCurrent};

/// A simulated trajectory sampled on a uniform grid.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trajectory {
    /// Sample times [s].
    pub t: Vec<f64>,
    /// Input held from each sample time to the next: the torque [N·m] for the torque drive,
    /// the drive's command otherwise (current command [A], voltage [V]; see [`Drive`]).
    pub tau: Vec<f64>,
    /// States (θ0 [rad], θ̇0 [rad/s], θ1 [rad], θ̇1 [rad/s]) at the sample times.
    pub x: Vec<State>,
}

/// One sample interval of a zero-order hold: the model's input `u` held from `t0` to `t1`
/// [s], as a DAC holds it between two samples of a rig log.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hold {
    /// Start of the interval t0 [s].
    pub t0: f64,
    /// End of the interval t1 [s].
    pub t1: f64,
    /// The input held over it: the torque τ [N·m] for the torque drive, the drive's command
    /// otherwise (current command [A], voltage [V]).
    pub u: f64,
}

/// Advances `x` over `hold` with the motor torque τ = `hold.u` [N·m] held, or with the arm
/// held still (a drop test; the torque is then unused): one sample interval of a rig log, as
/// the simulator, the log synthesizer and the identification's free run all integrate it.
///
/// # Errors
/// Those of [`DormandPrince::integrate`].
pub fn advance(
    dp: &mut DormandPrince,
    p: &Parameters,
    x: &mut State,
    hold: Hold,
    arm_locked: bool,
) -> Result<(), ModelError> {
    let Hold { t0, t1, u: tau } = hold;
    if arm_locked {
        dp.integrate(|x| arm_locked_derivative(p, x), x, t0, t1)
    } else {
        dp.integrate(|x| state_derivative(p, x, tau), x, t0, t1)
    }
}

/// [`advance`] with the input `hold.u` going through `drive` (see [`driven_derivative`]): the
/// torque [N·m], the current command [A] or the voltage [V], held over `hold`. With the arm
/// held still the input is unused.
///
/// # Errors
/// Those of [`DormandPrince::integrate`]; [`ModelError::InvalidParameter`] (`wc`) for a
/// current loop of finite bandwidth, whose current this function does not carry (use
/// [`advance_with_current`]).
pub fn advance_with_drive(
    dp: &mut DormandPrince,
    p: &Parameters,
    drive: &Drive,
    x: &mut State,
    hold: Hold,
    arm_locked: bool,
) -> Result<(), ModelError> {
    if arm_locked || drive.kind == DriveKind::Torque {
        // The model's own right-hand side, without the drive's dispatch in each evaluation.
        advance(dp, p, x, hold, arm_locked)
    } else if drive.has_current_loop() {
        Err(ModelError::InvalidParameter {
            name: "wc",
            value: drive.parameters.wc,
            reason: "a current loop of finite bandwidth is not supported here: this path does not carry the \
                     loop's current from one sample to the next; use wc = 0 (the ideal loop)",
        })
    } else {
        let Hold { t0, t1, u } = hold;
        dp.integrate(|x| driven_derivative(p, drive, x, u), x, t0, t1)
    }
}

/// [`advance_with_drive`] carrying the motor current `i` [A] of a current loop of finite
/// bandwidth (wc > 0) over `hold`: the torque at time t is km·i(t) from the closed form
/// [`Drive::loop_current`] (the elapsed time t − t0 is integrated beside the state, so the
/// adaptive integrator sees an autonomous system), and `i` becomes the loop's current at t1.
/// For other drives this is [`advance_with_drive`], and `i` becomes the drive's current at the
/// input and the arm rate at t1 ([`Drive::current`]; 0 for the torque drive).
///
/// # Errors
/// Those of [`DormandPrince::integrate`].
pub fn advance_with_current(
    dp: &mut DormandPrince,
    p: &Parameters,
    drive: &Drive,
    x: &mut State,
    i: &mut f64,
    hold: Hold,
) -> Result<(), ModelError> {
    if !drive.has_current_loop() {
        advance_with_drive(dp, p, drive, x, hold, false)?;
        *i = drive.current(hold.u, x[OMEGA0]).unwrap_or(0.0);
        return Ok(());
    }
    advance_loop(dp, p, drive, x, i, hold, |tau| tau)
}

/// [`advance_with_current`] with a disturbance torque `w` [N·m] held on the arm beside the
/// drive's: one sample interval of a synthetic drive log whose torque has an unlogged noise.
/// The torque drive's torque is then u + w, a current or voltage drive's
/// [`Drive::torque`] + w, a current loop's km·i(t) + w.
///
/// # Errors
/// Those of [`DormandPrince::integrate`].
pub fn advance_with_current_disturbed(
    dp: &mut DormandPrince,
    p: &Parameters,
    drive: &Drive,
    x: &mut State,
    i: &mut f64,
    hold: Hold,
    w: f64,
) -> Result<(), ModelError> {
    if !drive.has_current_loop() {
        let Hold { t0, t1, u } = hold;
        dp.integrate(|x| state_derivative(p, x, drive.torque(u, x[OMEGA0]) + w), x, t0, t1)?;
        *i = drive.current(u, x[OMEGA0]).unwrap_or(0.0);
        return Ok(());
    }
    advance_loop(dp, p, drive, x, i, hold, |tau| tau + w)
}

/// The current loop's step of [`advance_with_current`] and [`advance_with_current_disturbed`]:
/// the torque on the arm is `disturb(km·i(t))` [N·m], with the loop's current i(t) [A] from
/// [`Drive::loop_current`] at the elapsed time t − t0 integrated beside the state.
fn advance_loop(
    dp: &mut DormandPrince,
    p: &Parameters,
    drive: &Drive,
    x: &mut State,
    i: &mut f64,
    hold: Hold,
    disturb: impl Fn(f64) -> f64,
) -> Result<(), ModelError> {
    let Hold { t0, t1, u } = hold;
    let (i0, km) = (*i, drive.parameters.km);
    // (θ0, θ̇0, θ1, θ̇1, t − t0)
    let mut y = state::join(x, 0.0);
    dp.integrate(
        |y| {
            let (m, elapsed) = state::split(y);
            let d = state_derivative(p, &m, disturb(km * drive.loop_current(i0, u, elapsed)));
            state::join(&d, 1.0)
        },
        &mut y,
        t0,
        t1,
    )?;
    (*x, _) = state::split(&y);
    *i = drive.loop_current(i0, u, t1 - t0);
    Ok(())
}

/// Advances the state with the motor current `x` = (θ0, θ̇0, θ1, θ̇1, i) over `hold`, the
/// drive's input u (N·m, A or V) held: one sample interval of the five-state model
/// ([`derivative_with_current`]), as [`simulate_with_current`] and the replay of a drive log
/// integrate it. The caller checks the drive with [`Drive::validate_with_current`].
///
/// # Errors
/// Those of [`DormandPrince::integrate`].
pub fn advance_state_with_current(
    dp: &mut DormandPrince,
    p: &Parameters,
    drive: &Drive,
    x: &mut StateWithCurrent,
    hold: Hold,
) -> Result<(), ModelError> {
    let Hold { t0, t1, u } = hold;
    dp.integrate(|x| derivative_with_current(p, drive, x, u), x, t0, t1)
}

/// [`advance_state_with_current`] with a disturbance torque `w` [N·m] held on the arm beside
/// the drive's km·i ([`disturbed_derivative_with_current`]): one sample interval of a synthetic
/// log of a motor with inductance whose torque has an unlogged noise.
///
/// # Errors
/// Those of [`DormandPrince::integrate`].
pub fn advance_state_with_current_disturbed(
    dp: &mut DormandPrince,
    p: &Parameters,
    drive: &Drive,
    x: &mut StateWithCurrent,
    hold: Hold,
    w: f64,
) -> Result<(), ModelError> {
    let Hold { t0, t1, u } = hold;
    dp.integrate(|x| disturbed_derivative_with_current(p, drive, x, u, w), x, t0, t1)
}

/// Most samples one simulation returns (5 million: 240 MB of states).
pub const MAX_SAMPLES: usize = 5_000_000;

/// Simulates from `x0` at t = 0 to `stop` [s], sampling every `step` [s] and at
/// `stop` itself when it is not a whole number of steps.
///
/// Rectangular excitations are integrated exactly across their edges.
/// Continuous ones are held at their value at the start of each output step
/// (zero-order hold, as a DAC updated at the output rate would).
///
/// # Errors
/// [`ModelError::InvalidSetting`] for a non-positive step or stop time or more
/// than [`MAX_SAMPLES`] samples,
/// [`ModelError::InvalidParameter`] for invalid parameters, and any error of the integrator.
pub fn simulate(
    p: &Parameters,
    x0: State,
    input: &Excitation,
    stop: f64,
    step: f64,
    tol: Tolerances,
) -> Result<Trajectory, ModelError> {
    simulate_with_drive(p, &Drive::TORQUE, x0, input, stop, step, tol)
}

/// [`simulate`] with the excitation going through `drive`: `input` is then the drive's
/// command (current command [A] or voltage [V]; the torque [N·m] for [`Drive::TORQUE`],
/// which is [`simulate`] bit for bit), and the trajectory's `tau` holds that command. A current
/// loop of finite bandwidth (wc > 0) starts at rest ([`LOOP_INITIAL_CURRENT`]) and its current
/// is carried across samples ([`advance_with_current`]).
///
/// # Errors
/// Those of [`simulate`], and [`ModelError::InvalidParameter`] for invalid drive parameters
/// (Lm > 0 among them).
pub fn simulate_with_drive(
    p: &Parameters,
    drive: &Drive,
    x0: State,
    input: &Excitation,
    stop: f64,
    step: f64,
    tol: Tolerances,
) -> Result<Trajectory, ModelError> {
    p.validate()?;
    drive.validate_with_loop()?;
    let mut i = LOOP_INITIAL_CURRENT;
    let (t, tau, x) =
        grid(x0, input, stop, step, tol, |dp, x, hold| advance_with_current(dp, p, drive, x, &mut i, hold))?;
    Ok(Trajectory { t, tau, x })
}

/// [`simulate_with_drive`] with the motor current as a fifth state, for the drives that have
/// one (a current loop of bandwidth wc > 0, a motor with inductance Lm > 0; see
/// [`derivative_with_current`]): from `x0` = (θ0, θ̇0, θ1, θ̇1, i), it returns the trajectory
/// of the first four and the motor current i [A] at each sample time. For a drive without a
/// current state i stays at its initial value.
///
/// # Errors
/// Those of [`simulate_with_drive`], with wc > 0 and Lm > 0 allowed.
pub fn simulate_with_current(
    p: &Parameters,
    drive: &Drive,
    x0: StateWithCurrent,
    input: &Excitation,
    stop: f64,
    step: f64,
    tol: Tolerances,
) -> Result<(Trajectory, Vec<f64>), ModelError> {
    p.validate()?;
    drive.validate_with_current()?;
    let (t, tau, x) =
        grid(x0, input, stop, step, tol, |dp, x, hold| advance_state_with_current(dp, p, drive, x, hold))?;
    let (x, current) = x.iter().map(state::split).unzip();
    Ok((Trajectory { t, tau, x }, current))
}

/// Sample times [s], the input held from each, and the states there.
type Samples<const N: usize> = (Vec<f64>, Vec<f64>, Vec<[f64; N]>);

/// The sample grid of [`simulate`] (times, input held from each sample, states), with
/// `advance(dp, x, hold)` integrating the state over one interval with its input held ([`Hold`]).
fn grid<const N: usize>(
    x0: [f64; N],
    input: &Excitation,
    stop: f64,
    step: f64,
    tol: Tolerances,
    mut advance: impl FnMut(&mut DormandPrince, &mut [f64; N], Hold) -> Result<(), ModelError>,
) -> Result<Samples<N>, ModelError> {
    if !(step.is_finite() && step > 0.0) {
        return Err(ModelError::InvalidSetting { name: "step", value: step, reason: "must be > 0" });
    }
    if !(stop.is_finite() && stop >= 0.0) {
        return Err(ModelError::InvalidSetting { name: "stop", value: stop, reason: "must be >= 0" });
    }
    if !x0.iter().all(|v| v.is_finite()) {
        return Err(ModelError::NonFiniteState { time: 0.0 });
    }
    let steps = stop / step;
    if steps >= MAX_SAMPLES as f64 {
        return Err(ModelError::InvalidSetting {
            name: "stop / step",
            value: steps,
            reason: "more samples than one simulation returns (5 million)",
        });
    }
    let whole = (steps * (1.0 + 1e-12)).floor() as usize;
    // The grid t_k = k·step, and the stop time when it falls between two samples.
    let partial = stop - whole as f64 * step > 1e-9 * step;
    let n = whole + usize::from(partial);
    let time = |k: usize| if k > whole { stop } else { k as f64 * step };
    let (mut ts, mut us, mut xs) = (Vec::new(), Vec::new(), Vec::new());
    let mut dp = DormandPrince::new(tol);
    let mut x = x0;
    for k in 0..=n {
        let t0 = time(k);
        ts.push(t0);
        xs.push(x);
        if k == n {
            us.push(input.torque(t0));
            break;
        }
        let t1 = time(k + 1).min(stop);
        if input.is_rectangular() {
            us.push(input.torque(t0));
            let mut a = t0;
            while a < t1 {
                let b = input.next_edge(a, t1).unwrap_or(t1);
                let tau = input.torque(0.5 * (a + b));
                advance(&mut dp, &mut x, Hold { t0: a, t1: b, u: tau })?;
                a = b;
            }
        } else {
            let tau = input.torque(t0);
            us.push(tau);
            advance(&mut dp, &mut x, Hold { t0, t1, u: tau })?;
        }
    }
    Ok((ts, us, xs))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::energy;
    use crate::input::Pulse;
    use crate::params::table1;
    use crate::reference::PAPER_EXPERIMENT;
    use core::f64::consts::PI;

    #[test]
    fn papers_experiment_matches_the_reference_solution() {
        let tr = simulate(
            &table1(),
            [0.0, 0.0, PI, 0.0],
            &Excitation::Pulse(Pulse::PAPER),
            3.0,
            1e-3,
            Tolerances::uniform(1e-10).unwrap(),
        )
        .unwrap();
        for (t, x) in PAPER_EXPERIMENT {
            let k = (t / 1e-3_f64).round() as usize;
            assert!((tr.t[k] - t).abs() < 1e-12);
            for i in 0..4 {
                assert!((tr.x[k][i] - x[i]).abs() < 2e-8, "t={t} i={i}: {} vs {}", tr.x[k][i], x[i]);
            }
        }
    }

    #[test]
    fn energy_is_conserved_after_the_pulse() {
        let p = table1();
        let tol = Tolerances::uniform(1e-10).unwrap();
        let tr = simulate(&p, [0.0, 0.0, PI, 0.0], &Excitation::Pulse(Pulse::PAPER), 3.0, 0.01, tol).unwrap();
        let e0 = energy(&p, &tr.x[20]);
        assert!(e0 > energy(&p, &tr.x[0]) + 1e-3, "the pulse does work on the pendulum");
        for x in &tr.x[20..] {
            assert!((energy(&p, x) - e0).abs() < 1e-8, "{} vs {e0}", energy(&p, x));
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(32))]
        #[test]
        fn energy_is_conserved_without_friction_and_input(
            w0 in -20.0..20.0f64, th1 in -PI..PI, w1 in -15.0..15.0f64,
        ) {
            let p = table1();
            let x0 = [0.0, w0, th1, w1];
            let tol = Tolerances::uniform(1e-10).unwrap();
            let tr = simulate(&p, x0, &Excitation::Zero, 1.0, 0.05, tol).unwrap();
            let e0 = energy(&p, &x0);
            for x in &tr.x {
                proptest::prop_assert!((energy(&p, x) - e0).abs() < 1e-7 * (1.0 + e0.abs()));
            }
        }
    }

    #[test]
    fn regression_the_stop_time_was_dropped_when_not_a_whole_number_of_steps() {
        let tr =
            simulate(&table1(), [0.0, 0.0, PI, 0.0], &Excitation::Zero, 0.0025, 1e-3, Tolerances::default()).unwrap();
        assert_eq!(tr.t, vec![0.0, 1e-3, 2e-3, 0.0025]);
        let tr = simulate(&table1(), [0.0, 0.0, PI, 0.0], &Excitation::Zero, 1.0, 10.0, Tolerances::default()).unwrap();
        assert_eq!(tr.t, vec![0.0, 1.0]);
    }

    #[test]
    fn regression_a_huge_grid_was_allocated_until_memory_ran_out() {
        let x0 = [0.0, 0.0, PI, 0.0];
        for (stop, step) in [(1e9, 1e-3), (1.0, 1e-300)] {
            let e = simulate(&table1(), x0, &Excitation::Zero, stop, step, Tolerances::default()).unwrap_err();
            assert!(matches!(e, ModelError::InvalidSetting { .. }), "{e:?}");
        }
    }

    #[test]
    fn rejects_bad_settings() {
        let p = table1();
        let x0 = [0.0, 0.0, PI, 0.0];
        assert!(simulate(&p, x0, &Excitation::Zero, 1.0, 0.0, Tolerances::default()).is_err());
        assert!(simulate(&p, x0, &Excitation::Zero, f64::NAN, 0.1, Tolerances::default()).is_err());
        assert!(simulate(&p, [f64::NAN; 4], &Excitation::Zero, 1.0, 0.1, Tolerances::default()).is_err());
    }
}
