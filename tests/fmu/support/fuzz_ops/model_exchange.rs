//! The Model Exchange part of the FMI 2.0 call fuzzer ([`run`]): on a Model Exchange instance
//! that fmi2Instantiate made, a bounded sequence of calls decoded from the input through
//! initialization, event mode and continuous-time mode, then fmi2Terminate.
//!
//! The oracle, besides the statuses' range: a call the Model Exchange state machine forbids in
//! the tracked mode is fmi2Error, one it allows with valid arguments fmi2OK; fmi2SetTime to a
//! finite time is refused exactly when it lies before the start time, the second-last
//! fmi2CompletedIntegratorStep or the last event mode ([`TimeBounds`]), and the time read back
//! is the last one accepted; fmi2NewDiscreteStates asks for nothing and announces the next
//! encoder sample after the time; the encoder counts change only in fmi2NewDiscreteStates.

use super::super::fmu::{ERROR, EventInfo, OK, api};
use super::input::Input;
use super::world::{TIME, check, get_reals};
use furuta_fmu::{Structure, variables_for};
use std::ffi::{c_int, c_void};

/// What bounds Model Exchange's time from below (FMI 3.0 §3.2.1, which fmi2SetTime keeps too).
#[derive(Debug, Clone, Copy)]
struct TimeBounds {
    /// fmi2SetupExperiment's start time [s].
    start: f64,
    /// The second-last and last fmi2CompletedIntegratorStep's times [s].
    steps: [f64; 2],
    /// The last event mode's time, initialization's included [s].
    event: f64,
    /// The instance's time [s].
    time: f64,
}

impl TimeBounds {
    /// Whether the FMU must refuse the finite time `t`: before a bound by more than 1e-9·|t|.
    fn refuses(&self, t: f64) -> bool {
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(b.abs());
        [self.start, self.steps[0], self.event].iter().any(|&b| t < b && !close(t, b))
    }
}

/// The encoder counts of `c` (`None` unless fmi2OK: a count past an fmi2Integer).
fn counts(c: *mut c_void, vrs: &[u32; 2]) -> Option<[c_int; 2]> {
    let mut v = [0; 2];
    // SAFETY: live instance; two elements each.
    let s = check(unsafe { (api().get_integer)(c, vrs.as_ptr(), 2, v.as_mut_ptr()) }, "fmi2GetInteger");
    (s == OK).then_some(v)
}

/// Runs the calls decoded from `input` on `c`, a fresh Model Exchange instance of the FMU of
/// `kind`; returns the number of calls made. The instance is left terminated (or instantiated,
/// after a setup the FMU refused) for the caller to free.
pub(super) fn run(c: *mut c_void, kind: Structure, input: &mut Input<'_>) -> usize {
    let a = api();
    let vr = |name: &str| variables_for(kind).iter().find(|v| v.name == name).unwrap().value_reference;
    let count_vrs = [vr("counts0"), vr("counts1")];
    let start = if input.u8() & 1 == 0 { 0.0 } else { input.real() };
    // SAFETY (every call below): `c` is a live Model Exchange instance; every array passed is
    // valid for the length passed with it.
    unsafe {
        let s = check((a.setup_experiment)(c, 0, 0.0, start, 0, 0.0), "fmi2SetupExperiment");
        assert_eq!(s == OK, start.is_finite(), "fmi2SetupExperiment(start {start})");
        if s != OK {
            return 1;
        }
        assert_eq!(check((a.enter_initialization_mode)(c), "fmi2EnterInitializationMode"), OK);
        assert_eq!(check((a.exit_initialization_mode)(c), "fmi2ExitInitializationMode"), OK);
    }
    let mut calls = 3;
    let mut continuous = false;
    let mut tb = TimeBounds { start, steps: [start; 2], event: start, time: start };
    let mut sample = counts(c, &count_vrs);
    let n = input.u8() % 48;
    for _ in 0..n {
        calls += 1;
        // SAFETY: as above.
        unsafe {
            match input.u8() % 8 {
                0 => {
                    const DELTAS: [f64; 5] = [0.0, 2.5e-4, 1e-3, -1e-4, -2e-3];
                    let t = match input.u8() % 4 {
                        0 => input.real(),
                        _ => tb.time + DELTAS[usize::from(input.u8()) % DELTAS.len()],
                    };
                    let s = check((a.set_time)(c, t), "fmi2SetTime");
                    let expected = if !t.is_finite() || tb.refuses(t) { ERROR } else { OK };
                    assert_eq!(s, expected, "fmi2SetTime({t}) with {tb:?}");
                    if s == OK {
                        tb.time = t;
                    }
                }
                1 => {
                    let (mut enter, mut stop) = (1, 1);
                    let s = check(
                        (a.completed_integrator_step)(c, 1, &mut enter, &mut stop),
                        "fmi2CompletedIntegratorStep",
                    );
                    assert_eq!(s == OK, continuous, "fmi2CompletedIntegratorStep: {s}");
                    if s == OK {
                        assert_eq!((enter, stop), (0, 0), "no step events, nothing to stop for");
                        tb.steps = [tb.steps[1], tb.time];
                    }
                }
                2 => {
                    let s = check((a.enter_event_mode)(c), "fmi2EnterEventMode");
                    assert_eq!(s == OK, continuous, "fmi2EnterEventMode: {s}");
                    if s == OK {
                        continuous = false;
                        tb.event = tb.time;
                    }
                }
                3 => {
                    let mut info = EventInfo { flags: [1; 5], next_event_time: f64::NAN };
                    let s = check((a.new_discrete_states)(c, &mut info), "fmi2NewDiscreteStates");
                    assert_eq!(s == OK, !continuous, "fmi2NewDiscreteStates: {s}");
                    if s == OK {
                        assert_eq!(info.flags[..4], [0; 4], "{info:?}");
                        let next = info.next_event_time;
                        let after = next.is_finite() && next > tb.time;
                        assert!(info.flags[4] == 0 || after, "next event {next} at t = {}", tb.time);
                        sample = counts(c, &count_vrs);
                    }
                }
                4 => {
                    let s = check((a.enter_continuous_time_mode)(c), "fmi2EnterContinuousTimeMode");
                    assert_eq!(s == OK, !continuous, "fmi2EnterContinuousTimeMode: {s}");
                    continuous |= s == OK;
                }
                5 => {
                    let x: Vec<f64> = (0..kind.n_states()).map(|_| input.real()).collect();
                    let s = check((a.set_continuous_states)(c, x.as_ptr(), x.len()), "fmi2SetContinuousStates");
                    assert_eq!(s == OK, continuous && x.iter().all(|v| v.is_finite()), "fmi2SetContinuousStates {x:?}");
                }
                6 => assert_eq!(counts(c, &count_vrs), sample, "the counts changed between events"),
                _ => assert_eq!(get_reals(c, &[TIME]), Some(vec![tb.time]), "fmi2GetReal(time)"),
            }
        }
    }
    // SAFETY: as above.
    assert_eq!(check(unsafe { (a.terminate)(c) }, "fmi2Terminate"), OK);
    calls + 1
}
